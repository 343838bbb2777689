#pragma once
// The calibration envelope: the sea states of the reference points a coefficient set was fitted
// to. Inside it a forecast interpolates between fitted cells; outside it the empirical
// coefficients are extrapolated (the empirical added resistance grows as (L/lambda)^m with no
// physical cap toward short waves, the foil and hull factors were only ever seen at
// lambda/L = 1.5-3 in head seas). `calibrate` writes it as the [envelope] table of the
// coefficients file, and forecast / sweep say next to each number whether it is inside.
//
// Only the sea state is checked. A changed vessel (a sweep over foil positions, an optimised
// layout) is also an extrapolation of the fit, but that is what design exploration is for; the
// README says so rather than flagging every design.
#include <optional>
#include <string>
#include <vector>

#include "waves/regular_wave.hpp"

namespace wavecat {

struct CalibrationEnvelope {
  double wave_height_min = 0, wave_height_max = 0;  ///< m, of the fitted points
  double wavelength_min = 0, wavelength_max = 0;    ///< m, of the fitted points
  std::vector<Heading> headings;                    ///< headings of the fitted points
};

/// The [envelope] table of a coefficients file, or nullopt when the file has none (a file
/// written before the table existed, or a hand-made coefficient file). Throws
/// std::runtime_error "FILE:LINE:COL: [envelope] KEY ..." for a malformed table (missing key,
/// not a [min, max] pair of positive numbers with min <= max, unknown heading or key).
std::optional<CalibrationEnvelope> load_calibration_envelope(const std::string& path);

/// The TOML text of the [envelope] table (with its header line), as calibrate writes it.
std::string envelope_toml(const CalibrationEnvelope& e);

/// Empty when (H, lambda, heading) lies inside the envelope (bounds widened by 1e-9 relative, so
/// 0.15 from a sweep range 0.05:0.5:0.05 counts as 0.15); otherwise one line naming every
/// quantity outside, e.g. "lambda = 4 m is below the fitted 6-12 m".
std::string outside_envelope(const CalibrationEnvelope& e, double wave_height, double wavelength,
                             Heading heading);

/// "H 0.15-0.3 m, lambda 6-12 m, head seas".
std::string describe_envelope(const CalibrationEnvelope& e);

/// `calibration_range_note` of forecast --json and of a sweep row: "fitted on " +
/// describe_envelope inside the envelope, else outside_envelope's reason.
std::string calibration_range_note(const CalibrationEnvelope& e, double wave_height, double wavelength,
                                   Heading heading);

}  // namespace wavecat
