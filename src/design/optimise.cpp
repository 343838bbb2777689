#include "design/optimise.hpp"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <limits>
#include <map>
#include <memory>
#include <nlopt.hpp>
#include <stdexcept>
#include <thread>

#include "sim/simulator.hpp"
#include "vessel/parameters.hpp"

namespace wavecat {

std::vector<WaveSpec> objective_waves(const OptimiseSpec& spec) {
  if (spec.objective == ObjectiveKind::MeanSpeed) return {spec.base.wave};
  std::vector<WaveSpec> waves;
  for (const auto& ss : spec.sea_states) {
    WaveSpec w = spec.base.wave;
    w.height = ss.wave_height;
    w.wavelength = ss.wavelength;
    w.heading = ss.heading;
    waves.push_back(w);
  }
  return waves;
}
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

std::string g10(double x) {
  char b[64];
  std::snprintf(b, sizeof b, "%.10g", x);
  return b;
}

std::string_view trim(std::string_view s) {
  while (!s.empty() && (s.front() == ' ' || s.front() == '\t')) s.remove_prefix(1);
  while (!s.empty() && (s.back() == ' ' || s.back() == '\t')) s.remove_suffix(1);
  return s;
}

std::string one_line(std::string s) {
  for (char& ch : s)
    if (ch == '\n' || ch == '\r') ch = ' ';
  return s;
}

struct AlgorithmInfo {
  Algorithm a;
  const char* name;
  nlopt::algorithm nl;
  const char* nl_name;
  bool native_constraints;
  bool stochastic;
  bool global;
};

// See optimise.hpp for the choice: native_constraints = COBYLA, ISRES, ORIG_DIRECT(_L); the
// others run inside AUGLAG (augmented Lagrangian), which handles the constraints for them.
const AlgorithmInfo kAlgorithms[] = {
    {Algorithm::Cobyla, "cobyla", nlopt::LN_COBYLA, "LN_COBYLA", true, false, false},
    {Algorithm::Bobyqa, "bobyqa", nlopt::LN_BOBYQA, "LN_BOBYQA", false, false, false},
    {Algorithm::Sbplx, "sbplx", nlopt::LN_SBPLX, "LN_SBPLX", false, false, false},
    {Algorithm::DirectL, "direct-l", nlopt::GN_ORIG_DIRECT_L, "GN_ORIG_DIRECT_L", true, false, true},
    {Algorithm::Direct, "direct", nlopt::GN_ORIG_DIRECT, "GN_ORIG_DIRECT", true, false, true},
    {Algorithm::Isres, "isres", nlopt::GN_ISRES, "GN_ISRES", true, true, true},
    {Algorithm::Crs2, "crs2", nlopt::GN_CRS2_LM, "GN_CRS2_LM", false, true, true},
    {Algorithm::Mlsl, "mlsl", nlopt::G_MLSL_LDS, "G_MLSL_LDS", false, true, true},
};

const AlgorithmInfo& info(Algorithm a) {
  for (const auto& i : kAlgorithms)
    if (i.a == a) return i;
  return kAlgorithms[0];
}

std::string stop_reason_of(nlopt::result r) {
  switch (r) {
    case nlopt::SUCCESS: return "success";
    case nlopt::STOPVAL_REACHED: return "stopval reached";
    case nlopt::FTOL_REACHED: return "ftol reached";
    case nlopt::XTOL_REACHED: return "xtol reached";
    case nlopt::MAXEVAL_REACHED: return "max evaluations reached";
    case nlopt::MAXTIME_REACHED: return "max time reached";
    case nlopt::FAILURE: return "nlopt failure";
    case nlopt::INVALID_ARGS: return "nlopt invalid arguments";
    case nlopt::OUT_OF_MEMORY: return "nlopt out of memory";
    case nlopt::ROUNDOFF_LIMITED: return "roundoff limited";
    case nlopt::FORCED_STOP: return "forced stop";
    default: return "nlopt result " + std::to_string(static_cast<int>(r));
  }
}

}  // namespace

void validate_optimise_spec(const OptimiseSpec& spec) {
  auto bad = [](const std::string& m) { throw std::invalid_argument(m); };
  if (spec.variables.empty()) bad("--vary: at least one design variable NAME=LO:HI is required");
  for (std::size_t i = 0; i < spec.variables.size(); ++i) {
    const auto& v = spec.variables[i];
    const ParamInfo* p = find_parameter(v.name);
    if (!p) bad("--vary " + v.name + ": unknown parameter (see `wavecat params`)");
    if (!(std::isfinite(v.lo) && std::isfinite(v.hi)) || !(v.lo < v.hi))
      bad("--vary " + v.name + "=" + g10(v.lo) + ":" + g10(v.hi) + ": LO must be < HI");
    if (v.lo < p->min || v.hi > p->max)
      bad("--vary " + v.name + "=" + g10(v.lo) + ":" + g10(v.hi) + ": bounds must lie within the allowed range [" +
          g10(p->min) + ", " + g10(p->max) + "] " + p->unit);
    for (std::size_t j = 0; j < i; ++j)
      if (spec.variables[j].name == v.name) bad("--vary " + v.name + ": given more than once");
  }
  if (spec.max_evals < 1 || spec.max_evals > 1000000)
    bad("--max-evals = " + std::to_string(spec.max_evals) + ": must be in [1, 1000000]");
  if (!std::isfinite(spec.xtol) || spec.xtol <= 0.0 || spec.xtol >= 1.0)
    bad("--xtol = " + g10(spec.xtol) + ": must be in (0, 1) (variables are scaled to [0, 1])");
  if (spec.threads < 1 || spec.threads > 4096)
    bad("--threads = " + std::to_string(spec.threads) + ": must be in [1, 4096]");
  if (spec.objective == ObjectiveKind::WeightedSpeed) {
    if (spec.sea_states.empty()) bad("--objective weighted-speed: needs --sea-states FILE");
    double w = 0;
    for (const auto& s : spec.sea_states) {
      if (!std::isfinite(s.weight) || s.weight < 0.0) bad("--sea-states: weights must be finite and >= 0");
      w += s.weight;
    }
    if (!(w > 0.0) || !std::isfinite(w)) bad("--sea-states: the weights must have a positive, finite sum");
  }
}

namespace {

/// Shared state of one optimisation, reached from the NLopt callbacks.
struct Context {
  const OptimiseSpec* spec = nullptr;
  const std::function<void(const Evaluation&)>* on_eval = nullptr;
  std::vector<double> lo, hi, u0, start;
  std::map<std::vector<double>, DesignScore> cache;
  OptimiseResult* result = nullptr;
  bool cap_hit = false;
  std::exception_ptr callback_error;

  std::vector<double> to_x(const double* u) const {
    std::vector<double> x(lo.size());
    for (std::size_t i = 0; i < x.size(); ++i) {
      // The start maps back to the baseline value exactly (so its evaluation is the baseline's).
      x[i] = u[i] == u0[i] ? start[i] : std::clamp(lo[i] + u[i] * (hi[i] - lo[i]), lo[i], hi[i]);
    }
    return x;
  }
};

struct ConstraintData {
  Context* ctx;
  std::size_t index;
};

double objective_cb(unsigned n, const double* u, double* grad, void* data) {
  auto* ctx = static_cast<Context*>(data);
  (void)grad;  // derivative-free algorithms only
  OptimiseResult& r = *ctx->result;
  if (r.evaluations >= ctx->spec->max_evals) {
    // Some algorithms (ORIG_DIRECT) check the limit only between iterations.
    ctx->cap_hit = true;
    throw nlopt::forced_stop();
  }
  Evaluation e;
  e.index = ++r.evaluations;
  e.x = ctx->to_x(u);
  (void)n;
  auto it = ctx->cache.find(e.x);
  if (it != ctx->cache.end()) {
    e.score = it->second;
    e.cached = true;
  } else {
    Vessel v = ctx->spec->base.vessel;
    Coefficients c = ctx->spec->base.coef;
    apply_design(*ctx->spec, e.x, v, c);
    e.score = evaluate_design(*ctx->spec, v, c);
    ctx->cache.emplace(e.x, e.score);
  }
  switch (e.score.status) {
    case EvalStatus::Ok: ++r.ok_evaluations; break;
    case EvalStatus::Infeasible: ++r.infeasible_evaluations; break;
    case EvalStatus::Failed: ++r.failed_evaluations; break;
  }
  if (e.score.status == EvalStatus::Ok && (!r.found || e.score.objective > r.best.objective)) {
    r.found = true;
    r.best_index = e.index;
    r.best_x = e.x;
    r.best = e.score;
  }
  e.best_objective = r.found ? r.best.objective : kNaN;
  const double f = e.score.objective;
  r.history.push_back(std::move(e));
  if (ctx->on_eval && *ctx->on_eval) {
    try {
      (*ctx->on_eval)(r.history.back());
    } catch (...) {
      ctx->callback_error = std::current_exception();
      throw nlopt::forced_stop();
    }
  }
  return f;
}

double constraint_cb(unsigned, const double* u, double*, void* data) {
  auto* cd = static_cast<ConstraintData*>(data);
  const Context& ctx = *cd->ctx;
  Vessel v = ctx.spec->base.vessel;
  Coefficients c = ctx.spec->base.coef;
  apply_design(*ctx.spec, ctx.to_x(u), v, c);
  const ConstraintValue g = vessel_constraints(v)[cd->index];
  return g.value + (g.strict ? kConstraintMargin : 0.0);
}

/// The bounds-only algorithm itself (the subsidiary of AUGLAG, or the whole optimiser).
nlopt::opt make_core(const OptimiseSpec& spec, unsigned n) {
  const AlgorithmInfo& ai = info(spec.algorithm);
  nlopt::opt o(ai.nl, n);
  o.set_lower_bounds(std::vector<double>(n, 0.0));
  o.set_upper_bounds(std::vector<double>(n, 1.0));
  o.set_xtol_abs(spec.xtol);
  if (!ai.global) o.set_initial_step(0.25);  // a quarter of each variable's range
  if (spec.algorithm == Algorithm::Mlsl) {
    // The local polisher of each MLSL start: BOBYQA (COBYLA for one variable, where BOBYQA's
    // quadratic model has too few points), limited so that several starts fit into the budget.
    nlopt::opt local(n >= 2 ? nlopt::LN_BOBYQA : nlopt::LN_COBYLA, n);
    local.set_lower_bounds(std::vector<double>(n, 0.0));
    local.set_upper_bounds(std::vector<double>(n, 1.0));
    local.set_xtol_abs(spec.xtol);
    local.set_initial_step(0.1);
    local.set_maxeval(std::max<int>(4 * static_cast<int>(n) + 6, spec.max_evals / 4));
    o.set_local_optimizer(local);
  }
  return o;
}

}  // namespace

// ---- names -----------------------------------------------------------------------------------

const char* objective_name(ObjectiveKind k) {
  return k == ObjectiveKind::MeanSpeed ? "mean-speed" : "weighted-speed";
}

const char* objective_quantity(ObjectiveKind k) {
  return k == ObjectiveKind::MeanSpeed ? "velocity_mean_mps" : "weighted_mean_speed_mps";
}

const std::vector<std::string>& algorithm_names() {
  static const std::vector<std::string> names = [] {
    std::vector<std::string> v;
    for (const auto& i : kAlgorithms) v.push_back(i.name);
    return v;
  }();
  return names;
}

Algorithm parse_algorithm(std::string_view name) {
  for (const auto& i : kAlgorithms)
    if (name == i.name) return i.a;
  std::string list;
  for (const auto& n : algorithm_names()) list += (list.empty() ? "" : ", ") + n;
  throw std::invalid_argument("--algorithm " + std::string(name) + ": unknown algorithm; one of " + list);
}

const char* algorithm_name(Algorithm a) { return info(a).name; }

std::string algorithm_description(Algorithm a) {
  const AlgorithmInfo& i = info(a);
  std::string s = std::string(i.global ? "global" : "local") + ", NLopt ";
  if (i.native_constraints) return s + i.nl_name + " (inequality constraints natively)";
  s += std::string("AUGLAG around ") + i.nl_name;
  if (a == Algorithm::Mlsl) s += " with a BOBYQA local polisher";
  return s + " (AUGLAG handles the constraints)";
}

bool algorithm_is_stochastic(Algorithm a) { return info(a).stochastic; }
bool algorithm_is_global(Algorithm a) { return info(a).global; }

const char* eval_status_name(EvalStatus s) {
  switch (s) {
    case EvalStatus::Ok: return "ok";
    case EvalStatus::Infeasible: return "infeasible";
    case EvalStatus::Failed: return "failed";
  }
  return "failed";
}

// ---- variables -------------------------------------------------------------------------------

DesignVariable parse_design_variable(std::string_view text) {
  const auto eq = text.find('=');
  if (eq == std::string_view::npos)
    throw std::invalid_argument("--vary " + std::string(text) + ": expected NAME=LO:HI");
  DesignVariable dv;
  dv.name = std::string(trim(text.substr(0, eq)));
  const std::string_view range = trim(text.substr(eq + 1));
  const std::string what = "--vary " + dv.name + "=" + std::string(range);
  const ParamInfo* p = find_parameter(dv.name);
  if (!p) throw std::invalid_argument("--vary " + dv.name + ": unknown parameter (see `wavecat params`)");
  const auto colon = range.find(':');
  if (colon == std::string_view::npos || range.find(':', colon + 1) != std::string_view::npos)
    throw std::invalid_argument(what + ": expected LO:HI, two numbers in " + p->unit);
  const auto lo = parse_number(range.substr(0, colon));
  const auto hi = parse_number(range.substr(colon + 1));
  if (!lo || !hi) throw std::invalid_argument(what + ": expected LO:HI, two finite numbers in " + p->unit);
  if (!(*lo < *hi)) throw std::invalid_argument(what + ": LO must be < HI");
  if (*lo < p->min || *hi > p->max)
    throw std::invalid_argument(what + ": bounds must lie within the allowed range [" + g10(p->min) + ", " +
                                g10(p->max) + "] " + p->unit);
  if (p->integer)
    throw std::invalid_argument("--vary " + dv.name + ": integer parameters cannot be optimised (use `wavecat sweep`)");
  dv.lo = *lo;
  dv.hi = *hi;
  return dv;
}

void apply_design(const OptimiseSpec& spec, const std::vector<double>& x, Vessel& v, Coefficients& c) {
  for (std::size_t i = 0; i < spec.variables.size(); ++i) {
    const ParamInfo* p = find_parameter(spec.variables[i].name);
    if (!p) throw std::invalid_argument("--vary " + spec.variables[i].name + ": unknown parameter");
    set_parameter(*p, x.at(i), v, c);
  }
}

// ---- scoring ---------------------------------------------------------------------------------

DesignScore evaluate_design(const OptimiseSpec& spec, const Vessel& v, const Coefficients& c) {
  DesignScore s;
  s.speed = kNaN;
  s.constraints = vessel_constraints(v);
  s.violation = total_violation(s.constraints);
  if (!constraints_feasible(s.constraints)) {
    s.status = EvalStatus::Infeasible;
    s.objective = kInfeasibleBase - s.violation;
    s.note = "infeasible:";
    for (const auto& g : s.constraints)
      if (!g.feasible()) s.note += " " + g.name + " = " + g10(g.value) + " m";
    return s;
  }

  const std::vector<WaveSpec> waves = objective_waves(spec);
  const std::size_t ns = waves.size();
  std::vector<ForecastResult> res(ns);
  std::vector<std::string> err(ns);
  std::vector<double> survived(ns, 1.0);  // fraction of the run before it diverged
  std::atomic<std::size_t> next{0};
  auto work = [&] {
    for (;;) {
      const std::size_t j = next.fetch_add(1);
      if (j >= ns) return;
      try {
        CaseSpec cs;
        cs.vessel = v;
        cs.coef = c;
        cs.wave = waves[j];
        cs.build = spec.base.build;
        cs.run = spec.base.run;
        cs.run.observer = nullptr;
        res[j] = forecast(cs);
        if (!std::isfinite(res[j].summary.velocity_mean)) err[j] = "non-finite mean speed";
      } catch (const SimulationDiverged& e) {
        err[j] = one_line(e.what());
        const double d = spec.base.run.duration;
        survived[j] = d > 0.0 && std::isfinite(e.time) ? std::clamp(e.time / d, 0.0, 1.0) : 0.0;
      } catch (const std::exception& e) {
        err[j] = one_line(e.what());
        survived[j] = 0.0;
      } catch (...) {
        err[j] = "unknown error";
        survived[j] = 0.0;
      }
    }
  };
  const std::size_t nt = std::min<std::size_t>(static_cast<std::size_t>(std::max(1, spec.threads)), ns);
  if (nt <= 1) {
    work();
  } else {
    std::vector<std::thread> pool;
    for (std::size_t t = 0; t < nt; ++t) pool.emplace_back(work);
    for (auto& t : pool) t.join();
  }
  for (std::size_t j = 0; j < ns; ++j) {
    if (err[j].empty()) continue;
    // A sea state of weight 0 does not enter the weighted speed, so its failure does not fail the
    // design (it did: a following-sea surf-riding state at weight 0 scored the baseline as failed
    // and the "optimum" came out below it; session-23 probe).
    if (spec.objective == ObjectiveKind::WeightedSpeed && spec.sea_states[j].weight == 0.0) {
      s.ignored_failures.resize(ns);
      s.ignored_failures[j] = err[j];
      continue;
    }
    s.status = EvalStatus::Failed;
    double frac = 0;
    for (const double f : survived) frac += f;
    s.objective = kFailedObjective + kFailedSurvivalCredit * (frac / static_cast<double>(ns));
    s.note = spec.objective == ObjectiveKind::MeanSpeed
                 ? "failed: " + err[j]
                 : "failed: sea state " + std::to_string(j + 1) + " (H = " + g10(waves[j].height) +
                       " m, lambda = " + g10(waves[j].wavelength) + " m): " + err[j];
    return s;
  }
  if (spec.objective == ObjectiveKind::MeanSpeed) {
    s.objective = res[0].summary.velocity_mean;
  } else {
    // Same expression and order as the weighted mean of `wavecat sweep --sea-states`.
    double wsum = 0;
    for (const auto& ss : spec.sea_states) wsum += ss.weight;
    double acc = 0;
    for (std::size_t j = 0; j < ns; ++j)
      if (spec.sea_states[j].weight != 0.0) acc += spec.sea_states[j].weight / wsum * res[j].summary.velocity_mean;
    s.objective = acc;
  }
  s.speed = s.objective;
  s.results = std::move(res);
  return s;
}

// ---- optimisation ----------------------------------------------------------------------------

OptimiseResult optimise(const OptimiseSpec& spec, const std::function<void(const Evaluation&)>& on_evaluation) {
  validate_optimise_spec(spec);
  const auto t0 = std::chrono::steady_clock::now();
  const unsigned n = static_cast<unsigned>(spec.variables.size());
  OptimiseResult r;
  Context ctx;
  ctx.spec = &spec;
  ctx.on_eval = &on_evaluation;
  ctx.result = &r;

  Vessel bv = spec.base.vessel;
  Coefficients bc = spec.base.coef;
  for (const auto& dv : spec.variables) {
    const ParamInfo* p = find_parameter(dv.name);
    const double x = get_parameter(*p, bv, bc);
    r.baseline_x.push_back(x);
    r.start_x.push_back(std::clamp(x, dv.lo, dv.hi));
    if (x < dv.lo || x > dv.hi) r.baseline_in_bounds = false;
    ctx.lo.push_back(dv.lo);
    ctx.hi.push_back(dv.hi);
    ctx.start.push_back(r.start_x.back());
    ctx.u0.push_back(std::clamp((r.start_x.back() - dv.lo) / (dv.hi - dv.lo), 0.0, 1.0));
  }
  r.baseline = evaluate_design(spec, bv, bc);
  if (r.baseline_in_bounds) {
    // NLopt's x0 is the baseline: its first evaluation reuses this score.
    ctx.cache.emplace(r.baseline_x, r.baseline);
  }

  const AlgorithmInfo& ai = info(spec.algorithm);
  if (ai.stochastic) nlopt::srand(spec.seed);
  nlopt::opt core = make_core(spec, n);
  nlopt::opt outer = ai.native_constraints ? core : nlopt::opt(nlopt::AUGLAG, n);
  if (!ai.native_constraints) {
    outer.set_lower_bounds(std::vector<double>(n, 0.0));
    outer.set_upper_bounds(std::vector<double>(n, 1.0));
    outer.set_xtol_abs(spec.xtol);
    outer.set_local_optimizer(core);
  }
  outer.set_maxeval(spec.max_evals);
  outer.set_max_objective(objective_cb, &ctx);
  std::vector<ConstraintData> cdata(vessel_constraint_count());
  for (std::size_t k = 0; k < cdata.size(); ++k) {
    cdata[k] = ConstraintData{&ctx, k};
    outer.add_inequality_constraint(constraint_cb, &cdata[k], 0.0);
  }

  std::vector<double> u = ctx.u0;
  double fval = 0;
  try {
    const nlopt::result res = outer.optimize(u, fval);
    r.nlopt_result = static_cast<int>(res);
    r.stop_reason = stop_reason_of(res);
  } catch (const nlopt::forced_stop&) {
    r.nlopt_result = static_cast<int>(nlopt::FORCED_STOP);
    r.stop_reason = ctx.cap_hit ? "max evaluations reached" : "forced stop";
  } catch (const nlopt::roundoff_limited&) {
    r.nlopt_result = static_cast<int>(nlopt::ROUNDOFF_LIMITED);
    r.stop_reason = "roundoff limited";
  } catch (const std::exception& e) {
    // NLopt failures end the search but keep what was found.
    r.nlopt_result = static_cast<int>(nlopt::FAILURE);
    r.stop_reason = std::string("nlopt failure: ") + one_line(e.what());
  }
  if (ctx.callback_error) std::rethrow_exception(ctx.callback_error);
  if (r.stop_reason == "max evaluations reached" || r.nlopt_result == nlopt::MAXEVAL_REACHED)
    r.stop_reason = "max evaluations reached";

  if (r.found) {
    r.best_vessel = spec.base.vessel;
    r.best_coef = spec.base.coef;
    apply_design(spec, r.best_x, r.best_vessel, r.best_coef);
  }
  r.wall_time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return r;
}

// ---- history ---------------------------------------------------------------------------------

bool all_steady(const DesignScore& s) {
  if (s.status != EvalStatus::Ok) return false;
  for (std::size_t k = 0; k < s.results.size(); ++k)
    if (!s.results[k].summary.steady && !(k < s.ignored_failures.size() && !s.ignored_failures[k].empty()))
      return false;
  return true;
}

std::string history_header(const OptimiseSpec& spec) {
  std::string h = "evaluation,objective,best_objective,feasible,steady";
  for (const auto& v : spec.variables) h += "," + v.name;
  return h;
}

std::string history_row(const Evaluation& e) {
  // Appended piece by piece: `"," + format_value(x)` inserts at the front of a temporary, which
  // GCC 12 reports as a -Wrestrict false positive from char_traits.h.
  std::string s = std::to_string(e.index);
  s += ',';
  if (e.score.status != EvalStatus::Failed) s += format_value(e.score.objective);
  s += ',';
  s += format_value(e.best_objective);
  s += ',';
  s += e.score.status == EvalStatus::Infeasible ? "0" : "1";
  // steady: 1 when every sea state's forecast settled, 0 when one was averaged over its last
  // periods unsettled, empty when nothing was simulated to the end (infeasible, failed).
  s += ',';
  if (e.score.status == EvalStatus::Ok) s += all_steady(e.score) ? "1" : "0";
  for (const double x : e.x) {
    s += ',';
    s += format_value(x);
  }
  return s;
}

}  // namespace wavecat
