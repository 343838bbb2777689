#pragma once
// Validation of a coefficient set against every bundled reference case: per-dataset tables
// (case, reference, model, error), summaries (mean absolute and max relative error), the paper's
// Table 6 quantities for the tank points (E = D - S, U_V^2 = U_D^2 + U_SN^2) next to the CFD's own,
// trend checks, optional tank hold-out and leave-one-out cross-validation, and pass/fail against
// calibration/thresholds.toml.
#include <cmath>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "calibration/calibration.hpp"
#include "calibration/reference_data.hpp"
#include "calibration/uncertainty.hpp"

namespace wavecat {

/// calibration/thresholds.toml: acceptance limits (relative errors as fractions).
struct Thresholds {
  std::string path;
  double cfd_velocity_mean_abs = 0.05;
  double tank_velocity_mean_abs = 0.05;
  double holdout_tank_mean_abs = 0.08;
  double cfd_thrust_mean_abs = 0.15;
  double cfd_resistance_mean_abs = 0.15;
  std::optional<double> cross_validation_mean_abs;  ///< checked only when given
  bool trends = true;                               ///< all trend checks must hold
};

std::string default_thresholds_path();  ///< data_root() + "/calibration/thresholds.toml"
/// Throws std::runtime_error "FILE:LINE:COL: message" (unknown keys, non-numbers, limits <= 0) or
/// "FILE: missing key ..." (every limit but cross_validation_mean_abs must be in the file).
Thresholds load_thresholds(const std::string& path);

struct ValidationRow {
  std::string dataset;
  double wave_height = 0, wavelength = 0;
  double reference = 0, model = 0, relative_error = 0;
};

struct DatasetSummary {
  std::string dataset;
  int n = 0;
  double mean_abs = 0, max_abs = 0;
  std::vector<ValidationRow> rows;
};

/// One tank point in the form of the paper's Table 6.
struct TankValidationRow {
  double wave_height = 0, wavelength = 0;
  double D = 0;          ///< tank V_C, m/s
  double U_D = 0;        ///< 2.5 % of D (the paper's test uncertainty), m/s
  // model
  double S = 0, E = 0;   ///< model V_C and D - S, m/s
  double U_dt = 0;       ///< |V(dt) - V(dt/2)|, m/s
  double U_avg = 0;      ///< half the change of V between the last two N-period windows, m/s
  double U_SN = 0;       ///< sqrt(U_dt^2 + U_avg^2): the model's numerical uncertainty, m/s
  double U_V = 0;        ///< sqrt(U_D^2 + U_SN^2), m/s
  double U_coef = std::nan("");  ///< propagated coefficient sigma (reported, not in U_V), m/s
  bool validated = false;        ///< |E| <= U_V
  // the paper's CFD
  double S_cfd = 0, E_cfd = 0, U_SN_cfd = 0, U_V_cfd = 0;
  bool validated_cfd = false;
};

struct TrendCheck {
  std::string name;    ///< e.g. "V_C rises with H at lambda = 8 m"
  bool pass = false;
  std::string detail;  ///< the model values
};

struct Check {
  std::string name;
  double value = 0, limit = 0;
  bool pass = false;
};

struct CrossValidationRow {
  double wave_height = 0, wavelength = 0;
  double reference = 0, predicted = 0, relative_error = 0;
  bool ok = true;
  std::string error;
  /// The refit without the cell moved some coefficient from the validated values. When it did
  /// not (Levenberg-Marquardt found no descent step on the rough cost surface, the usual case
  /// with the shipped fit), the "prediction" is the in-sample value.
  bool refit_moved = false;
};

/// One CFD cell as `forecast` reports it (warm start, steady-state detection) next to the fixed
/// window of the fit and validation. They differ where the boat sits on a long plateau that the
/// steady detector accepts but that ends later (a metastable state).
struct ForecastConsistencyRow {
  double wave_height = 0, wavelength = 0;
  double window = 0;    ///< V_C over the fixed window (what validate compares), m/s
  double forecast = 0;  ///< V_C that `forecast` reports, m/s (NaN when it failed)
  bool steady = false;  ///< forecast reached its steady criterion
  double time_to_steady = 0;  ///< s
  double relative_difference = 0;  ///< (forecast - window) / window
  bool metastable = false;    ///< |difference| > kMetastableTolerance
  /// V_C of a kLongRunDuration run from rest (mean of its last average_periods encounter
  /// periods), m/s; NaN when it failed. Where it differs from the forecast by more than
  /// kMetastableTolerance (long_run_differs), forecast and window both stop on a plateau that
  /// the boat leaves later: the steady detector cannot tell a slow saddle-node "ghost" from a
  /// steady state, only a longer run can.
  double long_run = std::nan("");
  double long_run_difference = std::nan("");  ///< (forecast - long_run) / long_run, like relative_difference
  bool long_run_differs = false;
  std::string error;
};
/// One CFD cell's T_S and R_hull (Tables 9, 10) against the model's means over the CFD's own
/// window, wave periods 5-12 of the run from rest (calibration.hpp ForceWindow::StartUp), where
/// the boat is still speeding up. Informational: the fit's window is set by [run] force_window.
struct StartupWindowRow {
  double wave_height = 0, wavelength = 0;
  double thrust_reference = 0, resistance_reference = 0;  ///< N; NaN where the paper has none
  double thrust_model = 0, resistance_model = 0;          ///< N
  double velocity_model = 0;                              ///< mean over the window, m/s
  double thrust_error = 0, resistance_error = 0;          ///< relative; NaN without reference
};

/// 2.5 %: above the slow wander of a steady cell (~2 %), below the gap between branches.
constexpr double kMetastableTolerance = 0.025;
/// Simulated time of the long run that checks a forecast's steady state, s: four times the fit's
/// 300 s window. Session 20: the shipped set at 0.20 m / 6 m holds 0.53-0.545 m/s from ~120 s to
/// ~400 s, which the forecast (steady after 159 s) and the 300 s window both report, then moves to
/// 0.600 m/s by ~480 s and stays there to 1200 s; in the other 15 cells a 700 s run is within
/// 0.41 % of the forecast. A plateau that lasts longer than this run is not caught. One run of
/// 1200 s at 0.025 s is ~190,000 right-hand sides (~0.15 s).
constexpr double kLongRunDuration = 1200.0;
/// V_C of the fit's fixed-window run (evaluate_cell: from rest, mean over the last
/// e.average_periods encounter periods ending at the last step) with the duration set to
/// kLongRunDuration, m/s. Throws std::runtime_error with the cell's error when the run fails.
double long_run_velocity(const Vessel& v, const Coefficients& c, double wave_height, double wavelength,
                         EvalOptions e);
/// 1 %: the forecast's time-step budget (tests/test_dynamics.cpp, all 16 paper cells).
constexpr double kStepSensitiveTolerance = 0.01;

/// Whether a fitted coefficient set describes states the forecast reports, at one cell: the
/// fixed-window V_C the fit saw, the forecast's (warm start, steady detection) and the forecast's
/// at half the step. On this model's rough cost surface a fit can reach a lower cost by fitting a
/// plateau the boat later leaves (metastable) or a branch the step picks (step-sensitive); such a
/// fit describes the window or the step, not the boat (calibration/README.md, Session 14).
struct FitConsistencyRow {
  double wave_height = 0, wavelength = 0;
  double window = 0;          ///< fixed-window V_C (the fit's), m/s
  double forecast = 0;        ///< forecast at the run's dt, m/s (NaN if it failed)
  double forecast_half = 0;   ///< forecast at dt/2, m/s (NaN if it failed)
  bool metastable = false;    ///< |forecast - window| > kMetastableTolerance window
  bool step_sensitive = false;  ///< |forecast_half - forecast| > kStepSensitiveTolerance forecast_half
  /// long_run_velocity at the run's dt, m/s (NaN if it failed), and whether it differs from the
  /// forecast by more than kMetastableTolerance: fit and forecast then agree on a plateau that the
  /// boat leaves later (ForecastConsistencyRow::long_run).
  double long_run = std::nan("");
  bool long_run_differs = false;
};
/// The rows for the given cells (H, lambda) with coefficients c; 2 forecasts and one long run per cell on
/// `threads` threads, in cell order (deterministic). `window` holds the fit's V_C per cell.
std::vector<FitConsistencyRow> fit_consistency(const Vessel& v, const Coefficients& c,
                                               const std::vector<std::pair<double, double>>& cells,
                                               const std::vector<double>& window,
                                               const EvalOptions& eval, int threads);
/// How many of the rows are flagged metastable and step-sensitive (the summary line of both the
/// report section and calibrate's warning).
struct FitConsistencyCounts {
  int metastable = 0, step_sensitive = 0, long_run_differs = 0;
};
FitConsistencyCounts count_flags(const std::vector<FitConsistencyRow>& rows);
/// The Markdown section calibrate appends to REPORT.md for these rows.
std::string fit_consistency_markdown(const std::vector<FitConsistencyRow>& rows, double dt);

/// The least the T_S and R_hull mean absolute errors can add up to for ANY model whose mean foil
/// thrust equals its mean hull resistance in every cell (steady self-propulsion, the window the
/// fit and `validate` use by default). Per cell, with the model's T = R = X >= 0 and the CFD's
/// T > R: |X - T| / T + |X - R| / R >= 1 - R / T, with equality at X = R (the sum is linear in X
/// between R and T and larger outside). So mean e_T + mean e_R >= mean (1 - R / T) over the
/// cells that have both values. On Tables 9 and 10 that is 42.1 % (calibration/README.md, "T_S
/// against R_hull"): the 15 % + 15 % targets cannot both hold in the steady window, by any
/// change of the model that keeps the balance closed; only a window where the boat accelerates
/// can meet them.
struct ClosedBalanceFloor {
  double sum_of_mean_errors = std::nan("");  ///< mean (1 - R/T), relative
  int cells = 0;                             ///< cells with both T_S and R_hull
};
ClosedBalanceFloor closed_balance_force_floor(const ReferenceSet& ref);

struct ValidationOptions {
  EvalOptions eval;
  int threads = 0;
  Thresholds thresholds;
  std::optional<CoefficientCovariance> covariance;  ///< for U_coef
  bool holdout_tank = false;
  bool cross_validate = false;
  bool forecast_consistency = true;  ///< run `forecast` at every CFD cell beside the window
  /// For hold-out and cross-validation refits.
  std::optional<CalibrationConfig> config;
  Coefficients fit_start;                           ///< start of the hold-out refit
  std::function<void(const std::string&)> progress; ///< one line per step (refits)
  std::function<void(const FitProgress&)> fit_progress;
  /// Called after each model run of the report itself (fixed-window cells, the tank points at
  /// dt/2, the coefficient-sigma runs, the forecast-consistency runs), from any worker thread; refits report through
  /// fit_progress instead. The CLI counts them for its interrupt notice.
  std::function<void()> run_done;
};

struct ValidationReport {
  std::vector<DatasetSummary> datasets;  ///< cfd_velocity, cfd_thrust, cfd_resistance, tank_velocity
  std::vector<TankValidationRow> tank;
  double U_SN_cfd_relative = 0;          ///< CFD numerical uncertainty / S used for all tank points
  std::vector<TrendCheck> trends;
  /// Trend checks left out because a cell they need is not in the reference data (a trimmed
  /// --data directory): a trend cannot be judged on cells that were not run.
  int trends_skipped = 0;
  std::optional<DatasetSummary> holdout;               ///< tank predicted from a CFD-only fit
  std::optional<FitResult> holdout_fit;
  /// The hold-out refit started from the declaration's holdout_start values (found without the
  /// tank data: an out-of-sample test), not from its starts.
  bool holdout_tank_blind_start = false;
  std::vector<CrossValidationRow> cross_validation;
  std::optional<double> cross_validation_mean_abs, cross_validation_max_abs;
  std::vector<ForecastConsistencyRow> forecast_consistency;  ///< CFD V_C cells
  std::vector<StartupWindowRow> startup_window;              ///< CFD T_S / R_hull cells
  double startup_thrust_mean_abs = 0, startup_resistance_mean_abs = 0;  ///< relative
  /// closed_balance_force_floor(ref): what the T_S and R_hull mean errors can reach together in
  /// the steady window; NaN when the reference data hold no cell with both.
  ClosedBalanceFloor closed_balance_floor;
  std::vector<Check> checks;
  bool pass = false;
  std::vector<std::string> failed;  ///< names of failed checks
  EvalOptions eval;
};

/// Runs every case and the requested extras. Throws when a nominal run diverges.
ValidationReport validate(const Vessel& v, const Coefficients& c, const ReferenceSet& ref,
                          const ValidationOptions& opt);

/// Plain-text tables and summary.
std::string format_validation(const ValidationReport& r);

/// Whether a fit moved any coefficient from its start: a hold-out (or leave-one-out) refit that
/// found no descent step predicts with its starts, which is an out-of-sample test only when the
/// starts did not see the held-out data.
bool fit_moved(const FitResult& fit);

}  // namespace wavecat
