// Still-water behaviour of the full model: the rest state stays at rest, and a free heave
// oscillation has the natural period of the strip-theory heave stiffness and mass.
#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>

#include <algorithm>
#include <cmath>
#include <iostream>
#include <vector>

#include "sim/dynamics.hpp"
#include "sim/model.hpp"
#include "sim/simulator.hpp"
#include "hydro/hull.hpp"
#include "vessel/vessel_io.hpp"

using namespace wavecat;

namespace {

Model still_water_model() {
  Vessel v;
  Coefficients c;
  load_parameter_file(default_vessel_path(), false, v, c);
  WaveSpec still;
  still.height = 0.0;
  return build_model(v, c, still);
}

struct History {
  std::vector<double> t, x, u, z, theta;
};

RunOptions recording(History& h, double duration) {
  RunOptions o;
  o.duration = duration;
  o.stop_when_steady = false;
  o.observer = [&h](const State& s, const Outputs&) {
    h.t.push_back(s.t);
    h.x.push_back(s.q[0]);
    h.u.push_back(s.qd[0]);
    h.z.push_back(s.q[1]);
    h.theta.push_back(s.q[2]);
  };
  return o;
}

double half_range(const std::vector<double>& v) {
  const auto [lo, hi] = std::minmax_element(v.begin(), v.end());
  return 0.5 * (*hi - *lo);
}

/// Zero up-crossing times of z(t) - z0 (linear interpolation between samples).
std::vector<double> up_crossings(const History& h, double z0) {
  std::vector<double> up;
  for (size_t k = 1; k < h.z.size(); ++k) {
    const double a = h.z[k - 1] - z0, b = h.z[k] - z0;
    if (a < 0.0 && b >= 0.0) up.push_back(h.t[k - 1] + (h.t[k] - h.t[k - 1]) * (-a) / (b - a));
  }
  return up;
}

}  // namespace

// Reference: the static equilibrium is an exact fixed point (build_model solves it to 1e-11 m/s^2
// residual accelerations), and without waves nothing can excite the boat. Over 60 s a residual
// acceleration of 1e-11 m/s^2 gives ~1e-8 m; the bounds (1e-9 m/s, 1e-6 m, 1e-6 rad) are far
// below any real wave response yet would catch a spurious still-water force (e.g. a Froude-Krylov
// or hydrostatic term evaluated at the wrong point) or a mis-solved equilibrium.
TEST(StillWater, RestStateStaysAtRestFor60s) {
  const Model m = still_water_model();
  History h;
  const RunOptions o = recording(h, 60.0);
  const Summary s = run(m, rest_state(m), o);
  ASSERT_GE(h.t.size(), static_cast<size_t>(60.0 / o.dt));
  double umean = 0.0;
  for (double u : h.u) umean += u;
  umean /= static_cast<double>(h.u.size());
  std::cout << "[measured] still water 60 s: mean u = " << umean << " m/s, heave half-range = "
            << half_range(h.z) << " m, pitch half-range = " << half_range(h.theta) << " rad\n";
  // Measured ~1e-20 m/s. A spurious mean x-force F on the ~520 kg surge mass would give a mean
  // speed of F t / 2M over 60 s, i.e. 6e-4 m/s for 0.01 N; 1e-9 m/s catches forces down to
  // ~2e-8 N, while the equilibrium's allowed residual (1e-11 m/s^2) gives at most 3e-10 m/s.
  EXPECT_LT(std::abs(umean), 1e-9);
  EXPECT_LT(std::abs(s.velocity_mean), 1e-9);
  EXPECT_LT(half_range(h.z), 1e-6);
  EXPECT_LT(half_range(h.theta), 1e-6);
  EXPECT_LT(s.heave_amplitude, 1e-6);
  EXPECT_LT(s.pitch_amplitude, 1e-6);
}

// Reference: single-degree-of-freedom heave by hand from the model's own strip and foil data,
//   T_n = 2 pi sqrt((m_hull + sum a33 dx + sum_foils (m + m33)) / (rho g sum bwl0 dx)),
// i.e. rigid mass plus hull heave added mass plus the foil pairs (rigid + added mass normal to the
// level chord), over the waterplane stiffness. This formula assumes the foils heave rigidly with
// the hull, so the hinges are locked here with the stiffest allowed spring (5000 N m/rad: foil
// pitch mode at ~21 rad/s, five times the heave frequency; a 2-DOF estimate puts its effect on
// the heave period at 0.3 %). With the default 100 N m/rad spring heave and foil pitch are
// strongly coupled — see the next test. The damped period exceeds T_n by 1/sqrt(1 - zeta^2)
// (~0.8 % at the radiation damping zeta ~ 0.12); 5 % is still a real check of the added masses
// (dropping the foil added mass alone shortens T_n by ~25 %, dropping the hull's by ~12 %).
TEST(StillWater, FreeHeaveDecayWithLockedHingesHasHandComputedNaturalPeriod) {
  Vessel v;
  Coefficients c;
  load_parameter_file(default_vessel_path(), false, v, c);
  v.foil[0].stiffness = v.foil[1].stiffness = 5000.0;
  const Model m = build_model(v, c, WaveSpec{});
  const double rho = m.env.rho, g = m.env.g;
  double a33 = 0.0, awp = 0.0;
  for (int i = 0; i < m.strips.n; ++i) {
    a33 += m.strips.a33dx[i];
    awp += m.strips.bwl0[i] * m.strips.dx[i];
  }
  double mass = m.vessel.hull.mass + a33;
  for (const FoilBody& f : m.foils) mass += f.mass + f.m33;
  const double Tn = 2.0 * M_PI * std::sqrt(mass / (rho * g * awp));
  // The model's precomputed frequency is the same formula.
  EXPECT_NEAR(m.heave_natural_omega, 2.0 * M_PI / Tn, 1e-9 * m.heave_natural_omega);

  const State s0 =
      assemble_state(m, 0.0, m.rest_z + 0.05, m.rest_theta, m.rest_phi[0], m.rest_phi[1]);
  History h;
  run(m, s0, recording(h, 15.0));
  const std::vector<double> up = up_crossings(h, m.rest_z);
  ASSERT_GE(up.size(), 4u) << "fewer than four zero up-crossings in 15 s";
  const double T = (up.back() - up.front()) / static_cast<double>(up.size() - 1);
  // Crest heights: the initial displacement (t = 0) and the maxima between up-crossings.
  std::vector<double> peaks{h.z.front() - m.rest_z};
  for (size_t k = 0; k + 1 < up.size(); ++k) {
    double p = -1e300;
    for (size_t j = 0; j < h.t.size(); ++j)
      if (h.t[j] > up[k] && h.t[j] < up[k + 1]) p = std::max(p, h.z[j] - m.rest_z);
    peaks.push_back(p);
  }
  std::cout << "[measured] locked-hinge free heave: period " << T << " s from " << up.size()
            << " up-crossings, hand T_n = " << Tn << " s (" << 100.0 * (T / Tn - 1.0)
            << " %); peaks " << peaks[0] << ", " << peaks[1] << ", " << peaks[2] << " m\n";
  EXPECT_NEAR(T, Tn, 0.05 * Tn);
  EXPECT_GT(peaks[1], 0.0);
  EXPECT_LT(peaks[1], peaks[0]);
  EXPECT_LT(peaks[2], peaks[1]);
}

// Reference: the linear two-degree-of-freedom model of heave z and the (symmetric) hinge angle
// phi of both foil pairs, derived by hand from the kinetic energy of the documented bodies: the
// foil CG rises by x_pivot phi and the added-mass point (mid-chord) by d_mid phi when the foil
// turns nose down about its hinge, so
//   M = [ m_h + A33 + 2(m + m33)          2(m x_p + m33 d_mid)                   ]
//       [ 2(m x_p + m33 d_mid)            2(I + m x_p^2 + m33 d_mid^2 + m55)     ],
//   K = diag(rho g A_wp, 2 k),  C = diag(sum_strips b33(omega_n) dx, 2 c_hinge),
// with b33 from strip_heave_damping() at the heave natural frequency (the model's still-water
// damping frequency). Its slow, lightly damped mode (~2.3 s, mostly foil pitch) is what remains
// of a free heave decay of the default vessel after the fast mode (~1.1 s, zeta ~ 0.12) has died
// out. Circulatory foil forces are switched off and the amplitude is 1 cm so the run is linear.
// 2 % separates this from the uncoupled heave period (1.54 s) and from the foil pitch period with
// the hull held fixed (2.06 s), i.e. it fails if the heave/foil inertial coupling is wrong.
TEST(StillWater, FreeHeaveDecayWithDefaultHingesFollowsCoupledHeaveFoilModes) {
  Vessel v;
  Coefficients c;
  load_parameter_file(default_vessel_path(), false, v, c);
  BuildOptions bo;
  bo.switches.foil_circulatory = false;
  const Model m = build_model(v, c, WaveSpec{}, bo);
  const double rho = m.env.rho, g = m.env.g;
  double A33 = 0.0, awp = 0.0, b33 = 0.0;
  const StripArrays& st = m.strips;
  for (int i = 0; i < st.n; ++i) {
    A33 += st.a33dx[i];
    awp += st.bwl0[i] * st.dx[i];
    b33 += m.coef.hull_radiation_damping *
           strip_heave_damping(m.heave_natural_omega, st.bwl0[i], m.section.draft, rho, g) *
           st.dx[i];
  }
  const FoilParams& fp = m.vessel.foil[0];
  const FoilBody& f = m.foils[0];
  const double xp = fp.chord * (fp.cg - fp.pivot), dmid = fp.chord * (0.5 - fp.pivot);
  Eigen::Matrix2d M, K, C;
  const double S = 2.0 * (fp.mass * xp + f.m33 * dmid);
  M << m.vessel.hull.mass + A33 + 2.0 * (fp.mass + f.m33), S, S,
      2.0 * (fp.inertia + fp.mass * xp * xp + f.m33 * dmid * dmid + f.m55);
  K << rho * g * awp, 0.0, 0.0, 2.0 * fp.stiffness;
  C << b33, 0.0, 0.0, 2.0 * fp.damping;
  Eigen::Matrix4d A = Eigen::Matrix4d::Zero();
  A.topRightCorner<2, 2>().setIdentity();
  A.bottomLeftCorner<2, 2>() = -M.inverse() * K;
  A.bottomRightCorner<2, 2>() = -M.inverse() * C;
  const Eigen::Vector4cd ev = Eigen::EigenSolver<Eigen::Matrix4d>(A).eigenvalues();
  double w_slow = 1e300, w_fast = 0.0;
  for (int i = 0; i < 4; ++i) {
    w_slow = std::min(w_slow, std::abs(ev[i].imag()));
    w_fast = std::max(w_fast, std::abs(ev[i].imag()));
  }
  ASSERT_GT(w_slow, 0.5) << "hand model has no oscillatory slow mode";
  const double T_slow = 2.0 * M_PI / w_slow, T_fast = 2.0 * M_PI / w_fast;

  const State s0 =
      assemble_state(m, 0.0, m.rest_z + 0.01, m.rest_theta, m.rest_phi[0], m.rest_phi[1]);
  History h;
  RunOptions o = recording(h, 30.0);
  o.dt = 0.01;
  run(m, s0, o);
  std::vector<double> up;
  for (double t : up_crossings(h, m.rest_z))
    if (t > 6.0) up.push_back(t);  // fast mode decayed to exp(-0.7 * 6) ~ 1.5 %
  ASSERT_GE(up.size(), 5u);
  const double T = (up.back() - up.front()) / static_cast<double>(up.size() - 1);
  std::cout << "[measured] default-hinge free heave: late period " << T
            << " s; hand 2-DOF modes " << T_slow << " s (slow) and " << T_fast << " s ("
            << 100.0 * (T / T_slow - 1.0) << " % off the slow mode)\n";
  EXPECT_NEAR(T, T_slow, 0.02 * T_slow);
}
