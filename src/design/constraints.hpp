#pragma once
// Geometric feasibility of a vessel as smooth inequality constraints g(v) <= 0, for the optimiser
// (design/optimise.hpp). The geometry is exactly that of check_vessel_consistency()
// (vessel/parameters.cpp), written as signed margins in metres instead of a throw, so that an
// optimiser sees how far a design is from the boundary and in which direction:
//
//   hull.draft_below_depth   design_draft - depth                     < 0
//   hull.lcg_after_bow       -lcg                                     < 0
//   hull.lcg_before_stern    lcg - length                             < 0
//   foilN.x_after_bow        -x                                       <= 0   (shaft within the hull length)
//   foilN.x_before_stern     x - length                               <= 0
//   foilN.keel_clearance     design_draft + r sin(stop_angle) - depth < 0    (swept circle below the keel)
//   foils.clearance          r1 + r2 - |hinge2 - hinge1|              < 0    (swept circles apart)
//
// with r = chord max(pivot, 1 - pivot), the largest distance from the hinge to an edge (pivot is
// limited to [0, 0.5] by the registry, where r = chord (1 - pivot) is smooth). `strict` marks
// the comparisons check_vessel_consistency makes strictly: there a value of exactly 0 is
// infeasible. A vessel passes check_vessel_consistency exactly when every constraint is
// feasible() (tests/test_optimise.cpp checks this on random vessels).
#include <string>
#include <vector>

#include "vessel/vessel.hpp"

namespace wavecat {

struct ConstraintValue {
  std::string name;       ///< e.g. "foil1.keel_clearance"
  std::string parameter;  ///< the parameter check_vessel_consistency names when it fails
  double value = 0;       ///< g(v), m; <= 0 (strict: < 0) is feasible
  bool strict = true;
  bool feasible() const { return strict ? value < 0.0 : value <= 0.0; }
  /// How far the constraint is violated, m (0 when feasible; a strict constraint at exactly 0
  /// counts as violated by 0 but is still infeasible()).
  double violation() const { return value > 0.0 ? value : 0.0; }
};

/// All constraints of the vessel, in the fixed order of the table above (foil1 before foil2).
std::vector<ConstraintValue> vessel_constraints(const Vessel& v);

/// Number of constraints vessel_constraints returns (fixed).
std::size_t vessel_constraint_count();

/// True when every constraint is feasible(), i.e. check_vessel_consistency(v) would not throw.
bool constraints_feasible(const std::vector<ConstraintValue>& g);

/// Sum of the violations, m.
double total_violation(const std::vector<ConstraintValue>& g);

}  // namespace wavecat
