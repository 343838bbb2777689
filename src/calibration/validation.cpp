#include "calibration/validation.hpp"
#include "io/files.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <sstream>
#include <stdexcept>
#include <toml++/toml.h>

#include "sim/forecast.hpp"
#include "vessel/vessel_io.hpp"

namespace wavecat {

std::string default_thresholds_path() { return data_root() + "/calibration/thresholds.toml"; }

Thresholds load_thresholds(const std::string& path) {
  const toml::table tbl = parse_toml_file(path);
  Thresholds t;
  t.path = path;
  auto where = [&](const toml::node& n) {
    return path + ":" + std::to_string(n.source().begin.line) + ":" + std::to_string(n.source().begin.column);
  };
  // An empty file is a mistake (a truncated copy), not "the built-in thresholds".
  if (tbl.empty()) throw std::runtime_error(path + ": sets no thresholds (keys: cfd_velocity_mean_abs, ..., trends)");
  for (auto&& [k, n] : tbl) {
    const std::string key(k.str());
    if (key == "trends") {
      auto b = n.value_exact<bool>();
      if (!b) throw std::runtime_error(where(n) + ": trends must be true or false");
      t.trends = *b;
      continue;
    }
    double x = 0;
    if (auto d = n.value_exact<double>()) x = *d;
    else if (auto i = n.value_exact<int64_t>()) x = static_cast<double>(*i);
    else throw std::runtime_error(where(n) + ": " + key + " must be a number (a fraction, 0.05 = 5 %)");
    if (!(x > 0) || !std::isfinite(x)) throw std::runtime_error(where(n) + ": " + key + " must be > 0");
    if (key == "cfd_velocity_mean_abs") t.cfd_velocity_mean_abs = x;
    else if (key == "tank_velocity_mean_abs") t.tank_velocity_mean_abs = x;
    else if (key == "holdout_tank_mean_abs") t.holdout_tank_mean_abs = x;
    else if (key == "cfd_thrust_mean_abs") t.cfd_thrust_mean_abs = x;
    else if (key == "cfd_resistance_mean_abs") t.cfd_resistance_mean_abs = x;
    else if (key == "cross_validation_mean_abs") t.cross_validation_mean_abs = x;
    else
      throw std::runtime_error(where(n) + ": unknown key '" + key +
                               "' (cfd_velocity_mean_abs, tank_velocity_mean_abs, holdout_tank_mean_abs, "
                               "cfd_thrust_mean_abs, cfd_resistance_mean_abs, cross_validation_mean_abs, trends)");
  }
  // Every limit comes from the file: one left out would be checked against a built-in value the
  // file does not show (cross_validation_mean_abs is the one optional check).
  for (const char* k : {"cfd_velocity_mean_abs", "tank_velocity_mean_abs", "holdout_tank_mean_abs",
                        "cfd_thrust_mean_abs", "cfd_resistance_mean_abs", "trends"})
    if (!tbl.contains(k))
      throw std::runtime_error(path + ": missing key '" + k + "' (every threshold is set in the file; "
                               "only cross_validation_mean_abs may be left out)");
  return t;
}

namespace {

bool same(double a, double b) { return std::abs(a - b) < 1e-9; }

const CellOutput* find_cell(const std::vector<CellOutput>& cells, double H, double L) {
  for (const auto& c : cells)
    if (same(c.wave_height, H) && same(c.wavelength, L)) return &c;
  return nullptr;
}

DatasetSummary summarise(const std::string& name, const std::vector<ReferencePoint>& pts,
                         const std::vector<CellOutput>& cells) {
  DatasetSummary s;
  s.dataset = name;
  for (const auto& p : pts) {
    if (!p.value) continue;
    const CellOutput* c = find_cell(cells, p.wave_height_m, p.wavelength_m);
    if (!c) continue;
    ValidationRow r{name, p.wave_height_m, p.wavelength_m, *p.value, model_value(name, *c), 0};
    r.relative_error = (r.model - r.reference) / r.reference;
    s.rows.push_back(r);
    ++s.n;
    s.mean_abs += std::abs(r.relative_error);
    s.max_abs = std::max(s.max_abs, std::abs(r.relative_error));
  }
  if (s.n) s.mean_abs /= s.n;
  return s;
}

std::string f3(double x) {
  char b[32];
  std::snprintf(b, sizeof b, "%.3f", x);
  return b;
}

/// The forecast of one cell with the validation's wave and step settings.
CaseSpec cell_case(const Vessel& v, const Coefficients& c, double H, double L, const EvalOptions& e) {
  CaseSpec cs;
  cs.vessel = v;
  cs.coef = c;
  cs.wave.height = H;
  cs.wave.wavelength = L;
  cs.wave.depth = e.depth;
  cs.wave.theory = e.theory;
  cs.wave.heading = e.heading;
  cs.run.dt = e.dt;
  return cs;
}

}  // namespace

double long_run_velocity(const Vessel& v, const Coefficients& c, double wave_height, double wavelength,
                         EvalOptions e) {
  e.duration = kLongRunDuration;
  const CellOutput co = evaluate_cell(v, c, wave_height, wavelength, e);
  if (!co.ok) throw std::runtime_error(co.error);
  return co.velocity;
}

std::vector<FitConsistencyRow> fit_consistency(const Vessel& v, const Coefficients& c,
                                               const std::vector<std::pair<double, double>>& cells,
                                               const std::vector<double>& window,
                                               const EvalOptions& eval, int threads) {
  const int n = static_cast<int>(cells.size());
  std::vector<FitConsistencyRow> rows(cells.size());
  std::vector<double> v_full(cells.size()), v_half(cells.size()), v_long(cells.size());
  // The long runs first: each is ~5-10 forecasts' work, so the threads finish together.
  parallel_for(3 * n, threads, [&](int k) {
    const int i = k < n ? k : (k - n) / 2;
    CaseSpec cs = cell_case(v, c, cells[i].first, cells[i].second, eval);
    const bool half = k >= n && (k - n) % 2 == 1;
    if (half) cs.run.dt *= 0.5;
    double V = std::nan("");
    try {
      V = k < n ? long_run_velocity(v, c, cells[i].first, cells[i].second, eval) : forecast(cs).summary.velocity_mean;
    } catch (const std::exception&) {
    }
    (k < n ? v_long : half ? v_half : v_full)[i] = V;
  });
  for (int i = 0; i < n; ++i) {
    FitConsistencyRow& r = rows[i];
    r.wave_height = cells[i].first;
    r.wavelength = cells[i].second;
    r.window = window[i];
    r.forecast = v_full[i];
    r.forecast_half = v_half[i];
    r.metastable = !(std::abs(r.forecast - r.window) <= kMetastableTolerance * std::abs(r.window));
    r.step_sensitive = !(std::abs(r.forecast_half - r.forecast) <= kStepSensitiveTolerance * std::abs(r.forecast_half));
    r.long_run = v_long[i];
    // A long run that failed (NaN) flags nothing: the table says "failed", as validate's does.
    r.long_run_differs = std::isfinite(r.long_run) && std::isfinite(r.forecast) &&
                         std::abs(r.long_run - r.forecast) > kMetastableTolerance * std::abs(r.forecast);
  }
  return rows;
}

FitConsistencyCounts count_flags(const std::vector<FitConsistencyRow>& rows) {
  FitConsistencyCounts n;
  for (const auto& r : rows) {
    n.metastable += r.metastable;
    n.step_sensitive += r.step_sensitive;
    n.long_run_differs += r.long_run_differs;
  }
  return n;
}

std::string fit_consistency_markdown(const std::vector<FitConsistencyRow>& rows, double dt) {
  std::string s = "## Consistency of the fit\n\n";
  const FitConsistencyCounts n = count_flags(rows);
  char b[1024];
  std::snprintf(b, sizeof b,
                "Does the fitted set describe the states `forecast` reports? At every CFD V_C cell: the fixed-window V_C "
                "the fit saw, the forecast's (warm start, steady detection) at dt = %g s and at dt/2. Flagged: "
                "metastable (forecast and window differ by more than %.1f %%: the window fitted a plateau the boat "
                "leaves), step-sensitive (dt and dt/2 differ by more than %.0f %%: the step picks the state) and "
                "long run differs (a %.0f s run from rest ends more than %.1f %% from the forecast: forecast and fit "
                "describe a plateau the boat leaves later; calibration/README.md, \"Session 20\"). "
                "**%d metastable, %d step-sensitive, %d long run differs of %zu cells.**\n\n",
                dt, 100 * kMetastableTolerance, 100 * kStepSensitiveTolerance, kLongRunDuration,
                100 * kMetastableTolerance, n.metastable, n.step_sensitive, n.long_run_differs, rows.size());
  s += b;
  std::snprintf(b, sizeof b,
                "| H (m) | lambda (m) | window (m/s) | forecast (m/s) | forecast at dt/2 (m/s) | %.0f s run (m/s) | flag |\n"
                "|---|---|---|---|---|---|---|\n",
                kLongRunDuration);
  s += b;
  for (const auto& r : rows) {
    std::string flag = r.metastable ? "metastable" : "";
    if (r.step_sensitive) flag += flag.empty() ? "step-sensitive" : ", step-sensitive";
    if (r.long_run_differs) flag += flag.empty() ? "long run differs" : ", long run differs";
    char lr[32] = "failed";
    if (std::isfinite(r.long_run)) std::snprintf(lr, sizeof lr, "%.4f", r.long_run);
    std::snprintf(b, sizeof b, "| %.2f | %g | %.4f | %.4f | %.4f | %s | %s |\n", r.wave_height, r.wavelength,
                  r.window, r.forecast, r.forecast_half, lr, flag.c_str());
    s += b;
  }
  return s;
}

ValidationReport validate(const Vessel& v, const Coefficients& c, const ReferenceSet& ref,
                          const ValidationOptions& opt) {
  ValidationReport rep;
  rep.eval = opt.eval;
  const std::vector<std::string> sets = {"cfd_velocity", "cfd_thrust", "cfd_resistance", "tank_velocity"};
  const auto cells_hl = cells_of(ref, sets);
  // Nominal runs of every cell, then the tank points at dt/2 (numerical uncertainty).
  std::vector<std::pair<double, double>> tank_hl;
  for (const auto& p : ref.tank_velocity) tank_hl.push_back({p.wave_height_m, p.wavelength_m});
  const int nc = static_cast<int>(cells_hl.size()), nt = static_cast<int>(tank_hl.size());
  std::vector<CellOutput> cells(nc), half(nt);
  EvalOptions eh = opt.eval;
  eh.dt = 0.5 * opt.eval.dt;
  parallel_for(nc + nt, opt.threads, [&](int k) {
    if (k < nc) cells[k] = evaluate_cell(v, c, cells_hl[k].first, cells_hl[k].second, opt.eval);
    else half[k - nc] = evaluate_cell(v, c, tank_hl[k - nc].first, tank_hl[k - nc].second, eh);
    if (opt.run_done) opt.run_done();
  });
  for (const auto& co : cells)
    if (!co.ok)
      throw std::runtime_error("model fails at H = " + f3(co.wave_height) + " m, lambda = " +
                               f3(co.wavelength) + " m: " + co.error);
  for (const auto& d : sets) rep.datasets.push_back(summarise(d, ref.dataset(d), cells));

  // ---- T_S and R_hull over the CFD's own window (wave periods 5-12 from rest), from the same runs
  {
    double sum_t = 0, sum_r = 0;
    int n_t = 0, n_r = 0;
    for (const auto& p : ref.cfd_thrust) {
      const CellOutput* co = find_cell(cells, p.wave_height_m, p.wavelength_m);
      if (!co) continue;
      const ReferencePoint* pr = find_point(ref.cfd_resistance, p.wave_height_m, p.wavelength_m);
      StartupWindowRow r;
      r.wave_height = p.wave_height_m;
      r.wavelength = p.wavelength_m;
      r.thrust_reference = p.present() ? *p.value : std::nan("");
      r.resistance_reference = pr && pr->present() ? *pr->value : std::nan("");
      r.thrust_model = co->thrust_startup;
      r.resistance_model = co->resistance_startup;
      r.velocity_model = co->velocity_startup;
      r.thrust_error = (r.thrust_model - r.thrust_reference) / r.thrust_reference;
      r.resistance_error = (r.resistance_model - r.resistance_reference) / r.resistance_reference;
      if (std::isfinite(r.thrust_error)) { sum_t += std::abs(r.thrust_error); ++n_t; }
      if (std::isfinite(r.resistance_error)) { sum_r += std::abs(r.resistance_error); ++n_r; }
      rep.startup_window.push_back(r);
    }
    rep.startup_thrust_mean_abs = n_t ? sum_t / n_t : std::nan("");
    rep.startup_resistance_mean_abs = n_r ? sum_r / n_r : std::nan("");
  }
  rep.closed_balance_floor = closed_balance_force_floor(ref);

  // ---- what `forecast` says at the same cells (warm start, steady detection, the forecast's
  // own defaults for duration and tolerance)
  if (opt.forecast_consistency) {
    std::vector<std::pair<double, double>> fc_hl;
    for (const auto& p : ref.cfd_velocity) fc_hl.push_back({p.wave_height_m, p.wavelength_m});
    std::vector<ForecastConsistencyRow> rows(fc_hl.size());
    const int nf = static_cast<int>(fc_hl.size());
    std::vector<double> v_long(fc_hl.size(), std::nan(""));
    // The long runs first (each ~5-10 forecasts' work), then the forecasts.
    parallel_for(2 * nf, opt.threads, [&](int kk) {
      if (kk < nf) {
        try {
          v_long[kk] = long_run_velocity(v, c, fc_hl[kk].first, fc_hl[kk].second, opt.eval);
        } catch (const std::exception&) {
        }
        if (opt.run_done) opt.run_done();
        return;
      }
      const int k = kk - nf;
      ForecastConsistencyRow& r = rows[k];
      r.wave_height = fc_hl[k].first;
      r.wavelength = fc_hl[k].second;
      const CellOutput* co = find_cell(cells, r.wave_height, r.wavelength);
      r.window = co ? co->velocity : std::nan("");
      try {
        const Summary s = forecast(cell_case(v, c, r.wave_height, r.wavelength, opt.eval)).summary;
        r.forecast = s.velocity_mean;
        r.steady = s.steady;
        r.time_to_steady = s.time_to_steady;
      } catch (const std::exception& e) {
        r.forecast = std::nan("");
        r.error = e.what();
      }
      if (opt.run_done) opt.run_done();
      r.relative_difference = (r.forecast - r.window) / r.window;
      r.metastable = std::isfinite(r.relative_difference) &&
                     std::abs(r.relative_difference) > kMetastableTolerance;
    });
    for (int k = 0; k < nf; ++k) {
      ForecastConsistencyRow& r = rows[k];
      r.long_run = v_long[k];
      // The forecast relative to each reference, window and long run alike (until session 23 this
      // one was the long run relative to the forecast: the same row had two signs; probe).
      r.long_run_difference = (r.forecast - r.long_run) / r.long_run;
      r.long_run_differs = std::isfinite(r.long_run_difference) &&
                           std::abs(r.long_run_difference) > kMetastableTolerance;
    }
    rep.forecast_consistency = rows;
  }

  // ---- Table 6 quantities
  // The CFD's numerical uncertainty of V_C (paper Tables 3 and 5 at 0.25 m / 8 m): grid U_G =
  // 0.230 m/s and time step U_T = 3.67e-4 m/s on S = 0.692 m/s; applied as the same fraction of S
  // at the other tank points (the paper gives it only there).
  const double usn_cfd = std::hypot(0.230, 3.67e-4) / 0.692;
  rep.U_SN_cfd_relative = usn_cfd;
  for (int k = 0; k < nt; ++k) {
    const auto& p = ref.tank_velocity[k];
    TankValidationRow t;
    t.wave_height = p.wave_height_m;
    t.wavelength = p.wavelength_m;
    t.D = p.value.value_or(std::nan(""));
    t.U_D = 0.025 * t.D;
    const CellOutput* co = find_cell(cells, t.wave_height, t.wavelength);
    t.S = co->velocity;
    t.E = t.D - t.S;
    t.U_dt = half[k].ok ? std::abs(co->velocity - half[k].velocity) : std::nan("");
    t.U_avg = std::isfinite(co->velocity_previous_window)
                  ? 0.5 * std::abs(co->velocity - co->velocity_previous_window) : 0.0;
    t.U_SN = std::hypot(t.U_dt, t.U_avg);
    t.U_V = std::hypot(t.U_D, t.U_SN);
    t.validated = std::abs(t.E) <= t.U_V;
    for (const auto& q : ref.tank_velocity_cfd)
      if (same(q.wave_height_m, t.wave_height) && same(q.wavelength_m, t.wavelength) && q.value)
        t.S_cfd = *q.value;
    t.E_cfd = t.D - t.S_cfd;
    t.U_SN_cfd = usn_cfd * t.S_cfd;
    t.U_V_cfd = std::hypot(t.U_D, t.U_SN_cfd);
    t.validated_cfd = std::abs(t.E_cfd) <= t.U_V_cfd;
    if (opt.covariance) {
      try {
        CoefficientCovariance cov = *opt.covariance;
        cov.eval = opt.eval;
        t.U_coef = velocity_uncertainty(cell_case(v, c, t.wave_height, t.wavelength, opt.eval), cov,
                                        opt.threads).sigma;
      } catch (const std::exception&) {
        t.U_coef = std::nan("");
      }
      if (opt.run_done)  // its nominal run and 2 n perturbed ones (uncertainty.cpp)
        for (std::size_t i = 0; i < 2 * opt.covariance->names.size() + 1; ++i) opt.run_done();
    }
    rep.tank.push_back(t);
  }

  // ---- trends (model values)
  auto V = [&](double H, double L) { return find_cell(cells, H, L)->velocity; };
  auto T = [&](double H, double L) { return find_cell(cells, H, L)->thrust; };
  auto R = [&](double H, double L) { return find_cell(cells, H, L)->resistance; };
  const double Hs[] = {0.15, 0.20, 0.25, 0.30}, Ls[] = {6, 8, 10, 12};
  auto have = [&](std::initializer_list<std::pair<double, double>> need) {
    for (const auto& [H, L] : need)
      if (!find_cell(cells, H, L)) return false;
    return true;
  };
  auto rising = [&](const char* what, const std::function<double(double, double)>& f, double L) {
    if (!have({{Hs[0], L}, {Hs[1], L}, {Hs[2], L}, {Hs[3], L}})) {
      ++rep.trends_skipped;
      return;
    }
    TrendCheck tc;
    char b[128];
    std::snprintf(b, sizeof b, "%s rises with H at lambda = %g m", what, L);
    tc.name = b;
    tc.pass = true;
    for (int i = 0; i < 4; ++i) {
      tc.detail += (i ? " < " : "") + f3(f(Hs[i], L));
      if (i && !(f(Hs[i], L) > f(Hs[i - 1], L))) tc.pass = false;
    }
    rep.trends.push_back(tc);
  };
  for (double L : Ls) rising("V_C", V, L);
  for (double H : {0.20, 0.25, 0.30}) {
    if (!have({{H, 8.0}, {H, 10.0}, {H, 12.0}})) {
      ++rep.trends_skipped;
      continue;
    }
    TrendCheck tc;
    char b[128];
    std::snprintf(b, sizeof b, "V_C falls from lambda = 8 to 12 m at H = %.2f m", H);
    tc.name = b;
    tc.pass = V(H, 8) > V(H, 10) && V(H, 10) > V(H, 12);
    tc.detail = f3(V(H, 8)) + " > " + f3(V(H, 10)) + " > " + f3(V(H, 12));
    rep.trends.push_back(tc);
  }
  for (double L : Ls) rising("T_S", T, L);
  for (double L : Ls) rising("R_hull", R, L);

  // ---- hold-out: fit on CFD only, predict the tank
  if (opt.holdout_tank) {
    if (!opt.config) throw std::invalid_argument("--holdout tank needs the calibration configuration");
    if (opt.progress) opt.progress("hold-out: fitting on the CFD data only");
    FitOptions fo;
    fo.fit = "cfd";
    fo.threads = opt.threads;
    fo.progress = opt.fit_progress;
    CalibrationConfig cfg = *opt.config;
    cfg.eval = opt.eval;
    // Tank-blind starts when the declaration has them (calibration.hpp FitParameter::holdout_start).
    rep.holdout_tank_blind_start =
        !cfg.parameters.empty() && std::all_of(cfg.parameters.begin(), cfg.parameters.end(),
                                               [](const FitParameter& fp) { return fp.holdout_start.has_value(); });
    if (rep.holdout_tank_blind_start)
      for (auto& fp : cfg.parameters) fp.start = fp.holdout_start;
    FitResult fr = calibrate(v, opt.fit_start, ref, cfg, fo);
    DatasetSummary hs;
    hs.dataset = "tank_velocity (held out)";
    for (const auto& row : fr.residuals) {
      if (row.dataset != "tank_velocity") continue;
      hs.rows.push_back({row.dataset, row.wave_height, row.wavelength, row.reference, row.model, row.relative_error});
      ++hs.n;
      hs.mean_abs += std::abs(row.relative_error);
      hs.max_abs = std::max(hs.max_abs, std::abs(row.relative_error));
    }
    if (hs.n) hs.mean_abs /= hs.n;
    rep.holdout = hs;
    rep.holdout_fit = std::move(fr);
  }

  // ---- leave-one-out over the CFD V_C cells: refit without every datum at the cell
  if (opt.cross_validate) {
    if (!opt.config) throw std::invalid_argument("--cross-validate needs the calibration configuration");
    double sum = 0, mx = 0;
    int n = 0;
    const int total = static_cast<int>(ref.cfd_velocity.size());
    for (int k = 0; k < total; ++k) {
      const auto& p = ref.cfd_velocity[k];
      CrossValidationRow row;
      row.wave_height = p.wave_height_m;
      row.wavelength = p.wavelength_m;
      row.reference = p.value.value_or(std::nan(""));
      if (opt.progress) {
        char b[160];
        std::snprintf(b, sizeof b, "cross-validation %d/%d: refit without H = %.2f m, lambda = %g m",
                      k + 1, total, row.wave_height, row.wavelength);
        opt.progress(b);
      }
      FitOptions fo;
      fo.fit = "all";
      fo.threads = opt.threads;
      fo.progress = opt.fit_progress;
      for (const auto& d : sets) fo.exclude_points.emplace_back(d, p.wave_height_m, p.wavelength_m);
      CalibrationConfig cfg = *opt.config;
      cfg.eval = opt.eval;
      for (auto& fp : cfg.parameters) fp.start.reset();  // start at the validated values
      try {
        // Start from the validated coefficients: the refit only has to move by the cell's pull.
        FitResult fr = calibrate(v, c, ref, cfg, fo);
        row.refit_moved = fit_moved(fr);
        for (const auto& cc : fr.cells)
          if (same(cc.wave_height, row.wave_height) && same(cc.wavelength, row.wavelength)) row.predicted = cc.velocity;
        row.relative_error = (row.predicted - row.reference) / row.reference;
        sum += std::abs(row.relative_error);
        mx = std::max(mx, std::abs(row.relative_error));
        ++n;
      } catch (const std::exception& e) {
        row.ok = false;
        row.error = e.what();
      }
      rep.cross_validation.push_back(row);
    }
    if (n) {
      rep.cross_validation_mean_abs = sum / n;
      rep.cross_validation_max_abs = mx;
    }
  }

  // ---- checks
  const Thresholds& th = opt.thresholds;
  auto add = [&](const std::string& name, double value, double limit) {
    Check ck{name, value, limit, std::isfinite(value) && value <= limit};
    rep.checks.push_back(ck);
  };
  for (const auto& d : rep.datasets) {
    if (d.dataset == "cfd_velocity") add("cfd_velocity mean abs error", d.mean_abs, th.cfd_velocity_mean_abs);
    if (d.dataset == "tank_velocity") add("tank_velocity mean abs error", d.mean_abs, th.tank_velocity_mean_abs);
    if (d.dataset == "cfd_thrust") add("cfd_thrust mean abs error", d.mean_abs, th.cfd_thrust_mean_abs);
    if (d.dataset == "cfd_resistance") add("cfd_resistance mean abs error", d.mean_abs, th.cfd_resistance_mean_abs);
  }
  if (rep.holdout) add("tank_velocity mean abs error, tank held out", rep.holdout->mean_abs, th.holdout_tank_mean_abs);
  if (opt.cross_validate && th.cross_validation_mean_abs)
    add("cross-validation mean abs error", rep.cross_validation_mean_abs.value_or(std::nan("")),
        *th.cross_validation_mean_abs);
  if (th.trends) {
    int bad = 0;
    for (const auto& t : rep.trends) bad += !t.pass;
    add("trend checks failed", bad, 0.0);
    rep.checks.back().pass = bad == 0;
  }
  rep.pass = true;
  for (const auto& ck : rep.checks)
    if (!ck.pass) {
      rep.pass = false;
      rep.failed.push_back(ck.name);
    }
  return rep;
}

ClosedBalanceFloor closed_balance_force_floor(const ReferenceSet& ref) {
  ClosedBalanceFloor f;
  double sum = 0.0;
  for (const auto& p : ref.cfd_thrust) {
    const ReferencePoint* pr = find_point(ref.cfd_resistance, p.wave_height_m, p.wavelength_m);
    if (!p.present() || !pr || !pr->present()) continue;
    const double T = *p.value, R = *pr->value;
    if (!(T > 0.0 && R > 0.0)) continue;  // relative errors need positive references
    // 1 - R/T for T > R; the same bound written for the other order, 1 - T/R, when R > T.
    sum += T >= R ? 1.0 - R / T : 1.0 - T / R;
    ++f.cells;
  }
  if (f.cells) f.sum_of_mean_errors = sum / f.cells;
  return f;
}

bool fit_moved(const FitResult& fit) {
  for (const auto& fp : fit.parameters)
    if (fp.value != fp.start) return true;
  return false;
}

std::string format_validation(const ValidationReport& r) {
  std::ostringstream o;
  char b[512];
  std::snprintf(b, sizeof b,
                "wavecat validate: fixed-window runs (dt = %g s, %g s from rest, mean over the last "
                "%d encounter periods)\n",
                r.eval.dt, r.eval.duration, r.eval.average_periods);
  o << b;
  auto table = [&](const DatasetSummary& d) {
    const bool force = d.dataset == "cfd_thrust" || d.dataset == "cfd_resistance";
    const char* unit = force ? "N" : "m/s";
    o << "\n" << d.dataset << "\n";
    std::snprintf(b, sizeof b, "  %-6s %-10s %12s %12s %9s\n", "H (m)", "lambda (m)", (std::string("ref (") + unit + ")").c_str(),
                  (std::string("model (") + unit + ")").c_str(), "error");
    o << b;
    for (const auto& row : d.rows) {
      std::snprintf(b, sizeof b, "  %-6.2f %-10g %12.4g %12.4g %+8.1f%%\n", row.wave_height,
                    row.wavelength, row.reference, row.model, 100 * row.relative_error);
      o << b;
    }
    std::snprintf(b, sizeof b, "  mean abs error %.1f %%, max %.1f %% (%d points)\n", 100 * d.mean_abs,
                  100 * d.max_abs, d.n);
    o << b;
    if (d.dataset == "cfd_resistance" && r.eval.force_window == ForceWindow::Steady &&
        std::isfinite(r.closed_balance_floor.sum_of_mean_errors)) {
      // After both force tables: why the two force targets cannot hold together here.
      double model_sum = 0.0;
      int found = 0;
      for (const auto& e : r.datasets)
        if (e.dataset == "cfd_thrust" || e.dataset == "cfd_resistance") {
          model_sum += e.mean_abs;
          ++found;
        }
      char model[32] = "n/a";
      if (found == 2) std::snprintf(model, sizeof model, "%.1f %%", 100 * model_sum);
      std::snprintf(b, sizeof b,
                    "  T_S + R_hull: any model whose mean thrust equals its hull resistance (this window)\n"
                    "  has mean error T_S + mean error R_hull >= %.1f %% on these %d cells (model: %s);\n"
                    "  the CFD's T_S exceeds its R_hull because its boat was still speeding up\n",
                    100 * r.closed_balance_floor.sum_of_mean_errors, r.closed_balance_floor.cells, model);
      o << b;
    }
  };
  for (const auto& d : r.datasets) table(d);
  o << "\nTank validation (paper Table 6 form; V_C in m/s: D = tank, S = simulation, E = D - S, and the U columns; U_V^2 = U_D^2 + U_SN^2,\n"
       "U_D = 2.5 % of D; model U_SN = sqrt(U_dt^2 + U_avg^2) from its own dt/2 and averaging-window study;\n"
       "CFD U_SN = the paper's grid + time-step uncertainty, " ;
  std::snprintf(b, sizeof b, "%.1f %% of S; U_coef = propagated coefficient sigma, not in U_V)\n", 100 * r.U_SN_cfd_relative);
  o << b;
  std::snprintf(b, sizeof b, "  %-5s %-10s %6s | %6s %7s %6s %6s %6s %5s | %6s %7s %6s %5s\n", "H (m)", "lambda (m)",
                "D", "S", "E", "U_SN", "U_V", "U_coef", "|E|<U", "S_cfd", "E_cfd", "U_V", "|E|<U");
  o << b;
  for (const auto& t : r.tank) {
    std::snprintf(b, sizeof b,
                  "  %-5.2f %-10g %6.3f | %6.3f %+7.3f %6.4f %6.4f %6.4f %5s | %6.3f %+7.3f %6.3f %5s\n",
                  t.wave_height, t.wavelength, t.D, t.S, t.E, t.U_SN, t.U_V, t.U_coef,
                  t.validated ? "yes" : "no", t.S_cfd, t.E_cfd, t.U_V_cfd, t.validated_cfd ? "yes" : "no");
    o << b;
  }
  o << "\nTrends (model)\n";
  for (const auto& t : r.trends) o << "  [" << (t.pass ? "ok  " : "FAIL") << "] " << t.name << ": " << t.detail << "\n";
  if (r.trends_skipped)
    o << "  (" << r.trends_skipped << " trend check" << (r.trends_skipped == 1 ? "" : "s")
      << " skipped: a cell of the paper's 4 x 4 grid it needs is not in the reference data)\n";
  if (r.holdout) {
    o << "\nHold-out: fitted on CFD only (" << r.holdout_fit->termination << ", "
      << r.holdout_fit->iterations << " iterations, from the "
      << (r.holdout_tank_blind_start ? "declaration's tank-blind holdout_start values" : "declared starts")
      << "), tank predicted\n";
    table(*r.holdout);
    if (!r.holdout_tank_blind_start && !fit_moved(*r.holdout_fit))
      o << "  note: the CFD-only fit found no descent step from the declared starts, so these are the\n"
           "  starts' predictions; when the starts are a fit that saw the tank data (the shipped\n"
           "  declaration's are), this is not an out-of-sample test\n";
  }
  if (!r.cross_validation.empty()) {
    o << "\nLeave-one-out cross-validation over the CFD V_C cells (refit without every datum at the cell)\n";
    for (const auto& c : r.cross_validation) {
      if (c.ok) std::snprintf(b, sizeof b, "  %-6.2f %-8g %8.3f %8.3f %+8.1f%%\n", c.wave_height, c.wavelength, c.reference, c.predicted, 100 * c.relative_error);
      else std::snprintf(b, sizeof b, "  %-6.2f %-8g %8.3f   refit failed: %s\n", c.wave_height, c.wavelength, c.reference, c.error.c_str());
      o << b;
    }
    if (r.cross_validation_mean_abs) {
      std::snprintf(b, sizeof b, "  mean abs error %.1f %%, max %.1f %%\n", 100 * *r.cross_validation_mean_abs, 100 * *r.cross_validation_max_abs);
      o << b;
      // Say how much of it is a real out-of-sample test: a refit that found no descent from the
      // validated coefficients predicts its left-out cell with the full fit.
      int ok = 0, moved = 0;
      for (const auto& c : r.cross_validation)
        if (c.ok) {
          ++ok;
          moved += c.refit_moved;
        }
      std::snprintf(b, sizeof b,
                    "  refits that moved the coefficients: %d of %d%s\n", moved, ok,
                    moved < ok ? "; the others found no descent step from the validated values, so their"
                                 " prediction is the in-sample value and this mean is a lower bound on the"
                                 " out-of-sample error"
                               : "");
      o << b;
    }
  }
  if (!r.startup_window.empty()) {
    o << "\nT_S and R_hull over the CFD's own window (wave periods 5-12 from rest, while the boat\n"
         "speeds up; informational, see calibration/README.md \"T_S against R_hull\")\n";
    o << "  H (m)  lambda (m) T_S ref (N)  model    error   R_hull ref (N)  model    error   V (m/s)\n";
    auto ref_err = [](double ref, double err, int width) {  // "missing" where the paper has none
      char s[64];
      if (std::isfinite(ref)) std::snprintf(s, sizeof s, "%*.2f", width, ref);
      else std::snprintf(s, sizeof s, "%*s", width, "missing");
      char e[32];
      if (std::isfinite(err)) std::snprintf(e, sizeof e, "%+7.1f%%", 100 * err);
      else std::snprintf(e, sizeof e, "%8s", "");
      return std::make_pair(std::string(s), std::string(e));
    };
    for (const auto& w : r.startup_window) {
      const auto [tr, te] = ref_err(w.thrust_reference, w.thrust_error, 9);
      const auto [rr, re] = ref_err(w.resistance_reference, w.resistance_error, 11);
      std::snprintf(b, sizeof b, "  %-6.2f %-10g %s %8.2f %s   %s %8.2f %s   %6.3f\n", w.wave_height,
                    w.wavelength, tr.c_str(), w.thrust_model, te.c_str(), rr.c_str(), w.resistance_model,
                    re.c_str(), w.velocity_model);
      o << b;
    }
    std::snprintf(b, sizeof b, "  mean abs error: T_S %.1f %%, R_hull %.1f %%\n", 100 * r.startup_thrust_mean_abs,
                  100 * r.startup_resistance_mean_abs);
    o << b;
  }
  if (!r.forecast_consistency.empty()) {
    int n_meta = 0, n_long = 0;
    for (const auto& f : r.forecast_consistency) {
      n_meta += f.metastable;
      n_long += f.long_run_differs;
    }
    std::snprintf(b, sizeof b,
                  "\nforecast vs the fixed window and a %.0f s run (CFD cells; forecast = warm start + steady detection;\n"
                  "long run = from rest at the same step, mean of its last encounter periods)\n",
                  kLongRunDuration);
    o << b;
    std::snprintf(b, sizeof b, "  H (m)  lambda (m) window (m/s) forecast (m/s)   diff  steady after  %.0f s run (m/s)   diff\n"
                  "  (diff: the forecast relative to the window, and to the long run)\n",
                  kLongRunDuration);
    o << b;
    for (const auto& f : r.forecast_consistency) {
      std::string lr = std::isfinite(f.long_run) ? "" : "   failed";
      if (std::isfinite(f.long_run)) {
        char c[64];
        std::snprintf(c, sizeof c, "%18.4f %+6.1f%%", f.long_run, 100 * f.long_run_difference);
        lr = c;
      }
      if (std::isfinite(f.forecast))
        std::snprintf(b, sizeof b, "  %-6.2f %-10g %12.4f %14.4f %+6.1f%%  %-12s%s%s%s\n", f.wave_height, f.wavelength, f.window,
                      f.forecast, 100 * f.relative_difference,
                      f.steady ? (std::to_string(static_cast<int>(std::lround(f.time_to_steady))) + " s").c_str() : "not steady",
                      lr.c_str(),
                      f.metastable ? "   <- metastable: the forecast stopped on a plateau or slow creep the window has left" : "",
                      f.long_run_differs ? "   <- the boat leaves this plateau later (long run)" : "");
      else
        std::snprintf(b, sizeof b, "  %-6.2f %-10g %12.4f   forecast failed: %s\n", f.wave_height, f.wavelength, f.window, f.error.c_str());
      o << b;
    }
    std::snprintf(b, sizeof b, "  %d of %zu cells differ by more than %.1f %% from the window, %d from the %.0f s run\n", n_meta,
                  r.forecast_consistency.size(), 100 * kMetastableTolerance, n_long, kLongRunDuration);
    o << b;
  }
  o << "\nChecks\n";
  for (const auto& c : r.checks) {
    if (c.name == "trend checks failed")
      std::snprintf(b, sizeof b, "  [%s] %s: %g (limit %g)\n", c.pass ? "pass" : "FAIL", c.name.c_str(), c.value, c.limit);
    else
      std::snprintf(b, sizeof b, "  [%s] %s: %.1f %% (limit %.1f %%)\n", c.pass ? "pass" : "FAIL", c.name.c_str(), 100 * c.value, 100 * c.limit);
    o << b;
  }
  if (r.pass) o << "validate: PASS (all checks hold)\n";
  else {
    o << "validate: FAIL (";
    for (std::size_t i = 0; i < r.failed.size(); ++i) o << (i ? "; " : "") << r.failed[i];
    o << ")\n";
  }
  return o.str();
}

}  // namespace wavecat
