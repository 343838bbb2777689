// fit_consistency (calibration/validation.hpp): does a fitted coefficient set describe the states
// the forecast reports? calibrate writes its table into REPORT.md and warns on a flag.
#include <gtest/gtest.h>

#include <cmath>
#include <iostream>

#include "calibration/validation.hpp"
#include "vessel/vessel_io.hpp"

namespace wavecat {
namespace {

// Reference: the session-15 refits (calibration/README.md, "Session 15"). One of them, at cost
// 89.0 (its fitted coefficients below, from its REPORT), fitted 0.25 m / 8 m with a 300 s window
// of 0.6821 m/s while the forecast of the same set goes on to 0.605 m/s: the check must flag it
// metastable (that set was fitted with the 3/4-chord force direction, set below: the built-in
// default is the mid-chord one since session 17). The shipped set at 0.25 m / 8 m (window 0.6882 m/s,
// forecast 0.6876, calibration/REPORT.md, session 23 (0.6880 in session 22, before its fine phase averaged whole periods; 0.6875 at session 21's 0.025 s step); 0.6805 in session 20, 0.6747 in sessions 18-19, 0.7056 in 17) is steady well inside both runs and must not be flagged, at
// dt or at dt/2.
TEST(FitConsistency, FlagsAFitThatDescribesAPlateauAndPassesTheShippedSet) {
  Vessel v;
  Coefficients c;
  load_parameter_file(default_vessel_path(), false, v, c);
  Coefficients rejected = c;
  rejected.form_factor = 1.9413559153181124;
  rejected.added_resistance_motion = 1.7820394342214654;
  rejected.added_resistance_empirical = 1.5692329586174452;
  rejected.added_resistance_exponent = 1.7955132861390404;
  rejected.hull_radiation_damping = 2.3866561663616124;
  rejected.hull_viscous_heave = 0.60324790251421034;
  rejected.foil_lift_slope = 0.9203133500955234;
  rejected.hinge_stiffness = 0.90491212763986295;
  rejected.foil_force_midchord = 0.0;  // the direction it was fitted with (session 15)
  rejected.hull_forward_speed_terms = 0.0;  // and without the forward-speed terms (default 1 since session 18)
  EvalOptions e;  // the fit's run options: dt 0.025 s (calibration.toml [run])
  e.dt = 0.025;
  const auto bad = fit_consistency(v, rejected, {{0.25, 8.0}}, {0.6821}, e, 2);
  ASSERT_EQ(bad.size(), 1u);
  std::cout << "[measured] rejected refit at 0.25 m / 8 m: window 0.6821, forecast " << bad[0].forecast
            << ", at dt/2 " << bad[0].forecast_half << " m/s\n";
  EXPECT_TRUE(bad[0].metastable);
  EXPECT_LT(bad[0].forecast, 0.65);

  Coefficients shipped = c;
  load_parameter_file(default_coefficients_path(), true, v, shipped);
  // Its own 300 s window at this cell (calibration/REPORT.md, session 21): 0.6882 m/s.
  const auto good = fit_consistency(v, shipped, {{0.25, 8.0}}, {0.6882}, e, 2);
  ASSERT_EQ(good.size(), 1u);
  EXPECT_FALSE(good[0].metastable) << good[0].forecast;
  EXPECT_FALSE(good[0].step_sensitive) << good[0].forecast_half;
  EXPECT_NEAR(good[0].forecast, 0.6876, 0.005);
  EXPECT_FALSE(good[0].long_run_differs) << good[0].long_run;
  EXPECT_NEAR(good[0].long_run, 0.6882, 0.005);  // steady: the 1200 s run ends where the 300 s one does
  const std::string md = fit_consistency_markdown(good, e.dt);
  EXPECT_NE(md.find("**0 metastable, 0 step-sensitive, 0 long run differs of 1 cells.**"), std::string::npos) << md;
  EXPECT_NE(fit_consistency_markdown(bad, e.dt).find("| metastable"), std::string::npos);
}

// Reference: session 20 (calibration/README.md, "Session 20"). The session-18/19 shipped set
// (variant O's fitted file, the same values) at 0.20 m / 6 m holds 0.53-0.545 m/s from ~120 s to
// ~400 s: the forecast (steady after 159 s, 0.5304 m/s) and the fit's 300 s window (0.5391) both
// report that plateau, so neither the metastable nor the step flag can see it. From ~400 s the
// boat moves to 0.600 m/s and stays there to 1200 s (the second stable speed `balance` finds in
// this cell): only the long run shows it. The session-20 set (dynamic stall) sails 0.508 m/s
// there from ~140 s on, and no cell of it is flagged (test_validation.cpp).
TEST(FitConsistency, TheLongRunFlagsAPlateauThatForecastAndWindowShare) {
  Vessel v;
  Coefficients c;
  load_parameter_file(default_vessel_path(), false, v, c);
  load_parameter_file(std::string(WAVECAT_SOURCE_ROOT) + "/calibration/variants/fitted/O_forward_speed.toml", true, v, c);
  EvalOptions e;
  e.dt = 0.025;
  const auto rows = fit_consistency(v, c, {{0.20, 6.0}}, {0.5391}, e, 2);
  ASSERT_EQ(rows.size(), 1u);
  std::cout << "[measured] session-19 set at 0.20 m / 6 m: window 0.5391, forecast " << rows[0].forecast
            << ", 1200 s run " << rows[0].long_run << " m/s\n";
  EXPECT_FALSE(rows[0].metastable) << rows[0].forecast;
  EXPECT_NEAR(rows[0].forecast, 0.5304, 0.005);
  EXPECT_TRUE(rows[0].long_run_differs);
  EXPECT_NEAR(rows[0].long_run, 0.600, 0.01);
  EXPECT_EQ(count_flags(rows).long_run_differs, 1);
  EXPECT_NE(fit_consistency_markdown(rows, e.dt).find("| long run differs |"), std::string::npos);
}

}  // namespace
}  // namespace wavecat
