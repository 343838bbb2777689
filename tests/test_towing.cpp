// Towing-tank mode (ModelSwitches::tow_speed): the hull is held at a given surge speed.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>

#include "hydro/foil.hpp"
#include "hydro/hull.hpp"
#include "sim/dynamics.hpp"
#include "sim/forecast.hpp"
#include "vessel/vessel_io.hpp"

namespace {

wavecat::CaseSpec towed_case(double H, double V) {
  wavecat::CaseSpec cs;
  wavecat::load_parameter_file(wavecat::default_vessel_path(), false, cs.vessel, cs.coef);
  cs.wave.height = H;
  cs.wave.wavelength = 8.0;
  cs.build.switches.tow_speed = V;
  cs.run.duration = 40.0;
  return cs;
}

// The std::invalid_argument message of a forecast expected to be refused ("" if it ran).
std::string refusal_of(const wavecat::CaseSpec& cs) {
  try {
    wavecat::forecast(cs);
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "";
}

}  // namespace

// Reference: calm-water resistance by hand, R = 1/2 rho S V^2 C_F(Re) (1 + k) + 2 R_W(V), with
// the ITTC-1957 line, the model's wetted surface and Michell table — the towed hull must feel
// exactly that (no waves: no added resistance, no Froude-Krylov), and the level foils at zero
// incidence only their section drag, 1/2 rho V^2 S c_d(0) each (c_d(0) = 0.0079, Sheldahl &
// Klimas 1981 at Re = 3.6e5; zero lift, so no induced drag).
TEST(Towing, StillWaterResistanceIsFrictionPlusWaveMakingAndFoilsFeelSectionDrag) {
  const double V = 1.0;
  wavecat::CaseSpec cs = towed_case(0.0, V);
  const wavecat::Model m = wavecat::build_model(cs.vessel, cs.coef, cs.wave, cs.build);
  const wavecat::ForecastResult r = wavecat::forecast(cs);
  // The carriage is a stiff damper (K/M = 30 /s): it lags by R/K, a few mm/s.
  EXPECT_NEAR(r.summary.velocity_mean, V, 0.005 * V);
  // The two ingredients the hand formula shares with the model, pinned independently: the
  // ITTC-1957 line C_F = 0.075 / (log10 Re - 2)^2 at round Reynolds numbers (log10 = 6, 7 exactly),
  // and the wetted surface of the two demihulls, 5.56337 m^2 from a 2000 x 4000-point integral
  // of the Wigley-family girth (waterline exponent 1.33, parabolic sections, B 0.5 m, T 0.3 m,
  // L 4 m; computed outside the code), which the model's 24 strips reproduce within 0.1 %.
  EXPECT_NEAR(wavecat::ittc57_cf(1e6), 0.0046875, 1e-10);
  EXPECT_NEAR(wavecat::ittc57_cf(1e7), 0.003, 1e-10);
  EXPECT_NEAR(m.wetted_surface, 5.56337, 0.001 * 5.56337);
  const double rho = m.env.rho;
  const double Vm = r.summary.velocity_mean;
  const double Re = Vm * cs.vessel.hull.length / m.env.nu;
  const double Rf = 0.5 * rho * m.wetted_surface * Vm * Vm * wavecat::ittc57_cf(Re) * (1.0 + cs.coef.form_factor);
  const double Rw = 2.0 * m.wave_resistance->resistance(Vm, rho);
  EXPECT_NEAR(r.summary.hull_resistance_mean, Rf + Rw, 0.01 * (Rf + Rw));
  const double cd0 = wavecat::naca0012_section(0.0).cd;
  for (int i = 0; i < 2; ++i) {
    const double Dfoil = 0.5 * rho * Vm * Vm * m.foils[i].area * cd0;
    EXPECT_NEAR(r.summary.thrust_mean[i], -Dfoil, 0.05 * Dfoil) << "foil " << i + 1;
  }
}

// Energy: a free boat in still water started at 1 m/s must slow down — the foils cannot flutter
// it forward (before the non-circulatory pitch damping was added, the quasi-steady model did:
// it accelerated itself to 2 m/s). Reference: energy conservation; Theodorsen's C(k) = 1 forces
// are energy-neutral, drag and hull friction dissipate. The foils start deflected 25 deg on their
// springs and moving at 1 m/s with the boat, so the energy available is the boat's kinetic energy,
// the kinetic energy of the foils' added mass (m33 (u sin 25 deg)^2 / 2 per pair: ~51 J, from the
// session-12 review) and the hull's surge added mass, and the springs' strain energy (19 J). A
// foil swinging back is a pitching stroke that may turn some of it into thrust: the dynamic-stall
// foil, whose lagged lift deficit also lowers its induced drag since session 12 (separation drag
// is not modelled in that variant, hydro/foil.hpp SeparationLag), reaches 1.033 m/s at 0.6 s,
// and since session 17 the quasi-steady foil with its lift on the mid-chord flow (the built-in
// default now, coef.foil_force_midchord = 1: Garrick's leading-edge suction) does too, 1.016 m/s
// after 1 s (+8 J of the springs' 19 J; with the 3/4-chord direction it gained nothing).
// So the bound is the energy: the boat's dry-mass kinetic energy never exceeds that initial total,
// over the whole run, and the boat keeps slowing down.
TEST(Towing, FreeBoatInStillWaterSlowsDownAndNeverSpeedsUp) {
  for (double ds : {0.0, 1.0}) {
  SCOPED_TRACE(ds > 0 ? "dynamic stall on" : "quasi-steady stall");
  wavecat::CaseSpec cs = towed_case(0.0, 0.0);
  // Also with the dynamic stall model: a lagged separation point gives hysteresis loops in
  // lift, which can feed energy into a pitching foil (stall flutter); in still water it must not
  // propel the boat.
  cs.coef.foil_dynamic_stall = ds;
  cs.build.switches.tow_speed = std::numeric_limits<double>::quiet_NaN();
  const wavecat::Model m = wavecat::build_model(cs.vessel, cs.coef, cs.wave, cs.build);
  // Start with the foils pitched 25 deg nose-down on their hinges, moving at 1 m/s, and (for the
  // dynamic stall model) with their flow fully separated (f = 0, as after a stall): the hinge
  // springs swing them back through the stall range while the separation point lags behind,
  // which is where a hysteresis loop could pump energy.
  wavecat::State s = wavecat::assemble_state(m, 0.0, m.rest_z, m.rest_theta, 25.0 * M_PI / 180.0,
                                             25.0 * M_PI / 180.0);
  for (int b = 0; b < 3; ++b) s.qd[3 * b] = 1.0;
  if (ds > 0.0) s.aero[4] = s.aero[5] = 0.0;
  double f_end = 0.0;
  wavecat::RunOptions o;
  o.duration = 60.0;
  o.stop_when_steady = false;
  double u_end = 0.0, u_max = 0.0, u_max_after_1s = 0.0;
  o.observer = [&](const wavecat::State& st, const wavecat::Outputs&) {
    u_end = st.qd[0];
    u_max = std::max(u_max, st.qd[0]);
    if (st.t > 1.0) u_max_after_1s = std::max(u_max_after_1s, st.qd[0]);
    f_end = std::min(st.aero[4], st.aero[5]);
  };
  wavecat::run(m, s, o);
  const double phi0 = 25.0 * M_PI / 180.0, u0 = 1.0;
  double mass = cs.vessel.hull.mass, energy0 = 0.5 * m.hull_surge_added_mass * u0 * u0;
  for (int i = 0; i < 2; ++i) {
    mass += cs.vessel.foil[i].mass;
    const double vn = u0 * std::sin(phi0);  // the foil's velocity normal to its chord
    energy0 += 0.5 * m.foils[i].m33 * vn * vn +
               0.5 * wavecat::hinge_stiffness_multiplier(cs.coef, i) * cs.vessel.foil[i].stiffness * phi0 * phi0;
  }
  energy0 += 0.5 * mass * u0 * u0;
  EXPECT_LT(0.5 * mass * u_max * u_max, energy0) << "u_max = " << u_max;
  // The stroke's gain is a few percent of speed, far below the energy bound's ~1.1 m/s.
  EXPECT_LT(u_max_after_1s, 1.05);
  EXPECT_LT(u_end, 0.3);   // and keeps slowing down (friction at low Re)
  // and the flow reattaches once the foils are back at small angles (Kirchhoff f -> 1).
  if (ds > 0.0) EXPECT_GT(f_end, 0.95);
  }
}

// Waves give the boat held at 0.7 m/s a forward foil thrust (the paper's propulsion mechanism)
// of tens of newtons that grows faster than linearly with wave height: for a linear foil response
// the thrust goes as H^2 (ratio 2.78 from 0.15 to 0.25 m), stall and the hinge's give saturate
// it somewhat. Measured with the uncalibrated defaults (`forecast --coefficients none --tow-speed
// 0.7`): 16.2 and 39.4 N (ratio 2.43) since session 17's mid-chord default, 21.4 and 52.8 N
// (2.46) with the 3/4-chord direction's spurious chordwise force before; the CFD's
// self-propelled T_S at 0.15 / 0.25 m, 8 m is 35.7 / 66.0 N (Table 9, at lower speeds). A ratio
// near 1.67 (linear in H) would mean the thrust mechanism had saturated.
TEST(Towing, FoilThrustIsPositiveInWavesAndGrowsWithHeight) {
  const double t15 = wavecat::forecast(towed_case(0.15, 0.7)).summary.thrust_total_mean;
  const double t25 = wavecat::forecast(towed_case(0.25, 0.7)).summary.thrust_total_mean;
  EXPECT_GT(t15, 10.0);
  EXPECT_GT(t25, 2.0 * t15);
  EXPECT_LT(t25, 2.78 * t15);  // not faster than the linear response's H^2
}

// The drift-force speed factors (Fujii-Takahashi 1 + C_U Fn, STAwave-2's a2(Fn)) are written for
// a bow meeting the waves. Reference: Faltinsen's short-wave asymptote, whose speed term changes
// sign with the direction of travel relative to the waves. Held at speed in 6 m waves with the
// radiated-energy term off: in head seas the drift force grows with speed; in following seas it
// falls, to zero once both factors reach their floor (a2 at Fn = -0.043, i.e. 0.27 m/s for this
// 4 m hull). Before, both used |u| and a following-sea boat was pushed forward harder the faster
// it went.
TEST(Towing, DriftForceGrowsWithSpeedIntoTheWavesAndFallsWithThem) {
  auto added = [](wavecat::Heading h, double V) {
    wavecat::CaseSpec cs = towed_case(0.25, V);
    wavecat::load_parameter_file(wavecat::default_coefficients_path(), true, cs.vessel, cs.coef);
    cs.coef.added_resistance_motion = 0.0;
    cs.wave.wavelength = 6.0;
    cs.wave.heading = h;
    return wavecat::forecast(cs).summary.hull_added_waves_mean;  // N, + aft
  };
  const double head0 = added(wavecat::Heading::Head, 0.01), head1 = added(wavecat::Heading::Head, 1.0);
  EXPECT_GT(head0, 1.0);
  EXPECT_GT(head1, 3.0 * head0);
  const double fol0 = added(wavecat::Heading::Following, 0.01);
  EXPECT_LT(fol0, -1.0);                                    // along the waves: forward
  EXPECT_NEAR(fol0, -head0, 0.2 * head0);                    // nearly at rest: same size
  EXPECT_EQ(added(wavecat::Heading::Following, 0.6), 0.0);   // both factors at their floor
}

// Reference: Garrick (1936) / Theodorsen: the lift deficiency C(k) of unsteady thin-airfoil theory
// lowers a heaving foil's thrust at reduced frequency k = omega c / (2U) ~ 1.6 (0.15 m / 8 m waves
// towed at 0.5 m/s) to ~0.3 of the quasi-steady value, but keeps it positive. The session-12
// audit found the Wagner/Jones variant (coef.foil_unsteady = 1) giving the bow foil -0.6 N against
// +12.2 N quasi-steady: only the lift was lagged, its induced drag stayed that of the larger
// quasi-steady lift (FoilCirculatoryForce.AddedLiftCarriesTheInducedDragOfTheTotalLift).
TEST(Towing, UnsteadyLiftKeepsAPositiveThrustBelowTheQuasiSteadyOne) {
  wavecat::CaseSpec cs = towed_case(0.15, 0.5);
  wavecat::load_parameter_file(wavecat::default_coefficients_path(), true, cs.vessel, cs.coef);
  cs.run.duration = 120.0;
  const double qs = wavecat::forecast(cs).summary.thrust_mean[0];
  cs.coef.foil_unsteady = 1.0;
  const double us = wavecat::forecast(cs).summary.thrust_mean[0];
  // Session 16 (shipped fit with the mid-chord force direction): measured 7.71 and 7.00 N
  // (0.91 x; until session 15, with the 3/4-chord direction's spurious chordwise force in both,
  // 12.2 and 4.0 N, 0.33 x). Garrick's ~0.3 is for a foil in pure heave; this foil pitches
  // passively, and the lagged lift changes its pitch response too, so only the order holds: the
  // lift deficiency lowers the thrust, and keeps it positive.
  EXPECT_GT(qs, 5.0);
  EXPECT_GT(us, 0.1 * qs);
  EXPECT_LT(us, qs);
}

// Reference: the session-21 review. Towed in following 8 m waves at their celerity (3.534 m/s;
// the carriage holds ~3.47 m/s, so the waves overtake the hull every ~200 s), a 360 s run
// completes no whole encounter period after the ramp, and the error said it was "too short ...
// (needs more than ~10 s ... whole periods of ~2.26 s)": the wave period, not the encounter
// period that made it too short. It now names the measured encounter period.
TEST(Towing, NearTheCelerityTheTooShortErrorNamesTheEncounterPeriod) {
  wavecat::CaseSpec cs = towed_case(0.25, 3.534);
  // The shipped coefficients, as `forecast` runs it (with the built-in ones the carriage holds
  // 3.515 m/s and the waves stop passing altogether: WaveLocked, tests/test_envelope.cpp).
  wavecat::load_parameter_file(wavecat::default_coefficients_path(), true, cs.vessel, cs.coef);
  cs.wave.heading = wavecat::Heading::Following;
  cs.run.duration = 360.0;
  const std::string m = refusal_of(cs);
  ASSERT_FALSE(m.empty()) << "expected the too-short refusal";
  EXPECT_NE(m.find("the boat moves nearly with the waves, so its encounter periods last ~"), std::string::npos) << m;
  EXPECT_EQ(m.find("needs more than ~10 s"), std::string::npos) << m;
  // A short run in which not one encounter period completes (3.3 m/s: ~24 s periods, 20 s run)
  // names the time since the ramp as a lower bound.
  cs.build.switches.tow_speed = 3.3;
  cs.run.duration = 20.0;
  const std::string m20 = refusal_of(cs);
  ASSERT_FALSE(m20.empty()) << "expected the too-short refusal";
  EXPECT_NE(m20.find("encounter periods last more than 15 s"), std::string::npos) << m20;
}

// Reference: the short-wave limit of the mean wave force (Faltinsen et al. 1980): total
// reflection at a wall as wide as both bows, 1/2 rho g zeta^2 (2 B), times the forward-speed
// factor 1 + 2 omega U / g. The fitted empirical correlation grows as (L / lambda)^2.5 beyond its
// data (lambda / L = 1.5-3) and, uncapped, gave 162 N in 0.05 m waves of 0.5 m at 0.5 m/s (the
// limit there is 6.7 N; session-21 review). Now it is capped at that limit; the reflection term
// beside it (Fujii-Takahashi, with the bow's bluntness) is smaller still, so the total stays
// below twice the limit.
TEST(Towing, AddedResistanceInShortWavesStaysBelowTheReflectionLimit) {
  const double U = 0.5, rho = 1025.0, g = 9.81;
  for (const auto& [H, lambda] : {std::pair{0.05, 0.5}, std::pair{0.1, 1.0}, std::pair{0.25, 2.0}}) {
    wavecat::CaseSpec cs = towed_case(H, U);
    wavecat::load_parameter_file(wavecat::default_coefficients_path(), true, cs.vessel, cs.coef);
    cs.wave.wavelength = lambda;
    const double k = 2.0 * M_PI / lambda, omega = std::sqrt(g * k);  // deep water
    const double zeta = 0.5 * H;
    const double limit = 0.5 * rho * g * zeta * zeta * 2.0 * cs.vessel.hull.beam * (1.0 + 2.0 * omega * U / g);
    const wavecat::ForecastResult r = wavecat::forecast(cs);
    SCOPED_TRACE("H = " + std::to_string(H) + " m, lambda = " + std::to_string(lambda) + " m");
    EXPECT_GT(r.summary.hull_added_waves_mean, 0.0);
    EXPECT_LT(r.summary.hull_added_waves_mean, 2.0 * limit) << "limit " << limit << " N";
  }
}

// Reference: the towed run at a small step (0.0125 s). The carriage is a speed spring decaying at
// 30 /s, beyond RK4's stability limit (2.79 / step) for steps above 0.093 s: before session 22,
// --dt 0.1 ran "steady" with the carriage at 0.704 m/s instead of the set 0.6 and a hull
// resistance of -30 N, and 0.2 s diverged. The simulator now splits such steps for the carriage.
// Measured: 0.60030 m/s, 36.400 / 31.989 N at 0.0125 s; 36.401 / 31.983 N at 0.1 s; 36.402 /
// 31.964 N at 0.2 s (the foils still at the coarse step). 0.5 %: the forecast's time-step budget.
TEST(Towing, TheCarriageStaysStableAtTheLongestAllowedSteps) {
  wavecat::CaseSpec cs = towed_case(0.25, 0.6);
  wavecat::load_parameter_file(wavecat::default_coefficients_path(), true, cs.vessel, cs.coef);
  cs.run.duration = 120.0;
  cs.run.dt = 0.0125;
  const wavecat::Summary ref = wavecat::forecast(cs).summary;
  for (const double dt : {0.1, wavecat::kMaxTimeStep}) {
    cs.run.dt = dt;
    const wavecat::Summary s = wavecat::forecast(cs).summary;
    SCOPED_TRACE("dt = " + std::to_string(dt));
    EXPECT_NEAR(s.velocity_mean, 0.6, 0.005 * 0.6);
    EXPECT_NEAR(s.thrust_total_mean, ref.thrust_total_mean, 0.005 * ref.thrust_total_mean);
    EXPECT_NEAR(s.hull_resistance_mean, ref.hull_resistance_mean, 0.005 * ref.hull_resistance_mean);
  }
}
