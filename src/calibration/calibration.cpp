#include "calibration/calibration.hpp"
#include "io/files.hpp"

#include <ceres/ceres.h>
#include <nlopt.hpp>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <ctime>
#include <exception>
#include <filesystem>
#include <fstream>
#include <limits>
#include <mutex>
#include <set>
#include <sstream>
#include <stdexcept>
#include <thread>
#include <toml++/toml.h>

#include "sim/simulator.hpp"
#include "vessel/parameters.hpp"
#include "vessel/vessel_io.hpp"

namespace wavecat {

std::string fmt17(double x) {
  char b[64];
  std::snprintf(b, sizeof b, "%.17g", x);
  return b;
}

namespace {

std::string g6(double x) {
  char b[64];
  std::snprintf(b, sizeof b, "%.6g", x);
  return b;
}

struct Sample {
  double t, psi, u, T, R;
};

/// Mean of u, T, R over [psi_end - 2 pi n_end_shift - 2 pi N, psi_end - 2 pi n_end_shift]: the
/// window of N whole encounter periods ending `shift` periods before the last sample. The start
/// (and end) is interpolated linearly in the phase, with fractional end intervals.
struct WindowMean {
  bool ok = false;
  double t0 = 0, t1 = 0, u = 0, T = 0, R = 0;
};

WindowMean window_mean(const std::vector<Sample>& s, double psi_lo, double psi_hi) {
  WindowMean w;
  const int n = static_cast<int>(s.size());
  if (n < 2 || s.front().psi > psi_lo || s.back().psi < psi_hi) return w;
  // Sample-interval [j, j+1] containing the phase p (psi increasing in practice; scan from the
  // end so that a non-monotone start-up cannot confuse the window).
  auto locate = [&](double p) {
    int j = n - 2;
    while (j > 0 && s[j].psi > p) --j;
    return j;
  };
  auto frac = [&](int j, double p) {
    const double d = s[j + 1].psi - s[j].psi;
    return d > 0 ? std::clamp((p - s[j].psi) / d, 0.0, 1.0) : 0.0;
  };
  const int ja = locate(psi_lo), jb = locate(psi_hi);
  const double fa = frac(ja, psi_lo), fb = frac(jb, psi_hi);
  auto lerp = [](double a, double b, double f) { return a + f * (b - a); };
  double iu = 0, iT = 0, iR = 0;
  // Trapezoid over the part [f0, f1] of interval j.
  auto add = [&](int j, double f0, double f1) {
    const Sample &a = s[j], &b = s[j + 1];
    const double h = (f1 - f0) * (b.t - a.t);
    iu += 0.5 * h * (lerp(a.u, b.u, f0) + lerp(a.u, b.u, f1));
    iT += 0.5 * h * (lerp(a.T, b.T, f0) + lerp(a.T, b.T, f1));
    iR += 0.5 * h * (lerp(a.R, b.R, f0) + lerp(a.R, b.R, f1));
  };
  if (ja == jb) {
    add(ja, fa, fb);
  } else {
    add(ja, fa, 1.0);
    for (int j = ja + 1; j < jb; ++j) add(j, 0.0, 1.0);
    add(jb, 0.0, fb);
  }
  w.t0 = lerp(s[ja].t, s[ja + 1].t, fa);
  w.t1 = lerp(s[jb].t, s[jb + 1].t, fb);
  const double T = w.t1 - w.t0;
  if (!(T > 0)) return w;
  w.u = iu / T;
  w.T = iT / T;
  w.R = iR / T;
  w.ok = true;
  return w;
}

}  // namespace

CellOutput evaluate_cell(const Vessel& v, const Coefficients& c, double wave_height,
                         double wavelength, const EvalOptions& opt) {
  CellOutput o;
  o.wave_height = wave_height;
  o.wavelength = wavelength;
  try {
    if (opt.average_periods < 1) throw std::invalid_argument("average_periods must be >= 1");
    WaveSpec w;
    w.height = wave_height;
    w.wavelength = wavelength;
    w.depth = opt.depth;
    w.theory = opt.theory;
    w.heading = opt.heading;
    const Model m = build_model(v, c, w);
    const bool waves = m.wave.spec().height > 0.0;
    const double k = m.wave.wavenumber(), om = m.wave.omega(), dir = m.wave.direction();
    RunOptions ro;
    ro.dt = opt.dt;
    ro.duration = opt.duration;
    ro.stop_when_steady = false;
    ro.average_periods = opt.average_periods;
    std::vector<Sample> samples;
    samples.reserve(static_cast<std::size_t>(opt.duration / opt.dt) + 4);
    ro.observer = [&](const State& s, const Outputs& out) {
      const double psi = waves ? om * s.t - dir * k * s.q[0] : m.heave_natural_omega * s.t;
      samples.push_back({s.t, psi, s.qd[0], out.thrust[0] + out.thrust[1], out.hull_resistance});
    };
    run(m, rest_state(m), ro);
    const double two_pi_n = 2.0 * M_PI * opt.average_periods;
    const double psi_end = samples.back().psi;
    const WindowMean cur = window_mean(samples, psi_end - two_pi_n, psi_end);
    if (!cur.ok || cur.t0 < m.ramp_time) {
      o.error = "duration " + g6(opt.duration) + " s too short for " +
                std::to_string(opt.average_periods) + " encounter periods after the wave ramp";
      return o;
    }
    const WindowMean prev = window_mean(samples, psi_end - 2.0 * two_pi_n, psi_end - two_pi_n);
    o.velocity = cur.u;
    o.thrust_steady = cur.T;
    o.resistance_steady = cur.R;
    // The CFD's force window, wave periods 5-12 from rest (EvalOptions::force_window), trimmed
    // to the whole encounter periods inside it: the hull's Froude-Krylov surge force swings by
    // +-200 N within a period, and a fractional period left in a 7-period mean shifted R_hull
    // by several newtons.
    const double tau = m.wave.period();
    // Encounter phase at time t, interpolated between the samples around it (t inside the run).
    auto psi_at = [&](double t) {
      std::size_t j = 0;
      while (j + 2 < samples.size() && samples[j + 1].t < t) ++j;
      const Sample &a = samples[j], &b = samples[j + 1];
      const double f = b.t > a.t ? std::clamp((t - a.t) / (b.t - a.t), 0.0, 1.0) : 0.0;
      return a.psi + f * (b.psi - a.psi);
    };
    const double two_pi = 2.0 * M_PI;
    WindowMean su;
    if (samples.size() >= 2 && samples.back().t >= 12.0 * tau) {
      const double psi_a = two_pi * std::ceil(psi_at(5.0 * tau) / two_pi);
      const double psi_b = two_pi * std::floor(psi_at(12.0 * tau) / two_pi);
      if (psi_b > psi_a) su = window_mean(samples, psi_a, psi_b);
    }
    if (su.ok) {
      o.thrust_startup = su.T;
      o.resistance_startup = su.R;
      o.velocity_startup = su.u;
    } else {
      o.thrust_startup = o.resistance_startup = o.velocity_startup =
          std::numeric_limits<double>::quiet_NaN();
    }
    const bool startup = opt.force_window == ForceWindow::StartUp;
    if (startup && !su.ok) {
      o.error = "force_window = startup needs a run of at least 12 wave periods (" +
                g6(12.0 * tau) + " s) with a whole encounter period inside wave periods 5-12";
      return o;
    }
    o.thrust = startup ? o.thrust_startup : o.thrust_steady;
    o.resistance = startup ? o.resistance_startup : o.resistance_steady;
    o.window_start = cur.t0;
    o.encounter_period = (cur.t1 - cur.t0) / opt.average_periods;
    o.velocity_previous_window = prev.ok ? prev.u : std::numeric_limits<double>::quiet_NaN();
    o.ok = std::isfinite(o.velocity) && std::isfinite(o.thrust) && std::isfinite(o.resistance);
    if (!o.ok) o.error = "non-finite averages";
  } catch (const std::exception& e) {
    o.ok = false;
    o.error = e.what();
  }
  return o;
}

void parallel_for(int n, int threads, const std::function<void(int)>& f) {
  if (n <= 0) return;
  if (threads <= 0) threads = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  threads = std::min(threads, n);
  std::vector<std::exception_ptr> errors(static_cast<std::size_t>(n));
  std::atomic<int> next{0};
  auto worker = [&] {
    for (int i = next++; i < n; i = next++) {
      try {
        f(i);
      } catch (...) {
        errors[static_cast<std::size_t>(i)] = std::current_exception();
      }
    }
  };
  if (threads == 1) {
    worker();
  } else {
    std::vector<std::thread> pool;
    for (int t = 0; t < threads; ++t) pool.emplace_back(worker);
    for (auto& t : pool) t.join();
  }
  for (auto& e : errors)
    if (e) std::rethrow_exception(e);
}

// ---------------------------------------------------------------------------------------------
// Configuration

std::string default_calibration_config_path() { return data_root() + "/calibration/calibration.toml"; }

namespace {

std::string where(const std::string& path, const toml::source_region& r) {
  return path + ":" + std::to_string(r.begin.line) + ":" + std::to_string(r.begin.column);
}

[[noreturn]] void cfg_error(const std::string& path, const toml::node& n, const std::string& msg) {
  throw std::runtime_error(where(path, n.source()) + ": " + msg);
}

double need_number(const std::string& path, const toml::node& n, const std::string& key) {
  if (auto d = n.value_exact<double>()) {
    if (!std::isfinite(*d)) cfg_error(path, n, key + " must be a finite number");
    return *d;
  }
  if (auto i = n.value_exact<int64_t>()) return static_cast<double>(*i);
  cfg_error(path, n, key + " must be a number");
}

std::string need_string(const std::string& path, const toml::node& n, const std::string& key) {
  if (auto s = n.value_exact<std::string>()) return *s;
  cfg_error(path, n, key + " must be a string");
}

const std::set<std::string>& fit_dataset_names() {
  static const std::set<std::string> s = {"cfd_velocity", "cfd_thrust", "cfd_resistance",
                                          "tank_velocity"};
  return s;
}

}  // namespace

CalibrationConfig load_calibration_config(const std::string& path) {
  require_regular_file(path);
  CalibrationConfig cfg;
  cfg.path = path;
  {
    std::ifstream f(path, std::ios::binary);
    std::stringstream ss;
    ss << f.rdbuf();
    char h[32];
    std::snprintf(h, sizeof h, "%016llx", static_cast<unsigned long long>(fnv1a64(ss.str())));
    cfg.file_hash = h;
  }
  const toml::table tbl = parse_toml_file(path);
  for (auto&& [key, node] : tbl) {
    const std::string k(key.str());
    if (k == "run") {
      const toml::table* t = node.as_table();
      if (!t) cfg_error(path, node, "[run] must be a table");
      for (auto&& [rk, rn] : *t) {
        const std::string n(rk.str());
        if (n == "dt") cfg.eval.dt = need_number(path, rn, n);
        else if (n == "duration") cfg.eval.duration = need_number(path, rn, n);
        else if (n == "average_periods") {
          const double x = need_number(path, rn, n);
          if (x != std::floor(x) || x < 1 || x > 1000) cfg_error(path, rn, "average_periods must be a whole number in [1, 1000]");
          cfg.eval.average_periods = static_cast<int>(x);
        } else if (n == "depth") cfg.eval.depth = need_number(path, rn, n);
        else if (n == "theory") {
          const std::string s = need_string(path, rn, n);
          if (s == "airy") cfg.eval.theory = WaveTheory::Airy;
          else if (s == "stokes5") cfg.eval.theory = WaveTheory::Stokes5;
          else cfg_error(path, rn, "theory must be \"airy\" or \"stokes5\"");
        } else if (n == "force_window") {
          const std::string s = need_string(path, rn, n);
          if (s == "steady") cfg.eval.force_window = ForceWindow::Steady;
          else if (s == "startup") cfg.eval.force_window = ForceWindow::StartUp;
          else cfg_error(path, rn, "force_window must be \"steady\" or \"startup\"");
        } else cfg_error(path, rn, "unknown key '" + n + "' in [run] (dt, duration, average_periods, depth, theory, force_window)");
      }
      // validate also runs the tank points at dt / 2 (time-step uncertainty), so dt and the step
      // count are limited such that those runs stay within the simulator's range too.
      if (!(cfg.eval.dt >= 2.0 * kMinTimeStep && cfg.eval.dt <= kMaxTimeStep))
        cfg_error(path, *t, "[run] dt must be in [0.002, 0.2] s (validate also runs at dt/2)");
      if (!(cfg.eval.duration > 0 && cfg.eval.duration <= 1e5)) cfg_error(path, *t, "[run] duration must be in (0, 100000] s");
      // Every fitting run keeps its samples (40 bytes a step, on each thread): 1e6 steps (2e6 at
      // validate's dt/2) is ~80 MB a thread, 83 x the shipped 300 s at 0.025 s.
      if (cfg.eval.duration / cfg.eval.dt > 1e6)
        cfg_error(path, *t, "[run] duration / dt must be at most 1000000 steps (every sample of a fitting run is kept)");
      if (!(cfg.eval.depth >= 0.5 && cfg.eval.depth <= 1e4)) cfg_error(path, *t, "[run] depth must be in [0.5, 10000] m");
    } else if (k == "solver") {
      const toml::table* t = node.as_table();
      if (!t) cfg_error(path, node, "[solver] must be a table");
      for (auto&& [rk, rn] : *t) {
        const std::string n(rk.str());
        const double x = need_number(path, rn, n);
        auto positive = [&] { if (!(x > 0)) cfg_error(path, rn, n + " must be > 0"); };
        if (n == "max_iterations") {
          if (x != std::floor(x) || x < 0 || x > 10000) cfg_error(path, rn, "max_iterations must be a whole number in [0, 10000]");
          cfg.max_iterations = static_cast<int>(x);
        } else if (n == "function_tolerance") { positive(); cfg.function_tolerance = x; }
        else if (n == "parameter_tolerance") { positive(); cfg.parameter_tolerance = x; }
        else if (n == "gradient_tolerance") { positive(); cfg.gradient_tolerance = x; }
        else if (n == "fd_relative_step") {
          if (!(x > 0 && x <= 0.1)) cfg_error(path, rn, "fd_relative_step must be in (0, 0.1]");
          cfg.fd_relative_step = x;
        } else if (n == "flat_direction_tolerance") {
          if (!(x > 0 && x < 1)) cfg_error(path, rn, "flat_direction_tolerance must be in (0, 1)");
          cfg.flat_direction_tolerance = x;
        } else cfg_error(path, rn, "unknown key '" + n + "' in [solver]");
      }
    } else if (k == "datasets") {
      const toml::table* t = node.as_table();
      if (!t) cfg_error(path, node, "[datasets] must be a table");
      for (auto&& [dk, dn] : *t) {
        const std::string name(dk.str());
        if (!fit_dataset_names().count(name))
          cfg_error(path, dn, "unknown dataset '" + name + "' (cfd_velocity, cfd_thrust, cfd_resistance, tank_velocity)");
        const toml::table* dt = dn.as_table();
        if (!dt) cfg_error(path, dn, "[datasets." + name + "] must be a table");
        DatasetSettings ds;
        for (auto&& [sk, sn] : *dt) {
          const std::string n(sk.str());
          const double x = need_number(path, sn, n);
          if (n == "sigma") {
            if (!(x > 0)) cfg_error(path, sn, "sigma must be > 0 (relative uncertainty of one point)");
            ds.sigma_rel = x;
          } else if (n == "weight") {
            if (!(x >= 0)) cfg_error(path, sn, "weight must be >= 0");
            ds.weight = x;
          } else cfg_error(path, sn, "unknown key '" + n + "' in [datasets." + name + "] (sigma, weight)");
        }
        cfg.datasets[name] = ds;
      }
    } else if (k == "parameter") {
      const toml::array* arr = node.as_array();
      if (!arr || !arr->is_array_of_tables()) cfg_error(path, node, "parameter must be an array of tables [[parameter]]");
      for (const toml::node& pn : *arr) {
        const toml::table& pt = *pn.as_table();
        FitParameter fp;
        bool has_lower = false, has_upper = false;
        const toml::node* sigma_node = nullptr;
        for (auto&& [pk, pv] : pt) {
          const std::string n(pk.str());
          if (n == "name") fp.name = need_string(path, pv, n);
          else if (n == "lower") { fp.lower = need_number(path, pv, n); has_lower = true; }
          else if (n == "upper") { fp.upper = need_number(path, pv, n); has_upper = true; }
          else if (n == "start") fp.start = need_number(path, pv, n);
          else if (n == "holdout_start") fp.holdout_start = need_number(path, pv, n);
          else if (n == "prior") fp.prior = need_number(path, pv, n);
          else if (n == "prior_sigma") { fp.prior_sigma_rel = need_number(path, pv, n); sigma_node = &pv; }
          else if (n == "reason") fp.reason = need_string(path, pv, n);
          else cfg_error(path, pv, "unknown key '" + n + "' in [[parameter]] (name, lower, upper, start, holdout_start, prior, prior_sigma, reason)");
        }
        if (fp.name.empty()) cfg_error(path, pn, "[[parameter]] needs a name (\"coef.<field>\")");
        const ParamInfo* info = find_parameter(fp.name);
        if (!info || info->kind != ParamKind::Coefficient)
          cfg_error(path, pn, "'" + fp.name + "' is not a model coefficient (see `wavecat params`, kind coefficient)");
        for (const auto& q : cfg.parameters)
          if (q.name == fp.name) cfg_error(path, pn, fp.name + " is listed twice");
        if (!has_lower) fp.lower = info->min;
        if (!has_upper) fp.upper = info->max;
        if (!(fp.lower >= info->min && fp.upper <= info->max && fp.lower < fp.upper))
          cfg_error(path, pn, fp.name + ": bounds [" + g6(fp.lower) + ", " + g6(fp.upper) +
                                  "] must satisfy " + g6(info->min) + " <= lower < upper <= " + g6(info->max));
        if (fp.start && (*fp.start < fp.lower || *fp.start > fp.upper))
          cfg_error(path, pn, fp.name + ": start " + g6(*fp.start) + " outside its bounds");
        if (fp.holdout_start && (*fp.holdout_start < fp.lower || *fp.holdout_start > fp.upper))
          cfg_error(path, pn, fp.name + ": holdout_start " + g6(*fp.holdout_start) + " outside its bounds");
        if (fp.prior) {
          if (*fp.prior == 0.0) cfg_error(path, pn, fp.name + ": prior 0 cannot have a relative sigma");
          if (!(fp.prior_sigma_rel > 0))
            cfg_error(path, sigma_node ? *sigma_node : pn, fp.name + ": prior needs prior_sigma > 0 (relative to the prior)");
        } else if (sigma_node) {
          cfg_error(path, *sigma_node, fp.name + ": prior_sigma without prior");
        }
        cfg.parameters.push_back(fp);
      }
    } else if (k == "model") {
      const toml::table* t = node.as_table();
      if (!t) cfg_error(path, node, "model must be a table of coefficient = value");
      for (auto&& [mk, mv] : *t) {
        const std::string name = "coef." + std::string(mk.str());
        const ParamInfo* info = find_parameter(name);
        if (!info || info->kind != ParamKind::Coefficient)
          cfg_error(path, mv, "[model] " + std::string(mk.str()) + ": not a model coefficient (see `wavecat params`)");
        const double val = need_number(path, mv, std::string(mk.str()));
        if (!(val >= info->min && val <= info->max))
          cfg_error(path, mv, "[model] " + std::string(mk.str()) + " = " + std::to_string(val) +
                                  ": outside its range [" + std::to_string(info->min) + ", " +
                                  std::to_string(info->max) + "]");
        cfg.fixed.emplace_back(name, val);
      }
    } else {
      cfg_error(path, node, "unknown table '" + k + "' (run, solver, datasets, model, parameter)");
    }
  }
  if (cfg.parameters.empty()) throw std::runtime_error(path + ": no [[parameter]] to fit");
  {
    int with = 0;
    for (const auto& fp : cfg.parameters) with += fp.holdout_start.has_value();
    if (with != 0 && with != static_cast<int>(cfg.parameters.size()))
      throw std::runtime_error(path + ": holdout_start is given for " + std::to_string(with) + " of " +
                               std::to_string(cfg.parameters.size()) +
                               " [[parameter]] entries: give it for all of them or for none");
  }
  Vessel v0;  // the built-in defaults, for the value an omitted switch takes
  Coefficients c0;
  for (const auto& p : parameter_table()) {
    if (p.omitted_note.empty()) continue;
    const bool fixed = std::any_of(cfg.fixed.begin(), cfg.fixed.end(), [&](const auto& f) { return f.first == p.name; });
    const bool fitted = std::any_of(cfg.parameters.begin(), cfg.parameters.end(), [&](const auto& f) { return f.name == p.name; });
    if (fixed || fitted) continue;
    const std::string key = p.name.substr(5);  // without "coef."
    cfg.omitted_notes.push_back(path + ": " + key + " is neither fixed under [model] nor fitted, so the fit uses its built-in default " +
                                g6(get_parameter(p, v0, c0)) + ", whose meaning changed (`wavecat params`); a declaration written for the older model needs " +
                                key + " = 0.0 under [model]");
  }
  for (const auto& [name, val] : cfg.fixed)
    for (const auto& fp : cfg.parameters)
      if (fp.name == name)
        throw std::runtime_error(path + ": " + name.substr(5) +
                                 " is both held fixed in [model] and fitted in [[parameter]]: choose one");
  for (const auto& n : fit_dataset_names())
    if (!cfg.datasets.count(n)) cfg.datasets[n] = DatasetSettings{};
  return cfg;
}

// ---------------------------------------------------------------------------------------------
// The fit

std::vector<std::string> fit_datasets(const std::string& fit, const std::vector<std::string>& exclude) {
  std::vector<std::string> d;
  if (fit == "cfd") d = {"cfd_velocity", "cfd_thrust", "cfd_resistance"};
  else if (fit == "tank") d = {"tank_velocity"};
  else if (fit == "all") d = {"cfd_velocity", "cfd_thrust", "cfd_resistance", "tank_velocity"};
  else throw std::invalid_argument("--fit = " + fit + ": must be cfd, tank or all");
  std::set<std::string> seen;
  for (const auto& e : exclude) {
    if (!fit_dataset_names().count(e))
      throw std::invalid_argument("--exclude " + e + ": unknown dataset (cfd_velocity, cfd_thrust, cfd_resistance, tank_velocity)");
    if (!seen.insert(e).second) throw std::invalid_argument("--exclude " + e + ": given twice");
    d.erase(std::remove(d.begin(), d.end(), e), d.end());
  }
  if (d.empty()) throw std::invalid_argument("no dataset left to fit (check --fit and --exclude)");
  return d;
}

std::vector<std::pair<double, double>> cells_of(const ReferenceSet& ref,
                                               const std::vector<std::string>& datasets) {
  std::set<std::pair<double, double>> s;
  for (const auto& d : datasets)
    for (const auto& p : ref.dataset(d)) s.insert({p.wave_height_m, p.wavelength_m});
  return {s.begin(), s.end()};
}

double model_value(const std::string& dataset, const CellOutput& c) {
  if (dataset == "cfd_thrust") return c.thrust;
  if (dataset == "cfd_resistance") return c.resistance;
  return c.velocity;  // cfd_velocity, tank_velocity, tank_velocity_cfd
}

namespace {

bool same_cell(double a, double b) { return std::abs(a - b) < 1e-9; }

struct DataPoint {
  std::string dataset;
  double H, L, ref;
  int cell;
  double scale;  // sqrt(weight) / sigma
};

/// All residuals of the fit in one cost function; parameter blocks of size 1, one per
/// coefficient. Jacobian by central differences, perturbed forecasts run in parallel.
class CalibrationCost final : public ceres::CostFunction {
 public:
  CalibrationCost(const Vessel& v, const Coefficients& base, std::vector<const ParamInfo*> infos,
                  std::vector<FitParameter> params, std::vector<std::pair<double, double>> cells,
                  std::vector<DataPoint> points, const CalibrationConfig& cfg, int threads)
      : v_(v), base_(base), infos_(std::move(infos)), params_(std::move(params)),
        cells_(std::move(cells)), points_(std::move(points)), eval_(cfg.eval),
        eta_(cfg.fd_relative_step), threads_(threads) {
    for (const auto& p : params_) if (p.prior) ++n_prior_;
    set_num_residuals(static_cast<int>(points_.size()) + n_prior_);
    for (std::size_t i = 0; i < params_.size(); ++i) mutable_parameter_block_sizes()->push_back(1);
  }

  Coefficients coefficients(const std::vector<double>& x) const {
    Coefficients c = base_;
    Vessel vv = v_;
    for (std::size_t i = 0; i < x.size(); ++i) set_parameter(*infos_[i], x[i], vv, c);
    return c;
  }

  /// Finite-difference step of coefficient i at x.
  double step(std::size_t i, double x) const {
    const double range = params_[i].upper - params_[i].lower;
    return eta_ * std::max(std::abs(x), 0.1 * range);
  }

  bool Evaluate(double const* const* parameters, double* residuals,
                double** jacobians) const override {
    const std::size_t p = params_.size();
    std::vector<double> x(p);
    for (std::size_t i = 0; i < p; ++i) x[i] = parameters[i][0];
    // Stencil: for coefficient i the two extra points and their weights.
    struct Stencil { std::size_t i; double xa, xb; double ca, cb, c0; };
    std::vector<Stencil> stencils;
    if (jacobians) {
      for (std::size_t i = 0; i < p; ++i) {
        if (!jacobians[i] || cached_column(x, i)) continue;
        const double h = step(i, x[i]);
        const double lo = params_[i].lower, hi = params_[i].upper;
        Stencil s{i, x[i] - h, x[i] + h, -0.5 / h, 0.5 / h, 0.0};
        if (x[i] - h < lo) {  // forward, second order: (-3 f0 + 4 f1 - f2) / (2h)
          s = {i, x[i] + h, x[i] + 2 * h, 2.0 / h, -0.5 / h, -1.5 / h};
        } else if (x[i] + h > hi) {  // backward, second order
          s = {i, x[i] - h, x[i] - 2 * h, -2.0 / h, 0.5 / h, 1.5 / h};
        }
        stencils.push_back(s);
      }
    }
    // Parameter vectors: 0 = x, then two per stencil.
    std::vector<std::vector<double>> xs{x};
    for (const auto& s : stencils) {
      auto a = x, b = x;
      a[s.i] = s.xa;
      b[s.i] = s.xb;
      xs.push_back(a);
      xs.push_back(b);
    }
    const int nc = static_cast<int>(cells_.size());
    std::vector<std::vector<CellOutput>> out(xs.size(), std::vector<CellOutput>(nc));
    // Reuse the forecasts at x when they are cached (Ceres re-evaluates accepted points).
    const bool have_base = cached(x, out[0]);
    const int first = have_base ? 1 : 0;
    std::vector<Coefficients> coefs;
    for (const auto& xv : xs) coefs.push_back(coefficients(xv));
    const int ntask = static_cast<int>(xs.size() - first) * nc;
    parallel_for(ntask, threads_, [&](int t) {
      const int k = first + t / nc, c = t % nc;
      out[k][c] = evaluate_cell(v_, coefs[k], cells_[c].first, cells_[c].second, eval_);
    });
    forecasts_ += ntask;
    for (const auto& vec : out)
      for (const auto& c : vec)
        if (!c.ok) { last_error_ = c.error; return false; }
    if (!have_base) store(x, out[0]);
    auto data_res = [&](const std::vector<CellOutput>& o, std::size_t r) {
      const DataPoint& d = points_[r];
      const double m = model_value(d.dataset, o[d.cell]);
      return d.scale * (m - d.ref) / d.ref;
    };
    const std::size_t nd = points_.size();
    for (std::size_t r = 0; r < nd; ++r) residuals[r] = data_res(out[0], r);
    std::size_t r = nd;
    for (std::size_t i = 0; i < p; ++i) {
      if (!params_[i].prior) continue;
      const double pr = *params_[i].prior;
      residuals[r++] = (x[i] - pr) / (params_[i].prior_sigma_rel * std::abs(pr));
    }
    if (jacobians) {
      for (std::size_t i = 0; i < p; ++i)
        if (jacobians[i])
          for (int rr = 0; rr < num_residuals(); ++rr) jacobians[i][rr] = 0.0;
      for (std::size_t si = 0; si < stencils.size(); ++si) {
        const Stencil& s = stencils[si];
        const auto& oa = out[1 + 2 * si];
        const auto& ob = out[2 + 2 * si];
        std::vector<double> col(nd);
        for (std::size_t rr = 0; rr < nd; ++rr)
          col[rr] = s.ca * data_res(oa, rr) + s.cb * data_res(ob, rr) + s.c0 * residuals[rr];
        store_column(x, s.i, col);
      }
      for (std::size_t i = 0; i < p; ++i) {
        if (!jacobians[i]) continue;
        const std::vector<double>* col = cached_column(x, i);
        for (std::size_t rr = 0; rr < nd; ++rr) jacobians[i][rr] = (*col)[rr];
      }
      std::size_t rp = nd;
      for (std::size_t i = 0; i < p; ++i) {
        if (!params_[i].prior) continue;
        if (jacobians[i])
          jacobians[i][rp] = 1.0 / (params_[i].prior_sigma_rel * std::abs(*params_[i].prior));
        ++rp;
      }
    }
    return true;
  }

  long forecasts() const { return forecasts_; }
  const std::string& last_error() const { return last_error_; }
  int n_prior() const { return n_prior_; }

 private:
  bool cached(const std::vector<double>& x, std::vector<CellOutput>& o) const {
    for (const auto& [cx, co] : cache_)
      if (cx.size() == x.size() && std::memcmp(cx.data(), x.data(), x.size() * sizeof(double)) == 0) {
        o = co;
        return true;
      }
    return false;
  }
  static bool same(const std::vector<double>& a, const std::vector<double>& b) {
    return a.size() == b.size() && std::memcmp(a.data(), b.data(), a.size() * sizeof(double)) == 0;
  }
  /// Data-residual Jacobian column i at x, if computed before (the covariance re-asks for it).
  const std::vector<double>* cached_column(const std::vector<double>& x, std::size_t i) const {
    for (const auto& [cx, ci, col] : jcache_)
      if (ci == i && same(cx, x)) return &col;
    return nullptr;
  }
  void store_column(const std::vector<double>& x, std::size_t i, std::vector<double> col) const {
    jcache_.emplace_back(x, i, std::move(col));
    if (jcache_.size() > 4 * params_.size()) jcache_.erase(jcache_.begin());
  }
  void store(const std::vector<double>& x, const std::vector<CellOutput>& o) const {
    cache_.emplace_back(x, o);
    if (cache_.size() > 8) cache_.erase(cache_.begin());
  }

  Vessel v_;
  Coefficients base_;
  std::vector<const ParamInfo*> infos_;
  std::vector<FitParameter> params_;
  std::vector<std::pair<double, double>> cells_;
  std::vector<DataPoint> points_;
  EvalOptions eval_;
  double eta_;
  int threads_;
  int n_prior_ = 0;
  mutable long forecasts_ = 0;
  mutable std::string last_error_;
  mutable std::vector<std::pair<std::vector<double>, std::vector<CellOutput>>> cache_;
  mutable std::vector<std::tuple<std::vector<double>, std::size_t, std::vector<double>>> jcache_;
};

class ProgressCallback final : public ceres::IterationCallback {
 public:
  ProgressCallback(const FitOptions& o, const CalibrationCost& c,
                   std::chrono::steady_clock::time_point t0)
      : opt_(o), cost_(c), t0_(t0) {}
  ceres::CallbackReturnType operator()(const ceres::IterationSummary& s) override {
    if (opt_.progress) {
      FitProgress p;
      p.iteration = s.iteration;
      p.cost = s.cost;
      p.gradient_max_norm = s.gradient_max_norm;
      p.step_norm = s.step_norm;
      p.step_accepted = s.step_is_successful;
      p.forecasts = cost_.forecasts();
      p.elapsed_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0_).count();
      opt_.progress(p);
    }
    return ceres::SOLVER_CONTINUE;
  }

 private:
  const FitOptions& opt_;
  const CalibrationCost& cost_;
  std::chrono::steady_clock::time_point t0_;
};

std::string short_name(const std::string& n) { return n.rfind("coef.", 0) == 0 ? n.substr(5) : n; }

}  // namespace

FitResult calibrate(const Vessel& v, const Coefficients& start, const ReferenceSet& ref,
                    const CalibrationConfig& cfg, const FitOptions& opt) {
  const auto t0 = std::chrono::steady_clock::now();
  const std::clock_t c0 = std::clock();
  FitResult res;
  res.options = opt;
  if (res.options.threads <= 0)
    res.options.threads = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  res.eval = cfg.eval;
  res.config_path = cfg.path;
  res.config_hash = cfg.file_hash;
  res.data_hash = data_hash(ref);
  res.datasets = fit_datasets(opt.fit, opt.exclude);

  // ---- data points used
  auto excluded = [&](const std::string& d, double H, double L) {
    for (const auto& [ed, eh, el] : opt.exclude_points)
      if (ed == d && same_cell(eh, H) && same_cell(el, L)) return true;
    return false;
  };
  std::vector<std::pair<double, double>> cells;
  std::vector<DataPoint> points;
  for (const auto& d : res.datasets) {
    const DatasetSettings& ds = cfg.datasets.at(d);
    if (ds.weight == 0.0) continue;
    for (const auto& p : ref.dataset(d)) {
      if (!p.value || excluded(d, p.wave_height_m, p.wavelength_m)) continue;
      if (*p.value == 0.0)
        throw std::invalid_argument(d + " at H = " + g6(p.wave_height_m) + " m, lambda = " +
                                    g6(p.wavelength_m) + " m: reference 0 cannot give a relative error");
      int ci = -1;
      for (std::size_t c = 0; c < cells.size(); ++c)
        if (same_cell(cells[c].first, p.wave_height_m) && same_cell(cells[c].second, p.wavelength_m))
          ci = static_cast<int>(c);
      if (ci < 0) {
        cells.push_back({p.wave_height_m, p.wavelength_m});
        ci = static_cast<int>(cells.size() - 1);
      }
      points.push_back({d, p.wave_height_m, p.wavelength_m, *p.value, ci,
                        std::sqrt(ds.weight) / ds.sigma_rel});
    }
  }
  if (points.empty()) throw std::invalid_argument("no reference point left to fit");
  // Canonical cell order (H, lambda) so that the task order does not depend on dataset order.
  {
    std::vector<std::pair<double, double>> sorted = cells;
    std::sort(sorted.begin(), sorted.end());
    for (auto& p : points) {
      const auto c = cells[p.cell];
      p.cell = static_cast<int>(std::find(sorted.begin(), sorted.end(), c) - sorted.begin());
    }
    cells = sorted;
  }

  // ---- parameters
  std::vector<const ParamInfo*> infos;
  std::vector<double> x;
  Coefficients base = start;
  Vessel vv = v;
  for (const auto& [name, val] : cfg.fixed) set_parameter(*find_parameter(name), val, vv, base);
  for (const auto& fp : cfg.parameters) {
    const ParamInfo* info = find_parameter(fp.name);
    if (!info || info->kind != ParamKind::Coefficient)
      throw std::invalid_argument(fp.name + ": not a model coefficient");
    infos.push_back(info);
    double x0 = fp.start ? *fp.start : get_parameter(*info, v, start);
    x0 = std::clamp(x0, fp.lower, fp.upper);
    x.push_back(x0);
    set_parameter(*info, x0, vv, base);
  }
  const std::size_t p = x.size();
  res.data_residuals = static_cast<int>(points.size());

  auto* cost = new CalibrationCost(v, base, infos, cfg.parameters, cells, points, cfg, res.options.threads);
  ceres::Problem problem;  // owns cost
  std::vector<double*> blocks;
  for (std::size_t i = 0; i < p; ++i) blocks.push_back(&x[i]);
  problem.AddResidualBlock(cost, nullptr, blocks);
  for (std::size_t i = 0; i < p; ++i) {
    problem.SetParameterLowerBound(&x[i], 0, cfg.parameters[i].lower);
    problem.SetParameterUpperBound(&x[i], 0, cfg.parameters[i].upper);
  }
  {
    double c0 = 0;
    std::vector<double> r0;
    if (!problem.Evaluate(ceres::Problem::EvaluateOptions(), &c0, &r0, nullptr, nullptr)) {
      // A global search can leave a start where the model fails (it scores such points 1e30);
      // Levenberg-Marquardt cannot.
      if (opt.global_search_evaluations <= 0)
        throw std::runtime_error("the model fails at the start coefficients: " + cost->last_error());
      c0 = 1e30;
    }
    res.initial_cost = c0;
  }
  if (opt.global_search_evaluations > 0) {
    // CRS2's population is the start plus random points in the bounds (nlopt::srand: the same
    // points every run); a point where the model fails costs 1e30 instead of ending the search.
    struct Search {
      ceres::Problem* problem;
      std::vector<double>* x;
      const FitOptions* opt;
      std::chrono::steady_clock::time_point t0;
      double best = std::numeric_limits<double>::infinity();
      std::vector<double> xbest;
      int n = 0;
    } s{&problem, &x, &opt, t0, res.initial_cost, x, 0};
    auto f = [](const std::vector<double>& u, std::vector<double>&, void* d) -> double {
      Search& s = *static_cast<Search*>(d);
      // CRS2 checks maxeval per generation; stopping here makes the count exact.
      if (s.n >= s.opt->global_search_evaluations) throw nlopt::forced_stop();
      std::copy(u.begin(), u.end(), s.x->begin());  // the parameter blocks Ceres evaluates
      double c = 0;
      if (!s.problem->Evaluate(ceres::Problem::EvaluateOptions(), &c, nullptr, nullptr, nullptr) ||
          !std::isfinite(c))
        c = 1e30;
      ++s.n;
      if (c < s.best) {
        s.best = c;
        s.xbest = u;
      }
      if (s.opt->search_progress && s.n < s.opt->global_search_evaluations)
        s.opt->search_progress(s.n, s.best, std::chrono::duration<double>(std::chrono::steady_clock::now() - s.t0).count());
      return c;
    };
    nlopt::opt g(nlopt::GN_CRS2_LM, static_cast<unsigned>(p));
    std::vector<double> lo(p), hi(p);
    for (std::size_t i = 0; i < p; ++i) {
      lo[i] = cfg.parameters[i].lower;
      hi[i] = cfg.parameters[i].upper;
    }
    g.set_lower_bounds(lo);
    g.set_upper_bounds(hi);
    g.set_min_objective(+f, &s);
    g.set_maxeval(opt.global_search_evaluations);
    nlopt::srand(opt.global_search_seed);
    std::vector<double> u = x;
    double fu = 0;
    try {
      g.optimize(u, fu);
    } catch (const nlopt::forced_stop&) {
      // the evaluation budget (above): keep the best point evaluated so far
    } catch (const nlopt::roundoff_limited&) {
      // CRS2 could not improve further within rounding: keep the best point as well
    }
    if (opt.search_progress)
      opt.search_progress(s.n, s.best, std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
    res.search_evaluations = s.n;
    res.search_start_cost = res.initial_cost;
    res.search_best_cost = s.best;
    res.search_seed = opt.global_search_seed;
    // Into the same storage the parameter blocks point at (x must not reallocate).
    std::copy(s.xbest.begin(), s.xbest.end(), x.begin());
    if (s.best >= 1e30)
      throw std::runtime_error("the model fails at the start and at every one of the " +
                               std::to_string(s.n) + " global-search points: " + cost->last_error());
  }

  ceres::Solver::Options so;
  so.minimizer_type = ceres::TRUST_REGION;
  so.trust_region_strategy_type = ceres::LEVENBERG_MARQUARDT;
  so.linear_solver_type = ceres::DENSE_QR;
  so.max_num_iterations = cfg.max_iterations;
  so.function_tolerance = cfg.function_tolerance;
  so.parameter_tolerance = cfg.parameter_tolerance;
  so.gradient_tolerance = cfg.gradient_tolerance;
  so.num_threads = 1;  // parallelism is inside the cost function (deterministic)
  // No projected line search at the bounds: each of its points would need a full Jacobian
  // (2 p forecasts per cell); the projected trust-region step alone keeps the bounds.
  so.max_num_line_search_step_size_iterations = 0;
  so.logging_type = ceres::SILENT;
  so.minimizer_progress_to_stdout = false;
  ProgressCallback cb(opt, *cost, t0);
  so.callbacks.push_back(&cb);
  ceres::Solver::Summary summary;
  ceres::Solve(so, &problem, &summary);
  // Where LM started, from its own summary (after a global search: the search's best point).
  if (opt.global_search_evaluations > 0) res.initial_cost = summary.initial_cost;
  res.iterations = static_cast<int>(summary.iterations.size()) - 1;
  res.termination = ceres::TerminationTypeToString(summary.termination_type);
  res.message = summary.message;
  if (summary.termination_type == ceres::FAILURE)
    throw std::runtime_error("calibration failed: " + summary.message +
                             (cost->last_error().empty() ? "" : " (" + cost->last_error() + ")"));

  // ---- final residuals and the data-only Jacobian (full, for identifiability)
  const int nres = cost->num_residuals();
  std::vector<double> r(nres);
  Eigen::MatrixXd J(nres, p);
  {
    std::vector<std::vector<double>> jac(p, std::vector<double>(nres));
    std::vector<double*> jp;
    for (auto& c : jac) jp.push_back(c.data());
    std::vector<const double*> pp;
    for (std::size_t i = 0; i < p; ++i) pp.push_back(&x[i]);
    if (!cost->Evaluate(pp.data(), r.data(), jp.data()))
      throw std::runtime_error("the model fails at the fitted coefficients: " + cost->last_error());
    for (std::size_t i = 0; i < p; ++i)
      for (int k = 0; k < nres; ++k) J(k, i) = jac[i][k];
  }
  res.final_cost = 0;
  res.data_cost = 0;
  for (int k = 0; k < nres; ++k) {
    res.final_cost += 0.5 * r[k] * r[k];
    if (k < res.data_residuals) res.data_cost += 0.5 * r[k] * r[k];
  }
  const int dof = res.data_residuals - static_cast<int>(p);
  res.sigma_scale = dof > 0 ? std::sqrt(std::max(1.0, 2.0 * res.data_cost / dof)) : 1.0;

  // ---- identifiability from the data-only information in range-scaled units
  res.parameters.resize(p);
  for (std::size_t i = 0; i < p; ++i) {
    FittedCoefficient& fc = res.parameters[i];
    const FitParameter& fp = cfg.parameters[i];
    fc.name = fp.name;
    fc.start = get_parameter(*infos[i], vv, base);
    fc.value = x[i];
    fc.lower = fp.lower;
    fc.upper = fp.upper;
    fc.prior = fp.prior;
    fc.prior_sigma_rel = fp.prior_sigma_rel;
    fc.identifiable = true;
    fc.sigma = std::numeric_limits<double>::quiet_NaN();
    const double tol = 1e-9 * (fp.upper - fp.lower);
    if (x[i] <= fp.lower + tol) { fc.at_bound = true; fc.note = "at lower bound"; }
    if (x[i] >= fp.upper - tol) { fc.at_bound = true; fc.note = "at upper bound"; }
  }
  {
    const int nd = res.data_residuals;
    Eigen::MatrixXd Js = J.topRows(nd);
    for (std::size_t i = 0; i < p; ++i) Js.col(i) *= (cfg.parameters[i].upper - cfg.parameters[i].lower);
    const Eigen::MatrixXd F = Js.transpose() * Js;
    Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es(F);
    const Eigen::VectorXd lam = es.eigenvalues();
    const Eigen::MatrixXd V = es.eigenvectors();
    const double lmax = lam.size() ? lam.maxCoeff() : 0.0;
    for (std::size_t i = 0; i < p; ++i) {
      FittedCoefficient& fc = res.parameters[i];
      auto add_note = [&](const std::string& s) { fc.note += (fc.note.empty() ? "" : "; ") + s; };
      if (Js.col(i).norm() == 0.0 || !(lmax > 0)) {
        fc.identifiable = false;
        add_note("not identifiable: no effect on the fitted data (zero Jacobian column)");
        continue;
      }
      double var = 0;  // data-only variance in range units
      bool flat = false;
      std::string partners;
      for (int k = 0; k < lam.size(); ++k) {
        const double vik = V(static_cast<int>(i), k);
        if (lam[k] <= cfg.flat_direction_tolerance * lmax) {
          if (std::abs(vik) > 0.1) {
            flat = true;
            for (std::size_t j = 0; j < p; ++j)
              if (j != i && std::abs(V(static_cast<int>(j), k)) > 0.1 &&
                  partners.find(short_name(cfg.parameters[j].name)) == std::string::npos)
                partners += (partners.empty() ? "" : ", ") + short_name(cfg.parameters[j].name);
          }
        } else {
          var += vik * vik / lam[k];
        }
      }
      if (flat) {
        fc.identifiable = false;
        add_note("not identifiable: flat direction of the data" +
                 (partners.empty() ? std::string() : " (with " + partners + ")"));
        continue;
      }
      const double sd_range = std::sqrt(var) * res.sigma_scale;  // in units of the bound range
      if (sd_range > 1.0) {
        fc.identifiable = false;
        add_note("not identifiable: data-only sigma " + g6(sd_range * (fc.upper - fc.lower)) +
                 " exceeds the bound range");
      }
    }
  }

  // ---- covariance (data + priors) of the identifiable coefficients by ceres::Covariance
  std::vector<std::size_t> ident;
  for (std::size_t i = 0; i < p; ++i)
    if (res.parameters[i].identifiable) ident.push_back(i);
  while (!ident.empty()) {
    for (std::size_t i = 0; i < p; ++i) {
      const bool on = std::find(ident.begin(), ident.end(), i) != ident.end();
      if (on) problem.SetParameterBlockVariable(&x[i]);
      else problem.SetParameterBlockConstant(&x[i]);
    }
    ceres::Covariance::Options co;
    co.algorithm_type = ceres::DENSE_SVD;
    co.min_reciprocal_condition_number = 1e-14;
    co.null_space_rank = 0;
    co.num_threads = 1;
    ceres::Covariance cov(co);
    std::vector<const double*> cb;
    for (std::size_t i : ident) cb.push_back(&x[i]);
    if (cov.Compute(cb, &problem)) {
      const int n = static_cast<int>(ident.size());
      Eigen::MatrixXd C(n, n);
      cov.GetCovarianceMatrix(cb, C.data());
      C *= res.sigma_scale * res.sigma_scale;
      res.correlation.resize(n, n);
      for (int a = 0; a < n; ++a) {
        res.parameters[ident[a]].sigma = std::sqrt(std::max(0.0, C(a, a)));
        res.corr_names.push_back(cfg.parameters[ident[a]].name);
      }
      for (int a = 0; a < n; ++a)
        for (int b = 0; b < n; ++b) {
          const double d = std::sqrt(C(a, a) * C(b, b));
          res.correlation(a, b) = a == b ? 1.0 : (d > 0 ? C(a, b) / d : 0.0);
        }
      // Sigma wider than the bound range: as meaningless as no sigma.
      bool again = false;
      for (int a = 0; a < n; ++a) {
        FittedCoefficient& fc = res.parameters[ident[a]];
        if (!(fc.sigma > 0) || !std::isfinite(fc.sigma) || fc.sigma > fc.upper - fc.lower) {
          fc.identifiable = false;
          fc.note += std::string(fc.note.empty() ? "" : "; ") + "not identifiable: sigma " +
                     g6(fc.sigma) + " not finite/positive or wider than the bound range";
          fc.sigma = std::numeric_limits<double>::quiet_NaN();
          again = true;
        }
      }
      if (!again) break;
      std::vector<std::size_t> keep;
      for (std::size_t i : ident) if (res.parameters[i].identifiable) keep.push_back(i);
      ident = keep;
      res.corr_names.clear();
      for (std::size_t i : ident) res.parameters[i].sigma = std::numeric_limits<double>::quiet_NaN();
      continue;
    }
    // Rank-deficient: drop the coefficient with the weakest data information and retry.
    std::size_t worst = ident.front();
    double worst_n = std::numeric_limits<double>::infinity();
    for (std::size_t i : ident) {
      const double nrm = J.col(static_cast<int>(i)).topRows(res.data_residuals).norm() *
                         (cfg.parameters[i].upper - cfg.parameters[i].lower);
      if (nrm < worst_n) { worst_n = nrm; worst = i; }
    }
    res.parameters[worst].identifiable = false;
    res.parameters[worst].note += std::string(res.parameters[worst].note.empty() ? "" : "; ") +
                                  "not identifiable: covariance rank-deficient";
    ident.erase(std::find(ident.begin(), ident.end(), worst));
  }
  if (ident.empty()) {
    res.corr_names.clear();
    res.correlation.resize(0, 0);
  }

  // ---- final coefficients and the forecasts of every reference cell (used or predicted)
  res.coef = cost->coefficients(x);
  std::vector<std::string> all_sets = {"cfd_velocity", "cfd_thrust", "cfd_resistance",
                                       "tank_velocity"};
  const auto all_cells = cells_of(ref, all_sets);
  res.cells.resize(all_cells.size());
  parallel_for(static_cast<int>(all_cells.size()), res.options.threads, [&](int c) {
    res.cells[c] = evaluate_cell(v, res.coef, all_cells[c].first, all_cells[c].second, cfg.eval);
  });
  res.forecasts = cost->forecasts() + static_cast<long>(all_cells.size());
  for (const auto& d : all_sets) {
    const bool in_fit = std::find(res.datasets.begin(), res.datasets.end(), d) != res.datasets.end();
    const DatasetSettings& ds = cfg.datasets.at(d);
    for (const auto& pt : ref.dataset(d)) {
      if (!pt.value) continue;
      const CellOutput* co = nullptr;
      for (const auto& c : res.cells)
        if (same_cell(c.wave_height, pt.wave_height_m) && same_cell(c.wavelength, pt.wavelength_m)) co = &c;
      ResidualRow rr;
      rr.dataset = d;
      rr.wave_height = pt.wave_height_m;
      rr.wavelength = pt.wavelength_m;
      rr.reference = *pt.value;
      rr.model = co && co->ok ? model_value(d, *co) : std::numeric_limits<double>::quiet_NaN();
      rr.relative_error = (rr.model - rr.reference) / rr.reference;
      rr.residual = std::sqrt(ds.weight) / ds.sigma_rel * rr.relative_error;
      rr.used = in_fit && ds.weight > 0 && !excluded(d, pt.wave_height_m, pt.wavelength_m);
      res.residuals.push_back(rr);
    }
  }
  res.wall_time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  res.cpu_time_s = static_cast<double>(std::clock() - c0) / CLOCKS_PER_SEC;
  return res;
}

// ---------------------------------------------------------------------------------------------
// Output files

namespace {

void write_atomically(const std::string& path, const std::string& text) { write_file_atomically(path, text); }

std::string toml_string(const std::string& s) {
  std::string o = "\"";
  for (char c : s) {
    if (c == '"' || c == '\\') o += '\\';
    if (c == '\n') { o += "\\n"; continue; }
    o += c;
  }
  return o + "\"";
}

struct DatasetStats {
  int n = 0;
  double mean_abs = 0, max_abs = 0, rms = 0;
};

DatasetStats stats_of(const FitResult& r, const std::string& d) {
  DatasetStats s;
  for (const auto& row : r.residuals) {
    if (row.dataset != d || !std::isfinite(row.relative_error)) continue;
    const double e = std::abs(row.relative_error);
    ++s.n;
    s.mean_abs += e;
    s.rms += e * e;
    s.max_abs = std::max(s.max_abs, e);
  }
  if (s.n) {
    s.mean_abs /= s.n;
    s.rms = std::sqrt(s.rms / s.n);
  }
  return s;
}

const char* theory_name(WaveTheory t) { return t == WaveTheory::Airy ? "airy" : "stokes5"; }

}  // namespace

CalibrationEnvelope fit_envelope(const FitResult& r) {
  CalibrationEnvelope e;
  bool any = false;
  for (const ResidualRow& row : r.residuals) {
    if (!row.used) continue;
    if (!any) {
      e.wave_height_min = e.wave_height_max = row.wave_height;
      e.wavelength_min = e.wavelength_max = row.wavelength;
      any = true;
    }
    e.wave_height_min = std::min(e.wave_height_min, row.wave_height);
    e.wave_height_max = std::max(e.wave_height_max, row.wave_height);
    e.wavelength_min = std::min(e.wavelength_min, row.wavelength);
    e.wavelength_max = std::max(e.wavelength_max, row.wavelength);
  }
  if (!any) throw std::runtime_error("calibrate: no reference point was used in the fit");
  e.headings = {r.eval.heading};
  return e;
}

std::string coefficients_file_text(const FitResult& r) {
  std::ostringstream o;
  o << "# Model coefficients fitted by `wavecat calibrate` (src/calibration/calibration.cpp) to the\n"
       "# JMSE 2021 9 1221 reference data; see calibration/README.md and calibration/REPORT.md.\n"
       "# Regenerated by the command: do not edit by hand (edit calibration/calibration.toml).\n"
       "# [coef] holds every coefficient (fitted ones and the rest at their values during the fit);\n"
       "# [sigma] the standard deviation of each identifiable fitted coefficient (ceres::Covariance,\n"
       "# scaled by the residual spread); [correlation] the correlation matrix of those, one array per\n"
       "# coefficient in the order of `names`; [identifiable] true/false per fitted coefficient;\n"
       "# [envelope] the sea states of the fitted points (forecasts outside it extrapolate).\n\n";
  o << "[coef]\n";
  Vessel dv;
  for (const auto& p : parameter_table()) {
    if (p.kind != ParamKind::Coefficient) continue;
    o << short_name(p.name) << " = " << fmt17(get_parameter(p, dv, r.coef)) << "\n";
  }
  o << "\n[sigma]\n";
  for (const auto& fc : r.parameters)
    if (fc.identifiable) o << short_name(fc.name) << " = " << fmt17(fc.sigma) << "\n";
  o << "\n[correlation]\nnames = [";
  for (std::size_t a = 0; a < r.corr_names.size(); ++a)
    o << (a ? ", " : "") << toml_string(short_name(r.corr_names[a]));
  o << "]\n";
  for (std::size_t a = 0; a < r.corr_names.size(); ++a) {
    o << short_name(r.corr_names[a]) << " = [";
    for (std::size_t b = 0; b < r.corr_names.size(); ++b)
      o << (b ? ", " : "") << fmt17(r.correlation(static_cast<int>(a), static_cast<int>(b)));
    o << "]\n";
  }
  o << "\n[identifiable]\n";
  for (const auto& fc : r.parameters)
    o << short_name(fc.name) << " = " << (fc.identifiable ? "true" : "false") << "\n";
  o << "\n[fit]\n";
  o << "fitted = [";
  for (std::size_t i = 0; i < r.parameters.size(); ++i)
    o << (i ? ", " : "") << toml_string(short_name(r.parameters[i].name));
  o << "]\n";
  o << "datasets = [";
  for (std::size_t i = 0; i < r.datasets.size(); ++i) o << (i ? ", " : "") << toml_string(r.datasets[i]);
  o << "]\n";
  o << "fit = " << toml_string(r.options.fit) << "\n";
  o << "exclude = [";
  for (std::size_t i = 0; i < r.options.exclude.size(); ++i)
    o << (i ? ", " : "") << toml_string(r.options.exclude[i]);
  o << "]\n";
  o << "initial_cost = " << fmt17(r.initial_cost) << "\n";
  if (r.search_evaluations > 0) {  // calibrate --global-search: initial_cost is where it ended
    o << "global_search_evaluations = " << r.search_evaluations << "\n";
    o << "global_search_seed = " << r.search_seed << "\n";
    o << "global_search_start_cost = " << fmt17(r.search_start_cost) << "\n";
  }
  o << "final_cost = " << fmt17(r.final_cost) << "\n";
  o << "data_cost = " << fmt17(r.data_cost) << "\n";
  o << "data_residuals = " << r.data_residuals << "\n";
  o << "sigma_scale = " << fmt17(r.sigma_scale) << "\n";
  o << "iterations = " << r.iterations << "\n";
  o << "termination = " << toml_string(r.termination) << "\n";
  o << "message = " << toml_string(r.message) << "\n";
  o << "data_hash = " << toml_string(r.data_hash) << "\n";
  o << "config = " << toml_string(std::filesystem::path(r.config_path).filename().string()) << "\n";
  o << "config_hash = " << toml_string(r.config_hash) << "\n";
  o << "wall_time_s = " << fmt17(r.wall_time_s) << "\n";
  o << "cpu_time_s = " << fmt17(r.cpu_time_s) << "\n";
  o << "forecasts = " << r.forecasts << "\n";
  o << "threads = " << r.options.threads << "\n";
  o << "dt = " << fmt17(r.eval.dt) << "\n";
  o << "duration = " << fmt17(r.eval.duration) << "\n";
  o << "average_periods = " << r.eval.average_periods << "\n";
  o << "depth = " << fmt17(r.eval.depth) << "\n";
  o << "theory = " << toml_string(theory_name(r.eval.theory)) << "\n";
  o << "force_window = "
    << toml_string(r.eval.force_window == ForceWindow::StartUp ? "startup" : "steady") << "\n";
  o << "\n" << envelope_toml(fit_envelope(r));
  o << "\n[data]\n";
  for (const std::string d : {"cfd_velocity", "cfd_thrust", "cfd_resistance", "tank_velocity"}) {
    const DatasetStats s = stats_of(r, d);
    o << d << "_mean_abs_rel_error = " << fmt17(s.mean_abs) << "\n";
    o << d << "_max_abs_rel_error = " << fmt17(s.max_abs) << "\n";
  }
  return o.str();
}

void write_coefficients_file(const std::string& path, const FitResult& r) {
  write_atomically(path, coefficients_file_text(r));
}

std::string fit_report_text(const FitResult& r) {
  std::ostringstream o;
  char b[512];
  o << "# Calibration report\n\n";
  o << "Generated by `wavecat calibrate` (do not edit; see calibration/README.md for the method).\n\n";
  o << "* fit: `" << r.options.fit << "`, datasets used: ";
  for (std::size_t i = 0; i < r.datasets.size(); ++i) o << (i ? ", " : "") << "`" << r.datasets[i] << "`";
  o << "\n* data hash `" << r.data_hash << "`, config `" << std::filesystem::path(r.config_path).filename().string()
    << "` (hash `" << r.config_hash << "`)\n";
  std::snprintf(b, sizeof b,
                "* runs: dt = %g s, fixed duration %g s from rest, mean over the last %d whole "
                "encounter periods; %s waves, depth %g m; T_S and R_hull over %s\n",
                r.eval.dt, r.eval.duration, r.eval.average_periods,
                r.eval.theory == WaveTheory::Airy ? "Airy" : "Stokes 5th", r.eval.depth,
                r.eval.force_window == ForceWindow::StartUp
                    ? "wave periods 5-12 from rest (the CFD's window)"
                    : "the V_C window");
  o << b;
  if (r.search_evaluations > 0) {
    std::snprintf(b, sizeof b,
                  "* global search before Ceres: NLopt CRS2 (GN_CRS2_LM, seed %u) over the bounds, %d "
                  "evaluations, cost %.6g at the start -> %.6g, where Ceres started\n",
                  r.search_seed, r.search_evaluations, r.search_start_cost, r.search_best_cost);
    o << b;
  }
  std::snprintf(b, sizeof b,
                "* Ceres: %s after %d iterations (%s); cost %.6g -> %.6g (data part %.6g, %d data "
                "residuals); %ld forecasts, %.1f s wall on %d thread(s), %.1f s CPU\n",
                r.termination.c_str(), r.iterations, r.message.c_str(), r.initial_cost,
                r.final_cost, r.data_cost, r.data_residuals, r.forecasts, r.wall_time_s,
                r.options.threads, r.cpu_time_s);
  o << b;
  std::snprintf(b, sizeof b, "* sigma scale (residual spread, sqrt of reduced chi^2, >= 1): %.4g\n\n", r.sigma_scale);
  o << b;

  o << "## Coefficients\n\n| coefficient | start | fitted | sigma | bounds | prior | note |\n|---|---|---|---|---|---|---|\n";
  for (const auto& fc : r.parameters) {
    std::string prior = fc.prior ? g6(*fc.prior) + " +- " + g6(100 * fc.prior_sigma_rel) + " %" : "none";
    std::snprintf(b, sizeof b, "| `%s` | %.6g | %.6g | %s | [%g, %g] | %s | %s |\n", fc.name.c_str(),
                  fc.start, fc.value, fc.identifiable ? g6(fc.sigma).c_str() : "not identifiable",
                  fc.lower, fc.upper, prior.c_str(), fc.note.c_str());
    o << b;
  }
  if (!r.corr_names.empty()) {
    o << "\nCorrelation of the identifiable coefficients:\n\n|   |";
    for (const auto& n : r.corr_names) o << " " << short_name(n) << " |";
    o << "\n|---|";
    for (std::size_t a = 0; a < r.corr_names.size(); ++a) o << "---|";
    o << "\n";
    for (std::size_t a = 0; a < r.corr_names.size(); ++a) {
      o << "| " << short_name(r.corr_names[a]) << " |";
      for (std::size_t c = 0; c < r.corr_names.size(); ++c) {
        std::snprintf(b, sizeof b, " %.3f |", r.correlation(static_cast<int>(a), static_cast<int>(c)));
        o << b;
      }
      o << "\n";
    }
  }
  o << "\n## Fit quality per dataset\n\n| dataset | in fit | points | mean abs error | max abs error | rms |\n|---|---|---|---|---|---|\n";
  for (const std::string d : {"cfd_velocity", "cfd_thrust", "cfd_resistance", "tank_velocity"}) {
    const DatasetStats s = stats_of(r, d);
    const bool in_fit = std::find(r.datasets.begin(), r.datasets.end(), d) != r.datasets.end();
    std::snprintf(b, sizeof b, "| `%s` | %s | %d | %.1f %% | %.1f %% | %.1f %% |\n", d.c_str(),
                  in_fit ? "yes" : "no (predicted)", s.n, 100 * s.mean_abs, 100 * s.max_abs, 100 * s.rms);
    o << b;
  }
  o << "\n## Residual of every case\n\nrelative error = (model - reference) / reference; residual = "
       "sqrt(weight) / sigma x relative error (as in the cost).\n";
  for (const std::string d : {"cfd_velocity", "cfd_thrust", "cfd_resistance", "tank_velocity"}) {
    const char* unit = (d == "cfd_thrust" || d == "cfd_resistance") ? "N" : "m/s";
    o << "\n### " << d << "\n\n| H (m) | lambda (m) | reference (" << unit << ") | model (" << unit
      << ") | error | residual | used |\n|---|---|---|---|---|---|---|\n";
    for (const auto& row : r.residuals) {
      if (row.dataset != d) continue;
      std::snprintf(b, sizeof b, "| %.2f | %g | %.4g | %.4g | %+.1f %% | %+.3f | %s |\n",
                    row.wave_height, row.wavelength, row.reference, row.model,
                    100 * row.relative_error, row.residual, row.used ? "yes" : "no");
      o << b;
    }
  }
  o << "\nMissing reference values (H = 0.15 m, lambda = 12 m in Tables 9 and 10) are skipped.\n";
  return o.str();
}

void write_fit_report(const std::string& path, const FitResult& r) {
  write_atomically(path, fit_report_text(r));
}

}  // namespace wavecat
