#pragma once
// Calibration of the model coefficients (vessel.hpp: Coefficients, registry kind Coefficient)
// against the paper's reference data (reference_data.hpp), with Ceres.
//
// * Every forecast used by the fit runs from rest for a FIXED simulated time (stop_when_steady =
//   false) and averages over a FIXED number N of whole encounter periods that END at the last
//   step: the window start is where the encounter phase psi = omega t - dir k x was 2 pi N below
//   its final value (linear interpolation between steps, fractional first interval). Unlike a
//   steady-state detector or "the last completed periods", this window moves continuously with
//   the coefficients, so the averages are smooth enough for finite differences.
// * Residuals are relative errors (model - ref) / ref, each divided by the dataset's relative
//   sigma and multiplied by sqrt(weight); weak Gaussian priors (x - prior) / (sigma_rel |prior|)
//   are extra residuals. Bounds by SetParameterLower/UpperBound.
// * Derivatives: one ceres::CostFunction over all residuals; its Jacobian by central differences
//   (second-order one-sided at a bound), every perturbed forecast an independent task run on N
//   threads into its own slot, so the results do not depend on the thread count.
// * Covariance by ceres::Covariance over the identifiable coefficients (see FitResult).
//
// The library never prints: progress goes through FitOptions::progress.
#include <functional>
#include <map>
#include <optional>
#include <tuple>
#include <string>
#include <vector>

#include <Eigen/Dense>

#include "calibration/envelope.hpp"
#include "calibration/reference_data.hpp"
#include "sim/model.hpp"
#include "vessel/vessel.hpp"
#include "waves/regular_wave.hpp"

namespace wavecat {

// ---------------------------------------------------------------------------------------------
// Fixed-window evaluation

/// Which part of the run the model's T_S and R_hull are averaged over before they are compared
/// with the CFD's Tables 9 and 10.
enum class ForceWindow {
  /// The V_C window: the last average_periods encounter periods (steady speed, where the model's
  /// mean thrust equals its mean resistance).
  Steady,
  /// The CFD's own window (paper, section 3.1): "7 wave periods, from the 5th wave period to the
  /// 12th", read as t = 5 tau .. 12 tau of the run from rest (tau = wave period). The boat is
  /// still accelerating there, so T_S - R_hull is the inertia force of the speed-up; see
  /// calibration/README.md ("T_S against R_hull").
  StartUp,
};

/// How one calibration forecast is run.
struct EvalOptions {
  double dt = 0.05;            ///< s
  double duration = 180.0;     ///< simulated time from rest, s (fixed)
  int average_periods = 12;    ///< whole encounter periods averaged, ending at `duration`
  double depth = 10.0;         ///< m
  WaveTheory theory = WaveTheory::Airy;
  Heading heading = Heading::Head;
  ForceWindow force_window = ForceWindow::Steady;
};

struct CellOutput {
  double wave_height = 0, wavelength = 0;
  bool ok = false;
  std::string error;           ///< why not ok (divergence, bad input)
  double velocity = 0;         ///< V_C, m/s
  double thrust = 0;           ///< T_S = T1 + T2 over EvalOptions::force_window, N
  double resistance = 0;       ///< R_hull over EvalOptions::force_window, N
  double thrust_steady = 0, resistance_steady = 0;     ///< over the V_C window, N
  /// Over wave periods 5-12 from rest (ForceWindow::StartUp): N, N, m/s.
  double thrust_startup = 0, resistance_startup = 0, velocity_startup = 0;
  double window_start = 0;     ///< s
  double encounter_period = 0; ///< mean over the window, s
  /// Mean speed over the N whole periods before the window (for the averaging-wander estimate).
  double velocity_previous_window = 0;
};

/// One forecast with the fixed window. Never throws for a diverging run (ok = false).
CellOutput evaluate_cell(const Vessel& v, const Coefficients& c, double wave_height,
                         double wavelength, const EvalOptions& opt);

/// Runs f(0..n-1) on `threads` workers (0: hardware concurrency) taking indices from an atomic
/// counter. f must write only its own slot. Exceptions are rethrown (the first by index).
void parallel_for(int n, int threads, const std::function<void(int)>& f);

// ---------------------------------------------------------------------------------------------
// Configuration (calibration/calibration.toml)

struct FitParameter {
  std::string name;                ///< registry name, "coef.<field>"
  double lower = 0, upper = 0;     ///< physical bounds (inside the registry range)
  std::optional<double> start;     ///< start value (default: the value in the start coefficients)
  /// Start of `validate --holdout tank`'s CFD-only refit: a value found WITHOUT the tank data,
  /// so the held-out prediction is an out-of-sample test (the `start` values are a fit that saw
  /// the tank, and a refit that finds no descent from them predicts in-sample). All parameters
  /// or none have one (load_calibration_config checks).
  std::optional<double> holdout_start;
  std::optional<double> prior;     ///< prior value
  double prior_sigma_rel = 0;      ///< prior standard deviation relative to |prior|
  std::string reason;              ///< why it is fitted / why these bounds (for the report)
};

struct DatasetSettings {
  double sigma_rel = 0.05;         ///< relative standard uncertainty of one point
  double weight = 1.0;             ///< multiplier on its squared residual (redundancy)
};

struct CalibrationConfig {
  std::string path;                ///< file it was read from
  std::string file_hash;           ///< FNV-1a of its bytes
  std::vector<FitParameter> parameters;
  /// [model]: coefficients held at these values during the fit (model-structure switches such as
  /// coef.foil_dynamic_stall), applied on top of the start coefficients; (name, value) in order.
  std::vector<std::pair<std::string, double>> fixed;
  std::map<std::string, DatasetSettings> datasets;  ///< keyed by dataset name
  EvalOptions eval;
  double fd_relative_step = 1e-3;  ///< central-difference step relative to max(|x|, scale)
  int max_iterations = 25;
  double function_tolerance = 1e-5;
  double parameter_tolerance = 1e-6;
  double gradient_tolerance = 1e-8;
  /// Data-only information eigenvalues below this fraction of the largest are "flat".
  double flat_direction_tolerance = 1e-8;
  /// Coefficients whose built-in default changed meaning (ParamInfo::omitted_note) that the
  /// declaration neither fixes in [model] nor fits: a declaration written before the change
  /// meant the old value and now fits the new default. The commands warn about each.
  std::vector<std::string> omitted_notes;
};

/// data_root() + "/calibration/calibration.toml".
std::string default_calibration_config_path();

/// Reads and checks the configuration. Throws std::runtime_error "FILE:LINE:COL: message".
CalibrationConfig load_calibration_config(const std::string& path);

// ---------------------------------------------------------------------------------------------
// The fit

/// The datasets a fit uses.
std::vector<std::string> fit_datasets(const std::string& fit, const std::vector<std::string>& exclude);

struct FitProgress {
  int iteration = 0;
  double cost = 0;
  double elapsed_s = 0;
  double gradient_max_norm = 0;
  double step_norm = 0;
  long forecasts = 0;
  bool step_accepted = true;
};

struct FitOptions {
  std::string fit = "all";                  ///< cfd | tank | all
  std::vector<std::string> exclude;         ///< dataset names left out
  /// (dataset, H, lambda) points left out (cross-validation).
  std::vector<std::tuple<std::string, double, double>> exclude_points;
  int threads = 0;                          ///< 0: hardware concurrency
  std::function<void(const FitProgress&)> progress;
  /// Derivative-free global search before Levenberg-Marquardt (0: none): NLopt's CRS2 with local
  /// mutation (GN_CRS2_LM) over the declared bounds, this many evaluations of the same cost
  /// (data residuals and priors), seeded, so the same inputs give the same point; LM starts from
  /// its best point. For the rough cost surface of this model, where LM stays in the basin of
  /// its start, and for starts that must carry no information from other data (the tank-blind
  /// holdout_start values: calibration/README.md, "Session 19").
  int global_search_evaluations = 0;
  unsigned global_search_seed = 1;
  /// Called after every search evaluation and once more at the end: evaluations, best cost,
  /// elapsed s (the CLI prints every 50th and counts each for its Ctrl-C notice).
  std::function<void(int, double, double)> search_progress;
};

struct ResidualRow {
  std::string dataset;
  double wave_height = 0, wavelength = 0;
  double reference = 0, model = 0;
  double relative_error = 0;   ///< (model - ref) / ref
  double residual = 0;         ///< as in the cost
  bool used = true;            ///< in the fit (false: predicted only)
};

struct FittedCoefficient {
  std::string name;            ///< "coef.<field>"
  double start = 0, value = 0;
  double lower = 0, upper = 0;
  std::optional<double> prior;
  double prior_sigma_rel = 0;
  bool identifiable = false;
  double sigma = 0;            ///< NaN when not identifiable
  bool at_bound = false;
  std::string note;            ///< why not identifiable, or "at lower bound", ...
};

struct FitResult {
  Coefficients coef;
  std::vector<FittedCoefficient> parameters;
  /// Correlation matrix of the identifiable coefficients, in the order of corr_names.
  std::vector<std::string> corr_names;
  Eigen::MatrixXd correlation;
  double initial_cost = 0, final_cost = 0, data_cost = 0;
  int iterations = 0;
  std::string termination, message;
  std::string data_hash;
  double wall_time_s = 0;
  double cpu_time_s = 0;     ///< process CPU time (all threads) during the fit: load-independent
  long forecasts = 0;
  /// FitOptions::global_search_evaluations run (0: none), the cost at the declared start and at
  /// the search's best point (where LM started; initial_cost is then that one).
  int search_evaluations = 0;
  double search_start_cost = 0, search_best_cost = 0;
  unsigned search_seed = 0;
  /// sigma scale: sqrt(max(1, 2 data_cost / (m - p))) -- the residual spread the model leaves.
  double sigma_scale = 1;
  int data_residuals = 0;
  std::vector<std::string> datasets;
  std::vector<ResidualRow> residuals;  ///< every point of every dataset (used or not)
  std::vector<CellOutput> cells;       ///< final forecasts, in cell order
  EvalOptions eval;
  std::string config_path, config_hash;
  FitOptions options;
};

/// Fits the configured coefficients starting from `start` (other coefficients stay as given).
/// Throws std::invalid_argument / std::runtime_error for bad configurations or data.
FitResult calibrate(const Vessel& v, const Coefficients& start, const ReferenceSet& ref,
                    const CalibrationConfig& cfg, const FitOptions& opt);

/// The unique (H, lambda) cells of the given datasets, in canonical order (H, then lambda).
std::vector<std::pair<double, double>> cells_of(const ReferenceSet& ref,
                                               const std::vector<std::string>& datasets);

/// Model value of a dataset at a cell output (V_C for the velocity sets, T_S, R_hull).
double model_value(const std::string& dataset, const CellOutput& c);

/// The sea states of the reference points used in the fit (ResidualRow::used), heading from the
/// run options: what forecasts are checked against (calibration/envelope.hpp).
CalibrationEnvelope fit_envelope(const FitResult& r);

/// The text of calibration/coefficients.toml ([coef], [sigma], [correlation], [identifiable],
/// [fit], [envelope], [data]) with %.17g numbers; write_coefficients_file writes it atomically
/// (temporary file + rename).
std::string coefficients_file_text(const FitResult& r);
void write_coefficients_file(const std::string& path, const FitResult& r);

/// The Markdown report with the residual of every case; write_fit_report writes it atomically.
std::string fit_report_text(const FitResult& r);
void write_fit_report(const std::string& path, const FitResult& r);

/// Formats with %.17g (round-trip).
std::string fmt17(double x);

}  // namespace wavecat
