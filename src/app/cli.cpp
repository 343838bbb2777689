#include <CLI/CLI.hpp>
#include <cctype>
#include <cmath>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <iomanip>
#include <iostream>
#include <nlohmann/json.hpp>
#include <optional>
#include <sstream>

#include "calibration/calibration.hpp"
#include "calibration/envelope.hpp"
#include "calibration/reference_data.hpp"
#include "calibration/validation.hpp"
#include "design/sweep.hpp"
#include "app/case_options.hpp"
#include "app/commands.hpp"
#include "io/files.hpp"
#include "io/format.hpp"
#include "sim/dynamics.hpp"
#include "sim/forecast.hpp"
#include "waves/regular_wave.hpp"
#include "vessel/parameters.hpp"
#include "vessel/vessel_io.hpp"

namespace wavecat::app {

std::optional<double> forecast_velocity_std(const CaseSpec& cs, const std::string& coefficients_file);  // calibrate_cli.cpp

namespace {

constexpr double kDeg = 180.0 / M_PI;

/// Default --duration, s: a forecast runs until steady, at most RunOptions' limit; a simulate
/// run records 200 s, long enough for the paper's reference cell to settle (0.25 m / 8 m: steady
/// after 126 s, then 12 periods of averaging; at the former 80 s the table reported 0.645 m/s, a
/// start-up value, for that cell's 0.831).
const double kForecastDuration = RunOptions{}.duration, kSimulateDuration = 200.0;

/// Options shared by every command that runs the model.
struct CaseOptions {
  double wave_height = std::nan("");
  double wavelength = std::nan("");
  std::string heading = "head";
  std::string theory = "airy";
  double depth = WaveSpec{}.depth;
  double dt = RunOptions{}.dt;
  std::optional<double> duration;  // unset: the command's default (a given value is checked)
  double tow_speed = 0.0;
  CLI::Option* tow_option = nullptr;  // given or not
  std::string vessel_file;
  std::string coefficients_file;
  std::vector<std::string> sets;
  bool json = false;
  bool no_band = false;  // forecast: skip the +-1 sigma band (12 extra runs)
};

void add_case_options(CLI::App* c, CaseOptions& o, bool wave_required, double default_duration) {
  auto* h = c->add_option("--wave-height", o.wave_height, "regular wave height H (crest to trough), m: >= 0 and at most the breaking limit 0.142 tanh(kh) lambda; 0 = still water");
  auto* l = c->add_option("--wavelength", o.wavelength, "wavelength lambda, m, in [0.5, 1000]");
  if (wave_required) { h->required(); l->required(); }
  c->add_option("--heading", o.heading, "head | following (head: waves from ahead)");
  c->add_option("--wave-theory", o.theory, "airy | stokes5 (Fenton 1985 fifth order)");
  c->add_option("--depth", o.depth, "water depth, m, in [0.5, 10000] and deeper than the foils reach (default 10, the CFD domain and tank)");
  c->add_option("--dt", o.dt, "time step, s, in [" + format_g(kMinTimeStep) + ", " + format_g(kMaxTimeStep) + "] (default " + format_g(RunOptions{}.dt, 6) + ")");
  c->add_option("--duration", o.duration, "longest simulated time, s, in (0, 100000] (default " + format_g(default_duration, 6) + ")");
  o.tow_option = c->add_option("--tow-speed", o.tow_speed, "towing-tank mode: hold the hull's surge speed at V m/s, in [-5, 10], and report the mean thrust, resistance and net force there (default: self-propelled)");
  add_vessel_options(c, o.vessel_file, o.coefficients_file, o.sets);
  c->add_flag("--json", o.json, "print one JSON object instead of the table");
}

std::string num(double x, int prec = 6) {
  std::ostringstream s;
  s << std::setprecision(prec) << x;
  return s.str();
}

void load_vessel(const CaseOptions& o, Vessel& v, Coefficients& c) {
  load_vessel_and_coefficients(o.vessel_file, o.coefficients_file, o.sets, v, c);
  check_vessel_consistency(v);
}

CaseSpec make_case(const CaseOptions& o, double default_duration) {
  CaseSpec cs;
  load_vessel(o, cs.vessel, cs.coef);
  auto bad = [](const std::string& m) { throw std::invalid_argument(m); };
  set_regular_wave(o.wave_height, o.wavelength, o.heading, cs);
  apply_run_settings(o.depth, o.dt, o.duration.value_or(default_duration), o.theory, cs);
  // The wave model checks the breaking limit (and Stokes 5th's validity) when it is built:
  // built here once, before simulate opens its output (a device output would get a header, then
  // the error; run_cli names the field --wave-height).
  RegularWave{cs.wave};
  if (o.tow_option && o.tow_option->count() > 0) {
    if (!std::isfinite(o.tow_speed) || o.tow_speed < -5.0 || o.tow_speed > 10.0)
      bad("--tow-speed = " + format_shortest(o.tow_speed) + ": must be in [-5, 10] m/s");
    cs.build.switches.tow_speed = o.tow_speed;
  }
  return cs;
}


/// Towing-tank mode (--tow-speed): the surge speed is imposed.
bool is_towed(const CaseSpec& cs) { return !std::isnan(cs.build.switches.tow_speed); }

void print_table(const CaseSpec& cs, const ForecastResult& r, const char* command = "forecast") {
  const Summary& s = r.summary;
  const double tow = cs.build.switches.tow_speed;
  const bool towed = is_towed(cs);
  std::cout << "wavecat " << command << ": H = " << cs.wave.height << " m, lambda = " << cs.wave.wavelength
            << " m, " << (cs.wave.heading == Heading::Head ? "head" : "following") << " seas, "
            << (cs.wave.theory == WaveTheory::Airy ? "Airy" : "Stokes 5th")
            << (towed ? ", towed at " + num(tow) + " m/s (towing-tank mode)" : std::string()) << "\n";
  auto row = [](const std::string& name, double v, const std::string& unit, int prec = 4) {
    std::cout << "  " << std::left << std::setw(28) << name << std::right << std::setw(12);
    if (std::isnan(v)) {
      std::cout << "n/a" << "  " << unit << "\n";
      return;
    }
    std::cout << std::fixed << std::setprecision(prec)
              << (std::abs(v) < 0.5 * std::pow(10.0, -prec) ? 0.0 : v)  // no "-0.0000"
              << "  " << unit << "\n";
  };
  row(towed ? "mean speed (towed)" : "mean speed V_C", s.velocity_mean, "m/s", 4);
  row("thrust foil #1 T1", s.thrust_mean[0], "N", 2);
  row("thrust foil #2 T2", s.thrust_mean[1], "N", 2);
  row("total thrust T_S", s.thrust_total_mean, "N", 2);
  row("hull resistance R_hull", s.hull_resistance_mean, "N", 2);
  row("  friction (ITTC-57, 1+k)", s.hull_friction_mean, "N", 2);
  row("  wave making (Michell)", s.hull_wave_making_mean, "N", 2);
  row("  added resistance, waves", s.hull_added_waves_mean, "N", 2);
  row("  wave surge, FK + diffr. (fwd)", s.hull_froude_krylov_mean, "N", 2);
  // Towed, the carriage takes the difference: T_S - R_hull > 0 means the boat would speed up.
  if (towed) row("net force T_S - R_hull", s.thrust_total_mean - s.hull_resistance_mean, "N", 2);
  row("heave amplitude", s.heave_amplitude, "m", 4);
  row("pitch amplitude", s.pitch_amplitude * kDeg, "deg", 2);
  row("foil #1 hinge angle min", s.foil_angle_min[0] * kDeg, "deg", 2);
  row("foil #1 hinge angle max", s.foil_angle_max[0] * kDeg, "deg", 2);
  row("foil #2 hinge angle min", s.foil_angle_min[1] * kDeg, "deg", 2);
  row("foil #2 hinge angle max", s.foil_angle_max[1] * kDeg, "deg", 2);
  const std::string no_waves = std::isnan(s.wave_period) ? "  (still water)" : "";
  row("wave period", s.wave_period, "s" + no_waves, 3);
  row("encounter period", s.encounter_period, "s" + no_waves, 3);
  std::cout << "  " << std::left << std::setw(28) << "steady" << std::right << std::setw(12)
            << (s.steady ? "yes" : "NO") << "  "
            << (s.steady ? "after " + num(s.time_to_steady, 4) + " s"
                         : "the means are over the last " + std::to_string(s.periods_averaged) +
                               (s.periods_averaged == 1 ? " period" : " periods") + " of a run that had not settled: a longer --duration" +
                               (std::string(command) == "simulate" ? " (or forecast) settles it" : " may settle it"))
            << "\n";
  std::cout << "  " << std::left << std::setw(28) << "run" << std::right << std::setw(12)
            << std::fixed << std::setprecision(1) << r.wall_time_ms << "  ms wall, "
            << s.steps << " steps, " << std::setprecision(1) << s.simulated_time << " s simulated\n";
  // The carriage is a stiff speed spring (30 /s), so the boat lags the set speed by the mean net
  // force over that stiffness: negligible at the paper's speeds (< 1 mm/s), 2.4 % at 10 m/s.
  // The forces above are at the mean speed printed; say so when it is off the set one.
  if (towed && std::abs(s.velocity_mean - tow) > 0.005 * std::max(std::abs(tow), 0.1))
    std::cout << "  note: the carriage held " << num(s.velocity_mean, 4) << " m/s, "
              << num(100.0 * (s.velocity_mean - tow) / std::max(std::abs(tow), 0.1), 2)
              << " % off the set " << num(tow, 4) << " m/s (a stiff speed spring); the forces are at "
              << num(s.velocity_mean, 4) << " m/s\n";
  // The stops are soft (a stiff rubber spring, not a wall), so a hard-driven foil swings past
  // the stop angle; say so, since the angle range above then is not the design's.
  for (int i = 0; i < 2; ++i) {
    const FoilParams& f = cs.vessel.foil[i];
    const double past = std::max(s.foil_angle_max[i], -s.foil_angle_min[i]) - f.stop_angle;
    if (past > 0.5 / kDeg)
      std::cout << "  note: foil #" << i + 1 << " swung " << num(past * kDeg, 3) << " deg past its "
                << num(f.stop_angle * kDeg, 3) << " deg stops (soft stops, "
                << num(f.stop_stiffness, 4) << " N m/rad)\n";
  }
  const std::string bal = force_balance_note(s, towed);
  if (!bal.empty()) std::cout << "  note: " << bal << "\n";
}

/// The table's sign conventions, printed last (after the band and the calibration-range line).
void print_signs() {
  std::cout << "  signs: thrust + forward, resistance + aft; pitch + bow down; hinge angle = foil "
               "minus hull, + nose down\n";
}

int cmd_params(bool json, const CaseOptions& o) {
  Vessel v;
  Coefficients c;
  load_vessel(o, v, c);
  const Vessel v0;
  const Coefficients c0;
  if (json) {
    nlohmann::ordered_json arr = nlohmann::ordered_json::array();
    for (const auto& p : parameter_table()) {
      arr.push_back({{"name", p.name}, {"unit", p.unit}, {"value", get_parameter(p, v, c)},
                     {"default", get_parameter(p, v0, c0)}, {"min", p.min}, {"max", p.max},
                     {"kind", p.kind == ParamKind::Vessel ? "vessel" : "coefficient"},
                     {"description", p.description}});
    }
    std::cout << arr.dump(2) << "\n";
    return 0;
  }
  std::cout << std::left << std::setw(34) << "name" << std::setw(11) << "unit" << std::right
            << std::setw(11) << "value" << std::setw(11) << "built-in" << std::setw(20)
            << "allowed range" << "  meaning\n";
  for (const auto& p : parameter_table()) {
    std::ostringstream range;
    range << "[" << num(p.min, 4) << ", " << num(p.max, 4) << "]";
    std::cout << std::left << std::setw(34) << p.name << std::setw(11) << p.unit << std::right
              << std::setw(11) << num(get_parameter(p, v, c), 5) << std::setw(11)
              << num(get_parameter(p, v0, c0), 5) << std::setw(20) << range.str() << "  "
              << p.description << "\n";
  }
  std::cout << "(value: what a run uses, after the vessel file, the coefficients file (the shipped "
               "calibration unless --coefficients says otherwise) and --set; built-in: the value "
               "without files, as --coefficients none gives; in --json the key \"default\")\n";
  return 0;
}

void print_range(const RangeCheck& rc) {
  if (!rc.inside) return;
  std::cout << "  " << std::left << std::setw(28) << "calibration range" << std::right << std::setw(12)
            << (*rc.inside ? "inside" : "OUTSIDE") << "  "
            << (*rc.inside ? "(" + rc.note + ")" : rc.note + ": coefficients extrapolated") << "\n";
}

/// Towing-tank mode only (a sweep row has no such columns): the imposed speed and the net force
/// T_S - R_hull the carriage takes, as `forecast` and `simulate` print them.
void add_towed_json(nlohmann::ordered_json& j, const CaseSpec& cs, const ForecastResult& r) {
  if (!is_towed(cs)) return;
  j["tow_speed_mps"] = cs.build.switches.tow_speed;
  j["net_force_N"] = r.summary.thrust_total_mean - r.summary.hull_resistance_mean;
}

/// With --json the keys stay those of every sweep row, so force_balance_note's warning (the table
/// prints it as a note) goes to stderr, where a person sees it.
void warn_if_unbalanced(const ForecastResult& r, bool towed) {
  const std::string bal = force_balance_note(r.summary, towed);
  if (!bal.empty()) std::cerr << "wavecat: warning: " << bal << "\n";
}

int cmd_forecast(const CaseOptions& o) {
  CaseSpec cs = make_case(o, kForecastDuration);
  const RangeCheck range = check_calibration_range(cs, o.coefficients_file);  // a malformed [envelope] fails first
  const ForecastResult r = forecast(cs);
  // The +-1 sigma band costs 12 perturbed forecasts (~0.2 s on 2 cores); --no-band skips it.
  // Towed, the speed is imposed: there is no V_C to put a band on.
  const bool towed = is_towed(cs);
  const std::optional<double> vstd = o.no_band || towed
                                         ? std::nullopt
                                         : forecast_velocity_std(cs, o.coefficients_file);  // calibrate_cli.cpp
  if (o.json) {
    nlohmann::ordered_json j = result_json(r);
    j["velocity_std_mps"] = vstd ? nlohmann::ordered_json(*vstd) : nlohmann::ordered_json(nullptr);
    add_towed_json(j, cs, r);
    add_range_json(j, range);
    std::cout << j.dump(2) << "\n";
    warn_if_unbalanced(r, towed);
  } else {
    print_table(cs, r);
    if (vstd) std::cout << "  V_C +- 1 sigma (coefficient covariance): +- " << num(*vstd, 3) << " m/s\n";
    print_range(range);
    print_signs();
  }
  return 0;
}

/// Flushes what was printed to standard output; false, with the error's errno in `err` (0 when
/// none is known), when it did not all get there. cout shares stdout's buffer
/// (sync_with_stdio), so its flush is the failing write: errno is taken there, not after the
/// second, empty fflush (which reported EIO for /dev/full's ENOSPC). (A write that failed
/// earlier, while the command ran, leaves no errno.)
bool flush_stdout(int& err) {
  errno = 0;
  std::cout.flush();
  err = errno;
  bool failed = !std::cout;
  if (std::fflush(stdout) != 0) {
    failed = true;
    if (err == 0) err = errno;
  }
  return !(failed || std::ferror(stdout));
}

int cmd_simulate(const CaseOptions& o, const std::string& out_path) {
  CaseSpec cs = make_case(o, kSimulateDuration);
  cs.run.stop_when_steady = false;
  if (out_path.empty()) throw std::invalid_argument("--out: a CSV file name is required");
  // Before the run: a missing directory, a directory or a read-only file is named now; a device
  // or FIFO (/dev/null, a pipe) is written in place, a link's target replaced (io/files.hpp).
  const OutputTarget target = resolve_output(out_path, "--out", true, OutputKind::Simulate);
  const std::string tmp = temporary_path(target.path);  // (regular files only)
  const RangeCheck range = check_calibration_range(cs, o.coefficients_file);
  std::optional<TempFileGuard> guard;  // an interrupted run (Ctrl-C, kill) leaves no .tmp behind
  if (!target.in_place) guard.emplace(tmp);
  // A regular file through its temporary; a device, pipe or descriptor (/dev/stdout) in place.
  std::FILE* raw = target.in_place ? open_in_place(target) : std::fopen(tmp.c_str(), "wb");
  if (!raw) throw std::runtime_error("--out " + out_path + ": cannot open for writing (" + std::strerror(errno) + ")");
  StdioStreamBuf raw_buf(raw);
  std::ostream f(&raw_buf);
  auto close_output = [&] {  // false if the last buffered bytes could not be written
    std::FILE* r = raw;
    raw = nullptr;
    return r == nullptr || std::fclose(r) == 0;
  };
  // The comment line names every input, so a time history can be traced back to its run (as the
  // sweep, balance and optimise headers do); tools/plot recognises the file by its first words.
  f << "# wavecat simulate: H=" << cs.wave.height << " m, lambda=" << cs.wave.wavelength
    << " m, heading=" << o.heading << ", theory=" << o.theory << ", depth=" << cs.wave.depth
    << " m, dt=" << cs.run.dt << " s";
  if (is_towed(cs)) f << ", towed at " << cs.build.switches.tow_speed << " m/s";
  f << ", vessel=" << (o.vessel_file.empty() ? default_vessel_path() : o.vessel_file)
    << ", coefficients=" << coefficients_file_in_use(o.coefficients_file).value_or("(built-in)");
  for (const std::string& set : o.sets) f << ", --set " << set;
  f << "; signs: x, u, thrust + forward; z up; theta + bow down; phi (hinge angle, foil minus"
       " hull) + nose down; R_* + aft, F_froude_krylov_x + forward; hinge forces: hull on foil\n";
  f << "t_s,x_m,u_mps,z_m,theta_deg,phi1_deg,phi2_deg,T1_N,T2_N,R_hull_N,hinge1_fx_N,hinge1_fz_N,"
       "hinge2_fx_N,hinge2_fz_N,eta_cg_m,alpha1_deg,alpha2_deg,R_friction_N,R_wave_making_N,"
       "R_added_waves_N,F_froude_krylov_x_N,R_surge_added_mass_N\n";
  f << std::setprecision(9);
  cs.run.observer = [&](const State& s, const Outputs& out) {
    f << s.t << ',' << s.q[0] << ',' << s.qd[0] << ',' << s.q[1] << ',' << s.q[2] * kDeg << ','
      << out.phi[0] * kDeg << ',' << out.phi[1] * kDeg << ',' << out.thrust[0] << ','
      << out.thrust[1] << ',' << out.hull_resistance << ',' << out.hinge_force[0][0] << ','
      << out.hinge_force[0][1] << ',' << out.hinge_force[1][0] << ',' << out.hinge_force[1][1]
      << ',' << out.eta_cg << ',' << out.alpha[0] * kDeg << ',' << out.alpha[1] * kDeg << ','
      << out.hull_friction << ',' << out.hull_wave_making << ',' << out.hull_added_waves << ','
      << out.hull_froude_krylov_x << ',' << out.hull_surge_added_mass << '\n';
  };
  ForecastResult r;
  // A wave-locked run (surf-riding) has no summary, but its time history is complete and is what
  // shows the capture, so it is kept and the error names it.
  std::optional<std::string> locked;
  try {
    try {
      r = forecast(cs);
    } catch (const WaveLocked& e) {
      locked = e.what();
    }
    f.flush();
    if (!f || !close_output()) throw std::runtime_error("--out " + out_path + ": write failed");
  } catch (...) {
    close_output();
    if (!target.in_place) std::remove(tmp.c_str());
    throw;
  }
  if (locked) {
    if (!target.in_place) commit_temporary(tmp, target, "--out");
    throw WaveLocked(*locked + " (time history written to " + out_path + ")");
  }
  if (o.json) {
    nlohmann::ordered_json j = result_json(r);
    // The same keys as forecast --json: simulate computes no band (a time history of one run).
    j["velocity_std_mps"] = nullptr;
    add_towed_json(j, cs, r);
    add_range_json(j, range);
    std::cout << j.dump(2) << "\n";
    warn_if_unbalanced(r, is_towed(cs));
  } else {
    print_table(cs, r, "simulate");
    print_range(range);
    print_signs();
    std::cout << "  time history written to " << out_path << "\n";
  }
  // The summary must reach standard output before the time history is put in place: with
  // `> /dev/full` the command failed and still left the CSV (review, session 21). (The shell's
  // redirection is checked again, with its message, by run_cli.)
  int err = 0;
  if (!flush_stdout(err)) {
    if (!target.in_place) std::remove(tmp.c_str());
    throw std::runtime_error(std::string("cannot write to standard output") +
                             (err ? std::string(" (") + std::strerror(err) + ")" : std::string()) +
                             "; the time history was not written");
  }
  if (!target.in_place) commit_temporary(tmp, target, "--out");
  return 0;
}

}  // namespace

CLI::App* add_sweep_command(CLI::App& app, std::function<int()>& run);  // app/sweep_cli.cpp
CLI::App* add_calibrate_command(CLI::App& app, std::function<int()>& run);  // app/calibrate_cli.cpp
CLI::App* add_validate_command(CLI::App& app, std::function<int()>& run);   // app/calibrate_cli.cpp
CLI::App* add_optimise_command(CLI::App& app, std::function<int()>& run);  // app/optimise_cli.cpp
CLI::App* add_balance_command(CLI::App& app, std::function<int()>& run);  // app/balance_cli.cpp

/// An output file may not be one of the command's input files or another of its outputs: a
/// calibrate with --out F --report F wrote the report over the coefficients and said "written",
/// and simulate --vessel F --out F replaced the vessel by its time history. (sweep's --out is
/// also what --resume reads; that is one option, not two.)
void require_distinct_files(CLI::App* sub) {
  static const char* kOutputs[] = {"--out", "--report", "--out-vessel", "--history"};
  static const char* kInputs[] = {"--vessel", "--coefficients", "--sea-states", "--config", "--start", "--thresholds"};
  std::vector<std::pair<std::string, std::string>> outs, all;
  auto value_of = [&](const char* name) -> std::string {
    const CLI::Option* o = sub->get_option_no_throw(name);
    return (o && o->count() > 0 && !o->results().empty()) ? o->results().front() : "";
  };
  for (const char* n : kOutputs)
    if (std::string v = value_of(n); !v.empty()) outs.emplace_back(n, v), all.emplace_back(n, v);
  for (const char* n : kInputs)
    if (std::string v = value_of(n); !v.empty()) {
      if (std::string(n) == "--coefficients" && v == kNoCoefficientsFile) continue;  // no file read
      all.emplace_back(n, v);
    }
  // The bundled inputs a command reads when the option is not given.
  if (sub->get_option_no_throw("--vessel") && value_of("--vessel").empty())
    all.emplace_back("the default vessel (--vessel)", default_vessel_path());
  if (sub->get_option_no_throw("--coefficients") && value_of("--coefficients").empty())
    all.emplace_back("the default coefficients (--coefficients)", default_coefficients_path());
  if (sub->get_option_no_throw("--config") && value_of("--config").empty())
    all.emplace_back("the default calibration config (--config)", default_calibration_config_path());
  if (sub->get_option_no_throw("--thresholds") && value_of("--thresholds").empty())
    all.emplace_back("the default thresholds (--thresholds)", default_thresholds_path());
  // Every file of the reference data directory (calibrate --report data/cfd_velocity.csv
  // replaced a table of the paper by a report).
  if (sub->get_option_no_throw("--data")) {
    const std::string dir = value_of("--data").empty() ? default_reference_dir() : value_of("--data");
    std::error_code ec;
    for (const auto& e : std::filesystem::directory_iterator(dir, ec))
      if (e.is_regular_file(ec)) all.emplace_back("a file of the reference data directory (--data)", e.path().string());
  }
  // Updating a file of the same kind in place is safe (read whole, then written through a
  // temporary file and renamed): calibrate --start c.toml --out c.toml, optimise --vessel v.toml
  // --out-vessel v.toml.
  auto in_place = [](const std::string& out, const std::string& in) {
    return (out == "--out" && in == "--start") || (out == "--out-vessel" && in == "--vessel");
  };
  for (const auto& [on, ov] : outs)
    for (const auto& [an, av] : all)
      if (on != an && !in_place(on, an) && same_file(ov, av))
        throw std::invalid_argument(on + " " + ov + ": the same file as " + an + "; give the output another name");
}

/// The error text with control characters and bytes that are not UTF-8 text shown as \xNN, so a
/// binary file's contents quoted in a message do not reach the terminal raw.
std::string printable(const std::string& s) {
  std::string out;
  for (std::size_t i = 0; i < s.size(); ++i) {
    const unsigned char c = static_cast<unsigned char>(s[i]);
    int len = c < 0x80 ? 1 : (c >> 5) == 0x6 ? 2 : (c >> 4) == 0xE ? 3 : (c >> 3) == 0x1E ? 4 : 0;
    bool ok = len > 0 && i + len <= s.size() && !(c < 0x20 || c == 0x7F);
    for (int k = 1; ok && k < len; ++k) ok = (static_cast<unsigned char>(s[i + k]) >> 6) == 0x2;
    if (ok) {
      out.append(s, i, len);
      i += len - 1;
    } else {
      char b[8];
      std::snprintf(b, sizeof b, "\\x%02X", c);
      out += b;
    }
  }
  return out;
}

/// An error message as printed: printable, and cut at 600 bytes (messages quote the input; most
/// sites cut their quote with excerpt(), and this bounds the rest: a 100 kB --seed, heading or
/// CLI11 conversion error was echoed whole; review, session 23).
std::string bounded(const std::string& s) {
  constexpr std::size_t kMax = 600;
  const std::string p = printable(s.size() > 4 * kMax ? s.substr(0, 4 * kMax) : s);
  return p.size() > kMax ? p.substr(0, kMax - 3) + "..." : p;
}

int run_cli(int argc, char** argv) {
  CLI::App app{"wavecat: self-propulsion forecasts for a wave-driven catamaran"};
  app.require_subcommand(1);
  CaseOptions fo, so, po;
  std::string sim_out;
  bool params_json = false;

  auto* f = app.add_subcommand("forecast", "steady self-propelled speed, thrust and motions in a regular wave");
  add_case_options(f, fo, true, kForecastDuration);
  f->add_flag("--no-band", fo.no_band, "skip the +-1 sigma speed band from the coefficient covariance (velocity_std_mps = null); a forecast then takes milliseconds");
  auto* s = app.add_subcommand("simulate", "time history from rest, written as CSV");
  add_case_options(s, so, true, kSimulateDuration);
  s->add_option("--out", sim_out, "output CSV file")->required();
  auto* p = app.add_subcommand("params", "list every parameter: name, unit, value, default, range, meaning");
  add_vessel_options(p, po.vessel_file, po.coefficients_file, po.sets);
  p->add_flag("--json", params_json, "JSON array");
  std::function<int()> run_sweep;
  auto* sw = add_sweep_command(app, run_sweep);
  std::function<int()> run_calibrate, run_validate;
  auto* cal = add_calibrate_command(app, run_calibrate);
  auto* val = add_validate_command(app, run_validate);
  std::function<int()> run_optimise;
  auto* opt = add_optimise_command(app, run_optimise);
  std::function<int()> run_balance;
  auto* bal = add_balance_command(app, run_balance);

  // Every option that takes a value refuses an empty one: CLI11 reads "" as 0 for a number, so
  // `--wave-height ""` ran a still-water forecast.
  const CLI::Validator non_empty(
      [](std::string& v) { return v.empty() ? std::string("no value given") : std::string(); }, "", "NONEMPTY");
  // One number grammar for every option, as for --set and the value lists (parse_number:
  // decimal, blanks around it ignored): CLI11's own conversion took hexadecimal ("--wavelength
  // 0x10" ran a 16 m forecast, "--threads 0x10" 16 threads) and a leading but not a trailing
  // blank (session-23 probe). Integers: decimal digits with an optional sign.
  auto without_blanks = [](const std::string& v) {
    const std::size_t b = v.find_first_not_of(' '), e = v.find_last_not_of(' ');
    return b == std::string::npos ? std::string() : v.substr(b, e - b + 1);
  };
  const CLI::Validator decimal_number(
      [without_blanks](std::string& v) {
        const std::string t = without_blanks(v);
        if (t.empty()) return std::string();  // left to NONEMPTY
        if (!parse_number(t)) return "'" + excerpt(t) + "' is not a finite decimal number";
        v = t;
        return std::string();
      },
      "", "DECIMAL");
  const CLI::Validator decimal_integer(
      [without_blanks](std::string& v) {
        const std::string t = without_blanks(v);
        if (t.empty()) return std::string();
        const std::size_t d = (t[0] == '+' || t[0] == '-') ? 1 : 0;
        if (d == t.size() || t.find_first_not_of("0123456789", d) != std::string::npos)
          return "'" + excerpt(t) + "' is not a decimal integer";
        // Handed on without leading zeros: CLI11 reads a leading 0 as octal ("--max-evals 010"
        // ran 8 evaluations, "--threads 08" was "not an integer"; review). The range is left to
        // the option's own check (a uint64 --seed names its range).
        const std::size_t nz = std::min(t.find_first_not_of('0', d), t.size() - 1);
        v = (t[0] == '-' ? "-" : "") + t.substr(nz);
        return std::string();
      },
      "", "DECIMAL_INTEGER");
  for (CLI::App* sub : app.get_subcommands([](CLI::App*) { return true; }))
    for (CLI::Option* opt : sub->get_options()) {
      if (opt->get_expected_min() > 0) opt->check(non_empty);
      const std::string t = opt->get_type_name();
      if (t == "FLOAT") opt->transform(decimal_number);
      else if (t == "INT" || t == "UINT") opt->transform(decimal_integer);
    }

  app.set_version_flag("--version", std::string("wavecat ") + WAVECAT_VERSION);

  // A first word that is no command: CLI11 only says "A subcommand is required".
  const std::vector<CLI::App*> subs = app.get_subcommands([](CLI::App*) { return true; });
  if (argc >= 2 && argv[1][0] != '-') {
    std::string names;
    bool known = false;
    for (const CLI::App* sub : subs) {
      known = known || sub->check_name(argv[1]);  // names and aliases (optimize)
      names += (names.empty() ? "" : ", ") + sub->get_name();
    }
    if (!known) {
      std::cerr << "wavecat: error: unknown command '" << bounded(argv[1]) << "': one of " << names
                << " (wavecat --help)\n";
      return 2;
    }
  }
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForVersion& e) {
    return app.exit(e);
  } catch (const CLI::ConversionError& e) {
    // "Could not convert: --threads = 1e3" -> name the kind of value the option takes.
    std::string msg = e.what();
    const std::string lead = "Could not convert: ";
    if (msg.rfind(lead, 0) == 0) {
      msg = msg.substr(lead.size());
      const std::string name = msg.substr(0, msg.find(' '));
      std::string kind = "a value of another form";
      for (const CLI::App* sub : subs)
        if (const CLI::Option* o = sub->get_option_no_throw(name)) {
          const std::string t = o->get_type_name();
          kind = t == "INT" || t == "UINT" ? "an integer in range" : t == "FLOAT" ? "a number" : "a " + t;
          if (*sub) break;  // the command being run decides, if it has the option
        }
      msg += ": not " + kind + " (wavecat COMMAND --help lists each option and its default)";
    }
    std::cerr << "wavecat: error: " << bounded(msg) << "\n";
    return 2;
  } catch (const CLI::ParseError& e) {
    std::string msg = e.what();
    // CLI11's "A subcommand is required" names neither the commands nor what was given instead
    // (`wavecat --bogus` said only that).
    if (msg == "A subcommand is required") {
      msg = "a command is required: forecast, simulate, sweep, optimise, balance, calibrate, validate or params "
            "(wavecat --help)";
      if (argc > 1) msg += "; got '" + std::string(argv[1]) + "'";
    }
    // CLI11 checks the required options before the unknown ones, so a misspelled required
    // option (`--wavelenght 8`) was reported as "--wavelength is required" without naming the
    // typo: name the first argument the parse left over (CLI11's remaining()), the likelier
    // mistake.
    if (msg.find("is required") != std::string::npos)
      for (const CLI::App* sub : subs) {
        if (!*sub) continue;
        for (const std::string& a : app.remaining(true))
          if (a.size() > 1 && a[0] == '-' && !std::isdigit(static_cast<unsigned char>(a[1]))) {
            msg = "unknown option " + a.substr(0, a.find('=')) + " (wavecat " + sub->get_name() +
                  " --help lists the options); " + msg;
            break;
          }
      }
    std::cerr << "wavecat: error: " << bounded(msg) << "\n";
    return 2;
  }
  // What a command printed must have reached standard output: `forecast --json > /dev/full`
  // exited 0 with nothing written (session-13 audit). The stream's error shows only when its
  // buffer is flushed, so flush and check once the command is done.
  auto checked_stdout = [](int rc) {
    int err = 0;
    if (flush_stdout(err)) return rc;
    std::cerr << "wavecat: error: cannot write to standard output"
              << (err ? std::string(" (") + std::strerror(err) + ")" : std::string()) << "\n";
    return rc != 0 ? rc : 1;
  };
  auto dispatch = [&]() -> int {
    if (*f) return cmd_forecast(fo);
    if (*s) return cmd_simulate(so, sim_out);
    if (*p) return cmd_params(params_json, po);
    if (*sw) return run_sweep();
    if (*cal) return run_calibrate();
    if (*val) return run_validate();
    if (*opt) return run_optimise();
    if (*bal) return run_balance();
    return 1;
  };
  try {
    for (CLI::App* sub : app.get_subcommands()) require_distinct_files(sub);
    return checked_stdout(dispatch());
  } catch (const SimulationDiverged& e) {
    std::cerr << "wavecat: error: " << bounded(e.what()) << "\n";
    return 3;
  } catch (const std::exception& e) {
    // The wave model names its own field (wave.height); at the command line it is --wave-height
    // (every command; forecast and simulate build the wave early, make_case; design/sweep.hpp).
    std::cerr << "wavecat: error: " << bounded(name_wave_input(e.what(), SeaState{})) << "\n";
    return 1;
  }
}

}  // namespace wavecat::app
