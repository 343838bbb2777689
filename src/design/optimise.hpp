#pragma once
// Design optimisation: maximise the self-propelled speed over chosen registry parameters
// (parameters.hpp) with NLopt, subject to the vessel's geometric feasibility (constraints.hpp).
//
// Variables: each `--vary NAME=LO:HI` is a registry parameter (display unit) with bounds inside
// its allowed range; NLopt works on u in [0, 1]^n, x = LO + u (HI - LO), so variables of very
// different size (a stiffness in N m/rad next to a position in m) get comparable steps and one
// xtol. The start is the baseline design (the loaded vessel), clipped into the bounds.
//
// Objective (maximised, m/s):
//   mean-speed      V_C of forecast() at one regular wave;
//   weighted-speed  sum_j w_j V_C,j / sum_j w_j over sea states (the --sea-states file of `sweep`),
//                   the sea states of one design run in parallel, summed in file order, so the
//                   value is bit-identical for any thread count and equal to the weighted mean
//                   `wavecat sweep --sea-states` prints for the same design.
//
// Constraints: every constraint of vessel_constraints() is an NLopt inequality constraint
// g(v) + margin <= 0 (margin kConstraintMargin on the strict ones, so that a point NLopt accepts
// passes check_vessel_consistency). Algorithms without constraint support run inside
// nlopt::AUGLAG. Nothing is clipped silently: a design outside the constraints is not simulated
// (the model refuses it) and scores the penalty kInfeasibleBase - total violation (m), below any
// self-propelling design and continuous in the violation, so an optimiser that steps outside
// is led back. A design whose simulation diverges or fails scores between kFailedObjective and
// kFailedObjective + kFailedSurvivalCredit (far below any sailing or infeasible design), higher the
// longer its runs survived before diverging (the mean over its sea states of t_diverge / duration,
// 1 for a sea state that ran), so a search that starts among diverging designs is still led
// toward stable ones; the evaluation carries a note and the optimisation always goes on. The reported optimum is the best
// feasible, successfully simulated evaluation (not NLopt's last point).
//
// Algorithms (all derivative-free: V_C comes out of a time-domain run with a discrete
// steady-state window, so it has no useful gradient and a ~0.1-0.3 % jitter between designs):
//   cobyla (default)  LN_COBYLA, local. The default because it is NLopt's local derivative-free
//                     algorithm that supports nonlinear inequality constraints itself, so the
//                     geometry constraints go in as they are, and its linear models tolerate the
//                     jitter; a foil layout is normally refined from a sensible start.
//   bobyqa, sbplx     LN_BOBYQA / LN_SBPLX, local, bounds only: inside nlopt::AUGLAG.
//   direct-l, direct  GN_ORIG_DIRECT_L / GN_ORIG_DIRECT, global, deterministic, native
//                     inequality constraints (the ORIG_ versions; NLopt's own DIRECT has none).
//   isres             GN_ISRES, global, stochastic, native inequality constraints.
//   crs2              GN_CRS2_LM, global, stochastic, bounds only: inside AUGLAG.
//   mlsl              G_MLSL_LDS with a BOBYQA local polisher (COBYLA for one variable), global,
//                     bounds only: inside AUGLAG.
// NLopt's derivative-free algorithms with native inequality constraints are COBYLA, ISRES and
// ORIG_DIRECT(_L); the others get AUGLAG with the algorithm as its subsidiary. The stochastic
// ones are seeded with nlopt::srand(seed), so a run repeats exactly.
#include <functional>
#include <string>
#include <string_view>
#include <vector>

#include "design/constraints.hpp"
#include "design/sweep.hpp"
#include "sim/forecast.hpp"

namespace wavecat {

/// Penalty objectives, m/s (see above).
constexpr double kInfeasibleBase = -1.0;    ///< infeasible design: kInfeasibleBase - violation[m]
constexpr double kFailedObjective = -100.0; ///< simulation failed at once / did not start
constexpr double kFailedSurvivalCredit = 50.0; ///< added times the survived fraction of the run
/// Margin given to NLopt on the strict constraints, m (0.001 mm).
constexpr double kConstraintMargin = 1e-6;

/// One design variable: a registry parameter and its bounds in the display unit.
struct DesignVariable {
  std::string name;
  double lo = 0, hi = 0;
};

/// Parses one `--vary NAME=LO:HI`. Throws std::invalid_argument with one line starting with
/// "--vary NAME" for malformed text, unknown names, LO >= HI, bounds outside the parameter's
/// allowed range or integer parameters (not supported by the continuous optimisers).
DesignVariable parse_design_variable(std::string_view text);

enum class ObjectiveKind { MeanSpeed, WeightedSpeed };
const char* objective_name(ObjectiveKind k);  ///< "mean-speed", "weighted-speed"
/// The quantity, as named in the history's `objective=` and by the plot: "velocity_mean_mps"
/// (the forecast --json key) or "weighted_mean_speed_mps" (the sweep summary column).
const char* objective_quantity(ObjectiveKind k);

enum class Algorithm { Cobyla, Bobyqa, Sbplx, DirectL, Direct, Isres, Crs2, Mlsl };
/// Accepted names, in --help order: cobyla, bobyqa, sbplx, direct-l, direct, isres, crs2, mlsl.
const std::vector<std::string>& algorithm_names();
/// Throws std::invalid_argument "--algorithm NAME: ..." listing the names.
Algorithm parse_algorithm(std::string_view name);
const char* algorithm_name(Algorithm a);
/// How the algorithm runs in NLopt, e.g. "NLopt LN_COBYLA (inequality constraints natively)".
std::string algorithm_description(Algorithm a);
bool algorithm_is_stochastic(Algorithm a);  ///< uses nlopt::srand (isres, crs2, mlsl)
bool algorithm_is_global(Algorithm a);

struct OptimiseSpec {
  /// Vessel, coefficients and run settings of the baseline; for mean-speed also the wave.
  CaseSpec base;
  std::vector<DesignVariable> variables;
  ObjectiveKind objective = ObjectiveKind::MeanSpeed;
  std::vector<SeaState> sea_states;  ///< weighted-speed only
  Algorithm algorithm = Algorithm::Cobyla;
  int max_evals = 60;        ///< objective evaluations NLopt may make (history rows)
  double xtol = 1e-3;        ///< absolute tolerance on the scaled variables u in [0, 1]
  unsigned long seed = 1;    ///< nlopt::srand for the stochastic algorithms
  int threads = 1;           ///< sea states of one design in parallel (weighted-speed)
};

enum class EvalStatus { Ok, Infeasible, Failed };
const char* eval_status_name(EvalStatus s);  ///< "ok", "infeasible", "failed"

/// The score of one design.
struct DesignScore {
  EvalStatus status = EvalStatus::Ok;
  double objective = 0;   ///< the value the optimiser sees (penalised unless ok)
  double speed = 0;       ///< the objective when ok, NaN otherwise
  double violation = 0;   ///< total constraint violation, m
  std::string note;       ///< why it is infeasible / failed; empty when ok
  std::vector<ConstraintValue> constraints;
  std::vector<ForecastResult> results;  ///< one per sea state (mean-speed: one); ok only
  /// Why a sea state of weight 0 failed ("" where it did not): such a failure leaves the design
  /// ok (the state has no part in the objective), its results entry empty.
  std::vector<std::string> ignored_failures;
};

/// Sets the variables (display units) on the base vessel / coefficients. Throws
/// std::invalid_argument for values outside a parameter's range.
void apply_design(const OptimiseSpec& spec, const std::vector<double>& x, Vessel& v, Coefficients& c);

/// True when the score is ok and every sea state's forecast reached a steady state (a run that
/// did not is averaged over its last periods, a speed still changing); failed sea states of
/// weight 0 (DesignScore::ignored_failures) do not count.
bool all_steady(const DesignScore& s);

/// Scores one vessel (never throws for model failures; see the header comment).
DesignScore evaluate_design(const OptimiseSpec& spec, const Vessel& v, const Coefficients& c);

/// One row of the convergence history.
struct Evaluation {
  int index = 0;                 ///< 1-based, in evaluation order
  std::vector<double> x;         ///< display units, one per variable
  DesignScore score;
  double best_objective = 0;     ///< best ok objective so far; NaN when none yet
  bool cached = false;           ///< the same x was evaluated before (no new forecast)
};

struct OptimiseResult {
  std::vector<double> baseline_x;  ///< the loaded design's values of the variables
  DesignScore baseline;            ///< score of the loaded design itself (unclipped)
  bool baseline_in_bounds = true;
  std::vector<double> start_x;     ///< baseline clipped into the bounds (NLopt's x0)

  bool found = false;              ///< some evaluation was ok (feasible and simulated)
  int best_index = 0;              ///< its evaluation index (1-based)
  std::vector<double> best_x;
  DesignScore best;
  Vessel best_vessel;
  Coefficients best_coef;

  int evaluations = 0;
  int ok_evaluations = 0, infeasible_evaluations = 0, failed_evaluations = 0;
  std::string stop_reason;         ///< e.g. "xtol reached", "max evaluations reached"
  int nlopt_result = 0;            ///< nlopt::result code (negative: failure code)
  std::vector<Evaluation> history;
  double wall_time_s = 0;
};

/// Throws std::invalid_argument with one line naming the option (--vary, --max-evals, --xtol,
/// --threads, --sea-states) when the spec cannot be run.
void validate_optimise_spec(const OptimiseSpec& spec);

/// The regular waves a design is scored in: base.wave for mean-speed, else one per sea state
/// (base.wave with its height, wavelength and heading), in file order.
std::vector<WaveSpec> objective_waves(const OptimiseSpec& spec);

/// Validates the spec (validate_optimise_spec), scores the baseline,
/// then runs NLopt. `on_evaluation` is called after every evaluation, in order (may be empty;
/// exceptions thrown from it stop the optimisation and propagate).
OptimiseResult optimise(const OptimiseSpec& spec,
                        const std::function<void(const Evaluation&)>& on_evaluation = {});

/// Header of the history CSV: "evaluation,objective,best_objective,feasible,<names>".
std::string history_header(const OptimiseSpec& spec);
/// One history row (no line break), values round-trip exact (shortest of %.15g-%.17g): objective = the value the optimiser saw
/// (penalised when infeasible), empty for failed evaluations; best_objective empty while there
/// is no ok evaluation; feasible 1/0 = the geometric constraints hold.
std::string history_row(const Evaluation& e);

}  // namespace wavecat
