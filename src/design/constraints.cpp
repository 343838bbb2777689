#include "design/constraints.hpp"

#include <algorithm>
#include <cmath>

namespace wavecat {

std::vector<ConstraintValue> vessel_constraints(const Vessel& v) {
  const auto& h = v.hull;
  std::vector<ConstraintValue> g;
  g.reserve(vessel_constraint_count());
  g.push_back({"hull.draft_below_depth", "hull.design_draft", h.design_draft - h.depth, true});
  g.push_back({"hull.lcg_after_bow", "hull.lcg", -h.lcg, true});
  g.push_back({"hull.lcg_before_stern", "hull.lcg", h.lcg - h.length, true});
  for (int i = 0; i < 2; ++i) {
    const auto& f = v.foil[i];
    const std::string p = "foil" + std::to_string(i + 1);
    g.push_back({p + ".x_after_bow", p + ".x", -f.x, false});
    g.push_back({p + ".x_before_stern", p + ".x", f.x - h.length, false});
    // check_vessel_consistency: fails when depth - r sin(stop) <= draft.
    g.push_back({p + ".keel_clearance", p + ".depth",
                 h.design_draft - (f.depth - foil_swept_radius(f) * std::sin(f.stop_angle)), true});
  }
  // check_vessel_consistency: fails when hypot(dx, dz) <= r0 + r1.
  const double dx = v.foil[1].x - v.foil[0].x, dz = v.foil[1].depth - v.foil[0].depth;
  g.push_back({"foils.clearance", "foil2.x",
               foil_swept_radius(v.foil[0]) + foil_swept_radius(v.foil[1]) - std::hypot(dx, dz), true});
  return g;
}

std::size_t vessel_constraint_count() { return 10; }

bool constraints_feasible(const std::vector<ConstraintValue>& g) {
  return std::all_of(g.begin(), g.end(), [](const ConstraintValue& c) { return c.feasible(); });
}

double total_violation(const std::vector<ConstraintValue>& g) {
  double s = 0;
  for (const auto& c : g) s += c.violation();
  return s;
}

}  // namespace wavecat
