// The towed force balance (design/balance.hpp, `wavecat balance`): equilibria from sign changes,
// thread-independent results, and its agreement with the self-propelled forecast where the two
// share a state.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <limits>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "design/balance.hpp"
#include "design/sweep.hpp"
#include "support/cli_test_support.hpp"
#include "support/shipped_case.hpp"
#include "vessel/vessel_io.hpp"

namespace fs = std::filesystem;
using namespace wavecat;

namespace {

using wavecat_test::shipped_case;

}  // namespace

TEST(Balance, EquilibriaAreSignChangesWithTheirStability) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  // + to - between 0.2 and 0.4 (at 0.3 by linear interpolation): stable; - to + at 0.5: unstable.
  auto e = equilibria_of({0.0, 0.2, 0.4, 0.6}, {10.0, 5.0, -5.0, 5.0});
  ASSERT_EQ(e.size(), 2u);
  EXPECT_DOUBLE_EQ(e[0].velocity, 0.3);
  EXPECT_TRUE(e[0].stable);
  EXPECT_DOUBLE_EQ(e[0].slope, -50.0);
  EXPECT_DOUBLE_EQ(e[1].velocity, 0.5);
  EXPECT_FALSE(e[1].stable);
  // A zero point is one equilibrium (not two), including at the ends of the list.
  e = equilibria_of({0.0, 0.5, 1.0}, {0.0, -3.0, 0.0});
  ASSERT_EQ(e.size(), 2u);
  EXPECT_EQ(e[0].velocity, 0.0);
  EXPECT_TRUE(e[0].stable);
  EXPECT_EQ(e[1].velocity, 1.0);
  EXPECT_FALSE(e[1].stable);
  // A failed point breaks the curve: no crossing is claimed across it.
  EXPECT_TRUE(equilibria_of({0.0, 0.5, 1.0}, {4.0, nan, -4.0}).empty());
  EXPECT_TRUE(equilibria_of({0.0, 0.5}, {4.0, 2.0}).empty());
  // A touch (+ 0 +, - 0 -) is no crossing.
  EXPECT_TRUE(equilibria_of({0.0, 0.5, 1.0}, {1.0, 0.0, 1.0}).empty());
  EXPECT_TRUE(equilibria_of({0.0, 0.5, 1.0}, {-1.0, 0.0, -1.0}).empty());
  // A zero beside a gap is classified by its one side.
  e = equilibria_of({0.0, 0.5, 1.0}, {1.0, 0.0, nan});
  ASSERT_EQ(e.size(), 1u);
  EXPECT_EQ(e[0].velocity, 0.5);
  EXPECT_TRUE(e[0].stable);
  // A run of zeros is one equilibrium, at its middle.
  e = equilibria_of({0.0, 0.2, 0.4, 0.6}, {2.0, 0.0, 0.0, -2.0});
  ASSERT_EQ(e.size(), 1u);
  EXPECT_DOUBLE_EQ(e[0].velocity, 0.3);
  EXPECT_TRUE(e[0].stable);
  EXPECT_DOUBLE_EQ(e[0].slope, -4.0 / 0.6);
  // Round-off counts as zero (the still-water net force at rest), whatever its sign.
  for (const double r : {1e-17, -1e-17}) {
    e = equilibria_of({0.0, 0.25, 0.5}, {r, -3.0, -11.0});
    ASSERT_EQ(e.size(), 1u) << r;
    EXPECT_EQ(e[0].velocity, 0.0);
    EXPECT_TRUE(e[0].stable);
  }
  // A failed point's net force is NaN, never an exact zero.
  EXPECT_TRUE(std::isnan(BalancePoint{}.net_force()));
}

// Reference: in still water nothing drives the boat. At rest every mean force is zero (an exact
// equilibrium), and towed ahead the hull resists and the level foils add their section drag.
TEST(Balance, StillWaterHasOneStableEquilibriumAtRest) {
  CaseSpec cs = shipped_case(0.0, 8.0);
  const auto pts = towed_balance(cs, {0.0, 0.25, 0.5}, 2);
  ASSERT_EQ(pts.size(), 3u);
  for (const auto& p : pts) ASSERT_TRUE(p.ok) << p.message;
  EXPECT_NEAR(pts[0].net_force(), 0.0, 1e-9);
  // Hand value at 0.25 m/s: ITTC-1957 friction 1/2 rho S V^2 C_F (1 + k) = 2.60 N (Re = 8.40e5,
  // C_F = 0.004870, S = 5.563 m^2, shipped 1 + k = 3.0) plus the level foils' section drag,
  // 2 x 1/2 rho V^2 (1.056 m^2) c_d(0) = 0.53 N (c_d(0) = 0.0079, Sheldahl & Klimas 1981): 3.14 N;
  // within 3 % (the carriage lags the set speed by a few mm/s).
  EXPECT_NEAR(pts[1].net_force(), -3.14, 0.03 * 3.14);
  EXPECT_LT(pts[2].net_force(), 3.0 * pts[1].net_force());  // ~V^2: four times at twice the speed
  std::vector<double> v, f;
  for (const auto& p : pts) { v.push_back(p.tow_speed); f.push_back(p.net_force()); }
  const auto e = equilibria_of(v, f);
  ASSERT_EQ(e.size(), 1u);
  EXPECT_NEAR(e[0].velocity, 0.0, 1e-9);  // the net force at rest is ~1e-17 N, not exactly 0
  EXPECT_TRUE(e[0].stable);
}

// Consistency of the force bookkeeping: at 0.25 m / 8 m the towed balance point lies just above
// the self-propelled speed (session 23: 0.694 against 0.6876 m/s, 0.9 %; session 22: 0.694 against 0.6880 m/s, 0.8 %; session 21: 0.694 against 0.6875 m/s, 0.9 %; session 20: 0.704 against 0.680 m/s, 3.4 %; session 18: 0.699 against 0.675 m/s, 3.5 %; session 16: 0.737 against
// 0.705 m/s, 4.4 %; the free boat's surge
// oscillation changes its mean forces at one mean speed, README "balance"; until session 15 the
// two agreed within 1 %). A sign or bookkeeping error in T_S or R_hull (towed, free, or only one
// of them) moves it by far more or removes it.
TEST(Balance, TowedEquilibriumIsTheSelfPropelledSpeedAt025m8m) {
  CaseSpec cs = shipped_case(0.25, 8.0);
  std::vector<double> speeds;
  for (int i = 0; i <= 8; ++i) speeds.push_back(0.6 + 0.025 * i);  // 0.6-0.8 m/s
  const auto pts = towed_balance(cs, speeds, 2);
  std::vector<double> v, f;
  for (const auto& p : pts) {
    ASSERT_TRUE(p.ok) << p.message;
    v.push_back(p.tow_speed);
    f.push_back(p.net_force());
  }
  const auto e = equilibria_of(v, f);
  ASSERT_FALSE(e.empty());
  const double vc = forecast(cs).summary.velocity_mean;
  bool found = false;
  for (const auto& q : e)
    if (q.stable && q.velocity > vc && q.velocity < 1.07 * vc) found = true;
  EXPECT_TRUE(found) << "forecast " << vc << " m/s, first equilibrium " << e[0].velocity;
  // The same points on one thread: bit-identical.
  const auto one = towed_balance(cs, speeds, 1);
  for (std::size_t i = 0; i < pts.size(); ++i) EXPECT_EQ(one[i].net_force(), pts[i].net_force());
}

TEST(Balance, BadSpeedListsAreOneLineErrors) {
  const CaseSpec cs = shipped_case(0.25, 8.0);
  auto msg = [&](const std::vector<double>& s) {
    try {
      towed_balance(cs, s, 1);
    } catch (const std::invalid_argument& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_EQ(msg({}), "--speeds: at least one speed is needed");
  EXPECT_EQ(msg({0.5, 0.4}), "--speeds: must increase (0.5 then 0.4 m/s)");
  EXPECT_EQ(msg({0.0, 11.0}), "--speeds: 11 m/s: each must be in [-5, 10] m/s");
}

TEST(BalanceCli, JsonAndCsvCarryTheCurveAndTheEquilibria) {
  const fs::path d = wavecat_test::scratch("wavecat_balance");
  const auto r = wavecat_test::run_wavecat(
      "balance --wave-height 0.25 --wavelength 8 --speeds 0.65:0.8:0.05 --out b.csv --json", d);
  ASSERT_EQ(r.rc, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  ASSERT_EQ(j["points"].size(), 4u);
  EXPECT_EQ(j["points"][0]["tow_speed_mps"], 0.65);
  EXPECT_EQ(j["points"][0]["status"], "ok");
  ASSERT_GE(j["equilibria"].size(), 1u);
  EXPECT_TRUE(j["equilibria"][0]["stable"].get<bool>());
  // The forecast (0.6876 m/s) is 0.9 % below the towed equilibrium (0.6939), inside the 3 % match
  // (session 23; 0.6880 in session 22; session 21, with the stern pair's own spring; 0.680 against 0.704 m/s, 3.3 % and outside, in
  // session 20; 0.675 against 0.699 m/s in session 18, 0.705 against 0.737 m/s in session 17).
  EXPECT_TRUE(j["forecast_at_stable_equilibrium"].get<bool>());
  EXPECT_TRUE(j["equilibria"][0]["released_velocity_mps"].is_number());
  ASSERT_EQ(j["stable_free_speeds_mps"].size(), 1u);  // one stable free speed at 0.25 m / 8 m
  EXPECT_EQ(j["in_calibration_range"], true);
  const auto ls = wavecat_test::lines_of(wavecat_test::slurp(d / "b.csv"));
  // Comment, header, 4 rows, then one '# equilibrium' line per equilibrium.
  ASSERT_EQ(ls.size(), 6u + j["equilibria"].size());
  // The equilibrium lies among the towed speeds (0.694 m/s with the session-21 fit, 0.704 with session 20's, 0.699 with session 18's).
  ASSERT_EQ(ls[6].rfind("# equilibrium 0.", 0), 0u) << ls[6];
  const double v_eq = std::stod(ls[6].substr(std::string("# equilibrium ").size()));
  EXPECT_GT(v_eq, 0.65);
  EXPECT_LT(v_eq, 0.75);
  EXPECT_NE(ls[6].find(" m/s stable slope -"), std::string::npos) << ls[6];
  EXPECT_EQ(ls[0].rfind("# wavecat balance: H=0.25 m, lambda=8 m, heading=head, theory=airy, depth=10 m, "
                        "dt=0.04 s, duration=360 s", 0), 0u) << ls[0];  // the defaults (sim/simulator.hpp)
  EXPECT_EQ(ls[1], "tow_speed_mps,velocity_mean_mps,thrust_total_mean_N,thrust_foil1_mean_N,"
                   "thrust_foil2_mean_N,hull_resistance_mean_N,net_force_N,steady,status,message");
  const auto row = split_csv_line(ls[2]);
  ASSERT_EQ(row.size(), 10u);
  EXPECT_EQ(row[0], "0.65");
  EXPECT_EQ(std::stod(row[6]), j["points"][0]["net_force_N"].get<double>());
  EXPECT_EQ(row[8], "ok");
  // A failed point (9 m/s capsizes the towed hull) has every key of an ok one, null, as a sweep's
  // failed row keeps every column (it had only tow_speed_mps, status and message; review).
  const auto rf = wavecat_test::run_wavecat("balance --wave-height 0.25 --wavelength 8 --speeds 0.5,9 --json", d);
  ASSERT_EQ(rf.rc, 0) << rf.err;
  const auto jf = nlohmann::json::parse(rf.out);
  ASSERT_EQ(jf["points"].size(), 2u);
  EXPECT_EQ(jf["points"][1]["status"], "failed");
  for (const auto& [key, value] : jf["points"][0].items()) {
    ASSERT_TRUE(jf["points"][1].contains(key)) << key;
    if (key != "tow_speed_mps" && key != "status" && key != "message") EXPECT_TRUE(jf["points"][1][key].is_null()) << key;
  }

  const auto bad = wavecat_test::run_wavecat("balance --wave-height 0.25 --wavelength 8 --speeds 0:1:-0.1", d);
  EXPECT_EQ(bad.rc, 1);
  EXPECT_EQ(bad.err.rfind("wavecat: error: --speeds", 0), 0u) << bad.err;
  // A wave above the breaking limit is bad input before any run, and no file is written.
  const auto steep = wavecat_test::run_wavecat(
      "balance --wave-height 2 --wavelength 8 --speeds 0,0.5 --out steep.csv", d);
  EXPECT_EQ(steep.rc, 1);
  EXPECT_NE(steep.err.find("--wave-height = 2: must be"), std::string::npos) << steep.err;
  EXPECT_FALSE(fs::exists(d / "steep.csv"));
  // --out naming a directory fails before the runs.
  fs::create_directories(d / "adir");
  const auto dir = wavecat_test::run_wavecat("balance --wave-height 0.25 --wavelength 8 --out adir", d);
  EXPECT_EQ(dir.rc, 1);
  EXPECT_EQ(dir.err, "wavecat: error: --out adir: is a directory; give a file name\n");
}

// The hand-over from towed to free keeps the state: at 0.25 m / 8 m, where the towed equilibrium
// is the forecast's speed (above), the boat let go there stays at the forecast's speed.
TEST(Balance, ReleasedFromItsTowedEquilibriumTheBoatKeepsTheForecastSpeedAt025m8m) {
  CaseSpec cs = shipped_case(0.25, 8.0);
  const double vc = forecast(cs).summary.velocity_mean;
  const Summary s = release_from_tow(cs, vc);
  EXPECT_TRUE(s.steady);
  EXPECT_NEAR(s.velocity_mean, vc, 0.005 * vc);
}

// Reference: the session-9 user walkthrough. A run too short to settle (20 s: the start-up
// transient, steady after ~126 s at this cell) is no speed the boat holds: balance says the
// forecast from rest is not steady and lists no stable free speed from unsettled runs (before,
// it printed V_C = 0.4435 m/s as "the" stable free speed without a mark).
TEST(BalanceCli, UnsettledRunsAreNotCountedAsStableSpeeds) {
  const fs::path d = wavecat_test::scratch("wavecat_balance_short");
  const auto r = wavecat_test::run_wavecat(
      "balance --wave-height 0.25 --wavelength 8 --speeds 0.7,0.9 --duration 20 --json", d);
  ASSERT_EQ(r.rc, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["forecast_steady"], false);
  EXPECT_TRUE(j["forecast_velocity_mps"].is_number());
  EXPECT_TRUE(j["stable_free_speeds_mps"].empty()) << j["stable_free_speeds_mps"].dump();
  const auto t = wavecat_test::run_wavecat("balance --wave-height 0.25 --wavelength 8 --speeds 0.7,0.9 --duration 20", d);
  ASSERT_EQ(t.rc, 0) << t.err;
  EXPECT_NE(t.out.find("(not steady: the mean of the last periods"), std::string::npos) << t.out;
}
