// The forecast's warm start (coarse-step start-up, then the requested step) must land on the
// same steady state as a plain run from rest at the requested step, in every cell of the
// paper's 4 x 4 grid (Table 7: H = 0.15-0.30 m, lambda = 6-12 m). The dynamics can have more
// than one steady branch (a stalled start-up branch at ~0.05 m/s exists for soft hinge springs),
// so this is checked, not assumed.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <iostream>

#include "support/shipped_case.hpp"

namespace {

// The shipped calibration: what `forecast` uses by default, and the set with the most branch
// structure (two stable speeds in some cells).
wavecat::CaseSpec grid_case(double H, double L) { return wavecat_test::shipped_case(H, L); }

}  // namespace

// Tolerance: other stable states differ by 5 % to tens of per cent (measured: 0.231 / 0.242 m/s
// at 0.15 m / 8 m with the shipped fit and a 1.5x start-up; with the previous fit 0.46 / 0.64 m/s
// at 0.20 m / 8 m and 0.63 / 0.89 at 0.25 m / 6 m); within a state the speed keeps a slow wander
// or creep (up to ~2 % between averaging windows, 1.8 % at 0.30 m / 6 m, ~0.2 % elsewhere,
// measured), so 2.5 % separates "same steady state" from "another state".
TEST(WarmStart, ReachesTheSameSteadyStateAsARunFromRestOnThePaperGrid) {
  int close = 0;
  double worst = 0.0;
  for (double H : {0.15, 0.20, 0.25, 0.30}) {
    for (double L : {6.0, 8.0, 10.0, 12.0}) {
      wavecat::CaseSpec cs = grid_case(H, L);
      cs.warm_start = true;
      const double warm = wavecat::forecast(cs).summary.velocity_mean;
      cs.warm_start = false;
      const double cold = wavecat::forecast(cs).summary.velocity_mean;
      ASSERT_GT(std::abs(cold), 0.01) << "H=" << H << " L=" << L;
      const double rel = std::abs(warm / cold - 1.0);
      EXPECT_LT(rel, 0.025) << "H=" << H << " lambda=" << L << ": warm " << warm << " cold " << cold;
      if (rel < 0.005) ++close;
      worst = std::max(worst, rel);
    }
  }
  std::cout << "[measured] warm against cold: " << close << " of 16 within 0.5 %, worst "
            << 100.0 * worst << " %\n";
  // Most cells agree to the 0.5 % convergence budget, not just to the branch tolerance: 15 of 16
  // at the 0.04 s default step (worst 0.68 %, 0.15 m / 8 m, a creeping cell whose run from rest
  // at 0.04 s is 0.36 % from the 0.0125 s answer; session 22), 16 of 16 at 0.025 s (worst 0.20 %
  // with session 21's set; 0.45 % in session 10); at 0.05 s in session 10 it was 13 of 16
  // (worst 1.8 %, the wandering cells). 15 leaves one cell for the wander.
  EXPECT_GE(close, 15);
}

// The warm start is cheaper than the run from rest it replaces (fewer right-hand sides).
TEST(WarmStart, NeedsFewerRightHandSideEvaluationsThanARunFromRest) {
  wavecat::CaseSpec cs = grid_case(0.25, 8.0);
  const long warm = wavecat::forecast(cs).summary.rhs_evaluations;
  cs.warm_start = false;
  const long cold = wavecat::forecast(cs).summary.rhs_evaluations;
  EXPECT_LT(warm, cold);
}

// The start-up's coarser step must not make a case fail that the requested step can run. Before
// session 22 a forecast whose 0.08 s start-up diverged failed at every --dt from 0.025 to 0.1 s
// at the same time (all start up at 0.08 s), so a smaller --dt did not help until the start-up
// step itself was small enough. Now the forecast runs from rest at the requested step when the
// start-up diverges. Case: a light hull with a 2 m beam (hull.mass = 50 kg, hull.beam = 2 m, both
// in range), whose start-up diverges at 0.08 s (foil through its stop) while 0.025 s runs; it is
// pushed backward by its huge added resistance. Reference: the same case at 0.01 s (-0.3834 m/s,
// measured in session 22; -0.3788 at 0.025 s); 2 % separates "the same state" from another one.
TEST(WarmStart, ADivergingStartUpFallsBackToARunFromRestAtTheRequestedStep) {
  wavecat::CaseSpec cs = grid_case(0.25, 8.0);
  cs.vessel.hull.mass = 50.0;
  cs.vessel.hull.beam = 2.0;
  cs.run.dt = 0.025;
  {
    // The start-up alone (its step and criterion, as forecast() runs it) diverges.
    const wavecat::Model m = wavecat::build_model(cs.vessel, cs.coef, cs.wave, cs.build);
    wavecat::RunOptions coarse = cs.run;
    coarse.dt = 0.08;
    coarse.steady_tolerance = wavecat::kStartupSteadyTolerance;
    EXPECT_THROW(wavecat::run(m, wavecat::rest_state(m), coarse), wavecat::SimulationDiverged);
  }
  const wavecat::Summary s = wavecat::forecast(cs).summary;
  cs.run.dt = 0.01;
  const wavecat::Summary fine = wavecat::forecast(cs).summary;
  std::cout << "[measured] light wide hull: V_C " << s.velocity_mean << " m/s (0.025 s), "
            << fine.velocity_mean << " m/s (0.01 s)\n";
  EXPECT_LT(fine.velocity_mean, -0.1);
  EXPECT_NEAR(s.velocity_mean, fine.velocity_mean, 0.02 * std::abs(fine.velocity_mean));
}

// The fine phase starts where the start-up stopped, up to one start-up step past an encounter
// period boundary. Its periods must still be whole: over N whole periods the encounter phase
// omega t + k x (head seas) gains 2 pi N, so the mean encounter period equals 2 pi / (omega + k V_C)
// with V_C the window's mean speed (to the O(dt^2) difference between the trapezoidal mean of u and
// RK4's x; 1e-7 measured). Until session 23 the fine phase counted the part-period before its first
// boundary as a period, inside the window whenever the first check passed: at 0.25 m / 8 m the
// mean encounter period was 1.89094 s against 1.89475 s from the speed (2e-3 off; probe), and
// 0.20 m / 6 m, whose first check failed, was right.
TEST(WarmStart, FinePhaseAveragesWholeEncounterPeriods) {
  for (double H : {0.25, 0.15}) {
    const double L = 8.0;
    const wavecat::Summary s = wavecat::forecast(grid_case(H, L)).summary;
    ASSERT_TRUE(s.steady) << H;
    const double k = 2.0 * M_PI / L, omega = 2.0 * M_PI / s.wave_period;
    const double doppler = 2.0 * M_PI / (omega + k * s.velocity_mean);
    EXPECT_NEAR(s.encounter_period / doppler, 1.0, 1e-5) << "H = " << H << " m: " << s.encounter_period
                                                        << " s against " << doppler << " s";
  }
}

// The divergence check measures heave from the static equilibrium, not from where the fine
// phase starts: a hull riding an 8 m / 1000 m swell heaves by +-4 m, and a fine phase started near
// a crest "diverged" at 7 m from there at t = 389 s until session 23 (probe; the limit is 3 m
// beyond H/2). The run from rest, and `simulate` to 800 s, were fine.
TEST(WarmStart, FinePhaseMeasuresHeaveFromRest) {
  wavecat::CaseSpec cs = grid_case(8.0, 1000.0);
  cs.wave.depth = 10000.0;
  cs.run.duration = 700.0;
  const wavecat::Summary s = wavecat::forecast(cs).summary;  // throws SimulationDiverged before
  EXPECT_NEAR(s.heave_amplitude, 4.0, 0.05);  // the hull follows the swell (kH/2 = 0.025)
}
