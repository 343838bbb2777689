// Static equilibrium of the default vessel (data/vessels/wave-controller.toml) as solved by
// build_model(): draft, trim, hinge angles at rest and the hydrostatic heave stiffness.
#include <gtest/gtest.h>

#include <cmath>
#include <iostream>

#include "sim/model.hpp"
#include "vessel/vessel_io.hpp"

using namespace wavecat;

namespace {

constexpr double kDeg = M_PI / 180.0;

Model default_model(double extra_hull_mass = 0.0) {
  Vessel v;
  Coefficients c;
  load_parameter_file(default_vessel_path(), false, v, c);
  v.hull.mass += extra_hull_mass;
  WaveSpec still;
  still.height = 0.0;
  return build_model(v, c, still);
}

/// Depth of the keel below the still waterline, m (the hull CG is vcg above the keel).
double draft(const Model& m) { return -(m.rest_z - m.vessel.hull.vcg); }

/// Waterplane area of both demihulls as the strip model sees it, m^2.
double waterplane_area(const Model& m) {
  double a = 0.0;
  for (int i = 0; i < m.strips.n; ++i) a += m.strips.bwl0[i] * m.strips.dx[i];
  return a;
}

}  // namespace

// Reference: the vessel file's own design statement (Table 1 of the paper: 500 kg displacement at
// 0.30 m draft; hull.mass = 468 kg plus two 16 kg neutrally buoyant foil pairs, hull form chosen
// so that this floats at 0.300 m). 5 mm is 1.7 % of the draft, i.e. ~2 % of the displacement
// (~9 kg): a wrong buoyancy integral, a missing foil weight or a lost demihull all fail it.
TEST(StaticEquilibrium, DefaultVesselFloatsAtDesignDraft) {
  const Model m = default_model();
  const double T = draft(m);
  std::cout << "[measured] draft = " << T << " m, rest_theta = " << m.rest_theta / kDeg
            << " deg, rest_phi = " << m.rest_phi[0] << ", " << m.rest_phi[1] << " rad\n";
  EXPECT_NEAR(T, 0.30, 0.005) << "rest_z = " << m.rest_z;
}

// Reference: lcg = 2.0 m is mid-length of a fore-aft symmetric hull with the two foil pairs at
// 0.5 m from either end, so the buoyancy centre is under the CG and the boat must float level.
// 0.05 deg = 3.5 mm of trim over the 4 m length.
TEST(StaticEquilibrium, DefaultVesselFloatsLevel) {
  const Model m = default_model();
  EXPECT_LT(std::abs(m.rest_theta), 0.05 * kDeg) << "rest_theta = " << m.rest_theta / kDeg << " deg";
}

// Reference: hand moment balance about the hinge. The foil pair's CG coincides with its buoyancy
// centroid (cg = 0.42 c), so the only hinge moment at rest is the net weight
// W = (mass - rho V) g acting x_pivot = c (cg - pivot) aft of the hinge, balanced by the spring:
//   k (phi - neutral) = -W x_pivot   (nose up, i.e. negative phi, for a net downward force aft).
// With 16 kg - 1025 * 0.0156 = 0.01 kg this is -1.27e-4 rad. The hinge angle must equal this to
// 2 % and in any case stay within 0.01 deg of neutral (foils are neutrally buoyant).
TEST(StaticEquilibrium, HingeAnglesAtRestAreNeutralUpToResidualFoilWeight) {
  const Model m = default_model();
  for (int i = 0; i < 2; ++i) {
    const FoilParams& f = m.vessel.foil[i];
    const double W = (f.mass - m.env.rho * f.displaced_volume) * m.env.g;
    const double x_pivot = f.chord * (f.cg - f.pivot);
    const double expected = f.neutral_angle - W * x_pivot * std::cos(m.rest_theta) / f.stiffness;
    EXPECT_LT(std::abs(m.rest_phi[i] - f.neutral_angle), 0.01 * kDeg) << "foil " << i + 1;
    EXPECT_NEAR(m.rest_phi[i], expected, 0.02 * std::abs(expected) + 1e-9) << "foil " << i + 1;
  }
}

// Reference: hydrostatics. Extra mass dm sinks the hull by dT = dm / (rho A_wp) to first order,
// with A_wp the waterplane area of the strips. The Wigley section's breadth has zero slope at the
// design draft (n = 2) and the hull is wall sided above it (hull.hpp), so for 50 kg (dT ~ 2 cm)
// the linear estimate is exact up to the fraction of a millimetre below 0.30 m; 2 % (tighter
// than the 10 % a flared hull would need) catches a wrong density, a missing demihull factor or
// sectional-area error.
TEST(StaticEquilibrium, ExtraHullMassSinksByMassOverRhoWaterplaneArea) {
  const Model m0 = default_model();
  const Model m1 = default_model(50.0);
  const double dT = draft(m1) - draft(m0);
  const double expected = 50.0 / (m0.env.rho * waterplane_area(m0));
  std::cout << "[measured] sinkage for +50 kg = " << dT << " m, hand 50/(rho A_wp) = " << expected
            << " m (A_wp = " << waterplane_area(m0) << " m^2)\n";
  EXPECT_GT(dT, 0.0);
  EXPECT_NEAR(dT, expected, 0.02 * expected);
  // Still level: the extra mass is at the CG.
  EXPECT_LT(std::abs(m1.rest_theta), 0.05 * kDeg);
}

// Reference: the session-13 input audit: hull.mass = 5000 kg, foil1.stiffness = 0 and
// foil1.displaced_volume = 1 m^3 all gave one generic "static equilibrium not found". Each now
// names its cause and the numbers: 5032 kg against the ~1320 kg the hulls displace to the deck
// (Wigley sections, 2 x 4 m x 0.5 m x 0.65 m), no spring, and a foil buoyancy of ~9.9 kN.
TEST(StaticEquilibrium, AVesselWithoutOneNamesTheCause) {
  auto error_of = [](auto edit) {
    Vessel v;
    Coefficients c;
    load_parameter_file(default_vessel_path(), false, v, c);
    edit(v);
    try {
      build_model(v, c, WaveSpec{});
    } catch (const std::exception& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  const std::string heavy = error_of([](Vessel& v) { v.hull.mass = 5000.0; });
  EXPECT_NE(heavy.find("does not float: its 5032 kg"), std::string::npos) << heavy;
  const std::string no_spring = error_of([](Vessel& v) { v.foil[0].stiffness = 0.0; });
  EXPECT_NE(no_spring.find("foil1.stiffness = 0 N m/rad"), std::string::npos) << no_spring;
  const std::string buoyant = error_of([](Vessel& v) { v.foil[0].displaced_volume = 1.0; });
  EXPECT_NE(buoyant.find("foil1: buoyancy - weight = 9898 N"), std::string::npos) << buoyant;
}
