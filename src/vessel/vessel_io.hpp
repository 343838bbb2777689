#pragma once
// Reading vessel and coefficient files (TOML, comments allowed). Each table [section] holds
// keys named after the dotted parameter names of parameters.hpp: `[foil1] x = 0.5` sets foil1.x.
// Values are in the units `wavecat params` lists (degrees for angles). Keys not given keep their
// built-in defaults; unknown keys, wrong types and out-of-range values are errors.
#include <string>
#include <vector>

#include "vessel/vessel.hpp"

namespace wavecat {

/// Directory holding data/ and calibration/: $WAVECAT_DATA_DIR if set, else the source checkout
/// this binary was built from.
std::string data_root();
std::string default_vessel_path();        ///< data/vessels/wave-controller.toml
std::string default_coefficients_path();  ///< calibration/coefficients.toml

/// Loads parameters of the given kind from a TOML file into v / c. Throws std::runtime_error with
/// a one-line "FILE:LINE:COL: message" on missing files, syntax errors, unknown names, wrong types
/// or out-of-range values. `coefficients_file` selects which parameters the file may hold. A file
/// that sets none of them (empty, or cut off before its first table) is an error: it would
/// otherwise run the built-in defaults unnoticed (an empty coefficients file gave 1.83 m/s against
/// the calibrated 0.83 m/s). `unset` (optional) receives the names of that kind the file leaves
/// at their previous values, so a caller can warn about a partial (e.g. truncated) file.
void load_parameter_file(const std::string& path, bool coefficients_file, Vessel& v, Coefficients& c,
                         std::vector<std::string>* unset = nullptr);

/// "warning: FILE does not set N coefficients (a, b, c, ...): built-in defaults used" for a partial
/// file (empty string when `unset` is empty); printed by the commands on stderr.
std::string partial_file_warning(const std::string& path, bool coefficients_file,
                                 const std::vector<std::string>& unset);

/// Writes all vessel parameters (display units) as a vessel file that load_parameter_file reads
/// back to the same values. Writes to a temporary file and renames, so no half-written output.
void write_vessel_file(const std::string& path, const Vessel& v, const std::string& header_comment);

}  // namespace wavecat
