// Unsteady (Wagner/Jones) circulation lag of the foil lift: the state-space form used in
// src/sim/dynamics.cpp (WagnerJones::lagged_cl, rate1, rate2 in hydro/foil.hpp, which the
// integrations below call) must reproduce Theodorsen's lift deficiency C(k) for harmonic motion.
#include <gtest/gtest.h>

#include <cmath>
#include <complex>
#include <array>
#include <algorithm>
#include <iostream>

#include "hydro/foil.hpp"

namespace {

using wavecat::WagnerJones;

// Frequency response of cl_lag / cl_qs for the state space of foil.hpp at reduced frequency
// k = omega c / (2U): x_i' = -b_i w x_i + cl, cl_lag = (1-A1-A2) cl + w (A1 b1 x1 + A2 b2 x2),
// w = 2U/c  ->  H(k) = 1 - A1 - A2 + A1 b1 / (b1 + i k) + A2 b2 / (b2 + i k).
std::complex<double> jones_response(double k) {
  using C = std::complex<double>;
  const C ik(0.0, k);
  return 1.0 - WagnerJones::A1 - WagnerJones::A2 + WagnerJones::A1 * WagnerJones::b1 / (WagnerJones::b1 + ik) +
         WagnerJones::A2 * WagnerJones::b2 / (WagnerJones::b2 + ik);
}

// Time-domain integration of the same states with RK4, as the simulator does.
double simulated_amplitude_ratio(double k) {
  const double w = 1.0;  // 2U/c = 1: time in semi-chords
  const double omega = k * w;
  double x1 = 0, x2 = 0;
  const double dt = 0.01;
  double peak = 0;
  auto rate = [&](double t, double a, double b, double& da, double& db) {
    const double cl = std::sin(omega * t);
    da = WagnerJones::rate1(cl, a, w);
    db = WagnerJones::rate2(cl, b, w);
  };
  const double T = 2 * M_PI / omega;
  for (double t = 0; t < 60 * T + 1e-9; t += dt) {
    double k1a, k1b, k2a, k2b, k3a, k3b, k4a, k4b;
    rate(t, x1, x2, k1a, k1b);
    rate(t + dt / 2, x1 + dt / 2 * k1a, x2 + dt / 2 * k1b, k2a, k2b);
    rate(t + dt / 2, x1 + dt / 2 * k2a, x2 + dt / 2 * k2b, k3a, k3b);
    rate(t + dt, x1 + dt * k3a, x2 + dt * k3b, k4a, k4b);
    x1 += dt / 6 * (k1a + 2 * k2a + 2 * k3a + k4a);
    x2 += dt / 6 * (k1b + 2 * k2b + 2 * k3b + k4b);
    const double tn = t + dt;
    if (tn > 50 * T) {  // after the slow state's transient (1/b1 = 22 semi-chords)
      const double cl = std::sin(omega * tn);
      const double lag = WagnerJones::lagged_cl(cl, x1, x2, w);
      peak = std::max(peak, std::abs(lag));
    }
  }
  return peak;
}

}  // namespace

// Reference: Theodorsen's function C(k) = F + iG, tabulated e.g. in Bisplinghoff, Ashley &
// Halfman, Aeroelasticity (1955), Table 5-1: k = 0.5: F = 0.5979, G = -0.1750 (|C| = 0.623);
// k = 0.1: F = 0.8319, G = -0.1723; k = 1.0: F = 0.5394, G = -0.1003. Jones' fit is within ~2 %.
TEST(UnsteadyFoilLift, JonesStateSpaceMatchesTheodorsenFunction) {
  const struct { double k, F, G; } ref[] = {{0.1, 0.8319, -0.1723}, {0.5, 0.5979, -0.1750}, {1.0, 0.5394, -0.1003}};
  for (const auto& r : ref) {
    const std::complex<double> H = jones_response(r.k);
    EXPECT_NEAR(H.real(), r.F, 0.02) << "k = " << r.k;
    EXPECT_NEAR(H.imag(), r.G, 0.02) << "k = " << r.k;
  }
}

// The time-domain states (RK4, as in the simulator) settle to the frequency response: the lag
// cuts the lift amplitude at the vessel's reduced frequency (~1) to ~55 % of quasi-steady.
TEST(UnsteadyFoilLift, IntegratedStatesReproduceTheLiftDeficiency) {
  for (double k : {0.2, 0.5, 1.0}) {
    const double expected = std::abs(jones_response(k));
    EXPECT_NEAR(simulated_amplitude_ratio(k), expected, 0.01 * expected) << "k = " << k;
  }
  EXPECT_LT(std::abs(jones_response(1.0)), 0.6);
}

// Steady flow: the lagged lift the simulator uses (WagnerJones::lagged_cl, rate1, rate2, as
// sim/dynamics.cpp calls them) equals the quasi-steady lift once the states have settled (the
// Wagner function tends to 1). The states are integrated from zero with a constant cl = 0.8
// for 400 semi-chords (18 time constants of the slow one) by RK4, as the simulator does.
TEST(UnsteadyFoilLift, SteadyFlowRecoversQuasiSteadyLift) {
  const double cl = 0.8, w = 2.0 * 0.7 / 0.48;  // 0.7 m/s on the 0.48 m chord
  double x1 = 0, x2 = 0;
  const double dt = 0.01;
  // Wagner at the start: an impulsive start carries half the lift (phi(0) = 1 - A1 - A2 = 0.5).
  EXPECT_NEAR(WagnerJones::lagged_cl(cl, 0.0, 0.0, w), 0.5 * cl, 1e-12);
  for (double t = 0; t < 400.0 / w; t += dt) {
    const double k1a = WagnerJones::rate1(cl, x1, w), k1b = WagnerJones::rate2(cl, x2, w);
    const double k2a = WagnerJones::rate1(cl, x1 + dt / 2 * k1a, w), k2b = WagnerJones::rate2(cl, x2 + dt / 2 * k1b, w);
    const double k3a = WagnerJones::rate1(cl, x1 + dt / 2 * k2a, w), k3b = WagnerJones::rate2(cl, x2 + dt / 2 * k2b, w);
    const double k4a = WagnerJones::rate1(cl, x1 + dt * k3a, w), k4b = WagnerJones::rate2(cl, x2 + dt * k3b, w);
    x1 += dt / 6 * (k1a + 2 * k2a + 2 * k3a + k4a);
    x2 += dt / 6 * (k1b + 2 * k2b + 2 * k3b + k4b);
  }
  EXPECT_NEAR(WagnerJones::lagged_cl(cl, x1, x2, w), cl, 1e-6 * cl);
  // The frequency response at k = 0 is the same statement in closed form.
  EXPECT_NEAR(std::abs(jones_response(0.0)), 1.0, 1e-12);
}

// ---- dynamic stall (SeparationLag) ------------------------------------------------------------

namespace {

// Lift coefficient history of a foil pitching alpha(t) = mean + amp sin(omega t) at reduced
// frequency k = omega c / (2U), with the lagged angle alpha_p and the separation point f
// integrated by RK4 as in the simulator. Returns {max dynamic cl, max static cl,
// max |dynamic - static|} over the last cycle.
std::array<double, 3> pitching_cycle(double k, double mean_deg, double amp_deg) {
  using wavecat::SeparationLag;
  const wavecat::FoilModelParams p;
  const wavecat::FoilCoefficientTable table(p);
  const double U = 1.0, c = 0.48, omega = 2.0 * U * k / c, T_f = 3.0;
  const double d = M_PI / 180.0;
  auto alpha = [&](double t) { return (mean_deg + amp_deg * std::sin(omega * t)) * d; };
  // y = (alpha_p, f)
  auto rate = [&](double t, const std::array<double, 2>& y) {
    return std::array<double, 2>{SeparationLag::angle_rate(y[0], alpha(t), U, c),
                                 SeparationLag::rate(y[1], table(y[0]).separation, U, c, T_f)};
  };
  const double tau = SeparationLag::kTp * c / (2.0 * U);
  const int per_cycle = static_cast<int>(std::max(2000.0, std::ceil(2.0 * M_PI / omega / (tau / 20.0))));
  const double dt = 2.0 * M_PI / omega / per_cycle;
  std::array<double, 2> y{alpha(0.0), table(alpha(0.0)).separation};
  double t = 0.0;
  std::array<double, 3> r{-1e9, -1e9, 0.0};
  auto axpy = [](const std::array<double, 2>& a, double h, const std::array<double, 2>& b) {
    return std::array<double, 2>{a[0] + h * b[0], a[1] + h * b[1]};
  };
  for (long n = 0; n < 3L * per_cycle; ++n) {
    const auto k1 = rate(t, y), k2 = rate(t + 0.5 * dt, axpy(y, 0.5 * dt, k1)),
               k3 = rate(t + 0.5 * dt, axpy(y, 0.5 * dt, k2)), k4 = rate(t + dt, axpy(y, dt, k3));
    for (int j = 0; j < 2; ++j) y[j] += dt / 6.0 * (k1[j] + 2 * k2[j] + 2 * k3[j] + k4[j]);
    t += dt;
    if (!std::isfinite(y[1])) return {NAN, NAN, NAN};
    if (n >= 2L * per_cycle) {
      const wavecat::FoilCoefficients s = table(alpha(t));
      const double cl_att = table.attached_slope() * alpha(t);
      const double cl = s.cl + SeparationLag::lift_increment(cl_att, y[1], s.separation, alpha(t));
      r[0] = std::max(r[0], cl);
      r[1] = std::max(r[1], s.cl);
      r[2] = std::max(r[2], std::abs(cl - s.cl));
    }
  }
  return r;
}

}  // namespace

// Kirchhoff's relation inverted on the table's own attached slope must give back the static
// polar: attached (f_s = 1) at small angles, separating past the stall break (~18.6 deg for the
// default foil), and cl_att K(f_s) = cl_static where 0 < f_s < 1 (to the table's resolution).
TEST(DynamicStall, StaticSeparationPointReproducesTheStaticPolar) {
  const wavecat::FoilModelParams p;
  const wavecat::FoilCoefficientTable table(p);
  const double d = M_PI / 180.0;
  EXPECT_NEAR(table(2.0 * d).separation, 1.0, 0.02);
  EXPECT_LT(table(25.0 * d).separation, 0.5);
  for (double deg : {16.0, 20.0, 24.0, -20.0}) {
    const wavecat::FoilCoefficients s = table(deg * d);
    if (s.separation <= 0.0 || s.separation >= 1.0) continue;
    const double cl_att = table.attached_slope() * deg * d;
    EXPECT_NEAR(cl_att * wavecat::SeparationLag::kirchhoff(s.separation), s.cl, 2e-3) << deg;
  }
}

// Physical facts of trailing-edge dynamic stall (McAlister, Carr & McCroskey 1978, NASA TP-1100:
// a NACA 0012 pitching through stall keeps lifting past the static maximum, and at very low
// reduced frequency the static polar is recovered). Model: SeparationLag, T_p = 1.7 and T_f = 3
// semi-chords, pitching 12 +- 10 deg. At k = 0.1 the lift peak must exceed the static one by
// more than 5 % (the model has no leading-edge vortex, which adds much of the measured 30-50 %),
// and stay below the attached-flow lift. At k = 1e-4 the loop
// collapses onto the static polar within 0.02 in cl (the stall break drops cl by 0.6 within
// 0.3 deg, so even a 0.003 deg lag shows there).
TEST(DynamicStall, PitchingThroughStallOvershootsStaticLiftAndCollapsesWhenSlow) {
  const auto fast = pitching_cycle(0.1, 12.0, 10.0);
  const auto slow = pitching_cycle(1e-4, 12.0, 10.0);
  std::cout << "[measured] k = 0.1: cl max dynamic " << fast[0] << ", static " << fast[1]
            << "; k = 1e-4: max |dynamic - static| " << slow[2] << "\n";
  ASSERT_TRUE(std::isfinite(fast[0]) && std::isfinite(slow[2]));
  EXPECT_GT(fast[0], 1.05 * fast[1]);
  const wavecat::FoilCoefficientTable table{wavecat::FoilModelParams{}};
  EXPECT_LT(fast[0], table.attached_slope() * 22.0 * M_PI / 180.0);
  EXPECT_LT(slow[2], 0.02);
}

// ---- leading-edge-vortex lift (VortexLift) ----------------------------------------------------

namespace {

// Foil pitching alpha(t) = mean + amp sin(omega t) at reduced frequency k with the static
// separation point; the vortex-lift lag y integrated by RK4. Returns {max cl with vortex lift,
// max static cl, max |vortex lift|, min vortex lift x sign(alpha)} over the third cycle.
std::array<double, 4> vortex_cycle(double k, double mean_deg, double amp_deg) {
  using wavecat::VortexLift;
  const wavecat::FoilCoefficientTable table{wavecat::FoilModelParams{}};
  const double U = 1.0, c = 0.48, omega = 2.0 * U * k / c, d = M_PI / 180.0;
  auto alpha = [&](double t) { return (mean_deg + amp_deg * std::sin(omega * t)) * d; };
  auto deficit = [&](double t) {
    const double a = alpha(t);
    return VortexLift::deficit(table.attached_slope() * a, table(a).separation, a);
  };
  auto rate = [&](double t, double y) { return VortexLift::rate(deficit(t), y, U, c); };
  const int per_cycle = 4000;
  const double dt = 2.0 * M_PI / omega / per_cycle;
  double y = deficit(0.0), t = 0.0;
  std::array<double, 4> r{-1e9, -1e9, 0.0, 1e9};
  for (long n = 0; n < 3L * per_cycle; ++n) {
    const double k1 = rate(t, y), k2 = rate(t + 0.5 * dt, y + 0.5 * dt * k1),
                 k3 = rate(t + 0.5 * dt, y + 0.5 * dt * k2), k4 = rate(t + dt, y + dt * k3);
    y += dt / 6.0 * (k1 + 2 * k2 + 2 * k3 + k4);
    t += dt;
    if (n >= 2L * per_cycle) {
      const double a = alpha(t), cs = table(a).cl, v = VortexLift::lift(deficit(t), y, a);
      r[0] = std::max(r[0], cs + v);
      r[1] = std::max(r[1], cs);
      r[2] = std::max(r[2], std::abs(v));
      r[3] = std::min(r[3], v * (a >= 0 ? 1.0 : -1.0));
    }
  }
  return r;
}

}  // namespace

// Physical facts of dynamic stall's vortex lift (McAlister, Carr & McCroskey 1978, NASA TP-1100:
// a NACA 0012 pitching 12 +- 10 deg at k = 0.1 peaks at a lift coefficient ~30-50 % above the
// static maximum; Leishman & Beddoes 1989). The model, with the STATIC separation point, must
// raise the peak above the static one by more than 5 % (measured: 7.4 %, well short of the
// experiment's 30-50 %: no shedding peak, no lagged separation), stay below the attached-flow lift at
// the top of the stroke, never push against the lift direction, and vanish in slow pitching
// (k = 1e-4: below 0.02 in cl) and in steady flow (y = deficit).
TEST(VortexLift, PitchingThroughStallAddsLiftThatVanishesWhenSlowOrSteady) {
  const auto fast = vortex_cycle(0.1, 12.0, 10.0);
  const auto slow = vortex_cycle(1e-4, 12.0, 10.0);
  std::cout << "[measured] k = 0.1: cl max with vortex " << fast[0] << ", static " << fast[1]
            << "; k = 1e-4: max |vortex lift| " << slow[2] << "\n";
  EXPECT_GT(fast[0], 1.05 * fast[1]);
  const wavecat::FoilCoefficientTable table{wavecat::FoilModelParams{}};
  EXPECT_LT(fast[0], table.attached_slope() * 22.0 * M_PI / 180.0);
  EXPECT_GE(fast[3], 0.0);
  EXPECT_LT(slow[2], 0.02);
  EXPECT_EQ(wavecat::VortexLift::lift(0.7, 0.7, 0.3), 0.0);
  EXPECT_EQ(wavecat::VortexLift::rate(0.7, 0.7, 1.0, 0.48), 0.0);
  EXPECT_LT(wavecat::VortexLift::lift(0.9, 0.2, -0.3), 0.0);  // along the lift, for alpha < 0
}
