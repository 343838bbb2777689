#pragma once
// Design-space sweeps: the Cartesian product of value lists for any registered parameter
// (parameters.hpp) and of sea states, each case one independent, deterministic forecast().
//
// Case order (the `case` column, 0-based): the varied parameters are the outer loops in the order
// given (the first one slowest), then the sea state. Without a sea-state file the sea state is
// itself the product heading x wave height x wavelength (heading slowest, wavelength fastest);
// with one, the sea states are taken in file order.
//
// Running: N std::thread workers take cases from an atomic counter (work stealing); finished
// outcomes are buffered and handed to the row callback strictly in case order, on the calling
// thread, as soon as the contiguous prefix grows. Each case builds its own model, so every result
// is bit-identical for any thread count; only wall_time_ms (time measured) differs run to run.
#include <atomic>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <string>
#include <string_view>
#include <optional>
#include <vector>

#include "calibration/envelope.hpp"
#include "calibration/uncertainty.hpp"
#include "sim/forecast.hpp"
#include "waves/regular_wave.hpp"

namespace wavecat {

/// Most cases one sweep may expand to (also the most values of one range).
constexpr std::size_t kMaxSweepCases = 1000000;

/// One varied parameter: a name from parameter_table() and its values in the display unit.
struct SweepParameter {
  std::string name;
  std::vector<double> values;
};

/// One sea state of a --sea-states file (or of the heading x height x wavelength product).
struct SeaState {
  double wave_height = 0;   ///< m
  double wavelength = 8;    ///< m
  Heading heading = Heading::Head;
  double weight = 1;        ///< as given (not normalised)
  int line = 0;             ///< its line in the --sea-states file (0: not read from a file)
};

struct SweepSpec {
  /// Vessel, coefficients, depth, theory, dt, duration, ...; wave height, wavelength, heading and
  /// the varied parameters are overwritten per case.
  CaseSpec base;
  std::vector<SweepParameter> parameters;  ///< outer loops, in order
  // Regular-wave product, used when sea_states is empty.
  std::vector<Heading> headings{Heading::Head};
  std::vector<double> wave_heights;
  std::vector<double> wavelengths;
  /// When non-empty: the sea states (with weights) replace the product above, and the CSV gets a
  /// `weight` column.
  std::vector<SeaState> sea_states;
  /// Sea states the coefficients were fitted to (the coefficients file's [envelope]); when set,
  /// the CSV's `in_calibration_range` column is 1 or 0 per case, otherwise empty.
  std::optional<CalibrationEnvelope> envelope;
  /// The coefficient covariance for the +-1 sigma band of V_C (`sweep --band`): when set, every
  /// ok row gets velocity_std_mps (2 n + 1 extra fixed-window forecasts per case, ~19 for the
  /// shipped fit); otherwise that column is empty.
  std::optional<CoefficientCovariance> band;
};

struct SweepCase {
  std::size_t index = 0;              ///< position in case order = the `case` column
  std::size_t design = 0;             ///< index of the parameter combination
  std::vector<double> parameter_values;  ///< display units, one per SweepSpec::parameters
  SeaState sea;
};

enum class CaseStatus { Ok, Diverged, Invalid };
const char* status_name(CaseStatus s);  ///< "ok", "diverged", "invalid"

struct CaseOutcome {
  CaseStatus status = CaseStatus::Ok;
  std::string message;   ///< one line: the reason when not ok; when ok, empty or force_balance_note's warning
  ForecastResult result; ///< meaningful only when ok
  double velocity_std = std::nan("");  ///< +-1 sigma of V_C, m/s (SweepSpec::band; NaN: none)
};

// ---- value lists -----------------------------------------------------------------------------

/// Parses "V" | "V1,V2,..." | "START:STOP:STEP" into values. A range includes STOP when it lies
/// on the step grid within 1e-9 relative (and then ends exactly at STOP); values are START + i*STEP
/// rounded to 15 significant digits when that is closer than 1e-6 STEP (so 0:1:0.1 gives 0.3, not
/// 0.30000000000000004). Throws std::invalid_argument with a one-line message starting with
/// `option` for malformed numbers, STEP <= 0, START > STOP or more than kMaxSweepCases values.
/// `allowed` (optional) is appended to a malformed number's message: "(allowed: [0.5, 1000] m)".
std::vector<double> parse_value_list(std::string_view text, const std::string& option,
                                     const std::string& allowed = "");

/// Parses the value of one `--vary NAME=VALUES` and checks every value against the parameter's
/// allowed range (and integrality). Throws std::invalid_argument naming `--vary NAME` and the
/// range.
SweepParameter parse_vary(std::string_view text);

/// Reads a sea-state CSV: header `wave_height_m,wavelength_m,heading,weight`, '#' comment lines
/// and blank lines skipped, heading head|following, weight finite >= 0 with a positive sum.
/// Throws std::runtime_error "FILE:LINE: message".
std::vector<SeaState> read_sea_states(const std::string& path);

/// Checks wave heights (finite >= 0) and wavelengths ([0.5, 1000] m) the way `forecast` does, so
/// that only per-case problems (breaking limit, vessel consistency) become `invalid` rows.
/// Throws std::invalid_argument naming the option.
void validate_sweep_spec(const SweepSpec& spec);

// ---- cases -----------------------------------------------------------------------------------

/// Number of sea states per design and of cases (saturating at kMaxSweepCases + 1).
std::size_t sea_state_count(const SweepSpec& spec);
std::size_t design_count(const SweepSpec& spec);
std::size_t case_count(const SweepSpec& spec);

/// All cases in case order. Throws std::invalid_argument when there are more than kMaxSweepCases
/// or none.
std::vector<SweepCase> expand_cases(const SweepSpec& spec);

/// The forecast input of one case: base with the parameters set and the sea state applied.
/// Throws std::invalid_argument for out-of-range values or an inconsistent vessel.
CaseSpec case_spec(const SweepSpec& spec, const SweepCase& c);
/// `base` with the sea state's height, wavelength and heading (the wave of case_spec).
WaveSpec sea_state_wave(const WaveSpec& base, const SeaState& s);
/// An error message of the wave model (which names its field "wave.height = ...") in the
/// words of the input it came from: "--sea-states line N: wave_height_m = ..." for a sea state
/// read from a file, else "--wave-height = ...". Other messages are returned unchanged.
std::string name_wave_input(const std::string& message, const SeaState& s);

/// Runs one case; never throws for model failures: invalid input -> Invalid, SimulationDiverged
/// or non-finite results -> Diverged.
CaseOutcome run_case(const SweepSpec& spec, const SweepCase& c);

struct SweepRunOptions {
  int threads = 1;
  /// Called on the calling thread, in case order, once per case of `cases`. May throw: the sweep
  /// then stops (workers finish their current case) and the exception propagates.
  std::function<void(const SweepCase&, const CaseOutcome&)> on_row;
  /// Called on the calling thread after rows are delivered and about every 200 ms: (delivered
  /// rows, cases.size()).
  std::function<void(std::size_t, std::size_t)> on_progress;
};

/// Runs `cases` (any subset of expand_cases, in increasing index order) on opt.threads workers.
void run_sweep(const SweepSpec& spec, const std::vector<SweepCase>& cases,
               const SweepRunOptions& opt);

// ---- CSV -------------------------------------------------------------------------------------

/// The shortest exact form (io/format.hpp format_shortest); NaN as an empty field, infinities
/// as inf / -inf. Also the optimiser's history format.
std::string format_value(double x);
/// Quotes a field: "...", inner quotes doubled, line breaks replaced by spaces.
std::string csv_quote(std::string_view s);
/// Splits one CSV line (no line break) into fields, honouring quotes. Throws
/// std::invalid_argument on an unterminated quote.
std::vector<std::string> split_csv_line(std::string_view line);

/// Column names in order: case, wave_height_m, wavelength_m, heading, [weight,] each varied
/// parameter, every key of result_fields(), status, message.
std::vector<std::string> csv_columns(const SweepSpec& spec);
std::string csv_header(const SweepSpec& spec);  ///< csv_columns joined by ',' (no line break)
/// The input columns of a case: case .. last varied parameter (used to check resumed rows).
std::vector<std::string> csv_case_fields(const SweepSpec& spec, const SweepCase& c);
/// One row (no line break). Result fields are empty when the case is not ok.
std::string csv_row(const SweepSpec& spec, const SweepCase& c, const CaseOutcome& o);

/// 64-bit FNV-1a hash, as 16 hex digits, of everything that determines the rows: the CSV header,
/// every registry parameter of the base vessel and coefficients, the run, build and wave settings
/// and every case's inputs. Written into the comment line; --resume refuses a file whose
/// fingerprint differs (e.g. another --duration, --set or an edited vessel file).
std::string sweep_fingerprint(const SweepSpec& spec, const std::vector<SweepCase>& cases);

/// What --resume keeps of an existing output file.
struct ExistingOutput {
  bool exists = false;       ///< the file exists
  bool has_header = false;   ///< a complete comment line and header line were found
  std::string comment_line;  ///< the first line, without line break
  std::string header_line;   ///< the second line, without line break
  std::uintmax_t keep_bytes = 0;  ///< length of the complete lines to keep (torn tail dropped)
  std::vector<std::vector<std::string>> rows;  ///< fields of each complete data row
};

/// Reads an existing output file. A last line without a line break is dropped (torn write).
/// Throws std::runtime_error "FILE:LINE: message" for unreadable files or malformed rows.
ExistingOutput read_existing_output(const std::string& path);

/// Checks the kept rows against the cases and returns, per case index, whether it is done.
/// Throws std::runtime_error when a row's case number or input columns do not match this sweep
/// (the value lists changed) or a case appears twice.
std::vector<bool> completed_cases(const SweepSpec& spec, const std::vector<SweepCase>& cases,
                                  const ExistingOutput& existing, const std::string& path);

}  // namespace wavecat
