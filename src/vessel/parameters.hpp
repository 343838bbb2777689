#pragma once
// The parameter registry: every named, dotted, stable parameter of the vessel and of the model
// coefficients, with unit, allowed range and meaning. The vessel file, `--set NAME=VALUE`,
// `wavecat params`, sweeps and the optimiser all go through this one table.
#include <functional>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "vessel/vessel.hpp"

namespace wavecat {

/// Where a parameter lives: the vessel file or the coefficients file.
enum class ParamKind { Vessel, Coefficient };

struct ParamInfo {
  std::string name;         ///< dotted name, e.g. "foil1.x"
  std::string unit;         ///< unit as people read it (deg for angles)
  std::string description;  ///< one line
  double min = 0, max = 0;  ///< allowed range in the display unit (inclusive)
  double to_si = 1.0;       ///< display value * to_si = SI value stored in the struct
  ParamKind kind = ParamKind::Vessel;
  bool integer = false;
  std::function<double&(Vessel&, Coefficients&)> ref;  ///< the SI field
  /// A model switch added after coefficients files and sweeps were first written (session 8)
  /// whose built-in default 0 is the model from before, so a file may omit it (no partial-file
  /// warning) and a sweep's fingerprint leaves it out at 0 (older sweeps still resume). A switch
  /// whose default is not 0 (coef.foil_force_midchord since session 17, coef.hull_forward_speed_terms since
  /// session 18) is not one.
  bool later_switch = false;
  /// A former later switch whose default is no longer 0 (coef.hull_forward_speed_terms since
  /// session 18): a sweep's fingerprint still leaves it out at 0, so the sweeps written while it
  /// was a later switch resume (coef.foil_force_midchord is not one: session 17 fingerprinted it
  /// at 0, and those sweeps resume as they are).
  bool fingerprint_skips_zero = false;
  /// Added to the partial-file warning when a file omits this parameter (empty: nothing), for a
  /// default whose meaning changed (coef.foil_force_midchord, coef.hull_forward_speed_terms); a
  /// calibration declaration that does not set it is warned about too (calibration.cpp).
  std::string omitted_note = {};
};

/// All parameters, in a fixed order (hull, foil1, foil2, coefficients).
const std::vector<ParamInfo>& parameter_table();
/// Lookup by name; nullptr when unknown.
const ParamInfo* find_parameter(std::string_view name);

/// Value in the display unit.
double get_parameter(const ParamInfo& p, const Vessel& v, const Coefficients& c);
/// Sets a value given in the display unit. Throws std::invalid_argument with a one-line message
/// naming the parameter and its allowed range when the value is outside it or not finite.
void set_parameter(const ParamInfo& p, double display_value, Vessel& v, Coefficients& c);
/// Parses "NAME=VALUE" and applies it; throws std::invalid_argument on unknown names, malformed
/// text or out-of-range values.
void apply_assignment(std::string_view assignment, Vessel& v, Coefficients& c);

/// The NAME of a --set NAME=VALUE (the whole text when it has no '=').
inline std::string assignment_name(std::string_view assignment) {
  return std::string(assignment.substr(0, assignment.find('=')));
}

/// Cross-parameter consistency (foils inside the hull length, below the keel, clear of each
/// other over their swing, ...). Throws std::invalid_argument naming the offending parameter.
void check_vessel_consistency(const Vessel& v);

/// Strict parse of a finite double from text (whole string); nullopt if malformed.
std::optional<double> parse_number(std::string_view text);

}  // namespace wavecat
