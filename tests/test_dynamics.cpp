// Whole-model dynamics: momentum conservation in calm water, constraint closure, determinism,
// time-step convergence and no thrust without waves.
#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstring>
#include <iostream>
#include <vector>

#include "hydro/hull.hpp"
#include "multibody/planar.hpp"
#include "sim/dynamics.hpp"
#include "sim/forecast.hpp"
#include "sim/model.hpp"
#include "sim/simulator.hpp"
#include "vessel/vessel_io.hpp"

using namespace wavecat;

namespace {

CaseSpec default_case(double H, double lambda) {
  CaseSpec cs;
  load_parameter_file(default_vessel_path(), false, cs.vessel, cs.coef);
  cs.wave.height = H;
  cs.wave.wavelength = lambda;
  return cs;
}

/// x-component of the impulse of the fluid set in motion by foil pair i (Kirchhoff): the added
/// mass m33 acts on the chord-normal velocity of the mid-chord point, P = m33 v_n n.
double foil_fluid_impulse_x(const Model& m, const State& s, int i) {
  const FoilBody& f = m.foils[i];
  const Vec3 q = s.q.segment<3>(3 * (i + 1)), qd = s.qd.segment<3>(3 * (i + 1));
  const Rot2 R(q[2]);
  const Vec2 v_mid = Vec2(qd[0], qd[1]) + qd[2] * R.dapply(Vec2(f.x_mid, 0.0));
  const Vec2 n = R.normal();
  return f.m33 * n.dot(v_mid) * n[0];
}

}  // namespace

// Reference: Newton/Kirchhoff. With the circulatory foil forces and hull resistance switched off,
// still water exerts no horizontal force on the system (hydrostatics and gravity are vertical,
// the Froude-Krylov terms vanish, hinge forces and springs are internal), so the total
// x-impulse of bodies plus fluid,
//   P_x = (m_hull + m_surge_added) u_hull + sum_foils (m u_cg + m33 v_n n_x),
// is conserved: it must stay at its initial value 0 up to integration error (a non-conservative
// added-mass form, e.g. a missing Kirchhoff velocity-product term, shows up here at once as a
// force of order m33 theta' v_n ~ 100 N). The boat is started displaced (5 cm heave, foils at
// +-0.3 rad) and left to oscillate for 60 s.
// Surge bounds: with nothing resisting surge, a mean spurious force F moves the ~520 kg boat by
// F t^2 / (2 M); |x| < 2 cm over 60 s detects F of ~0.01 N. A real, bounded excursion is
// expected: shape changes of the hinged system move it by mm even in ideal flow (measured peak
// ~1 cm, settling at ~6 mm). The mean speed over the last 30 s must be below 2e-3 m/s (brief) and
// in fact below 1e-4 m/s (no drift once the motion has died down). For scale: with the Kirchhoff
// term -m33 theta' v_n along the chord dropped from dynamics.cpp (checked on a patched copy) the
// boat sails off at 0.3 m/s, 17 m in 60 s, and P_x reaches 160 kg m/s.
TEST(CalmWaterMomentum, OscillatingBoatWithoutCirculationOrResistanceDoesNotPropelItself) {
  Vessel v;
  Coefficients c;
  load_parameter_file(default_vessel_path(), false, v, c);
  BuildOptions bo;
  bo.switches.foil_circulatory = false;
  bo.switches.hull_resistance = false;
  const Model m = build_model(v, c, WaveSpec{}, bo);
  const State s0 = assemble_state(m, 0.0, m.rest_z + 0.05, m.rest_theta, m.rest_phi[0] + 0.3,
                                  m.rest_phi[1] - 0.3);
  auto impulse = [&](const State& s) {
    double P = (m.hull_mass + m.hull_surge_added_mass) * s.qd[0];
    for (int i = 0; i < 2; ++i)
      P += m.foils[i].mass * s.qd[3 * (i + 1)] + foil_fluid_impulse_x(m, s, i);
    return P;
  };
  struct Result {
    double x_max = 0, P_max = 0, fluid_max = 0, u_late = 0, phi_max = 0;
  };
  auto simulate = [&](double dt) {
    Result r;
    double u_sum = 0.0;
    long n_late = 0;
    RunOptions o;
    o.dt = dt;
    o.duration = 60.0;
    o.stop_when_steady = false;
    o.observer = [&](const State& s, const Outputs& out) {
      r.x_max = std::max(r.x_max, std::abs(s.q[0]));
      r.P_max = std::max(r.P_max, std::abs(impulse(s)));
      r.fluid_max = std::max(r.fluid_max, std::abs(foil_fluid_impulse_x(m, s, 0)));
      r.phi_max = std::max(r.phi_max, std::abs(out.phi[0]));
      if (s.t > 30.0) {
        u_sum += s.qd[0];
        ++n_late;
      }
    };
    run(m, s0, o);
    r.u_late = u_sum / static_cast<double>(n_late);
    return r;
  };
  const Result r = simulate(0.01), coarse = simulate(0.02);
  std::cout << "[measured] calm-water oscillation (dt 0.01 s): max |x| = " << r.x_max
            << " m, mean u(30-60 s) = " << r.u_late << " m/s, max |P_x| = " << r.P_max
            << " kg m/s (dt 0.02 s: " << coarse.P_max << "; fluid impulse of one foil up to "
            << r.fluid_max << " kg m/s)\n";
  ASSERT_GT(r.phi_max, 0.29);    // the foils really swung
  ASSERT_GT(r.fluid_max, 1.0);   // ... and carried fluid impulse worth checking
  // P_x is nonlinear in the state, so RK4 conserves it only to its truncation error: small, and
  // falling as dt^4 (measured factor ~16 per halving); a modelling error would not fall with dt.
  EXPECT_LT(r.P_max, 1e-6 * r.fluid_max);
  EXPECT_GT(coarse.P_max, 8.0 * r.P_max);
  EXPECT_LT(std::abs(r.u_late), 2e-3);
  EXPECT_LT(std::abs(r.u_late), 1e-4);
  EXPECT_LT(r.x_max, 0.02);
}

/// Total mechanical energy of the model in still water: kinetic energy of bodies and of the
/// added masses (hull strips: heave of the strip's section centroid; foils: chord-normal motion of
/// the mid-chord and pitch), gravity, hydrostatic potential of the strips (the integral of rho g A(h)
/// over the immersion h = kb - z_centroid, hydro/hull_strips.hpp), foil buoyancy at the centroid
/// and the hinge springs.
double calm_water_energy(const Model& m, const State& s) {
  const double rho = m.env.rho, g = m.env.g;
  const Vec3 qh = s.q.segment<3>(0), vh = s.qd.segment<3>(0);
  const Rot2 Rh(qh[2]);
  double E = 0.5 * (m.hull_mass + m.hull_surge_added_mass) * vh[0] * vh[0] +
             0.5 * m.hull_mass * vh[1] * vh[1] + 0.5 * m.hull_inertia * vh[2] * vh[2] +
             m.hull_mass * g * qh[1];
  const StripArrays& st = m.strips;
  for (int i = 0; i < st.n; ++i) {
    const PointKinematics pk = point_kinematics(qh, vh, Rh, Vec2(st.rx[i], st.rz[i] + st.kb));
    E += 0.5 * st.a33dx[i] * pk.v[1] * pk.v[1];
    // Hydrostatic potential: rho g dx * integral_0^h A(s) ds, h = kb - z_centroid (Simpson).
    const double h = st.kb - pk.p[1];
    const int N = 400;
    double integral = 0.0;
    if (h > 0.0) {
      for (int k = 0; k <= N; ++k) {
        const double w = (k == 0 || k == N) ? 1.0 : (k % 2 ? 4.0 : 2.0);
        integral += w * section_area(m.section, st.w[i], h * k / N);
      }
      integral *= h / (3.0 * N);
    }
    E += rho * g * st.dx[i] * integral;
  }
  for (int i = 0; i < 2; ++i) {
    const FoilBody& f = m.foils[i];
    const Vec3 q = s.q.segment<3>(3 * (i + 1)), qd = s.qd.segment<3>(3 * (i + 1));
    const Rot2 R(q[2]);
    const Vec2 v_mid = Vec2(qd[0], qd[1]) + qd[2] * R.dapply(Vec2(f.x_mid, 0.0));
    const double vn = R.normal().dot(v_mid);
    E += 0.5 * f.mass * (qd[0] * qd[0] + qd[1] * qd[1]) +
         0.5 * (f.inertia + f.m55) * qd[2] * qd[2] + 0.5 * f.m33 * vn * vn + f.mass * g * q[1];
    E -= rho * g * f.volume * (q[1] + R.apply(Vec2(f.x_centroid, 0.0))[1]);
    const double phi = q[2] - qh[2];
    E += 0.5 * f.stiffness * (phi - f.neutral) * (phi - f.neutral);
  }
  return E;
}

/// A 30 s calm-water run at dt = 0.01 s from s0: the largest |E - E0| (calm_water_energy), the
/// largest hinge angle and the last surge speed.
struct EnergyRun {
  double drift = 0, phi_max = 0, u_end = 0;
};
EnergyRun energy_run(const Model& m, const State& s0) {
  const double E0 = calm_water_energy(m, s0);
  EnergyRun r;
  RunOptions o;
  o.dt = 0.01;
  o.duration = 30.0;
  o.stop_when_steady = false;
  o.observer = [&](const State& s, const Outputs& out) {
    r.drift = std::max(r.drift, std::abs(calm_water_energy(m, s) - E0));
    r.phi_max = std::max({r.phi_max, std::abs(out.phi[0]), std::abs(out.phi[1])});
    r.u_end = s.qd[0];
  };
  run(m, s0, o);
  return r;
}

// Reference: energy conservation. With every dissipative term switched off (no circulatory foil
// force, no resistance, zero hull radiation and viscous heave damping, zero hinge damping, foils
// inside their stops) the calm-water model is a conservative mechanical system: strip added-mass
// forces are -d/dt(a33 v_z) on each strip, the foil forces are Kirchhoff's (fluid impulse
// m33 v_n n, Munk moment m33 v_s v_n), hydrostatics derive from a potential. The total energy
// above must then stay constant up to RK4 truncation error (measured: 1.5e-5 J of 11.7 J over
// 30 s at dt = 0.01 s). Tolerance 1e-5 of the oscillation energy; for scale, flipping the sign of
// the Munk moment in dynamics.cpp drifts by 12.7 J, dropping the Kirchhoff term -m33 theta' v_n
// along the chord by 150 J (checked by hand on patched copies).
TEST(CalmWaterEnergy, ConservativeModelKeepsTotalEnergy) {
  Vessel v;
  Coefficients c;
  load_parameter_file(default_vessel_path(), false, v, c);
  c.hull_radiation_damping = 0.0;
  c.hull_viscous_heave = 0.0;
  v.foil[0].damping = v.foil[1].damping = 0.0;
  BuildOptions bo;
  bo.switches.foil_circulatory = false;
  bo.switches.hull_resistance = false;
  const Model m = build_model(v, c, WaveSpec{}, bo);
  const double E_rest = calm_water_energy(m, rest_state(m));
  const State s0 = assemble_state(m, 0.0, m.rest_z + 0.03, m.rest_theta + 0.01,
                                  m.rest_phi[0] + 0.1, m.rest_phi[1] - 0.05);
  const double E_osc = calm_water_energy(m, s0) - E_rest;
  ASSERT_GT(E_osc, 1.0);
  const EnergyRun r = energy_run(m, s0);
  std::cout << "[measured] conservative calm water: oscillation energy " << E_osc
            << " J, max |E - E0| = " << r.drift << " J over 30 s\n";
  ASSERT_LT(r.phi_max, m.foils[0].stop_angle);  // stops never engaged
  EXPECT_LT(r.drift, 1e-5 * E_osc);
}

/// The ideal boat of the two calm-water tests below: no resistance, no hull radiation or viscous
/// damping, no hinge damping, thin-airfoil foils (cl = 2 pi alpha, no drag) with 2-D added mass
/// (foil_added_mass = 1, Theodorsen with C(k) = 1) and the energy-consistent mid-chord force
/// direction; started with 3 cm of heave, 0.01 rad of pitch and the foils deflected, then every
/// body moving at 1 m/s. E_osc is the oscillation energy before the forward speed is added.
struct IdealBoat {
  Model m;
  State s0;
  double E_osc = 0;
};
IdealBoat ideal_boat_under_way(double forward_speed_terms) {
  Vessel v;
  Coefficients c;
  load_parameter_file(default_vessel_path(), false, v, c);
  c.hull_radiation_damping = 0.0;
  c.hull_viscous_heave = 0.0;
  c.hull_forward_speed_terms = forward_speed_terms;
  c.foil_added_mass = 1.0;      // 2-D added mass, as Theodorsen's theory has it
  c.foil_force_midchord = 1.0;  // the energy-consistent force direction (the shipped calibration's)
  v.foil[0].damping = v.foil[1].damping = 0.0;
  BuildOptions bo;
  bo.switches.hull_resistance = false;
  IdealBoat b{build_model(v, c, WaveSpec{}, bo), State{}, 0.0};
  for (FoilBody& f : b.m.foils) f.polar.thin_airfoil = true;
  const double E_rest = calm_water_energy(b.m, rest_state(b.m));
  b.s0 = assemble_state(b.m, 0.0, b.m.rest_z + 0.03, b.m.rest_theta + 0.01, b.m.rest_phi[0] + 0.1,
                        b.m.rest_phi[1] - 0.05);
  b.E_osc = calm_water_energy(b.m, b.s0) - E_rest;
  for (int k = 0; k < 3; ++k) b.s0.qd[3 * k] = 1.0;
  return b;
}

// Reference: Salvesen, Tuck & Faltinsen (1970). The forward-speed terms of strip theory that come
// from the added mass, B35 = +U A33 in heave and B53 = -U A33 in pitch, are antisymmetric: a
// gyroscopic coupling, which does no work over any motion. So the conservative boat of the test
// above (with the ideal foils of IdealFoilEnergy, which turn oscillation into speed without loss),
// moving at 1 m/s with coef.hull_forward_speed_terms = 1, must keep its energy as well as it does
// without them, up to the Munk moment U^2 A33 theta, whose potential (-U^2 A33 theta^2 / 2,
// a few hundredths of a joule at 0.01 rad) the calm-water energy leaves out. Measured: max
// |E - E0| = 0.019 J of 11.7 J over 30 s (0.005 J with the terms off); with only the pitch half
// (the heave half's rate term -a33 U theta' patched out by hand) 0.149 J, with only the heave
// half 0.236 J. Tolerance 0.5 % (0.059 J), between.
TEST(CalmWaterEnergy, ForwardSpeedTermsOfStripTheoryDoNoWork) {
  IdealBoat b = ideal_boat_under_way(1.0);
  const Model& m = b.m;
  const State& s0 = b.s0;
  const double E_osc = b.E_osc;
  ASSERT_GT(E_osc, 1.0);
  const EnergyRun r = energy_run(m, s0);
  std::cout << "[measured] forward-speed terms at 1 m/s, conservative boat: oscillation energy "
            << E_osc << " J, max |E - E0| = " << r.drift << " J over 30 s, surge 1 -> " << r.u_end << " m/s\n";
  ASSERT_LT(r.phi_max, m.foils[0].stop_angle);
  EXPECT_GT(r.u_end, 1.0);  // under way throughout: the terms were exercised
  EXPECT_LT(r.drift, 0.005 * E_osc);
}

// Reference: Garrick (1936) / Theodorsen with C(k) = 1. Quasi-steady thin-airfoil lift
// (cl = 2 pi alpha, no drag, no finite span) plus 2-D added mass (foil_added_mass = 1) is
// Theodorsen's theory with the lift deficiency C(k) = 1, which leaves no energy in a wake: the
// power the foils take from the hull's oscillation all goes into thrust (propulsive efficiency
// 1), so with every other loss switched off a free boat's total mechanical energy, its surge
// kinetic energy included, stays constant while its heave and pitch die out into forward speed.
// Started at 1 m/s with 3 cm of heave and the foils deflected, 30 s at dt = 0.01 s: measured
// |E - E0| = 0.005 J, 0.04 % of the 11.7 J oscillation energy (what is left is of higher order
// in the angles and RK4's truncation), with the force direction of coef.foil_force_midchord = 1.
// With the lift perpendicular to the 3/4-chord flow (0, the built-in default up to session 16, the model of
// sessions 1-15) the chordwise force exceeds Garrick's leading-edge suction by m33 theta' Q, and
// the same run gains 1.43 J, 12 %, from nothing (asserted too); the tolerance, 1 %, lies between.
TEST(IdealFoilEnergy, MidChordForceDirectionTurnsOscillationEnergyIntoSpeedWithoutGain) {
  IdealBoat b = ideal_boat_under_way(0.0);
  Model& m = b.m;
  const State& s0 = b.s0;
  const double E_osc = b.E_osc;
  ASSERT_GT(E_osc, 1.0);
  const EnergyRun r = energy_run(m, s0);
  std::cout << "[measured] ideal thin foils: oscillation energy " << E_osc << " J, max |E - E0| = "
            << r.drift << " J over 30 s, surge 1 -> " << r.u_end << " m/s\n";
  ASSERT_LT(r.phi_max, m.foils[0].stop_angle);  // stops never engaged
  EXPECT_GT(r.u_end, 1.0);  // the oscillation's energy went into speed
  EXPECT_LT(r.drift, 0.01 * E_osc);
  // The 3/4-chord direction (the built-in default up to session 16) on the same ideal boat: energy from nothing.
  m.coef.foil_force_midchord = 0.0;
  const EnergyRun old_direction = energy_run(m, s0);
  std::cout << "[measured] the same with the 3/4-chord force direction: max |E - E0| = " << old_direction.drift << " J\n";
  EXPECT_GT(old_direction.drift, 0.05 * E_osc);
}

// Reference: the simulator projects the positions onto the hinge constraints with Newton to
// 1e-13 after every step (hinged_system.hpp). It aborts above 1e-9 m, so asserting 1e-9 alone
// could never fail without an exception; the residual must stay at round-off level, < 1e-11 m,
// over a 40 s run in H = 0.25 m waves (x travels ~70 m, so round-off in q is ~1e-14 m).
TEST(ForecastConstraints, HingeResidualStaysAtRoundOffInWaves) {
  CaseSpec cs = default_case(0.25, 8.0);
  cs.run.duration = 40.0;
  cs.run.stop_when_steady = false;
  const ForecastResult r = forecast(cs);
  std::cout << "[measured] constraint residual max = " << r.summary.constraint_residual_max
            << " m\n";
  EXPECT_LT(r.summary.constraint_residual_max, 1e-9);
  EXPECT_LT(r.summary.constraint_residual_max, 1e-11);
  EXPECT_GT(r.summary.velocity_mean, 0.1);  // it did move: the residual was exercised
}

// Reference: the model is a pure function of its inputs (no threads, no clocks, no random
// numbers), so two identical forecasts must agree bit for bit in every summary value.
TEST(ForecastDeterminism, IdenticalRunsGiveBitIdenticalSummaries) {
  CaseSpec cs = default_case(0.25, 8.0);
  cs.run.duration = 40.0;
  cs.run.stop_when_steady = false;
  const Summary a = forecast(cs).summary;
  const Summary b = forecast(cs).summary;
  auto same = [](double x, double y) { return std::memcmp(&x, &y, sizeof x) == 0; };
  EXPECT_TRUE(same(a.velocity_mean, b.velocity_mean));
  for (int i = 0; i < 2; ++i) {
    EXPECT_TRUE(same(a.thrust_mean[i], b.thrust_mean[i]));
    EXPECT_TRUE(same(a.foil_angle_min[i], b.foil_angle_min[i]));
    EXPECT_TRUE(same(a.foil_angle_max[i], b.foil_angle_max[i]));
  }
  EXPECT_TRUE(same(a.thrust_total_mean, b.thrust_total_mean));
  EXPECT_TRUE(same(a.hull_resistance_mean, b.hull_resistance_mean));
  EXPECT_TRUE(same(a.heave_amplitude, b.heave_amplitude));
  EXPECT_TRUE(same(a.pitch_amplitude, b.pitch_amplitude));
  EXPECT_TRUE(same(a.wave_period, b.wave_period));
  EXPECT_TRUE(same(a.encounter_period, b.encounter_period));
  EXPECT_TRUE(same(a.time_to_steady, b.time_to_steady));
  EXPECT_TRUE(same(a.constraint_residual_max, b.constraint_residual_max));
  EXPECT_TRUE(same(a.simulated_time, b.simulated_time));
  EXPECT_EQ(a.steady, b.steady);
  EXPECT_EQ(a.steps, b.steps);
  EXPECT_EQ(a.rhs_evaluations, b.rhs_evaluations);
  EXPECT_EQ(a.periods_averaged, b.periods_averaged);
}

// Reference: the convergence requirement: halving the DEFAULT time step (RunOptions{}.dt)
// must change the self-propelled speed by less than 0.5 % at H = 0.25 m, lambda = 8 m.
// The H = 0.25 m, lambda = 8 m case from rest is not reliably "steady" inside a short run, so both
// runs are compared on the mean hull speed over the same fixed window 120..180 s (after the 4.5 s
// wave ramp and the acceleration), recorded by the observer, rather than on the summary. (The
// window was 60..120 s up to session 16; with the mid-chord force direction, the built-in
// default since session 17, the uncalibrated boat accelerates to 1.94 m/s for ~100 s, and at
// 60..120 s the test failed: the two steps' transients differed by 0.52 %. The requirement is
// about the self-propelled speed, not the acceleration, so the window was moved past it to make
// the test measure that again: 0.0007 % at 120..180 s, and the forecasts' own answers, below,
// differ by 0.05 %. Since session 18 the built-in boat has the hull's forward-speed terms and
// sails at 2.14 m/s; the window still lies past its acceleration and the test holds.)
TEST(ForecastConvergence, SpeedChangesLessThanHalfPercentWhenTheDefaultStepIsHalved) {
  const double d = RunOptions{}.dt;
  auto window_speed = [](double dt) {
    CaseSpec cs = default_case(0.25, 8.0);
    cs.run.dt = dt;
    cs.run.duration = 180.0;
    cs.run.stop_when_steady = false;
    double sum = 0.0, t_prev = -1.0, u_prev = 0.0;
    cs.run.observer = [&](const State& s, const Outputs&) {
      if (s.t > 120.0 + 1e-9 && t_prev >= 120.0 - 1e-9)
        sum += 0.5 * (s.qd[0] + u_prev) * (s.t - t_prev);
      t_prev = s.t;
      u_prev = s.qd[0];
    };
    forecast(cs);
    return sum / 60.0;
  };
  const double v02 = window_speed(d), v01 = window_speed(0.5 * d);
  const double rel = std::abs(v01 - v02) / std::abs(v01);
  std::cout << "[measured] mean speed 120..180 s: dt " << d << " -> " << v02 << " m/s, dt/2 -> "
            << v01 << " m/s, relative difference " << 100.0 * rel << " %\n";
  EXPECT_GT(v01, 0.5);  // the boat sails
  EXPECT_LT(rel, 0.005);

  // And the forecast's own answer: both runs must reach the steady state within 360 s (they do,
  // measured; a change of the steady detection that breaks this is a regression) and agree.
  auto steady_forecast = [](double dt) {
    CaseSpec cs = default_case(0.25, 8.0);
    cs.run.dt = dt;
    return forecast(cs).summary;
  };
  const Summary s02 = steady_forecast(d), s01 = steady_forecast(0.5 * d);
  std::cout << "[measured] forecast V_C: dt " << d << " -> " << s02.velocity_mean << " (steady "
            << s02.steady << "), dt/2 -> " << s01.velocity_mean << " (steady " << s01.steady
            << ")\n";
  EXPECT_TRUE(s02.steady);
  EXPECT_TRUE(s01.steady);
  EXPECT_LT(std::abs(s01.velocity_mean - s02.velocity_mean) / s01.velocity_mean, 0.005);
}

// The same budget with the shipped calibration (what `forecast` uses by default): the forecast's
// V_C at 0.25 m / 8 m with dt and dt/2 (measured 0.8317 / 0.8315 m/s, 0.01 %, session 14;
// 0.8309 / 0.8307 m/s before).
TEST(ForecastConvergence, ShippedCoefficientsSpeedChangesLessThanHalfPercentWhenTheStepIsHalved) {
  auto v = [](double dt) {
    CaseSpec cs = default_case(0.25, 8.0);
    load_parameter_file(default_coefficients_path(), true, cs.vessel, cs.coef);
    cs.run.dt = dt;
    const Summary s = forecast(cs).summary;
    EXPECT_TRUE(s.steady) << dt;
    return s.velocity_mean;
  };
  const double d = RunOptions{}.dt;
  const double v1 = v(d), v2 = v(0.5 * d);
  std::cout << "[measured] shipped coefficients, V_C: dt " << d << " -> " << v1 << ", dt/2 -> " << v2 << " m/s\n";
  EXPECT_GT(v2, 0.3);
  EXPECT_LT(std::abs(v1 - v2) / v2, 0.005);
}

// The same budget on every cell of the paper's 4 x 4 grid (H 0.15-0.30 m, lambda 6-12 m) with the
// shipped calibration. The model has more than one periodic state in some cells, and the step
// decides which one a run settles on when the step is too coarse: at the former default 0.05 s
// six cells failed this (0.15 m / 8 m by 5.1 %, 0.20 m / 8 m by 2.3 %, 0.15 m / 6 m, 0.20 m / 6 m
// and 0.30 m / 6 m by 1.0-1.4 %), measured in session 10. At 0.025 s 15 cells are within 0.38 %
// (0.47 % with the former 0.3 % steady tolerance); 0.15 m / 6 m is at 0.75 % (0.96 %): that boat
// creeps (steady only after ~220 s) and its
// speed wanders by +-0.6 % between windows at every step (0.2266-0.2292 m/s from 0.03 to
// 0.00625 s), so 1 % is its floor, not a step effect. Hence: every cell within 1 %, and at
// most one outside 0.5 %. Session 22, the default step 0.04 s against 0.02 s with session 21's
// set: all 16 within 0.32 % (0.20 m / 6 m; 0.31 % at 0.15 m / 8 m); 0.025 s against 0.0125 s:
// worst 0.14 %.
TEST(ForecastConvergence, ShippedCoefficientsMeetTheBudgetOnAllSixteenPaperCells) {
  const double d = RunOptions{}.dt;
  double worst = 0.0;
  int outside = 0;
  for (double H : {0.15, 0.20, 0.25, 0.30})
    for (double L : {6.0, 8.0, 10.0, 12.0}) {
      auto v = [&](double dt) {
        CaseSpec cs = default_case(H, L);
        load_parameter_file(default_coefficients_path(), true, cs.vessel, cs.coef);
        cs.run.dt = dt;
        return forecast(cs).summary.velocity_mean;
      };
      const double v1 = v(d), v2 = v(0.5 * d);
      const double rel = std::abs(v1 - v2) / v2;
      worst = std::max(worst, rel);
      std::cout << "[measured] H " << H << " m, lambda " << L << " m: V_C " << v1 << " (dt), " << v2
                << " (dt/2) m/s, " << 100.0 * rel << " %\n";
      EXPECT_LT(rel, 0.01) << "H = " << H << " m, lambda = " << L << " m";
      outside += rel >= 0.005;
    }
  std::cout << "[measured] worst " << 100.0 * worst << " %, " << outside << " of 16 outside 0.5 %\n";
  EXPECT_LE(outside, 1);
}

// Reference: without waves there is nothing to flap the foils (rest state is an exact
// equilibrium), so the period-mean foil thrust must vanish; 1e-6 N is ~1e-8 of the built-in
// boat's 77 N thrust in 0.25 m waves (session 18).
TEST(ForecastStillWater, NoWavesMeansNoThrust) {
  const ForecastResult r = forecast(default_case(0.0, 8.0));
  std::cout << "[measured] still water: T_S = " << r.summary.thrust_total_mean << " N, V = "
            << r.summary.velocity_mean << " m/s\n";
  EXPECT_LT(std::abs(r.summary.thrust_total_mean), 1e-6);
  EXPECT_LT(std::abs(r.summary.thrust_mean[0]), 1e-6);
  EXPECT_LT(std::abs(r.summary.thrust_mean[1]), 1e-6);
  EXPECT_LT(std::abs(r.summary.velocity_mean), 1e-6);
}

// Steep short waves drive the foils onto their stops every period. Without sub-stepping, RK4
// threw the foil through its 2000 N m/rad stop at the forecast's former 0.125 s start-up step
// ("diverged"), and at 0.05 s it ran but gave a speed 23 % low (0.4 m / 5 m, session 9); the
// simulator sub-steps contact at <= 0.025 s, so a run at 0.05 s (the default step up to session
// 9) or at the default 0.04 s (since session 22; any --dt above 0.025 s) splits its steps there. Case: H = 0.4 m, lambda = 4 m (H/lambda = 0.1, below breaking at 1/7), where the bow
// pair of session 18's fit swings to 38.5 deg, past its 35 deg stops (until session 17 the case
// was 0.4 m / 5 m, whose foils now stay inside +-31 deg).
// Reference: the same case run from rest at 0.0125 s, where the contact is resolved without
// sub-stepping. Measured in session 18: 0.5173 / 0.5210 / 0.5172 m/s at 0.025 / 0.05 / 0.0125 s,
// all steady; 3 %: a mishandled contact changes the speed by tens of per cent or diverges.
TEST(ForecastStops, SteepShortWavesWithFoilsOnTheirStopsRunAtTheDefaultStep) {
  CaseSpec cs = default_case(0.4, 4.0);
  load_parameter_file(default_coefficients_path(), true, cs.vessel, cs.coef);
  const Summary def = forecast(cs).summary;
  CaseSpec coarse = cs;
  coarse.run.dt = 0.05;
  const Summary c = forecast(coarse).summary;
  EXPECT_GT(c.stop_substepped_steps, 0);
  cs.run.dt = 0.0125;
  cs.warm_start = false;
  const Summary fine = forecast(cs).summary;
  std::cout << "[measured] 0.4 m / 4 m: V_C " << def.velocity_mean << " m/s (default step), "
            << c.velocity_mean << " m/s (0.05 s, " << c.stop_substepped_steps
            << " sub-stepped steps), " << fine.velocity_mean << " m/s (0.0125 s)\n";
  EXPECT_GT(std::max(std::abs(def.foil_angle_max[0]), std::abs(def.foil_angle_min[0])), 35.0 * M_PI / 180.0);
  EXPECT_GT(fine.velocity_mean, 0.2);  // under way (session 21: 0.2836 / 0.2836 / 0.2833 m/s)
  EXPECT_LT(std::abs(def.velocity_mean / fine.velocity_mean - 1.0), 0.03);
  EXPECT_LT(std::abs(c.velocity_mean / fine.velocity_mean - 1.0), 0.03);
}

// The reported hull resistance is the sum of its parts: friction + wave making + added
// resistance in waves - the Froude-Krylov surge force + the surge added-mass reaction, whose mean
// vanishes at a steady speed. Checked on the steady window of the shipped model at 0.25 m / 8 m
// (measured in session 18: 15.689 + 0.153 + 15.913 - 0.628 = 31.127 N against 31.130 N; the
// tolerance, 0.02 N, is below the smallest part, so leaving out any of them fails).
TEST(HullResistance, PartsAddUpToTheReportedMeanAtSteadySpeed) {
  CaseSpec cs = default_case(0.25, 8.0);
  load_parameter_file(default_coefficients_path(), true, cs.vessel, cs.coef);
  const Summary s = forecast(cs).summary;
  ASSERT_TRUE(s.steady);
  const double parts = s.hull_friction_mean + s.hull_wave_making_mean + s.hull_added_waves_mean -
                       s.hull_froude_krylov_mean;
  EXPECT_NEAR(parts, s.hull_resistance_mean, 0.02);
  EXPECT_GT(s.hull_wave_making_mean, 0.1);
  EXPECT_GT(s.hull_friction_mean, 0.0);
  EXPECT_GT(s.hull_added_waves_mean, 0.0);
  EXPECT_LT(std::abs(s.hull_froude_krylov_mean), 0.05 * s.hull_resistance_mean);
}

// A stiff hinge damper (foil2.damping = 900 N m s/rad, inside the allowed [0, 1000]) decays at
// c / I_hinge, which at the default 0.05 s step (0.08 s in the start-up) is beyond RK4's real-axis
// stability limit: before session 6 the run diverged within 0.3 s ("foil1 hinge angle 84 deg:
// through its stop") while at 0.01 s it sailed at 0.772 m/s. The simulator now splits every step
// so that the hinge rate x substep <= 1. Reference: the same case at 0.01 s (measured 0.65078
// against 0.65101 m/s at the default step in session 18; 0.77222 / 0.77220 in session 6's
// model); 0.5 % is the time-step budget of the forecast.
TEST(ForecastStiffHinge, StiffDamperRunsAtTheDefaultStepAndMatchesASmallStep) {
  auto v = [](double dt) {
    CaseSpec cs = default_case(0.2, 8.0);
    load_parameter_file(default_coefficients_path(), true, cs.vessel, cs.coef);
    cs.vessel.foil[1].damping = 900.0;
    cs.run.dt = dt;
    const Summary s = forecast(cs).summary;
    EXPECT_TRUE(s.steady) << dt;
    return s.velocity_mean;
  };
  const double coarse = v(RunOptions{}.dt), fine = v(0.01);
  std::cout << "[measured] foil2 damping 900 N m s/rad: V_C " << coarse << " m/s (default step), "
            << fine << " m/s (0.01 s)\n";
  EXPECT_GT(fine, 0.3);
  EXPECT_LT(std::abs(coarse - fine) / fine, 0.005);
}

// A hull in a swell 50 times its length follows it (heave RAO -> 1): a 6 m / 200 m swell
// (H / lambda = 0.03, far from breaking) heaves it +-3 m. The divergence guard used to stop such
// a run at a fixed 3 m from rest and call it a divergence (session-13 audit); it now allows H/2
// more. Reference: long-wave limit of any seakeeping theory.
TEST(LongSwell, TheHullRidesASixMetreSwellWithoutBeingCalledDiverged) {
  CaseSpec cs = default_case(6.0, 200.0);
  load_parameter_file(default_coefficients_path(), true, cs.vessel, cs.coef);
  // The session-16 fit's foils lie on their +-35 deg stops for ten periods in this swell (the
  // orbital flow of +-1.7 m/s presses them there), which the simulator reports as a failed
  // design; wider stops keep this test about the hull's heave guard (measured +-3.02 m).
  cs.vessel.foil[0].stop_angle = cs.vessel.foil[1].stop_angle = 60.0 * M_PI / 180.0;
  const Summary s = forecast(cs).summary;
  EXPECT_NEAR(s.heave_amplitude, 3.0, 0.15);
}

namespace wavecat {
namespace {

// Reference: session 20, the session-18/19 shipped coefficients (variant O's fitted file, the
// same values) at 0.20 m / 6 m (calibration/README.md, "Session 20"): from rest the boat holds a
// 0.53-0.545 m/s plateau from ~120 s to ~400 s (the steady checks pass from ~160 s), then moves
// to 0.600 m/s, where it stays to 1200 s. A run to the end (simulate) must report that end state
// and say it has been steady only since the move, not average from the first passing check
// (0.582 m/s "steady after 164 s" up to session 19).
TEST(RunToTheEnd, ReportsTheLastPeriodsNotTheMeanSinceTheFirstSteadyCheck) {
  CaseSpec cs;
  load_parameter_file(default_vessel_path(), false, cs.vessel, cs.coef);
  load_parameter_file(std::string(WAVECAT_SOURCE_ROOT) + "/calibration/variants/fitted/O_forward_speed.toml", true,
                      cs.vessel, cs.coef);
  cs.wave.height = 0.20;
  cs.wave.wavelength = 6.0;
  const Model m = build_model(cs.vessel, cs.coef, cs.wave, cs.build);
  RunOptions o = cs.run;
  o.duration = 1200.0;
  o.stop_when_steady = false;
  const Summary s = run(m, rest_state(m), o);
  std::cout << "[measured] 1200 s run: V " << s.velocity_mean << " m/s over " << s.periods_averaged
            << " periods, steady since " << s.time_to_steady << " s\n";
  EXPECT_NEAR(s.velocity_mean, 0.600, 0.01);
  EXPECT_EQ(s.periods_averaged, 12);
  EXPECT_TRUE(s.steady);
  EXPECT_GT(s.time_to_steady, 450.0);  // the checks broke while the boat left the plateau
  EXPECT_LT(s.time_to_steady, 700.0);
  // The forecast (stops at its first steady window) reports the plateau.
  EXPECT_NEAR(forecast(cs).summary.velocity_mean, 0.5304, 0.005);
  // The shipped set (dynamic stall; session 21's, with the stern pair's own spring) sails
  // 0.5256 m/s there from ~120 s to the end (session 20's: 0.508 m/s from ~140 s); the wander of
  // its block means (a check now and then just over the 0.2 % tolerance) does not end the
  // steady stretch (it said "steady after 1195 s" when any failing check did).
  CaseSpec shipped = cs;
  load_parameter_file(default_coefficients_path(), true, shipped.vessel, shipped.coef);
  const Model ms = build_model(shipped.vessel, shipped.coef, shipped.wave, shipped.build);
  const Summary q = run(ms, rest_state(ms), o);
  std::cout << "[measured] shipped set, 1200 s run: V " << q.velocity_mean << " m/s, steady since "
            << q.time_to_steady << " s\n";
  EXPECT_TRUE(q.steady);
  EXPECT_NEAR(q.velocity_mean, 0.5256, 0.005);
  EXPECT_LT(q.time_to_steady, 300.0);
}

}  // namespace
}  // namespace wavecat

// Over whole periods of a steady self-propelled state the boat gains no momentum, so the mean
// foil thrust equals the mean hull resistance (at 0.01 s: 10.14 against 10.15 N in the case
// below). The period means were sampled once a step, so a foil slamming its stop, which the
// simulator resolves in substeps, was missed by the means: at the default step the thrust came
// out 15 % above the resistance (11.67 against 10.13 N, session-22 probe). The means now
// integrate over the substeps: 10.32 against 10.06 N (2.6 %). Case: 0.20 m / 7 m with the bow
// foil at 1.1 m, whose stern pair swings to -37 deg past its 35 deg stops. 5 %: above the
// sampling error of the smooth parts, below the 15 % of once-a-step sampling.
TEST(PeriodMeans, IntegrateOverStopSubstepsSoThrustBalancesResistance) {
  CaseSpec cs = default_case(0.20, 7.0);
  load_parameter_file(default_coefficients_path(), true, cs.vessel, cs.coef);
  cs.vessel.foil[0].x = 1.1;
  const Summary s = forecast(cs).summary;
  ASSERT_TRUE(s.steady);
  ASSERT_GT(s.stop_substepped_steps, 0);
  ASSERT_LT(s.foil_angle_min[1], -cs.vessel.foil[1].stop_angle);  // in contact (the test's premise)
  std::cout << "[measured] T_S " << s.thrust_total_mean << " N, R_hull " << s.hull_resistance_mean << " N\n";
  EXPECT_NEAR(s.thrust_total_mean, s.hull_resistance_mean, 0.05 * s.hull_resistance_mean);
  EXPECT_TRUE(force_balance_note(s, false).empty());
}

// The warning of force_balance_note: named means and a remedy when the means of a steady free
// run are more than 10 % apart; nothing when they balance, when the run is towed (the carriage
// takes the difference) or not steady, or in still water.
TEST(PeriodMeans, AnUnbalancedSteadyRunIsFlagged) {
  Summary s;
  s.steady = true;
  s.wave_period = 2.26;
  s.thrust_total_mean = 67.26;
  s.hull_resistance_mean = 47.69;
  const std::string note = force_balance_note(s, false);
  EXPECT_NE(note.find("T_S 67.26 N against hull resistance R_hull 47.69 N"), std::string::npos) << note;
  EXPECT_NE(note.find("smaller --dt"), std::string::npos) << note;
  EXPECT_TRUE(force_balance_note(s, true).empty());
  Summary balanced = s;
  balanced.hull_resistance_mean = 64.0;  // 4.9 % apart
  EXPECT_TRUE(force_balance_note(balanced, false).empty());
  Summary unsteady = s;
  unsteady.steady = false;
  EXPECT_TRUE(force_balance_note(unsteady, false).empty());
  Summary still = s;
  still.wave_period = std::nan("");
  EXPECT_TRUE(force_balance_note(still, false).empty());
}

// The hull's own fast rates split steps as a stiff hinge's do (Model::hull_rate). Heavy radiation
// damping (coef.hull_radiation_damping = 20, in range) decays the heave at ~23 /s; at --dt 0.2
// the run used to end on a wrong state without an error (0.907 against 0.411 m/s at 0.01 s, thrust
// 567 against 22 N; session-22 probe). Reference: the same case at 0.01 s (0.4112 m/s, measured
// in session 22; 0.4114 at 0.2 s with the split). The shipped hull (6.1 /s) splits no step at
// the default step or the 0.08 s start-up, so the shipped forecasts are unchanged.
TEST(ForecastStiffHull, HeavyRadiationDampingRunsAtTheLongestStepAndMatchesASmallStep) {
  CaseSpec cs = default_case(0.25, 8.0);
  load_parameter_file(default_coefficients_path(), true, cs.vessel, cs.coef);
  const Model shipped = build_model(cs.vessel, cs.coef, cs.wave, cs.build);
  EXPECT_LT(0.08 * shipped.hull_rate, 1.0);
  EXPECT_GT(shipped.hull_rate, shipped.heave_natural_omega - 1e-12);
  cs.coef.hull_radiation_damping = 20.0;
  auto v = [&](double dt) {
    CaseSpec c = cs;
    c.run.dt = dt;
    const Summary s = forecast(c).summary;
    EXPECT_TRUE(s.steady) << dt;
    return s.velocity_mean;
  };
  const double coarse = v(kMaxTimeStep), fine = v(0.01);
  std::cout << "[measured] radiation damping x20: V_C " << coarse << " m/s (dt 0.2 s), " << fine << " m/s (0.01 s)\n";
  EXPECT_GT(fine, 0.3);
  EXPECT_LT(std::abs(coarse - fine) / fine, 0.005);
}
