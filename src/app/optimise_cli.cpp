// `wavecat optimise`: command-line glue around the optimiser of design/optimise.hpp. Parses the
// design variables and the sea state(s) with the same set-up as forecast and sweep
// (case_options.hpp, the --sea-states reader of design/sweep.hpp), streams the convergence
// history, writes the best design as a vessel file and prints a table or one JSON object.
#include <CLI/CLI.hpp>
#include <unistd.h>

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <charconv>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <limits>
#include <functional>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include "app/case_options.hpp"
#include "app/line_writer.hpp"
#include "design/optimise.hpp"
#include "design/sweep.hpp"
#include "io/files.hpp"
#include "io/format.hpp"
#include "vessel/parameters.hpp"
#include "vessel/vessel_io.hpp"

namespace wavecat::app {

namespace {

struct OptimiseOptions {
  std::vector<std::string> vary;
  double wave_height = std::nan(""), wavelength = std::nan("");
  std::string heading = "head";
  std::string sea_states;
  std::string objective;  // empty: mean-speed, or weighted-speed with --sea-states
  std::string algorithm = "cobyla";
  int max_evals = 60;
  double xtol = 1e-3;
  unsigned long seed = 1;
  std::string out_vessel, history;
  bool json = false;
  std::string theory = "airy";
  double depth = WaveSpec{}.depth;
  double dt = RunOptions{}.dt;
  double duration = RunOptions{}.duration;
  int threads = 0;  // 0: hardware concurrency
  std::string vessel_file, coefficients_file;
  std::vector<std::string> sets;
  CLI::Option *wave_height_opt = nullptr, *wavelength_opt = nullptr, *heading_opt = nullptr;
};

nlohmann::ordered_json values_json(const OptimiseSpec& spec, const std::vector<double>& x) {
  nlohmann::ordered_json j = nlohmann::ordered_json::object();
  for (std::size_t i = 0; i < spec.variables.size() && i < x.size(); ++i) j[spec.variables[i].name] = x[i];
  return j;
}

/// The forecast / sweep command that reproduces the objective from the written vessel file.
std::string reproduce_command(const OptimiseOptions& o, const OptimiseSpec& spec, const std::string& vessel) {
  std::string s;
  if (spec.objective == ObjectiveKind::MeanSpeed) {
    s = "wavecat forecast --vessel " + vessel + " --wave-height " + format_shortest(spec.base.wave.height) +
        " --wavelength " + format_shortest(spec.base.wave.wavelength) + " --heading " + heading_name(spec.base.wave.heading);
  } else {
    s = "wavecat sweep --vessel " + vessel + " --sea-states " + o.sea_states;
  }
  s += " --wave-theory " + o.theory + " --depth " + format_shortest(o.depth) + " --dt " + format_shortest(o.dt) + " --duration " +
       format_shortest(o.duration);
  if (!o.coefficients_file.empty()) s += " --coefficients " + o.coefficients_file;
  // Coefficient values are not part of a vessel file: repeat the --set ones and the optimised ones.
  for (const auto& a : o.sets) {
    const ParamInfo* p = find_parameter(assignment_name(a));
    if (p && p->kind == ParamKind::Coefficient) s += " --set " + a;
  }
  for (const auto& dv : spec.variables) {
    const ParamInfo* p = find_parameter(dv.name);
    if (p && p->kind == ParamKind::Coefficient) s += " --set " + dv.name + "=@";
  }
  if (spec.objective == ObjectiveKind::MeanSpeed) s += " --json";
  else s += " --out FILE.csv";
  return s;
}

std::string with_coefficient_values(std::string cmd, const OptimiseSpec& spec, const OptimiseResult& r) {
  for (std::size_t i = 0; i < spec.variables.size(); ++i) {
    const std::string key = " --set " + spec.variables[i].name + "=@";
    const auto pos = cmd.find(key);
    if (pos != std::string::npos) cmd.replace(pos, key.size(), " --set " + spec.variables[i].name + "=" + format_shortest(r.best_x[i]));
  }
  return cmd;
}

/// What determines the run, for the history's first line (objective=NAME last, for tools/plot).
std::string command_summary(const OptimiseOptions& o, const OptimiseSpec& spec, const std::string& vessel_path,
                            const std::string& coef_path) {
  std::string s;
  for (const auto& v : spec.variables) s += "--vary " + v.name + "=" + format_shortest(v.lo) + ":" + format_shortest(v.hi) + " ";
  if (spec.objective == ObjectiveKind::MeanSpeed)
    s += "--wave-height " + format_shortest(spec.base.wave.height) + " --wavelength " + format_shortest(spec.base.wave.wavelength) +
         " --heading " + heading_name(spec.base.wave.heading) + " ";
  else
    s += "--sea-states " + o.sea_states + " ";
  s += "--algorithm " + std::string(algorithm_name(spec.algorithm)) + " --max-evals " +
       std::to_string(spec.max_evals) + " --xtol " + format_shortest(spec.xtol) + " --seed " + std::to_string(spec.seed) +
       " --wave-theory " + o.theory + " --depth " + format_shortest(o.depth) + " --dt " + format_shortest(o.dt) + " --duration " +
       format_shortest(o.duration) + " --vessel " + vessel_path + " --coefficients " + coef_path;
  for (const auto& a : o.sets) s += " --set " + a;
  // The units of the variables' columns too (named as `wavecat params` names them).
  std::string units;
  for (const auto& v : spec.variables) {
    const ParamInfo* info = find_parameter(v.name);
    units += "; " + v.name + " in " + (info ? info->unit : std::string("?"));
  }
  s += " --objective " + std::string(objective_name(spec.objective)) + " (maximised, m/s" + units + ") objective=" +
       objective_quantity(spec.objective);
  return s;
}

OptimiseSpec make_spec(const OptimiseOptions& o, std::string& vessel_path, std::string& coef_path) {
  OptimiseSpec spec;
  auto bad = [](const std::string& m) { throw std::invalid_argument(m); };
  if (o.vary.empty()) bad("--vary: at least one design variable NAME=LO:HI is required");
  for (const auto& v : o.vary) spec.variables.push_back(parse_design_variable(v));

  const bool seas = !o.sea_states.empty();
  if (o.objective.empty()) spec.objective = seas ? ObjectiveKind::WeightedSpeed : ObjectiveKind::MeanSpeed;
  else if (o.objective == "mean-speed") spec.objective = ObjectiveKind::MeanSpeed;
  else if (o.objective == "weighted-speed") spec.objective = ObjectiveKind::WeightedSpeed;
  else bad("--objective " + o.objective + ": must be mean-speed or weighted-speed");
  if (spec.objective == ObjectiveKind::WeightedSpeed && !seas)
    bad("--objective weighted-speed: needs --sea-states FILE");
  if (spec.objective == ObjectiveKind::MeanSpeed && seas)
    bad("--objective mean-speed: uses --wave-height/--wavelength, not --sea-states (use weighted-speed)");

  SweepSpec waves;  // only for the shared checks of sweep.hpp
  if (seas) {
    for (CLI::Option* opt : {o.wave_height_opt, o.wavelength_opt, o.heading_opt})
      if (opt && opt->count() > 0) bad("--sea-states: cannot be combined with " + opt->get_name());
    spec.sea_states = read_sea_states(o.sea_states);
    waves.sea_states = spec.sea_states;
  } else {
    if (!o.wave_height_opt || o.wave_height_opt->count() == 0) bad("--wave-height: required (or --sea-states FILE)");
    if (!o.wavelength_opt || o.wavelength_opt->count() == 0) bad("--wavelength: required (or --sea-states FILE)");
    waves.wave_heights = {o.wave_height};
    waves.wavelengths = {o.wavelength};
    if (o.heading == "head") spec.base.wave.heading = Heading::Head;
    else if (o.heading == "following") spec.base.wave.heading = Heading::Following;
    else bad("--heading = " + o.heading + ": must be head or following");
  }
  validate_sweep_spec(waves);
  spec.base.wave.height = seas ? 0.0 : o.wave_height;
  spec.base.wave.wavelength = seas ? 8.0 : o.wavelength;

  spec.algorithm = parse_algorithm(o.algorithm);
  spec.max_evals = o.max_evals;
  spec.xtol = o.xtol;
  spec.seed = o.seed;
  if (o.threads < 0 || o.threads > 4096)
    bad("--threads = " + std::to_string(o.threads) + ": must be in [0, 4096] (0: hardware concurrency)");
  spec.threads = o.threads > 0 ? o.threads : static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  load_vessel_and_coefficients(o.vessel_file, o.coefficients_file, o.sets, spec.base.vessel, spec.base.coef,
                               &vessel_path, &coef_path);
  apply_run_settings(o.depth, o.dt, o.duration, o.theory, spec.base);
  validate_optimise_spec(spec);
  return spec;
}

std::string values_text(const OptimiseSpec& spec, const std::vector<double>& x) {
  std::string s;
  for (std::size_t i = 0; i < spec.variables.size() && i < x.size(); ++i) {
    const ParamInfo* p = find_parameter(spec.variables[i].name);
    s += (i ? ", " : "") + spec.variables[i].name + " = " + format_g(x[i], 8) +
         (p && p->unit != "-" ? " " + p->unit : "");
  }
  return s;
}

int cmd_optimise(const OptimiseOptions& o) {
  std::string vessel_path, coef_path;
  const OptimiseSpec spec = make_spec(o, vessel_path, coef_path);
  // A missing --out-vessel directory fails now, not after the whole optimisation.
  // (resolve_output also refuses a directory or a read-only file.)
  // The vessel file is read back to check it reproduces the result: a device or pipe cannot be.
  // `--vessel F --out-vessel F` updates the user's vessel file in place, as asked; any other
  // existing file must be one wavecat wrote (io/files.hpp resolve_output).
  if (!o.out_vessel.empty() && same_file(o.out_vessel, vessel_path)) permit_replacing(o.out_vessel);
  if (!o.out_vessel.empty() && resolve_output(o.out_vessel, "--out-vessel", true, OutputKind::Vessel).in_place)
    throw std::runtime_error("--out-vessel " + o.out_vessel + ": not a regular file (the written vessel is read back); give a file name");

  // Each sea state once, before the first evaluation and before any file is written: a wave
  // above the breaking limit is bad input, not eight designs "scored -100" and a history of
  // failures. (The wave alone: whether a design fits the water depth or the hull is the
  // optimiser's feasibility question, asked design by design.)
  const std::vector<WaveSpec> waves = objective_waves(spec);
  for (std::size_t k = 0; k < waves.size(); ++k) {
    try {
      (void)RegularWave(waves[k]);
    } catch (const std::invalid_argument& e) {
      // A sea state from the file: name the file, the line and the column, as the file's other
      // errors do (it said "wave.height", a name the file does not use; session-23 probe).
      if (spec.objective == ObjectiveKind::WeightedSpeed && k < spec.sea_states.size() && spec.sea_states[k].line > 0) {
        std::string m = e.what();
        for (const auto& [from, to] : {std::pair<std::string, std::string>{"wave.height = ", "wave_height_m = "},
                                       {"wave.wavelength = ", "wavelength_m = "}})
          if (m.rfind(from, 0) == 0) m = to + m.substr(from.size());
        throw std::invalid_argument(o.sea_states + ":" + std::to_string(spec.sea_states[k].line) + ": " + m);
      }
      throw;
    }
    // The run options against that wave: not the sea-state file's fault, so no FILE:LINE.
    require_duration_holds_a_period(RegularWave(waves[k]), spec.base.run.duration, spec.base.build.ramp_periods);
  }

  std::unique_ptr<CheckedLineWriter> hist;
  std::unique_ptr<OutputFileLock> hist_lock;  // one writer per history file (io/files.hpp)
  if (!o.history.empty()) {
    resolve_output(o.history, "--history", true, OutputKind::History);  // not over a file wavecat did not write (io/files.hpp)
    hist_lock = std::make_unique<OutputFileLock>("--history", o.history);
    hist = std::make_unique<CheckedLineWriter>("--history", o.history, false, true);  // watchable
    hist->line("# wavecat optimise: " + command_summary(o, spec, vessel_path, coef_path));
    hist->line(history_header(spec));
  }
  // The sea states optimised for, against the coefficients' calibration envelope: a layout
  // tuned outside it is tuned to extrapolated coefficients.
  std::optional<bool> in_range;
  std::string range_note;
  if (const auto env = coefficients_envelope(o.coefficients_file)) {
    std::vector<std::string> outside;
    if (spec.objective == ObjectiveKind::MeanSpeed) {
      const std::string why = outside_envelope(*env, spec.base.wave.height, spec.base.wave.wavelength,
                                               spec.base.wave.heading);
      if (!why.empty()) outside.push_back(why);
    } else {
      for (const auto& st : spec.sea_states) {
        const std::string why = outside_envelope(*env, st.wave_height, st.wavelength, st.heading);
        if (!why.empty())
          outside.push_back("sea state H = " + format_g(st.wave_height, 6) + " m, lambda = " +
                            format_g(st.wavelength, 6) + " m, " + heading_name(st.heading) + ": " + why);
      }
    }
    in_range = outside.empty();
    range_note = outside.empty() ? "fitted on " + describe_envelope(*env) : outside.front();
    if (outside.size() > 1)
      range_note += " (and " + std::to_string(outside.size() - 1) + " more sea state" +
                    (outside.size() > 2 ? "s" : "") + " outside)";
  }
  const bool tty = isatty(fileno(stderr)) != 0;
  std::vector<std::string> notes;
  auto on_eval = [&](const Evaluation& e) {
    if (hist) hist->line(history_row(e));
    if (e.score.status == EvalStatus::Failed) {
      const std::string n = "evaluation " + std::to_string(e.index) + " (" + values_text(spec, e.x) + "): " +
                            e.score.note + "; scored " + format_g(e.score.objective, 6);
      notes.push_back(n);
      std::fprintf(stderr, "%swavecat optimise: note: %s\n", tty ? "\r\033[K" : "", n.c_str());
    }
    if (tty) {
      std::fprintf(stderr, "\revaluation %d/%d  best %s", e.index, spec.max_evals,
                   std::isnan(e.best_objective) ? "-" : format_g(e.best_objective, 6).c_str());
      std::fflush(stderr);
    }
  };
  OptimiseResult r;
  {
    const InterruptNotice notice("wavecat optimise: interrupted after ", static_cast<std::size_t>(spec.max_evals),
                                 " evaluations" + (o.history.empty() ? std::string() : "; the history so far is in " + o.history) +
                                     (o.out_vessel.empty() ? std::string() : "; no --out-vessel written"));
    r = optimise(spec, [&](const Evaluation& e) {
      on_eval(e);  // the history row first: the notice never counts a row not yet written
      InterruptNotice::progress(static_cast<std::size_t>(e.index));
    });
  }
  if (tty) std::fprintf(stderr, "\r\033[K");
  if (hist) hist->close();
  // An optimum whose forecast never settled is a transient's mean, not a steady speed: say so
  // (the objective is still what forecast reports for that design, so it is kept).
  const bool best_steady = r.found && all_steady(r.best);
  if (r.found && !best_steady) {
    const std::string n = "the best design's forecast did not reach a steady state within the " +
                          format_g(spec.base.run.duration, 6) +
                          " s run: its speed is the mean of the last periods of a speed still changing; "
                          "check it with `forecast --vessel` or rerun with a longer --duration";
    notes.push_back(n);
    std::fprintf(stderr, "wavecat optimise: note: %s\n", n.c_str());
  }

  std::string reproduce;
  if (r.found && !o.out_vessel.empty()) {
    reproduce = with_coefficient_values(reproduce_command(o, spec, o.out_vessel), spec, r);
    std::string header =
        "wavecat optimise: best design of " + std::to_string(r.evaluations) + " evaluations (evaluation " +
        std::to_string(r.best_index) + "; stopped: " + r.stop_reason + "), algorithm " + algorithm_name(spec.algorithm) +
        "\nobjective " + objective_name(spec.objective) + " = " + format_shortest(r.best.objective) + " m/s; baseline " +
        (r.baseline.status == EvalStatus::Ok ? format_shortest(r.baseline.objective) + " m/s"
                                             : std::string(eval_status_name(r.baseline.status))) +
        "\nvaried: " + values_text(spec, r.best_x) + "\nstarting from " + vessel_path + " (coefficients " +
        coef_path + (o.sets.empty() ? "" : ", with --set") + ")\nreproduce: " + reproduce;
    try {
      write_vessel_file(o.out_vessel, r.best_vessel, header);
    } catch (const std::exception& e) {
      // (the path was checked before the run; this is a failure while writing, e.g. a full disk)
      const std::string m = e.what();
      throw std::runtime_error(m.rfind("--out-vessel", 0) == 0 ? m : "--out-vessel " + m);
    }
    // The file must give the optimised vessel back bit for bit (forecast --vessel reproduces it).
    Vessel back;
    Coefficients cb;
    load_parameter_file(o.out_vessel, false, back, cb);
    Coefficients c0;
    for (const auto& p : parameter_table()) {
      if (p.kind != ParamKind::Vessel) continue;
      Vessel a = r.best_vessel, b = back;
      if (p.ref(a, c0) != p.ref(b, cb))
        throw std::runtime_error("--out-vessel " + o.out_vessel + ": " + p.name + " does not read back exactly");
    }
  }

  const bool base_ok = r.baseline.status == EvalStatus::Ok;
  if (o.json) {
    nlohmann::ordered_json j;
    j["objective"] = r.found ? nlohmann::ordered_json(r.best.objective) : nlohmann::ordered_json(nullptr);
    j["baseline_objective"] = base_ok ? nlohmann::ordered_json(r.baseline.objective) : nlohmann::ordered_json(nullptr);
    j["objective_name"] = objective_name(spec.objective);
    j["objective_quantity"] = objective_quantity(spec.objective);
    j["evaluations"] = r.evaluations;
    j["stop_reason"] = r.stop_reason;
    j["best"] = r.found ? values_json(spec, r.best_x) : nlohmann::ordered_json(nullptr);
    j["baseline"] = values_json(spec, r.baseline_x);
    j["baseline_status"] = eval_status_name(r.baseline.status);
    j["baseline_note"] = r.baseline.note;
    j["baseline_in_bounds"] = r.baseline_in_bounds;
    j["start"] = values_json(spec, r.start_x);
    j["best_evaluation"] = r.found ? nlohmann::ordered_json(r.best_index) : nlohmann::ordered_json(nullptr);
    j["best_steady"] = r.found ? nlohmann::ordered_json(best_steady) : nlohmann::ordered_json(nullptr);
    j["ok_evaluations"] = r.ok_evaluations;
    j["infeasible_evaluations"] = r.infeasible_evaluations;
    j["failed_evaluations"] = r.failed_evaluations;
    j["algorithm"] = algorithm_name(spec.algorithm);
    j["algorithm_description"] = algorithm_description(spec.algorithm);
    j["seed"] = spec.seed;
    nlohmann::ordered_json g = nlohmann::ordered_json::object();
    if (r.found)
      for (const auto& c : r.best.constraints) g[c.name] = c.value;
    j["constraints_at_best_m"] = g;
    if (r.found && spec.objective == ObjectiveKind::MeanSpeed && !r.best.results.empty()) {
      j["forecast"] = result_json(r.best.results[0]);
    } else if (r.found) {
      nlohmann::ordered_json arr = nlohmann::ordered_json::array();
      for (std::size_t k = 0; k < spec.sea_states.size() && k < r.best.results.size(); ++k) {
        const auto& s = spec.sea_states[k];
        const bool failed = k < r.best.ignored_failures.size() && !r.best.ignored_failures[k].empty();
        nlohmann::ordered_json e = {{"wave_height_m", s.wave_height}, {"wavelength_m", s.wavelength},
                                    {"heading", heading_name(s.heading)}, {"weight", s.weight},
                                    {"velocity_mean_mps", failed ? nlohmann::ordered_json(nullptr)
                                                                 : nlohmann::ordered_json(r.best.results[k].summary.velocity_mean)}};
        if (failed) e["error"] = r.best.ignored_failures[k];  // weight 0: no part in the objective
        arr.push_back(e);
      }
      j["sea_states"] = arr;
    }
    j["out_vessel"] = r.found && !o.out_vessel.empty() ? nlohmann::ordered_json(o.out_vessel) : nlohmann::ordered_json(nullptr);
    j["history"] = o.history.empty() ? nlohmann::ordered_json(nullptr) : nlohmann::ordered_json(o.history);
    j["reproduce"] = reproduce;
    j["notes"] = notes;
    j["in_calibration_range"] = in_range ? nlohmann::ordered_json(*in_range) : nlohmann::ordered_json(nullptr);
    j["calibration_range_note"] = in_range ? nlohmann::ordered_json(range_note) : nlohmann::ordered_json(nullptr);
    j["wall_time_s"] = r.wall_time_s;
    std::cout << j.dump(2) << "\n";
  } else {
    std::printf("wavecat optimise: maximise %s (%s) over %zu variable%s with %s [%s]\n", objective_name(spec.objective),
                spec.objective == ObjectiveKind::MeanSpeed
                    ? ("V_C at H = " + format_g(spec.base.wave.height, 6) + " m, lambda = " +
                       format_g(spec.base.wave.wavelength, 6) + " m, " + heading_name(spec.base.wave.heading) + " seas").c_str()
                    : ("weighted mean V_C over " + std::to_string(spec.sea_states.size()) + " sea states").c_str(),
                spec.variables.size(), spec.variables.size() == 1 ? "" : "s", algorithm_name(spec.algorithm),
                algorithm_description(spec.algorithm).c_str());
    std::printf("  baseline   %s  %s%s\n",
                base_ok ? (format_g(r.baseline.objective, 6) + " m/s").c_str() : eval_status_name(r.baseline.status),
                values_text(spec, r.baseline_x).c_str(), r.baseline_in_bounds ? "" : "  (outside the bounds; started clipped)");
    if (!base_ok) std::printf("             %s\n", r.baseline.note.c_str());
    if (r.found) {
      std::printf("  optimum    %s m/s", format_g(r.best.objective, 6).c_str());
      if (base_ok)
        std::printf(" (%+.2f %%)", 100.0 * (r.best.objective - r.baseline.objective) / std::abs(r.baseline.objective));
      std::printf("  %s%s\n", values_text(spec, r.best_x).c_str(), best_steady ? "" : "  (NOT steady)");
      for (std::size_t k = 0; k < r.best.ignored_failures.size(); ++k)
        if (!r.best.ignored_failures[k].empty())
          std::printf("             sea state %zu (weight 0, not in the objective) failed: %s\n", k + 1,
                      r.best.ignored_failures[k].c_str());
    } else {
      std::printf("  optimum    none: no evaluation was feasible and simulated\n");
    }
    std::printf("  evaluations %d (%d ok, %d infeasible, %d failed), %s; stopped: %s; %.2f s\n",
                r.evaluations, r.ok_evaluations, r.infeasible_evaluations, r.failed_evaluations,
                r.found ? ("best at evaluation " + std::to_string(r.best_index)).c_str() : "none feasible",
                r.stop_reason.c_str(), r.wall_time_s);
    if (r.found && !o.out_vessel.empty()) {
      // A varied model coefficient is not a vessel parameter: the file cannot carry it.
      std::string coefs;
      for (const auto& v : spec.variables)
        if (const ParamInfo* p = find_parameter(v.name); p && p->kind == ParamKind::Coefficient)
          coefs += (coefs.empty() ? "" : ", ") + v.name;
      std::printf("  best design written to %s%s\n  reproduce: %s\n", o.out_vessel.c_str(),
                  coefs.empty() ? ""
                                : (" (vessel parameters only: " + coefs +
                                   " is a model coefficient, given by --set as in the reproduce line)").c_str(),
                  reproduce.c_str());
    }
    if (!o.history.empty()) std::printf("  history written to %s\n", o.history.c_str());
    if (in_range)
      std::printf("  calibration range %s\n", *in_range ? ("inside (" + range_note + ")").c_str()
                                                       : ("OUTSIDE: " + range_note + ": coefficients extrapolated").c_str());
  }
  std::fflush(stdout);
  if (!r.found) {
    std::fprintf(stderr, "wavecat: error: optimise: no feasible design could be simulated in %d evaluations (%d infeasible, %d failed)%s\n",
                 r.evaluations, r.infeasible_evaluations, r.failed_evaluations,
                 o.out_vessel.empty() ? "" : "; no --out-vessel written");
    return 1;
  }
  return 0;
}

}  // namespace

/// Registers `wavecat optimise`; `run` is set to the function that executes it once parsed
/// (exceptions propagate to run_cli, which prints the one-line error).
CLI::App* add_optimise_command(CLI::App& app, std::function<int()>& run) {
  auto o = std::make_shared<OptimiseOptions>();
  auto* c = app.add_subcommand("optimise", "maximise the mean speed over design parameters (NLopt), within the geometric constraints");
  c->alias("optimize");
  std::string algos;
  for (const auto& n : algorithm_names()) algos += (algos.empty() ? "" : " | ") + n;
  c->footer(
      "Variables are scaled to [0, 1] inside (x = LO + u (HI - LO)); the start is the loaded design\n"
      "clipped into the bounds; LO and HI must lie within the parameter's range (`wavecat params`).\n"
      "Objectives: mean-speed = V_C of `forecast` at the regular wave (default); weighted-speed =\n"
      "sum w V_C / sum w over --sea-states (the sweep format wave_height_m,wavelength_m,heading,weight;\n"
      "the default when --sea-states is given), sea states run in parallel on --threads.\n"
      "Algorithms: cobyla (default): NLopt's local derivative-free algorithm that handles nonlinear\n"
      "inequality constraints itself (COBYLA), so the geometry constraints need no penalty wrapper;\n"
      "bobyqa, sbplx: local, bounds only, run inside AUGLAG for the constraints; direct-l, direct\n"
      "(ORIG_DIRECT_L / ORIG_DIRECT) and isres: global with native constraints; crs2 and mlsl\n"
      "(MLSL-LDS with a BOBYQA local polisher): global, inside AUGLAG. isres, crs2 and mlsl are\n"
      "stochastic: --seed makes them repeatable. Global runs need more --max-evals (~20-50 per variable).\n"
      "Constraints (g <= 0, NLopt inequality constraints, the geometry of the vessel check): foil\n"
      "shafts within the hull length, each foil's swept circle below the keel, the swept circles of the\n"
      "two pairs apart, draft below the hull depth, LCG inside the hull. A design that violates them is\n"
      "not simulated and scores -1 - violation[m]; a diverging or failing simulation scores -100 plus\n"
      "50 x the fraction of the run it survived, with a note; neither stops the search. The optimum is\n"
      "the best feasible evaluation.\n"
      "History CSV: '# wavecat optimise: ... objective=NAME', then evaluation,objective,best_objective,\n"
      "feasible,steady,<variables>, one row per evaluation in order (steady: 1 when every forecast of\n"
      "the design settled, 0 when not, empty when not simulated; tools/plot draws it).");
  c->add_option("--vary", o->vary, "design variable NAME=LO:HI, any parameter of `wavecat params` in its unit (repeatable)")->required();
  o->wave_height_opt = c->add_option("--wave-height", o->wave_height, "regular wave height H, m (mean-speed)");
  o->wavelength_opt = c->add_option("--wavelength", o->wavelength, "wavelength lambda, m (mean-speed)");
  o->heading_opt = c->add_option("--heading", o->heading, "head | following (mean-speed)");
  c->add_option("--sea-states", o->sea_states, "CSV wave_height_m,wavelength_m,heading,weight (# comments); weighted-speed");
  c->add_option("--objective", o->objective, "mean-speed | weighted-speed (default: mean-speed; weighted-speed with --sea-states)");
  c->add_option("--algorithm", o->algorithm, algos + " (default cobyla)");
  c->add_option("--max-evals", o->max_evals, "most objective evaluations")->capture_default_str();
  c->add_option("--xtol", o->xtol, "stop when a step moves every scaled variable by less than this")->capture_default_str();
  c->add_option("--seed", o->seed, "nlopt::srand seed for isres, crs2, mlsl")
      ->capture_default_str()
      ->check(CLI::Validator(  // CLI11 wraps "-1" to 2^64 - 1 for an unsigned option
          [](std::string& v) {
            // Digits only, and at most 2^64 - 1: a longer number was clamped to 2^64 - 1 silently
            // (and reported as a different seed than the one given).
            unsigned long x = 0;
            const auto [end, ec] = std::from_chars(v.data(), v.data() + v.size(), x);
            const bool ok = !v.empty() && v.find_first_not_of("0123456789") == std::string::npos &&
                            ec == std::errc() && end == v.data() + v.size();
            return ok ? std::string()
                      : "must be an integer in [0, " + std::to_string(std::numeric_limits<unsigned long>::max()) +
                            "], got '" + v + "'";
          },
          "", "SEED"));
  c->add_option("--out-vessel", o->out_vessel, "write the best design as a vessel file (forecast --vessel reads it)");
  c->add_option("--history", o->history, "write the convergence history CSV, one row per evaluation");
  c->add_flag("--json", o->json, "print one JSON object instead of the table");
  c->add_option("--threads", o->threads, "worker threads for the sea states of one design (default: hardware concurrency)");
  add_run_setting_options(c, o->theory, o->depth, o->dt, o->duration, "longest simulated time per forecast, s");
  add_vessel_options(c, o->vessel_file, o->coefficients_file, o->sets);
  run = [o] { return cmd_optimise(*o); };
  return c;
}

}  // namespace wavecat::app
