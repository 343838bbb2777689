// Tests of the hull's hydrostatics and added mass and of the foils' Froude-Krylov force against
// independent closed forms: the three defects a session-14 physics audit found (buoyancy and the
// surge force applied at the keel instead of the section centroid, Lewis' H0 taken as B/T, the
// foil's Froude-Krylov force on the acceleration along the foil's path).
#include <gtest/gtest.h>

#include <cmath>
#include <iostream>

#include "hydro/hull.hpp"
#include "hydro/hull_strips.hpp"
#include "sim/dynamics.hpp"
#include "sim/model.hpp"
#include "vessel/vessel_io.hpp"

namespace wavecat {
namespace {

Model default_model(const WaveSpec& w = WaveSpec{}, const BuildOptions& bo = {}) {
  Vessel v;
  Coefficients c;
  load_parameter_file(default_vessel_path(), false, v, c);
  return build_model(v, c, w, bo);
}

/// Sum of the strips' generalized pitch moments in still water with the hull's CG at height z and
/// pitch theta, at rest (no flow, no motion).
double strip_pitch_moment(const Model& m, double z, double theta) {
  StripFlow flow{};
  StripMotion sm;
  sm.z = z;
  sm.cos_theta = std::cos(theta);
  sm.sin_theta = std::sin(theta);
  sm.rho = m.env.rho;
  sm.g = m.env.g;
  StripForces out;
  strip_forces(m.section, m.strips, flow, sm, out);
  double M = 0.0;
  for (int i = 0; i < m.strips.n; ++i) M += out.moment[i];
  return M;
}

// Reference: ship hydrostatics (e.g. Rawson & Tupper, Basic Ship Theory, ch. 4): the pitch
// restoring stiffness about the CG of a floating hull is C55 = rho g I_yy + rho g V (z_B - z_G),
// i.e. W (BM_L + KB - KG) for weight = buoyancy, with I_yy the waterplane's second moment about
// the CG's station. Here I_yy and V are integrated independently of the strips (200,000 points
// along both demihulls of the default vessel at its design draft) and KB = 5T/8 for the Wigley
// section. The strip model (24 strips, midpoint rule) must give the same within 1 %; the
// keel-point version it replaces gave W (BM_L - KG), 5.4 % low.
TEST(HullHydrostatics, PitchStiffnessIsWaterplaneInertiaPlusVolumeTimesBG) {
  Vessel v;
  Coefficients c;
  load_parameter_file(default_vessel_path(), false, v, c);
  const Model m = build_model(v, c, WaveSpec{});
  const HullParams& h = v.hull;
  const double rho = m.env.rho, g = m.env.g, T = h.design_draft;
  const int N = 200000;
  double I = 0.0, A = 0.0;
  for (int k = 0; k < N; ++k) {
    const double x = (k + 0.5) * h.length / N;  // from the bow
    const double b = h.beam * waterline_factor(x - 0.5 * h.length, h.length, h.waterline_exponent);
    I += 2.0 * (x - h.lcg) * (x - h.lcg) * b * h.length / N;  // both demihulls
    A += 2.0 * b * h.length / N;
  }
  const double n = h.section_exponent;
  const double V = A * T * n / (n + 1.0);
  const double KB = T * (0.5 - 1.0 / (n + 1.0) + 1.0 / (n + 2.0)) * (n + 1.0) / n;
  ASSERT_NEAR(KB, 0.625 * T, 1e-15);  // Wigley section
  const double expected = rho * g * (I + V * (KB - h.vcg));
  // CG height with the design waterline at z = 0; +-1e-4 rad about level.
  const double z = h.vcg - T, d = 1e-4;
  const double C55 = -(strip_pitch_moment(m, z, d) - strip_pitch_moment(m, z, -d)) / (2.0 * d);
  std::cout << "[measured] pitch stiffness " << C55 << " N m/rad, closed form " << expected
            << " (keel-point model: " << rho * g * (I - V * h.vcg) << ")\n";
  EXPECT_NEAR(C55, expected, 0.01 * expected);
  EXPECT_NEAR(m.strips.kb, KB, 1e-15);
}

// Reference: Lewis (1929) / Journee & Massie (2001, eq. 6.52) with H0 = B/(2T), the half-breadth
// over draft. Two exact values: (1) sigma = pi/4 makes a3 = 0, the Lewis form is then an ellipse,
// and an ellipse's heave added mass is rho pi a^2 whatever its draft, so C = 1 for any H0;
// (2) a square of side 2a in infinite fluid has m = 4.754 rho a^2 (Newman, Marine Hydrodynamics,
// Table 4.1), so the floating half-square (B = 2a, T = a, sigma = 1) has C = 2.377 / (pi / 2)
// = 1.513. Lewis' form cannot make the corners and gives 1.43 (5 % low); with H0 read as B/T
// (the model's convention until session 14) it gives 1.26, 17 % low. The model's strips must use
// H0 = B/(2T) of the midship section.
TEST(HullAddedMass, LewisCoefficientMatchesExactSectionsAndTheModelUsesHalfBreadthOverDraft) {
  for (double H0 : {0.5, 1.0, 2.0}) EXPECT_NEAR(lewis_heave_coefficient(H0, M_PI / 4.0), 1.0, 1e-12) << H0;
  const double exact_square = 4.754 / 2.0 / (M_PI / 2.0);
  EXPECT_NEAR(lewis_heave_coefficient(1.0, 1.0), exact_square, 0.07 * exact_square);
  EXPECT_LT(lewis_heave_coefficient(2.0, 1.0), 0.85 * exact_square);  // the B/T reading is far off
  Vessel v;
  Coefficients c;
  load_parameter_file(default_vessel_path(), false, v, c);
  const Model m = build_model(v, c, WaveSpec{});
  const double n = v.hull.section_exponent;
  const double C = lewis_heave_coefficient(0.5 * v.hull.beam / v.hull.design_draft, n / (n + 1.0));
  double expected = 0.0;
  for (int i = 0; i < m.strips.n; ++i)
    expected += c.hull_added_mass * C * m.env.rho * M_PI * m.strips.bwl0[i] * m.strips.bwl0[i] / 8.0 * m.strips.dx[i];
  EXPECT_NEAR(m.strip_heave_added_mass, expected, 1e-9 * expected);
}

// Reference: G. I. Taylor (1928) / Morison et al. (1950): a body small against the wavelength in
// a fluid accelerating at du/dt feels the inertia force (rho V + a11) du/dt, the Froude-Krylov
// part rho V du/dt plus the diffraction part a11 du/dt (C_M = 1 + C_a). With the same du/dt at
// every strip the hull's strip sum must be exactly that, with a11 the model's surge added mass;
// the version it replaces had the Froude-Krylov part alone (5 % low for C_a = 0.05).
TEST(HullSurgeWaveForce, IsTaylorsInertiaForceDisplacedPlusAddedMassTimesFluidAcceleration) {
  // A long, low wave (lambda = 120 m, 40 x the hull): du/dt varies by < 0.2 % along the hull.
  const WaveSpec w{0.05, 120.0};
  BuildOptions bo;
  bo.switches.hull_resistance = false;
  const Model m = default_model(w, bo);
  ASSERT_GT(m.hull_surge_added_mass, 0.0);
  State s = assemble_state(m, 0.0, m.rest_z, m.rest_theta, m.rest_phi[0], m.rest_phi[1]);
  // The hull's CG station, at the section centroids' mean depth at rest.
  const double xc = s.q[0], zc = m.fk_sampling_z0 + 0.5 * (m.strips.n - 1) * m.fk_sampling_dz;
  double best = 3.0 * m.ramp_time;  // after the ramp, at the largest |du/dt| (0.05 s grid)
  for (int k = 0; k < 400; ++k) {
    const double t = 3.0 * m.ramp_time + 0.05 * k;
    if (std::abs(m.wave.flow(xc, zc, t).ut) > std::abs(m.wave.flow(xc, zc, best).ut)) best = t;
  }
  s.t = best;
  const double ut = m.wave.flow(xc, zc, s.t).ut;
  Vec9 qdd;
  Vec4 lambda;
  Outputs o;
  ASSERT_TRUE(evaluate(m, s, qdd, lambda, &o));
  const double expected = (m.env.rho * m.displacement_volume + m.hull_surge_added_mass) * ut;
  std::cout << "[measured] hull surge wave force " << o.hull_froude_krylov_x << " N, (rho V + a11) du/dt "
            << expected << " N, rho V du/dt alone " << m.env.rho * m.displacement_volume * ut << " N\n";
  EXPECT_NEAR(o.hull_froude_krylov_x, expected, 5e-3 * std::abs(expected));
}

/// The default vessel in 0.25 m / 8 m waves with the foils' added mass and circulation and the
/// hull resistance off: the foils feel only their weight, the undisturbed pressure and the hinge.
Model foils_without_added_mass_or_circulation() {
  BuildOptions bo;
  bo.switches.foil_circulatory = false;
  bo.switches.hull_resistance = false;
  Model m = default_model(WaveSpec{0.25, 8.0}, bo);
  for (FoilBody& f : m.foils) f.m33 = f.m55 = 0.0;
  return m;
}

// Reference: the Froude-Krylov force is minus the integral of the undisturbed wave pressure
// gradient over the body, rho V Du/Dt of the FLUID (linear waves: du/dt at the point); it does
// not depend on how the body moves. With the foils' added mass set to zero and circulation off,
// a foil pair's x-force in a wave is that term alone, so it must be the same for a boat at rest
// and one moving at 1 m/s through the same point at the same instant, and equal rho V du/dt at
// the mid-chord from RegularWave::flow. The version it replaces took the derivative along the
// foil's path (du/dt + v . grad u): 23 % different at 0.83 m/s.
TEST(FoilFroudeKrylov, ForceIsTheFluidAccelerationTimesDisplacedMassWhateverTheFoilSpeed) {
  const Model m = foils_without_added_mass_or_circulation();
  for (int i = 0; i < 2; ++i) {
    const FoilBody& f = m.foils[i];
    State s = assemble_state(m, 1.3, m.rest_z, m.rest_theta, m.rest_phi[0], m.rest_phi[1]);
    const double th = s.q[3 * (i + 1) + 2];
    const double xm = s.q[3 * (i + 1)] + std::cos(th) * f.x_mid, zm = s.q[3 * (i + 1) + 1] - std::sin(th) * f.x_mid;
    // After the ramp, at the instant of the largest |du/dt| at this mid-chord (0.01 s grid).
    double best = 0.0;
    for (int k = 0; k < 400; ++k) {
      const double t = 3.0 * m.ramp_time + 0.01 * k;
      if (std::abs(m.wave.flow(xm, zm, t).ut) > std::abs(m.wave.flow(xm, zm, best).ut)) best = t;
    }
    s.t = best;
    const double ut = m.wave.flow(xm, zm, s.t).ut;
    ASSERT_GT(std::abs(ut), 0.3);  // a phase with a real acceleration (amplitude ~0.5 m/s^2)
    Vec9 qdd;
    Vec4 lambda;
    Outputs at_rest, moving;
    ASSERT_TRUE(evaluate(m, s, qdd, lambda, &at_rest));
    for (int b = 0; b < 3; ++b) s.qd[3 * b] = 1.0;  // the whole boat surging at 1 m/s
    ASSERT_TRUE(evaluate(m, s, qdd, lambda, &moving));
    std::cout << "[measured] foil pair " << i + 1 << " x-force at rest " << at_rest.thrust[i]
              << " N, at 1 m/s " << moving.thrust[i] << " N, rho V du/dt " << m.env.rho * f.volume * ut << " N\n";
    EXPECT_NEAR(moving.thrust[i], at_rest.thrust[i], 1e-9 * std::abs(at_rest.thrust[i]));
    EXPECT_NEAR(at_rest.thrust[i], m.env.rho * f.volume * ut, 1e-9 * std::abs(at_rest.thrust[i]));
  }
}

// Reference: buoyancy and the Froude-Krylov force are the static and dynamic parts of one
// integral, minus the undisturbed pressure over the foil's surface, rho V (g e_z + Du/Dt) for a
// body small against the wavelength; both act at the centroid of the displaced volume (here the
// NACA section's area centroid, 0.42 c). With the foils' added mass, circulation, spring, damper
// and stops switched off, the only forces on a foil besides its weight are those two and the
// hinge force, so its equations of motion, read back from evaluate() (q'' and the hinge force
// lambda, the hull's force on the foil at the pivot), must give the moment of rho V (g + du/dt)
// about the CG with the centroid as arm. Until session 15 the Froude-Krylov part acted at the
// mid-chord, 0.038 m from the centroid: ~0.3 N m at 0.25 m / 8 m.
TEST(FoilFroudeKrylov, ActsAtTheCentroidLikeTheBuoyancy) {
  Model m = foils_without_added_mass_or_circulation();
  for (FoilBody& f : m.foils) {
    f.stiffness = f.damping = 0.0;
    f.stop_angle = 10.0;  // rad: never reached
    // The vessel's foils have their CG at the centroid (x_centroid = 0), where the centroid's
    // moments vanish (the mid-chord, 0.038 m from it, gave 0.33 N m); a CG 0.1 m aft of the
    // centroid makes its arm non-zero too.
    f.x_centroid += 0.1;
  }
  // Foils pitched 0.35 rad nose down from their rest angle (no spring, so any angle will do):
  // both components of the arm, (-sin x, -cos x), are then non-zero.
  State s = assemble_state(m, 1.3, m.rest_z, m.rest_theta, m.rest_phi[0] + 0.35, m.rest_phi[1] + 0.35);
  for (int i = 0; i < 2; ++i) {
    const FoilBody& f = m.foils[i];
    ASSERT_GT(std::abs(f.x_mid - f.x_centroid), 0.05 * f.chord);
    const int o = 3 * (i + 1);
    const double th = s.q[o + 2], c = std::cos(th), sn = std::sin(th);
    const double xm = s.q[o] + c * f.x_mid, zm = s.q[o + 1] - sn * f.x_mid;
    // After the ramp, at the largest |du/dt dw/dt| at the mid-chord (0.01 s grid): both
    // components of the Froude-Krylov force are then present.
    double best = 3.0 * m.ramp_time;
    const auto both = [&](double t) {
      const FlowPoint q = m.wave.flow(xm, zm, t);
      return std::abs(q.ut * q.wt);
    };
    for (int k = 0; k < 400; ++k) {
      const double t = 3.0 * m.ramp_time + 0.01 * k;
      if (both(t) > both(best)) best = t;
    }
    s.t = best;
    const FlowPoint fl = m.wave.flow(xm, zm, s.t);
    ASSERT_GT(std::abs(fl.wt), 0.2);
    ASSERT_GT(std::abs(fl.ut), 0.2);
    ASSERT_GT(std::abs(sn), 0.2);
    Vec9 qdd;
    Vec4 lambda;
    ASSERT_TRUE(evaluate(m, s, qdd, lambda));
    const double lx = lambda[2 * i], lz = lambda[2 * i + 1];
    // The foil's generalized forces implied by its equations of motion, M q'' = f + J^T lambda,
    // M = diag(m, m, I) here, J^T lambda = (lx, lz, dp_pivot/dtheta . lambda).
    const double fx = f.mass * qdd[o] - lx, fz = f.mass * qdd[o + 1] - lz;
    const double ft = f.inertia * qdd[o + 2] - ((-sn * f.x_pivot) * lx + (-c * f.x_pivot) * lz);
    const double rV = m.env.rho * f.volume;
    const double Px = rV * fl.ut, Pz = rV * (m.env.g + fl.wt);  // pressure force, N
    const double expected = (-sn * f.x_centroid) * Px + (-c * f.x_centroid) * Pz;
    const double at_mid = (-sn * f.x_centroid) * 0.0 + (-c * f.x_centroid) * rV * m.env.g +
                          (-sn * f.x_mid) * Px + (-c * f.x_mid) * rV * fl.wt;
    std::cout << "[measured] foil pair " << i + 1 << " moment about its CG " << ft << " N m, rho V (g + Du/Dt) at the centroid "
              << expected << " N m, Froude-Krylov at the mid-chord " << at_mid << " N m\n";
    EXPECT_NEAR(fx, Px, 1e-6 * std::abs(Pz));
    EXPECT_NEAR(fz, Pz - f.mass * m.env.g, 1e-6 * std::abs(Pz));
    EXPECT_NEAR(ft, expected, 1e-6 * std::abs(Pz));
  }
}

}  // namespace
}  // namespace wavecat
