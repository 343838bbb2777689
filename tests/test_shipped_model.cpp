// Regression pins of the shipped model: the bundled vessel with calibration/coefficients.toml, as
// `wavecat forecast` runs it. Every other test checks a physical law or a published value on a
// piece of the model; these check the assembled product's answer, so that a change anywhere in
// the physics (a friction constant 2 % off, a lift lag term dropped) that the piece-wise tests
// let through still shows here. A deliberate model change must update the calibration and these
// numbers together (measured in session 10 with the 0.025 s default step, the 0.2 % steady
// tolerance and the calibration refitted at that step; re-measured in session 14 after the hull
// and foil physics fixes and their refit, in session 15 after the surge diffraction force and
// its refit, and in session 16 after the foils' force direction was corrected and the
// vortex-lift start-up model went into the fit, in session 17 after the Michell table's
// finer speed grid and the refit, and in session 18 when the hull's forward-speed terms of strip
// theory went into the shipped model and its fit, in session 20 when dynamic stall did, and in
// session 21 when the stern pair got its own hinge spring; in session 22 the default step
// became 0.04 s and the start-up criterion 1 %, which moved these by 0.01-0.07 %, and in session
// 23 the forecast's fine phase averaged whole encounter periods (its first one had been short by
// up to a start-up step), which moved them by 0.0001-0.06 %;
// calibration/REPORT.md lists the same cells).
#include <gtest/gtest.h>

#include "support/shipped_case.hpp"

using wavecat_test::shipped_case;

// Tolerance 0.5 %: the time-step convergence budget of a forecast (sim/simulator.hpp RunOptions);
// round-off-level changes moved these cells by < 1e-6 (docs/development-log.md, Speed), while a 2 % change of
// the ITTC friction constant moved 0.25 m / 8 m by 0.5 % (0.8309 -> 0.8266 m/s, session-13 fit) and any change
// of the foil or added-resistance physics by more. The four cells span the calibrated grid:
// the paper's reference cell, the short-wave and long-wave corners and the slow H = 0.15 m row
// (CFD Table 11 for comparison: 0.69, 0.53, 0.49, 0.17 m/s).
TEST(ShippedModel, ForecastSpeedsAreThoseOfTheShippedCalibration) {
  const struct { double H, L, V, T; } pins[] = {
      {0.25, 8.0, 0.6876175214, 37.5648},
      {0.20, 6.0, 0.5246909348, 32.9711},
      {0.30, 12.0, 0.5141072619, 19.1763},
      {0.15, 10.0, 0.1983688991, 4.14776},
  };
  for (const auto& p : pins) {
    const wavecat::ForecastResult r = wavecat::forecast(shipped_case(p.H, p.L));
    SCOPED_TRACE("H = " + std::to_string(p.H) + " m, lambda = " + std::to_string(p.L) + " m");
    EXPECT_TRUE(r.summary.steady);
    EXPECT_NEAR(r.summary.velocity_mean, p.V, 0.005 * p.V);
    // Total foil thrust: its steady mean equals R_hull, a second route to the same balance.
    EXPECT_NEAR(r.summary.thrust_total_mean, p.T, 0.01 * p.T);
  }
}
