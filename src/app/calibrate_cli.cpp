// `wavecat calibrate` and `wavecat validate`: command-line glue around src/calibration/*, plus
// the +-1 sigma speed band of `wavecat forecast` (forecast_velocity_std). Registered in cli.cpp's
// run_cli with one call each.
#include <CLI/CLI.hpp>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <functional>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "app/case_options.hpp"
#include "calibration/calibration.hpp"
#include "calibration/reference_data.hpp"
#include "calibration/uncertainty.hpp"
#include "calibration/validation.hpp"
#include "io/files.hpp"
#include "sim/forecast.hpp"
#include "vessel/parameters.hpp"
#include "vessel/vessel_io.hpp"

namespace wavecat::app {

namespace {

struct CalibrateOptions {
  std::string data_dir;
  std::string fit = "all";
  std::vector<std::string> exclude;
  std::string out;
  std::string report;
  std::string config;
  std::string vessel_file;
  std::string start_file;
  int threads = 0;
  bool quiet = false;
  int global_search = 0;          ///< CRS2 evaluations before LM (0: none)
  unsigned seed = 1;              ///< of the global search
  bool ignore_declared_starts = false;
};

struct ValidateOptions {
  std::string coefficients_file;
  std::string vessel_file;
  std::string data_dir;
  std::string config;
  std::string thresholds;
  std::string holdout;
  bool cross_validate = false;
  bool variants = false;
  bool json = false;
  int threads = 0;
};

/// Model variants compared side by side by `validate --variants`: each switches one piece of
/// physics on or off at the shipped coefficients (not refitted), so the table shows what each
/// piece does to the agreement.
struct Variant {
  const char* name;
  std::function<void(Coefficients&)> apply;
};
const std::vector<Variant>& model_variants() {
  static const std::vector<Variant> v = {
      {"shipped (stern spring, dyn. stall, LEV, STF)", [](Coefficients&) {}},
      {"stern pair with the bow's spring (<= s20)", [](Coefficients& c) { c.hinge_stiffness_stern = 0.0; }},
      {"unsteady lift (Wagner/Jones)", [](Coefficients& c) { c.foil_unsteady = 1.0; }},
      {"no dynamic stall (quasi-steady, <= s19)", [](Coefficients& c) { c.foil_dynamic_stall = 0.0; }},
      {"no vortex lift (quasi-steady stall)", [](Coefficients& c) { c.foil_vortex_lift = 0.0; }},
      {"spanwise stall spread 5 deg (low-AR stall)", [](Coefficients& c) { c.foil_stall_spread = 5.0 * M_PI / 180.0; }},
      {"tandem wake (bow wake at the stern foils)", [](Coefficients& c) { c.foil_tandem_wake = 1.0; }},
      {"lift/drag on the 3/4-chord flow (<= s15)", [](Coefficients& c) { c.foil_force_midchord = 0.0; }},
      {"no hull forward-speed terms (<= s17)", [](Coefficients& c) { c.hull_forward_speed_terms = 0.0; }},
      {"no empirical added resistance", [](Coefficients& c) { c.added_resistance_empirical = 0.0; }},
      {"no Gerritsma-Beukelman added resistance", [](Coefficients& c) { c.added_resistance_motion = 0.0; }},
      {"no Michell wave making", [](Coefficients& c) { c.wave_making = 0.0; }},
  };
  return v;
}

/// The fitted variant coefficient files shipped in calibration/variants/fitted/, sorted by name
/// (none when the directory is missing: a trimmed install still validates).
std::vector<std::string> fitted_variant_files() {
  std::vector<std::string> files;
  std::error_code ec;
  const std::filesystem::path dir = std::filesystem::path(data_root()) / "calibration" / "variants" / "fitted";
  for (const auto& e : std::filesystem::directory_iterator(dir, ec))
    if (e.is_regular_file() && e.path().extension() == ".toml") files.push_back(e.path().string());
  std::sort(files.begin(), files.end());
  return files;
}

void print_progress(const FitProgress& p) {
  std::fprintf(stderr, "calibrate: iteration %3d  cost %.6g  |gradient| %.3g  %s  forecasts %ld  elapsed %.1f s\n",
               p.iteration, p.cost, p.gradient_max_norm, p.step_accepted ? "step accepted" : "step rejected",
               p.forecasts, p.elapsed_s);
  std::fflush(stderr);
}

int threads_or_default(int t) {
  if (t < 0 || t > 4096)
    throw std::invalid_argument("--threads = " + std::to_string(t) + ": must be in [0, 4096] (0: hardware concurrency)");
  return t;
}

int run_calibrate(const CalibrateOptions& o) {
  // A missing or wrong path is named with the option that gave it (as forecast --vessel does).
  if (!o.config.empty()) require_regular_file(o.config, "--config");
  if (!o.start_file.empty()) require_regular_file(o.start_file, "--start");
  if (!o.vessel_file.empty()) require_regular_file(o.vessel_file, "--vessel");
  CalibrationConfig cfg = load_calibration_config(o.config.empty() ? default_calibration_config_path() : o.config);
  for (const auto& note : cfg.omitted_notes) warn("wavecat calibrate: warning: " + note);
  if (o.global_search < 0 || o.global_search > 100000)
    throw std::invalid_argument("--global-search = " + std::to_string(o.global_search) +
                                ": must be in [0, 100000] evaluations (0: none)");
  // The declaration's starts are a previous fit's result; without them every coefficient starts
  // from the built-in default (or the --start file), e.g. for a start that has not seen some data.
  if (o.ignore_declared_starts)
    for (auto& fp : cfg.parameters) fp.start.reset();
  const ReferenceSet ref = load_reference_data(o.data_dir.empty() ? default_reference_dir() : o.data_dir);
  Vessel v;
  Coefficients start;  // built-in defaults: the fit does not depend on a previous fit's output
  load_parameter_file_warned(o.vessel_file.empty() ? default_vessel_path() : o.vessel_file, false, v, start);
  if (!o.start_file.empty()) load_parameter_file_warned(o.start_file, true, v, start);
  check_vessel_consistency(v);
  FitOptions fo;
  fo.fit = o.fit;
  fo.exclude = o.exclude;
  fo.threads = threads_or_default(o.threads);
  const bool quiet = o.quiet;
  // The Ctrl-C notice counts the global search's evaluations first, then the iterations.
  // (The evaluations the search really ran: CRS2 may stop before its budget.)
  const std::size_t searched = static_cast<std::size_t>(std::max(o.global_search, 0));
  auto evaluated = std::make_shared<std::atomic<std::size_t>>(0);
  fo.progress = [quiet, evaluated](const FitProgress& p) {
    if (!quiet) print_progress(p);
    InterruptNotice::progress(evaluated->load() + static_cast<std::size_t>(p.iteration));
  };
  fo.global_search_evaluations = o.global_search;
  fo.global_search_seed = o.seed;
  fo.search_progress = [quiet, n = o.global_search, evaluated](int k, double best, double elapsed) {
    evaluated->store(static_cast<std::size_t>(k));
    InterruptNotice::progress(static_cast<std::size_t>(k));
    if (!quiet && (k % 50 == 0 || k == n)) {
      std::fprintf(stderr, "calibrate: global search %5d/%d evaluations  best cost %.6g  elapsed %.1f s\n", k, n, best, elapsed);
      std::fflush(stderr);
    }
  };
  fit_datasets(fo.fit, fo.exclude);  // validate the options before the first forecast
  const std::string out = o.out.empty() ? default_coefficients_path() : o.out;
  const std::string report = !o.report.empty() ? o.report
                             : (std::filesystem::path(out).parent_path() / "REPORT.md").string();
  // Fail before the fit, not after it, when an output cannot be written (a missing directory, a
  // directory, a read-only file); then both files are written together or neither is.
  // `--start F --out F` continues a fit in place, as asked, whoever wrote F (io/files.hpp).
  if (!o.start_file.empty() && same_file(out, o.start_file)) permit_replacing(out);
  // The report's default place is beside the coefficients; a device or descriptor (/dev/null,
  // /dev/stdout) has no "beside": `--out /dev/null` wrote /dev/REPORT.md.
  // (The same-file refusal first: it is the more specific message when the file exists.)
  if (same_file(out, report))
    throw std::invalid_argument("--report " + report + ": the same file as --out; give the report another name");
  if (resolve_output(out, "--out", true, OutputKind::Coefficients).in_place && o.report.empty())
    throw std::invalid_argument("--out " + out + ": not a regular file, so the report has no default place "
                                "beside it; give --report FILE as well");
  resolve_output(report, "--report", true, OutputKind::Report);
  // Ctrl-C or kill during the fit says what was (not) written, as sweep and optimise do.
  FitResult r;
  std::vector<FitConsistencyRow> consistency;
  {
    const std::size_t iters = static_cast<std::size_t>(cfg.max_iterations);
    const InterruptNotice notice(
        "wavecat calibrate: interrupted after ", searched + iters,
        (searched ? " steps (" + std::to_string(searched) + " global-search evaluations, then up to " +
                        std::to_string(iters) + " iterations)"
                  : std::string(" iterations")) +
            "; nothing written (" + out + " and " + report + " unchanged)");
    // The first iteration line comes after the start point's Jacobian (~10 s): say what runs.
    if (!quiet) {
      std::fprintf(stderr, "calibrate: fitting %zu coefficients%s; the first iteration line follows the start "
                   "point's Jacobian (1 + 2 x %zu forecasts per reference cell)\n",
                   cfg.parameters.size(), o.global_search > 0 ? " after the global search" : "", cfg.parameters.size());
      std::fflush(stderr);
    }
    r = calibrate(v, start, ref, cfg, fo);
    // Is the fitted set one whose forecasts report the states it was fitted to (REPORT.md)?
    std::vector<std::pair<double, double>> cells;
    std::vector<double> window;
    for (const auto& row : r.residuals)
      if (row.dataset == "cfd_velocity") {
        cells.push_back({row.wave_height, row.wavelength});
        window.push_back(row.model);
      }
    consistency = fit_consistency(v, r.coef, cells, window, r.eval, fo.threads);
  }
  // The report first: should the second rename fail, a new report beside the old coefficients
  // (which forecasts keep using) is the lesser harm than new coefficients without their report.
  write_files_atomically({{report, fit_report_text(r) + "\n" + fit_consistency_markdown(consistency, r.eval.dt),
                           "--report"},
                          {out, coefficients_file_text(r), "--out"}});
  if (r.search_evaluations > 0)
    std::printf("wavecat calibrate: global search (CRS2, seed %u): %d evaluations, cost %.6g -> %.6g\n",
                r.search_seed, r.search_evaluations, r.search_start_cost, r.search_best_cost);
  std::printf("wavecat calibrate: %s after %d iterations, cost %.6g -> %.6g, %ld forecasts, %.1f s wall, %.1f s CPU\n",
              r.termination.c_str(), r.iterations, r.initial_cost, r.final_cost, r.forecasts, r.wall_time_s, r.cpu_time_s);
  for (const auto& p : r.parameters) {
    if (p.identifiable)
      std::printf("  %-34s %.17g +- %.3g%s%s\n", p.name.c_str(), p.value, p.sigma, p.note.empty() ? "" : "  ", p.note.c_str());
    else
      std::printf("  %-34s %.17g (not identifiable)  %s\n", p.name.c_str(), p.value, p.note.c_str());
  }
  for (const std::string d : {"cfd_velocity", "cfd_thrust", "cfd_resistance", "tank_velocity"}) {
    double s = 0, mx = 0;
    int n = 0;
    for (const auto& row : r.residuals)
      if (row.dataset == d && std::isfinite(row.relative_error)) {
        s += std::abs(row.relative_error);
        mx = std::max(mx, std::abs(row.relative_error));
        ++n;
      }
    const bool used = std::find(r.datasets.begin(), r.datasets.end(), d) != r.datasets.end();
    std::printf("  %-16s mean abs error %6.1f %%, max %6.1f %% (%d points%s)\n", d.c_str(),
                n ? 100 * s / n : 0.0, 100 * mx, n, used ? "" : ", not fitted");
  }
  const FitConsistencyCounts flags = count_flags(consistency);
  const int meta = flags.metastable, step = flags.step_sensitive, lng = flags.long_run_differs;
  // The report by the name it was written to (it said REPORT.md also for --report other.md; review).
  const std::string report_name = std::filesystem::path(report).filename().string();
  std::printf("  consistency: %d metastable, %d step-sensitive, %d long run differs of %zu CFD cells (%s)\n",
              meta, step, lng, consistency.size(), report_name.c_str());
  if (meta + step > 0)
    std::fprintf(stderr, "wavecat calibrate: warning: %d of %zu cells' forecasts do not report the state the fit saw "
                 "(%d metastable, %d step-sensitive; %s, 'Consistency of the fit'): the fit describes the "
                 "window or the step there, not the boat\n", meta + step, consistency.size(), meta, step,
                 report_name.c_str());
  if (lng > 0)
    std::fprintf(stderr, "wavecat calibrate: note: in %d of %zu cells a %.0f s run ends more than %.1f %% from the "
                 "forecast (%s, 'Consistency of the fit'): forecast and fit there describe a plateau the boat "
                 "leaves later\n", lng, consistency.size(), kLongRunDuration, 100 * kMetastableTolerance,
                 report_name.c_str());
  std::printf("  written: %s, %s\n", out.c_str(), report.c_str());
  return 0;
}

nlohmann::ordered_json num_or_null(double x) {
  return std::isfinite(x) ? nlohmann::ordered_json(x) : nlohmann::ordered_json(nullptr);
}

int run_validate(const ValidateOptions& o) {
  if (!o.config.empty()) require_regular_file(o.config, "--config");
  if (!o.thresholds.empty()) require_regular_file(o.thresholds, "--thresholds");
  if (!o.vessel_file.empty()) require_regular_file(o.vessel_file, "--vessel");
  if (!o.coefficients_file.empty() && o.coefficients_file != kNoCoefficientsFile)
    require_regular_file(o.coefficients_file, "--coefficients");
  const std::string cfg_path = o.config.empty() ? default_calibration_config_path() : o.config;
  const CalibrationConfig cfg = load_calibration_config(cfg_path);
  for (const auto& note : cfg.omitted_notes) warn("wavecat validate: warning: " + note);
  const ReferenceSet ref = load_reference_data(o.data_dir.empty() ? default_reference_dir() : o.data_dir);
  ValidationOptions vo;
  vo.thresholds = load_thresholds(o.thresholds.empty() ? default_thresholds_path() : o.thresholds);
  if (!o.holdout.empty() && o.holdout != "tank")
    throw std::invalid_argument("--holdout = " + o.holdout + ": only 'tank' can be held out");
  Vessel v;
  Coefficients c;
  load_parameter_file_warned(o.vessel_file.empty() ? default_vessel_path() : o.vessel_file, false, v, c);
  vo.fit_start = c;  // built-in defaults, as `calibrate` starts
  const std::optional<std::string> cf = coefficients_file_in_use(o.coefficients_file);
  if (cf) {
    vo.covariance = load_coefficient_covariance(*cf);  // first: a bad table is the only line
    load_parameter_file_warned(*cf, true, v, c);
  }
  check_vessel_consistency(v);
  vo.eval = cfg.eval;
  vo.threads = threads_or_default(o.threads);
  vo.holdout_tank = o.holdout == "tank";
  vo.cross_validate = o.cross_validate;
  vo.config = cfg;
  vo.progress = [](const std::string& s) { std::fprintf(stderr, "validate: %s\n", s.c_str()); std::fflush(stderr); };
  vo.fit_progress = print_progress;
  // Interrupted, validate would end without a word (the report is printed at the end): say how
  // far it got. The total is not known up front (refits, variants), so only the count is given.
  // Armed while the runs go on only: once printing starts the line would be false (`| head`
  // ends the process with SIGPIPE in the middle of the report).
  vo.run_done = [] { InterruptNotice::advance(); };
  std::optional<InterruptNotice> notice;
  notice.emplace("wavecat validate: interrupted after ", 0,
                 " model runs; nothing was printed (the report comes when every check has run)");
  const ValidationReport r = validate(v, c, ref, vo);
  std::string variants_table;  // appended to the text report (stderr with --json)
  if (o.variants) {
    // Side-by-side agreement of the model variants (plain runs, no refits, no extras).
    ValidationOptions plain = vo;
    plain.holdout_tank = false;
    plain.cross_validate = false;
    plain.covariance.reset();
    plain.forecast_consistency = false;
    char line[256];
    auto header = [&](const std::string& title) {
      std::string t = title;
      std::snprintf(line, sizeof line, "  %-46s %9s %9s %9s %9s %7s\n", "variant", "CFD V_C", "tank V_C", "T_S", "R_hull", "trends");
      return t + line;
    };
    // One row: the four datasets' mean abs errors and the trend checks of a plain validation.
    auto row = [&](const std::string& name, const Vessel& vv, const Coefficients& cv) {
      std::string cells[4] = {"-", "-", "-", "-"};
      std::string trends = "-";
      try {
        const ValidationReport rv = validate(vv, cv, ref, plain);
        const char* order[4] = {"cfd_velocity", "tank_velocity", "cfd_thrust", "cfd_resistance"};
        for (int k = 0; k < 4; ++k)
          for (const auto& d : rv.datasets)
            if (d.dataset == order[k]) {
              char b[32];
              std::snprintf(b, sizeof b, "%.1f %%", 100.0 * d.mean_abs);
              cells[k] = b;
            }
        int bad = 0;
        for (const auto& t : rv.trends) bad += t.pass ? 0 : 1;
        trends = bad == 0 ? "all ok" : std::to_string(bad) + " fail";
      } catch (const std::exception& e) {
        trends = "diverged";
      }
      std::snprintf(line, sizeof line, "  %-46s %9s %9s %9s %9s %7s\n", name.c_str(), cells[0].c_str(),
                    cells[1].c_str(), cells[2].c_str(), cells[3].c_str(), trends.c_str());
      return std::string(line);
    };
    std::string table = header("\nModel variants at the shipped coefficients (not refitted): mean abs error per dataset\n");
    for (const Variant& var : model_variants()) {
      Coefficients cv = c;
      var.apply(cv);
      table += row(var.name, v, cv);
    }
    // The same variants with their own fitted coefficients: a switch judged at coefficients
    // fitted without it understates what it can do (the stall spread: 34 % not refitted, ~9 %
    // refitted). Each file in calibration/variants/fitted/ is `calibrate`'s output for the
    // declaration of the same name in calibration/variants/ (README there); the rows use the
    // same fixed windows and vessel as the report above.
    const std::vector<std::string> fitted = fitted_variant_files();
    if (!fitted.empty()) {
      table += header("\nModel variants with their own fitted coefficients (calibration/variants/fitted/NAME.toml, written by\n"
                      "`wavecat calibrate --config calibration/variants/NAME.toml`): mean abs error per dataset\n");
      Vessel v0;
      Coefficients c0;
      load_parameter_file(o.vessel_file.empty() ? default_vessel_path() : o.vessel_file, false, v0, c0);
      for (const std::string& f : fitted) {
        Vessel vv = v0;
        Coefficients cv = c0;
        load_parameter_file_warned(f, true, vv, cv);
        table += row(std::filesystem::path(f).stem().string(), vv, cv);
      }
    }
    variants_table = table;
  }
  notice.reset();  // every run done: what follows is the report itself
  if (o.json) {
    nlohmann::ordered_json j;
    j["coefficients"] = cf ? *cf : std::string("(built-in)");
    j["thresholds"] = vo.thresholds.path;
    j["pass"] = r.pass;
    j["failed"] = r.failed;
    // Units: each dataset names the unit of its reference and model values; the rest in "units".
    j["units"] = {{"rel_error", "fraction (0.05 = 5 %), also mean_abs_rel_error and max_abs_rel_error"},
                  {"tank_validation", "m/s: D, U_D, S, E, U_dt, U_avg, U_SN, U_V, U_coef and the _cfd columns"},
                  {"cross_validation", "m/s: reference, predicted"},
                  {"forecast_consistency", "m/s: window_mps, forecast_mps, long_run_mps"},
                  {"wave_height_m", "m"}, {"wavelength_m", "m"}};
    auto ds_json = [&](const DatasetSummary& d) {
      nlohmann::ordered_json dj;
      dj["unit"] = d.dataset.find("velocity") != std::string::npos ? "m/s" : "N";
      dj["points"] = d.n;
      dj["mean_abs_rel_error"] = d.mean_abs;
      dj["max_abs_rel_error"] = d.max_abs;
      dj["rows"] = nlohmann::ordered_json::array();
      for (const auto& row : d.rows)
        dj["rows"].push_back({{"wave_height_m", row.wave_height}, {"wavelength_m", row.wavelength},
                              {"reference", row.reference}, {"model", row.model},
                              {"rel_error", row.relative_error}});
      return dj;
    };
    for (const auto& d : r.datasets) j["datasets"][d.dataset] = ds_json(d);
    j["tank_validation"] = nlohmann::ordered_json::array();
    for (const auto& t : r.tank)
      j["tank_validation"].push_back({{"wave_height_m", t.wave_height}, {"wavelength_m", t.wavelength},
                                      {"D", t.D}, {"U_D", t.U_D}, {"S", t.S}, {"E", t.E},
                                      {"U_dt", num_or_null(t.U_dt)}, {"U_avg", t.U_avg}, {"U_SN", num_or_null(t.U_SN)},
                                      {"U_V", num_or_null(t.U_V)}, {"U_coef", num_or_null(t.U_coef)},
                                      {"validated", t.validated}, {"S_cfd", t.S_cfd}, {"E_cfd", t.E_cfd},
                                      {"U_SN_cfd", t.U_SN_cfd}, {"U_V_cfd", t.U_V_cfd},
                                      {"validated_cfd", t.validated_cfd}});
    j["trends"] = nlohmann::ordered_json::array();
    for (const auto& t : r.trends) j["trends"].push_back({{"name", t.name}, {"pass", t.pass}, {"values", t.detail}});
    j["trends_skipped"] = r.trends_skipped;
    if (r.holdout) {
      j["holdout_tank"] = ds_json(*r.holdout);
      j["holdout_tank"]["fit_moved"] = fit_moved(*r.holdout_fit);  // false: the starts' prediction
      j["holdout_tank"]["tank_blind_start"] = r.holdout_tank_blind_start;  // holdout_start values
    }
    if (!r.cross_validation.empty()) {
      nlohmann::ordered_json cv = nlohmann::ordered_json::array();
      for (const auto& c2 : r.cross_validation)
        cv.push_back({{"wave_height_m", c2.wave_height}, {"wavelength_m", c2.wavelength},
                      {"reference", c2.reference}, {"predicted", c2.ok ? num_or_null(c2.predicted) : nullptr},
                      {"rel_error", c2.ok ? num_or_null(c2.relative_error) : nullptr},
                      {"refit_moved", c2.refit_moved}, {"error", c2.error}});
      j["cross_validation"]["rows"] = cv;
      j["cross_validation"]["mean_abs_rel_error"] = num_or_null(r.cross_validation_mean_abs.value_or(std::nan("")));
      j["cross_validation"]["max_abs_rel_error"] = num_or_null(r.cross_validation_max_abs.value_or(std::nan("")));
    }
    j["startup_window"]["rows"] = nlohmann::ordered_json::array();
    for (const auto& w : r.startup_window)
      j["startup_window"]["rows"].push_back(
          {{"wave_height_m", w.wave_height}, {"wavelength_m", w.wavelength},
           {"thrust_reference_N", num_or_null(w.thrust_reference)}, {"thrust_model_N", num_or_null(w.thrust_model)},
           {"thrust_rel_error", num_or_null(w.thrust_error)},
           {"resistance_reference_N", num_or_null(w.resistance_reference)},
           {"resistance_model_N", num_or_null(w.resistance_model)},
           {"resistance_rel_error", num_or_null(w.resistance_error)},
           {"velocity_model_mps", num_or_null(w.velocity_model)}});
    j["startup_window"]["thrust_mean_abs_rel_error"] = num_or_null(r.startup_thrust_mean_abs);
    j["startup_window"]["resistance_mean_abs_rel_error"] = num_or_null(r.startup_resistance_mean_abs);
    // The least mean T_S + mean R_hull error a closed steady balance can reach (validation.hpp);
    // it applies to the steady force window only, so with force_window = startup it is null.
    if (r.eval.force_window == ForceWindow::Steady)
      j["closed_balance_force_floor"] = {
          {"sum_of_mean_abs_rel_errors", num_or_null(r.closed_balance_floor.sum_of_mean_errors)},
          {"cells", r.closed_balance_floor.cells}};
    else
      j["closed_balance_force_floor"] = nullptr;
    j["forecast_consistency"] = nlohmann::ordered_json::array();
    for (const auto& f : r.forecast_consistency)
      j["forecast_consistency"].push_back({{"wave_height_m", f.wave_height}, {"wavelength_m", f.wavelength},
                                          {"window_mps", num_or_null(f.window)}, {"forecast_mps", num_or_null(f.forecast)},
                                          {"rel_difference", num_or_null(f.relative_difference)},
                                          {"metastable", f.metastable},
                                          {"long_run_mps", num_or_null(f.long_run)},
                                          {"long_run_rel_difference", num_or_null(f.long_run_difference)},
                                          {"long_run_differs", f.long_run_differs}, {"error", f.error}});
    j["checks"] = nlohmann::ordered_json::array();
    for (const auto& ck : r.checks)
      j["checks"].push_back({{"name", ck.name}, {"value", num_or_null(ck.value)}, {"limit", ck.limit}, {"pass", ck.pass}});
    std::cout << j.dump(2) << "\n";
    std::cerr << variants_table;
  } else {
    std::cout << format_validation(r) << variants_table;
  }
  std::cout.flush();
  if (!r.pass) {
    std::string f;
    for (std::size_t i = 0; i < r.failed.size(); ++i) f += (i ? "; " : "") + r.failed[i];
    std::fprintf(stderr, "wavecat validate: failed: %s\n", f.c_str());
  }
  return r.pass ? 0 : 1;
}

}  // namespace

CLI::App* add_calibrate_command(CLI::App& app, std::function<int()>& run) {
  auto o = std::make_shared<CalibrateOptions>();
  auto* c = app.add_subcommand("calibrate", "fit the model coefficients to the paper's CFD and tank data (Ceres)");
  c->add_option("--data", o->data_dir, "reference data directory (default data/reference)");
  c->add_option("--fit", o->fit, "cfd | tank | all (default all)")->check(CLI::IsMember({"cfd", "tank", "all"}));
  c->add_option("--exclude", o->exclude, "leave out a dataset: cfd_velocity, cfd_thrust, cfd_resistance, tank_velocity (repeatable)");
  c->add_option("--out", o->out, "coefficients file to write (default calibration/coefficients.toml; REPORT.md beside it)");
  c->add_option("--report", o->report, "report file (default REPORT.md next to --out)");
  c->add_option("--config", o->config, "fit declaration (default calibration/calibration.toml)");
  c->add_option("--vessel", o->vessel_file, "vessel file (default data/vessels/wave-controller.toml)");
  c->add_option("--start", o->start_file, "start from this coefficients file instead of the built-in defaults");
  c->add_flag("--ignore-declared-starts", o->ignore_declared_starts, "start every fitted coefficient from the built-in default (or the --start file) instead of the declaration's start values");
  CLI::Option* gs = c->add_option("--global-search", o->global_search, "derivative-free global search (NLopt CRS2) of this many cost evaluations over the declared bounds before Levenberg-Marquardt (default 0: none; each is one forecast per cell)");
  c->add_option("--seed", o->seed, "seed of the global search (default 1; the same seed gives the same fit)")->needs(gs);
  c->add_option("--threads", o->threads, "worker threads (default 0 = all cores; results identical for any count)");
  c->add_flag("--quiet", o->quiet, "no progress on stderr");
  run = [o] { return run_calibrate(*o); };
  return c;
}

CLI::App* add_validate_command(CLI::App& app, std::function<int()>& run) {
  auto o = std::make_shared<ValidateOptions>();
  auto* c = app.add_subcommand("validate", "run every bundled reference case and check the acceptance thresholds (exit 1 on failure)");
  c->add_option("--coefficients", o->coefficients_file, "coefficients file (default calibration/coefficients.toml when present; none = the uncalibrated built-in defaults)");
  c->add_option("--vessel", o->vessel_file, "vessel file (default data/vessels/wave-controller.toml)");
  c->add_option("--data", o->data_dir, "reference data directory (default data/reference)");
  c->add_option("--config", o->config, "calibration declaration for run options and refits (default calibration/calibration.toml)");
  c->add_option("--thresholds", o->thresholds, "acceptance thresholds (default calibration/thresholds.toml)");
  c->add_option("--holdout", o->holdout, "tank: fit on CFD data only, then predict the tank points")->check(CLI::IsMember({"tank"}));
  c->add_flag("--cross-validate", o->cross_validate, "leave-one-out over the 16 CFD V_C cells (slow)");
  c->add_flag("--variants", o->variants, "also compare the model variants (unsteady lift, dynamic stall, added-resistance and wave-making terms off) side by side, at the shipped coefficients and with their own fitted ones (calibration/variants/fitted/)");
  c->add_flag("--json", o->json, "print one JSON object");
  c->add_option("--threads", o->threads, "worker threads (default 0 = all cores)");
  run = [o] { return run_validate(*o); };
  return c;
}

/// The +-1 sigma of V_C propagated from the coefficient covariance of the coefficients file the
/// forecast used (explicit --coefficients, else the default file when it exists); nullopt when
/// that file has no covariance (or there is no file).
std::optional<double> forecast_velocity_std(const CaseSpec& cs, const std::string& coefficients_file) {
  const std::optional<std::string> cf = coefficients_file_in_use(coefficients_file);
  if (!cf) return std::nullopt;
  const auto cov = load_coefficient_covariance(*cf);  // malformed tables: an error
  if (!cov || cov->names.empty()) {
    // Said, not silently dropped (a file from `calibrate --fit tank` has an empty [sigma]; the
    // table lost its band line without a word, while `sweep --band` refuses such a file; probe).
    std::fprintf(stderr, "wavecat forecast: note: no +-1 sigma band: %s has no coefficient covariance ([sigma] and "
                         "[correlation]), so velocity_std_mps is null\n", cf->c_str());
    return std::nullopt;
  }
  try {
    return velocity_uncertainty(cs, *cov).sigma;
  } catch (const std::exception& e) {
    // A perturbed run diverged: no band rather than no forecast, and said so (the table used
    // to drop its band line without a word).
    std::fprintf(stderr, "wavecat forecast: note: no +-1 sigma band: a perturbed forecast failed (%s)\n", e.what());
    return std::nullopt;
  }
}

}  // namespace wavecat::app
