// The CFD's T_S (Table 9) and R_hull (Table 10) are means over "7 wave periods, from the 5th wave
// period to the 12nd wave period" of the self-propulsion run from rest (paper, section 3.1), while
// its V_C (Table 11) is the mean "when the curve is stable". T_S exceeds R_hull in every cell by
// 8-27 N. These tests check the reading that the difference is the inertia force of the boat
// still speeding up in that window (calibration/README.md, "T_S against R_hull"), and that the
// model's start-up force window (EvalOptions::force_window = StartUp) measures the same thing.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <utility>

#include "calibration/calibration.hpp"
#include "calibration/reference_data.hpp"
#include "calibration/validation.hpp"
#include "sim/model.hpp"
#include "vessel/vessel_io.hpp"

namespace {

using namespace wavecat;

// Wave periods for lambda = 6, 8, 10, 12 m as printed in the paper (section 3.2): s.
const std::map<double, double> kPaperPeriod = {{6, 1.96}, {8, 2.26}, {10, 2.53}, {12, 2.77}};

Vessel bundled_vessel() {
  Vessel v;
  Coefficients c;
  load_parameter_file(default_vessel_path(), false, v, c);
  return v;
}

double value_at(const std::vector<ReferencePoint>& pts, double H, double L) {
  for (const auto& p : pts)
    if (std::abs(p.wave_height_m - H) < 1e-9 && std::abs(p.wavelength_m - L) < 1e-9 && p.present())
      return *p.value;
  return std::nan("");
}

}  // namespace

// Impulse over the window = momentum gained: (T_S - R_hull) * 7 tau = m_eff (v(12 tau) - v(5 tau)).
// If the CFD boat starts the window near rest and ends it near V_C, the "mass" (T_S - R_hull) 7 tau
// / V_C is the boat's surge mass: hull + foils (500 kg, Table 1) plus the surge added mass (model:
// 5 % of the displaced mass). Measured on the bundled tables: 449-567 kg in the nine cells with
// H >= 0.20 m and lambda <= 10 m (the boat is at speed by the 12th period there); the 0.15 m row
// and lambda = 12 m need 790-910 kg, i.e. those boats were still below V_C at the 12th period (the
// window then holds less than the full speed-up), which the bound below does not claim.
TEST(CfdForceWindow, ThrustMinusResistanceIsTheMomentumOfTheSpeedUpInTheCfdWindow) {
  const ReferenceSet ref = load_reference_data();
  const Vessel v = bundled_vessel();
  Coefficients c;
  WaveSpec w;
  w.height = 0.25;
  w.wavelength = 8.0;
  const Model m = build_model(v, c, w);
  const double surge_mass =
      m.hull_mass + m.hull_surge_added_mass + m.foils[0].mass + m.foils[1].mass;
  ASSERT_NEAR(surge_mass, 525.0, 15.0);  // 500 kg boat + ~25 kg surge added mass
  int n = 0;
  for (double H : {0.20, 0.25, 0.30}) {
    for (double L : {6.0, 8.0, 10.0}) {
      const double T = value_at(ref.cfd_thrust, H, L), R = value_at(ref.cfd_resistance, H, L);
      const double V = value_at(ref.cfd_velocity, H, L);
      ASSERT_TRUE(std::isfinite(T) && std::isfinite(R) && std::isfinite(V)) << H << " " << L;
      const double implied_mass = (T - R) * 7.0 * kPaperPeriod.at(L) / V;
      // Within 16 % of the boat's surge mass: the speed at the window's ends is not exactly 0
      // and V_C, so this is a consistency check, not an identity.
      EXPECT_NEAR(implied_mass / surge_mass, 1.0, 0.16) << "H=" << H << " lambda=" << L
                                                        << ": implied " << implied_mass << " kg";
      ++n;
    }
  }
  EXPECT_EQ(n, 9);
}

// In the model: over the steady V_C window thrust and resistance balance (closed mean force
// balance), over the CFD's start-up window (wave periods 5-12 from rest) the boat accelerates and
// the thrust exceeds the resistance. CellOutput reports both, and `thrust`/`resistance` follow the
// selected window.
TEST(CfdForceWindow, ModelThrustExceedsResistanceOnlyWhileTheBoatSpeedsUp) {
  Vessel v;
  Coefficients c;
  load_parameter_file(default_vessel_path(), false, v, c);
  load_parameter_file(default_coefficients_path(), true, v, c);
  EvalOptions e;
  e.duration = 150.0;  // 0.25 m / 8 m is steady after ~80 s with the shipped coefficients
  e.force_window = ForceWindow::StartUp;
  const CellOutput o = evaluate_cell(v, c, 0.25, 8.0, e);
  ASSERT_TRUE(o.ok) << o.error;
  EXPECT_EQ(o.thrust, o.thrust_startup);
  EXPECT_EQ(o.resistance, o.resistance_startup);
  // Steady: T_S = R_hull within 2 % (the period-mean added-mass reactions are not exactly zero).
  EXPECT_NEAR(o.thrust_steady / o.resistance_steady, 1.0, 0.02);
  // Start-up: net forward force, and the boat is slower than its steady speed.
  EXPECT_GT(o.thrust_startup - o.resistance_startup, 5.0);
  EXPECT_LT(o.velocity_startup, 0.8 * o.velocity);
  e.force_window = ForceWindow::Steady;
  const CellOutput s = evaluate_cell(v, c, 0.25, 8.0, e);
  EXPECT_EQ(s.thrust, s.thrust_steady);
  EXPECT_EQ(s.thrust_steady, o.thrust_steady);  // the window choice changes nothing else
}

// The floor validate prints under the force tables (validation.hpp ClosedBalanceFloor): with the
// model's T_S = R_hull = X in a cell, |X - T|/T + |X - R|/R >= 1 - R/T for every X >= 0. The mean
// of 1 - R/T over the 15 cells of Tables 9 and 10 is 42.1 % (by hand from data/reference: 0.293
// at the 6 m cells up to 0.687 at 0.20 m / 12 m), above the 15 % + 15 % of the thresholds, so no
// closed-balance model meets both force targets in the steady window.
TEST(CfdForceWindow, ClosedBalanceFloorOnTheForceErrorsExceedsTheSumOfTheTargets) {
  const ReferenceSet ref = load_reference_data();
  const ClosedBalanceFloor f = closed_balance_force_floor(ref);
  EXPECT_EQ(f.cells, 15);  // 0.15 m / 12 m is missing in both tables
  EXPECT_NEAR(f.sum_of_mean_errors, 0.4215, 0.0005);
  const Thresholds th = load_thresholds(default_thresholds_path());
  EXPECT_GT(f.sum_of_mean_errors, th.cfd_thrust_mean_abs + th.cfd_resistance_mean_abs);

  // The bound itself, checked by brute force on one cell (0.25 m / 8 m: T 65.95, R 42.49 N):
  // no X on a fine grid beats 1 - R/T, and X = R attains it.
  const double T = value_at(ref.cfd_thrust, 0.25, 8.0), R = value_at(ref.cfd_resistance, 0.25, 8.0);
  double best = 1e9;
  for (int i = 0; i <= 20000; ++i) {
    const double X = 0.01 * i;
    best = std::min(best, std::abs(X - T) / T + std::abs(X - R) / R);
  }
  EXPECT_NEAR(best, 1.0 - R / T, 1e-4);
}

// With one cell whose R exceeds T the floor uses 1 - T/R there (the bound is symmetric), and with
// no cell holding both values it is NaN, not 0.
TEST(CfdForceWindow, ClosedBalanceFloorIsSymmetricAndNaNWithoutData) {
  ReferenceSet ref;
  ReferencePoint t, r;
  t.wave_height_m = r.wave_height_m = 0.2;
  t.wavelength_m = r.wavelength_m = 8.0;
  t.value = 10.0;
  r.value = 20.0;
  ref.cfd_thrust.push_back(t);
  ref.cfd_resistance.push_back(r);
  EXPECT_NEAR(closed_balance_force_floor(ref).sum_of_mean_errors, 0.5, 1e-12);
  ref.cfd_resistance.clear();
  const ClosedBalanceFloor none = closed_balance_force_floor(ref);
  EXPECT_EQ(none.cells, 0);
  EXPECT_TRUE(std::isnan(none.sum_of_mean_errors));
}

// validate prints the floor under the R_hull table for the steady window only: over the start-up
// window the model's thrust and resistance differ, and the bound does not apply.
TEST(CfdForceWindow, ValidatePrintsTheFloorForTheSteadyWindowOnly) {
  ValidationReport rep;
  for (const char* d : {"cfd_thrust", "cfd_resistance"}) {
    DatasetSummary s;
    s.dataset = d;
    s.n = 15;
    s.mean_abs = 0.5;
    rep.datasets.push_back(s);
  }
  rep.closed_balance_floor = closed_balance_force_floor(load_reference_data());
  const std::string line = "T_S + R_hull: any model whose mean thrust equals its hull resistance";
  rep.eval.force_window = ForceWindow::Steady;
  const std::string text = format_validation(rep);
  ASSERT_NE(text.find(line), std::string::npos) << text;
  EXPECT_NE(text.find(">= 42.1 % on these 15 cells (model: 100.0 %)"), std::string::npos) << text;
  EXPECT_GT(text.find(line), text.find("cfd_resistance"));  // after the R_hull table
  rep.eval.force_window = ForceWindow::StartUp;
  EXPECT_EQ(format_validation(rep).find(line), std::string::npos);
}
