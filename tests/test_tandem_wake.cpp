// The bow foils' wake at the stern foils (hydro/tandem_wake.hpp): the vortex-ring wake against
// closed-form Biot-Savart results.
#include <gtest/gtest.h>

#include <cmath>
#include <utility>

#include "hydro/tandem_wake.hpp"
#include "sim/dynamics.hpp"
#include "sim/forecast.hpp"
#include "sim/model.hpp"
#include "support/shipped_case.hpp"
#include "vessel/vessel_io.hpp"

namespace wavecat {
namespace {

TandemWake::Params params(double core) {
  TandemWake::Params p;
  p.span = 1.1;
  p.spacing = 0.02;
  p.core_radius = core;
  p.reach = 200.0;
  p.max_elements = 100000;
  return p;
}

// A foil with constant lift sailing at constant speed leaves a horseshoe vortex: trailing legs at
// y = +-b/2 from far behind up to the foil and the bound vortex. At a point of the wake plane a
// distance d behind the foil, Biot-Savart gives the downwash
//   w = -G / (4 pi h) * 2 (1 + d / sqrt(d^2 + h^2)) - G / (4 pi d) * 2 h / sqrt(d^2 + h^2),
// h = b / 2 (legs, then bound vortex; the starting vortex is 100 m away).
TEST(TandemWake, ASteadyLiftLeavesTheHorseshoeDownwashBehindTheFoil) {
  TandemWake wake(params(0.0));
  const double G = 0.4, d = 3.0, h = 0.55;
  double x = 0.0;
  for (int k = 0; k <= 5000; ++k) {  // the foil sails 100 m toward +x
    x = 0.02 * k;
    wake.update(x, -0.75, x + 0.36, -0.75, G);
  }
  double u = 0, w = 0;
  wake.induced(x - d, -0.75, u, w);
  const double r = std::sqrt(d * d + h * h);
  const double expected = -G / (4 * M_PI * h) * 2 * (1 + d / r) - G / (4 * M_PI * d) * 2 * h / r;
  // d is measured from the trailing edge, where the legs start; the bound vortex sits 0.36 m
  // further ahead, which moves the bound-vortex term by ~1e-3 G: hence the tolerance.
  EXPECT_NEAR(w, expected, 2e-3 * G);
  EXPECT_LT(w, 0.0);  // lift up leaves a downwash
  EXPECT_NEAR(u, 0.0, 1e-6);
}

// The same horseshoe with the simulator's settings (core and spacing c/4 = 0.12 m, reach 4 m):
// the vortex-lattice core scales a segment's velocity by r^2 / (r^2 + rc^2) at perpendicular
// distance r (legs at h = 0.55 m, the bound vortex at d = 3.36 m), and the bound vortex, 3.36 m
// away, must be inside the reach (it closes the rings).
TEST(TandemWake, TheCoredHorseshoeWithTheSimulatorsSettings) {
  TandemWake::Params p;  // the defaults the simulator overrides only for span, spacing and core
  p.span = 1.1;
  p.spacing = 0.12;
  p.core_radius = 0.12;
  TandemWake wake(p);
  const double G = 0.4, d = 3.0, h = 0.55, rc = 0.12, lb = 0.36;
  double x = 0.0;
  for (int k = 0; k <= 10000; ++k) {  // 100 m at 0.01 m per step: elements every 0.12 m
    x = 0.01 * k;
    wake.update(x, -0.75, x + lb, -0.75, G);
  }
  double u = 0, w = 0;
  const double xq = x - d;
  wake.induced(xq, -0.75, u, w);
  // Legs from the bound vortex (x + lb) back past the reach (4 m behind the point: the legs'
  // elements beyond it are skipped), bound vortex at d + lb.
  const double a = d + lb, back = 4.0;
  const double legs = 2.0 * G / (4 * M_PI) * h / (h * h + rc * rc) *
                      (a / std::sqrt(a * a + h * h) + back / std::sqrt(back * back + h * h));
  const double bound = G / (4 * M_PI) * a / (a * a + rc * rc) * 2.0 * h / std::sqrt(h * h + a * a);
  EXPECT_NEAR(w, -(legs + bound), 0.02 * (legs + bound));
}

// The 2-D limit: a very wide foil (span 400 m) whose circulation oscillates, G = G0 sin(omega t),
// sailing at V leaves a sheet gamma(x) = -(dG/dt) / V = -(G0 omega / V) cos(kappa x),
// kappa = omega / V; on the sheet it induces w = (gamma0 / 2) sin(kappa x) (the Hilbert transform
// of the cosine), of amplitude omega G0 / (2 V). This pins the sign of the shed vortices and
// which circulation each ring carries.
TEST(TandemWake, AnOscillatingWideFoilInducesHalfTheSheetStrength) {
  TandemWake::Params p;
  p.span = 400.0;
  p.spacing = 0.0099;
  p.core_radius = 0.002;
  p.reach = 200.0;
  p.max_elements = 100000;
  TandemWake wake(p);
  const double G0 = 0.3, omega = 2.0, V = 1.0, kappa = omega / V;
  double x = 0.0;
  for (int k = 0; k <= 6000; ++k) {  // 60 m of sheet
    const double t = 0.01 * k;
    x = V * t;
    wake.update(x, 0.0, x + 0.001, 0.0, G0 * std::sin(omega * t));
  }
  const double amp = omega * G0 / (2 * V);
  for (double xq = 20.0; xq < 40.0; xq += 0.73) {  // far from both ends of the sheet
    double u = 0, w = 0;
    wake.induced(xq + 0.005, 0.0, u, w);  // between two elements
    const double expected = -amp * std::sin(kappa * (xq + 0.005));
    EXPECT_NEAR(w, expected, 0.05 * amp) << "x = " << xq;
  }
}

// Kelvin and closure: a foil whose circulation steps from 0 to G leaves a starting vortex and
// trailing legs that begin at the same element (each ring carries the circulation of its newer
// end), so the wake with the bound vortex is a closed vortex ring whose far field falls as
// 1/r^3 (a missing starting vortex would leave the legs' 1/r^2 field). Whether the legs start
// at the starting vortex or one element (0.12 m) later is below what this far field resolves.
TEST(TandemWake, AStepInCirculationLeavesAClosedRing) {
  TandemWake::Params p;
  p.span = 1.1;
  p.spacing = 0.12;
  p.core_radius = 0.0;
  p.reach = 1000.0;
  TandemWake wake(p);
  for (int k = 0; k <= 50; ++k) {
    const double x = 0.12 * k;
    wake.update(x, 0.0, x + 0.36, 0.0, k < 20 ? 0.0 : 1.0);
  }
  double u1 = 0, w1 = 0, u2 = 0, w2 = 0;
  wake.induced(6.36 + 20.0, 0.0, u1, w1);  // ahead of the bound vortex, in the wake's plane
  wake.induced(6.36 + 40.0, 0.0, u2, w2);
  ASSERT_NE(w1, 0.0);
  EXPECT_NEAR(w2 / w1, 0.125, 0.03);  // (20 / 40)^3 for a dipole, 0.25 for an open segment
}

// Kelvin: a foil whose circulation changes sheds the difference; with constant circulation in
// the past and no lift now, the sheet behind is a vortex ring pair, and the far field of a wake
// dies out: 20 m ahead of everything the induced velocity is below 1e-4 of that near the wake.
TEST(TandemWake, InducedVelocityDecaysFarFromTheWake) {
  TandemWake wake(params(0.12));
  for (int k = 0; k <= 500; ++k) {
    const double x = 0.02 * k;
    wake.update(x, 0.0, x + 0.36, 0.0, 0.5 * std::sin(0.3 * k));
  }
  double u0 = 0, w0 = 0, u1 = 0, w1 = 0;
  wake.induced(5.0, 0.0, u0, w0);
  wake.induced(40.0, 0.0, u1, w1);
  EXPECT_GT(std::hypot(u0, w0), 1e-3);
  EXPECT_LT(std::hypot(u1, w1), 1e-4 * std::hypot(u0, w0) + 1e-9);
}

// The core keeps a point on a shed vortex finite: the induced velocity at the vortex itself is 0
// by symmetry and bounded next to it (without a core 1/r).
TEST(TandemWake, TheVortexCoreKeepsTheVelocityFinite) {
  TandemWake wake(params(0.12));
  wake.update(0.0, 0.0, 0.0, 0.0, 0.0);
  wake.update(1.0, 0.0, 1.36, 0.0, 1.0);  // one ring 0..1 m of G = 1, bound vortex at 1.36 m
  double u = 0, w = 0;
  wake.induced(0.0, 0.001, u, w);  // 1 mm above the starting vortex
  EXPECT_LT(std::hypot(u, w), 1.0 / (2 * M_PI * 0.12));
}

// The circulation the simulator records for the bow foils has the sign of their lift: sailing
// forward at 1 m/s in still water with the bow foils 5 deg nose up (hinge angle -5 deg), the
// lift is up and G = L' / (rho U) > 0, close to lifting-line theory's 1/2 c U a alpha with the
// finite-span slope a = 2 pi AR / (AR + 2) (AR = 2.3: 3.36 /rad) times the calibrated factor.
TEST(TandemWake, TheRecordedCirculationHasTheSignAndSizeOfTheLift) {
  Vessel v;
  Coefficients c;
  load_parameter_file(default_vessel_path(), false, v, c);
  c.foil_tandem_wake = 1.0;
  const Model m = build_model(v, c, WaveSpec{});
  State s = assemble_state(m, 0.0, m.rest_z, 0.0, -5.0 * M_PI / 180.0, 0.0);
  for (int b = 0; b < 3; ++b) s.qd[3 * b] = 1.0;
  Vec9 qdd;
  Vec4 lam;
  Outputs out;
  ASSERT_TRUE(evaluate(m, s, qdd, lam, &out));
  const double AR = v.foil[0].span / v.foil[0].chord;
  const double lifting_line = 0.5 * v.foil[0].chord * 1.0 * (2 * M_PI * AR / (AR + 2)) *
                              c.foil_lift_slope * (5.0 * M_PI / 180.0);
  EXPECT_GT(out.circulation[0], 0.0);
  EXPECT_NEAR(out.circulation[0], lifting_line, 0.25 * lifting_line);
  EXPECT_NEAR(out.circulation[1], 0.0, 1e-3 * lifting_line);  // stern foils at zero incidence
  // The trailing edge lies 3/4 chord behind the quarter chord.
  EXPECT_NEAR(out.quarter_chord[0][0] - out.trailing_edge[0][0], 0.75 * v.foil[0].chord, 0.01);
}

// The variant off leaves the shipped model untouched, and on it is deterministic and changes
// the answer (the wake is physics, not a no-op): 0.25 m / 8 m, shipped calibration.
TEST(TandemWake, TheVariantChangesTheForecastAndRepeatsBitForBit) {
  CaseSpec cs = wavecat_test::shipped_case(0.25, 8.0);
  const double off = forecast(cs).summary.velocity_mean;
  cs.coef.foil_tandem_wake = 1.0;
  const Summary a = forecast(cs).summary, b = forecast(cs).summary;
  EXPECT_EQ(a.velocity_mean, b.velocity_mean);
  EXPECT_EQ(a.thrust_mean[1], b.thrust_mean[1]);
  EXPECT_GT(std::abs(a.velocity_mean - off), 0.01 * off);
}

// The wake is shed by whichever pair is nearer the bow: the shipped vessel with its (identical)
// foil pairs' labels swapped (foil1 at 3.5 m, foil2 at 0.5 m) is the same boat, and with the wake
// on it sails at the same speed (to round-off: the sums run in another order), with T1 and T2
// swapped.
TEST(TandemWake, TheLeadingPairShedsTheWakeWhicheverItsNumber) {
  CaseSpec cs = wavecat_test::shipped_case(0.25, 8.0);
  cs.coef.foil_tandem_wake = 1.0;
  // With the 3/4-chord force direction (session 16): with the shipped mid-chord direction the
  // wake's runs at this cell are chaotic (moving foil 1 by 1e-12 m changes V_C by 0.5 %, and one
  // of the two runs does not settle), so the reordered sums' round-off would grow to 1e-5-1e-3 m/s
  // and hide the label bookkeeping this checks; with the old direction it stays at 2e-16.
  cs.coef.foil_force_midchord = 0.0;
  // Identical pairs: the shipped stern pair's own spring multiplier (session 21) would make them two.
  cs.coef.hinge_stiffness_stern = 0.0;
  const Summary a = forecast(cs).summary;
  std::swap(cs.vessel.foil[0].x, cs.vessel.foil[1].x);
  const Summary b = forecast(cs).summary;
  EXPECT_NEAR(b.velocity_mean, a.velocity_mean, 1e-8);
  EXPECT_NEAR(b.thrust_mean[0], a.thrust_mean[1], 1e-6);
  EXPECT_NEAR(b.thrust_mean[1], a.thrust_mean[0], 1e-6);
}

}  // namespace
}  // namespace wavecat
