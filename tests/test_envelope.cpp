// The calibration envelope (calibration/envelope.hpp): calibrate writes the sea states it fitted,
// forecast / simulate / sweep say whether a case lies inside them; and runs in which the waves
// stop passing the boat (surf-riding in following seas) say so instead of blaming the duration.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <nlohmann/json.hpp>
#include <string>

#include "calibration/envelope.hpp"
#include "design/sweep.hpp"
#include "sim/forecast.hpp"
#include "support/cli_test_support.hpp"
#include "vessel/vessel_io.hpp"

namespace fs = std::filesystem;
using namespace wavecat;

namespace {

using wavecat_test::CliRun;
using wavecat_test::run_wavecat;
using wavecat_test::slurp;

fs::path scratch() { return wavecat_test::scratch("wavecat_envelope"); }

CalibrationEnvelope paper_envelope() {
  CalibrationEnvelope e;
  e.wave_height_min = 0.15;
  e.wave_height_max = 0.3;
  e.wavelength_min = 6;
  e.wavelength_max = 12;
  e.headings = {Heading::Head};
  return e;
}

void write(const fs::path& p, const std::string& text) { std::ofstream(p) << text; }

// The shipped vessel and calibration in following waves of 0.45 m / 4 m, which catch the boat
// within ~25 s and carry it at their celerity, 2.499 m/s (the WaveLocked tests below).
CaseSpec surf_riding_case() {
  CaseSpec cs;
  load_parameter_file(default_vessel_path(), false, cs.vessel, cs.coef);
  load_parameter_file(default_coefficients_path(), true, cs.vessel, cs.coef);
  cs.wave.height = 0.45;
  cs.wave.wavelength = 4;
  cs.wave.heading = Heading::Following;
  return cs;
}

}  // namespace

// The paper's grid (Tables 9-13) spans H = 0.15-0.30 m and lambda = 6-12 m in head seas.
TEST(Envelope, InsideAtTheGridCornersIncludingSweepRoundOff) {
  const CalibrationEnvelope e = paper_envelope();
  EXPECT_EQ(outside_envelope(e, 0.15, 6, Heading::Head), "");
  EXPECT_EQ(outside_envelope(e, 0.3, 12, Heading::Head), "");
  // 0.05:0.5:0.05 and 0.15 + 0.15 give these neighbours of the fitted corners.
  EXPECT_EQ(outside_envelope(e, 0.15000000000000002, 6, Heading::Head), "");
  EXPECT_EQ(outside_envelope(e, 0.30000000000000004, 12, Heading::Head), "");
  EXPECT_EQ(outside_envelope(e, 0.22, 9.5, Heading::Head), "");
}

TEST(Envelope, OutsideNamesEveryQuantityOutside) {
  const CalibrationEnvelope e = paper_envelope();
  EXPECT_EQ(outside_envelope(e, 0.25, 4, Heading::Head), "lambda = 4 m is below the fitted 6-12 m");
  EXPECT_EQ(outside_envelope(e, 0.5, 13, Heading::Following),
            "H = 0.5 m is above the fitted 0.15-0.3 m; lambda = 13 m is above the fitted 6-12 m; "
            "following seas were not in the fit");
  EXPECT_EQ(outside_envelope(e, 0.149, 8, Heading::Head), "H = 0.149 m is below the fitted 0.15-0.3 m");
  EXPECT_EQ(describe_envelope(e), "H 0.15-0.3 m, lambda 6-12 m, head seas");
  // One fitted wavelength (a single-cell fit): named as one value, not "8-8".
  CalibrationEnvelope one = e;
  one.wavelength_min = one.wavelength_max = 8;
  one.headings = {Heading::Head, Heading::Following};
  EXPECT_EQ(describe_envelope(one), "H 0.15-0.3 m, lambda 8 m, head and following seas");
  EXPECT_EQ(outside_envelope(one, 0.2, 10, Heading::Following), "lambda = 10 m is above the fitted 8 m");
}

TEST(Envelope, TomlRoundTripsAndMalformedTablesNameFileLineAndKey) {
  const fs::path d = scratch();
  const CalibrationEnvelope e = paper_envelope();
  write(d / "c.toml", "[coef]\nform_factor = 0.2\n\n" + envelope_toml(e));
  const auto back = load_calibration_envelope((d / "c.toml").string());
  ASSERT_TRUE(back.has_value());
  EXPECT_EQ(back->wave_height_min, 0.15);
  EXPECT_EQ(back->wave_height_max, 0.3);
  EXPECT_EQ(back->wavelength_min, 6);
  EXPECT_EQ(back->wavelength_max, 12);
  ASSERT_EQ(back->headings.size(), 1u);
  EXPECT_EQ(back->headings[0], Heading::Head);
  // A coefficients file is still a valid coefficients file with the table in it.
  Vessel v;
  Coefficients c;
  EXPECT_NO_THROW(load_parameter_file((d / "c.toml").string(), true, v, c));

  write(d / "none.toml", "[coef]\nform_factor = 0.2\n");
  EXPECT_FALSE(load_calibration_envelope((d / "none.toml").string()).has_value());

  auto error_of = [&](const std::string& text) {
    write(d / "bad.toml", text);
    try {
      load_calibration_envelope((d / "bad.toml").string());
    } catch (const std::runtime_error& ex) {
      return std::string(ex.what());
    }
    return std::string("no error");
  };
  const std::string f = (d / "bad.toml").string();
  EXPECT_EQ(error_of("[envelope]\nwave_height_m = [0.3, 0.15]\nwavelength_m = [6, 12]\nheadings = [\"head\"]\n"),
            f + ":2:17: [envelope] wave_height_m must be a [min, max] pair of numbers in m with 0 < min <= max");
  EXPECT_EQ(error_of("[envelope]\nwave_height_m = [0.15, 0.3]\nheadings = [\"head\"]\n"),
            f + ":1:1: [envelope] wavelength_m: missing (a [min, max] pair in m)");
  EXPECT_EQ(error_of("[envelope]\nwave_height_m = [0.15, 0.3]\nwavelength_m = [6, 12]\nheadings = [\"beam\"]\n"),
            f + ":4:13: [envelope] headings: each entry must be \"head\" or \"following\"");
  EXPECT_EQ(error_of("[envelope]\nwave_height_m = [0.15, 0.3]\nwavelength_m = [6, 12]\nheadings = [\"head\", \"head\"]\n"),
            f + ":4:21: [envelope] headings: \"head\" is listed twice");
  EXPECT_EQ(error_of("[envelope]\nwave_height = [0.15, 0.3]\n"),
            f + ":2:15: [envelope] unknown key 'wave_height' (wave_height_m, wavelength_m, headings)");
}

// The shipped coefficients carry the envelope of the fit that made them: every reference point
// used (the 16 CFD cells and the tank points, all head seas).
TEST(Envelope, ShippedCoefficientsCarryThePaperGrid) {
  const auto e = load_calibration_envelope(default_coefficients_path());
  ASSERT_TRUE(e.has_value()) << "calibration/coefficients.toml has no [envelope]: rerun calibrate";
  EXPECT_NEAR(e->wave_height_min, 0.15, 1e-12);
  EXPECT_NEAR(e->wave_height_max, 0.30, 1e-12);
  EXPECT_EQ(e->wavelength_min, 6);
  EXPECT_EQ(e->wavelength_max, 12);
  ASSERT_EQ(e->headings.size(), 1u);
  EXPECT_EQ(e->headings[0], Heading::Head);
}

TEST(EnvelopeCli, ForecastSaysWhetherTheSeaStateWasFitted) {
  const fs::path d = scratch();
  const CliRun in = run_wavecat("forecast --wave-height 0.25 --wavelength 8 --no-band --duration 30 --json", d);
  ASSERT_EQ(in.rc, 0) << in.err;
  const auto ji = nlohmann::json::parse(in.out);
  EXPECT_EQ(ji["in_calibration_range"], true);
  EXPECT_EQ(ji["calibration_range_note"], "fitted on H 0.15-0.3 m, lambda 6-12 m, head seas");

  const CliRun out = run_wavecat("forecast --wave-height 0.25 --wavelength 4 --no-band --duration 30 --json", d);
  ASSERT_EQ(out.rc, 0) << out.err;
  const auto jo = nlohmann::json::parse(out.out);
  EXPECT_EQ(jo["in_calibration_range"], false);
  EXPECT_EQ(jo["calibration_range_note"], "lambda = 4 m is below the fitted 6-12 m");

  const CliRun text = run_wavecat("forecast --wave-height 0.25 --wavelength 4 --no-band --duration 30", d);
  ASSERT_EQ(text.rc, 0) << text.err;
  EXPECT_NE(text.out.find("calibration range                OUTSIDE  lambda = 4 m is below the fitted "
                          "6-12 m: coefficients extrapolated"), std::string::npos) << text.out;

  // A coefficients file without [envelope] (hand-made, or older): no claim either way.
  write(d / "c.toml", "[coef]\nform_factor = 0.2\n");
  const CliRun none = run_wavecat("forecast --coefficients c.toml --wave-height 0.25 --wavelength 8 --duration 30 --json", d);
  ASSERT_EQ(none.rc, 0) << none.err;
  const auto jn = nlohmann::json::parse(none.out);
  EXPECT_TRUE(jn["in_calibration_range"].is_null());
  EXPECT_TRUE(jn["calibration_range_note"].is_null());

  // A malformed one: one line naming the file, exit 1, no forecast.
  write(d / "bad.toml", "[coef]\nform_factor = 0.2\n[envelope]\nwave_height_m = 0.2\n");
  const CliRun bad = run_wavecat("forecast --coefficients bad.toml --wave-height 0.25 --wavelength 8 --duration 30", d);
  EXPECT_EQ(bad.rc, 1);
  EXPECT_EQ(bad.out, "");
  // The file sets one coefficient, so the partial-file warning comes first (vessel_io.hpp); the
  // error is one line after it.
  const std::string error = "wavecat: error: bad.toml:4:17: [envelope] wave_height_m must be a [min, max] pair of "
                            "numbers in m with 0 < min <= max\n";
  ASSERT_GE(bad.err.size(), error.size());
  EXPECT_EQ(bad.err.substr(bad.err.size() - error.size()), error);
  EXPECT_EQ(bad.err.rfind("warning: bad.toml does not set ", 0), 0u) << bad.err;
  EXPECT_EQ(std::count(bad.err.begin(), bad.err.end(), '\n'), 2);
}

TEST(EnvelopeCli, SweepMarksEachRowByItsSeaState) {
  const fs::path d = scratch();
  const CliRun r = run_wavecat("sweep --wave-height 0.1,0.2 --wavelength 8 --duration 30 --threads 1 --out s.csv", d);
  ASSERT_EQ(r.rc, 0) << r.err;
  const auto ls = wavecat_test::lines_of(slurp(d / "s.csv"));
  ASSERT_EQ(ls.size(), 4u);
  const auto cols = split_csv_line(ls[1]);
  const auto col = std::find(cols.begin(), cols.end(), "in_calibration_range") - cols.begin();
  ASSERT_LT(static_cast<std::size_t>(col), cols.size());
  EXPECT_EQ(split_csv_line(ls[2])[col], "0");  // H = 0.1 m: below 0.15 m
  EXPECT_EQ(split_csv_line(ls[3])[col], "1");
}

// Reference: in deep water a wave of length lambda travels at c = sqrt(g lambda / 2 pi), 2.499 m/s
// at 4 m. A following 0.45 m wave of 4 m catches the bundled boat within ~25 s (0.35 m up to session 19, 0.40 m in session 20; with session 21's stern spring the boat sails 1.46 m/s at 0.40 m) and carries it at c
// (the encounter phase stops advancing; session 18's fit, with the hull's forward-speed terms,
// still sails at 0.98 m/s in 0.2 m following waves of 4 m, which caught the boat up to session 17). Before, the forecast failed with "duration = 16.006 s:
// too short", a duration nobody asked for.
TEST(WaveLocked, SurfRidingIsReportedAsSuchWithTheCelerity) {
  CaseSpec cs = surf_riding_case();
  try {
    forecast(cs);
    FAIL() << "expected WaveLocked";
  } catch (const WaveLocked& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("against their celerity 2.499 m/s (surf-riding)"), std::string::npos) << m;
  }
  // Towed faster than the waves: the encounter phase runs backward, which is named as such.
  cs.build.switches.tow_speed = 3.0;
  cs.run.duration = 60.0;
  try {
    forecast(cs);
    FAIL() << "expected WaveLocked";
  } catch (const WaveLocked& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("the boat overtakes the waves"), std::string::npos) << m;
    EXPECT_NE(m.find("faster than their celerity 2.499 m/s"), std::string::npos) << m;
  }
  cs.build.switches.tow_speed = std::numeric_limits<double>::quiet_NaN();
  // A head sea at the same height and length passes the boat: an ordinary forecast.
  cs.wave.heading = Heading::Head;
  EXPECT_NO_THROW(forecast(cs));
}

// A forecast of a captured boat stops ten wave periods after it has been riding the wave (no
// encounter period for twice the longest one with the mean encounter frequency within 2 % of 0),
// instead of running the remaining ~300 s of its duration to fail at the end (session 22; it
// took 9,000 steps at 0.04 s before). A run to the end (simulate) still runs the whole duration.
// 0.45 m / 4 m following: captured within ~25 s, so the run must end well before 100 s.
TEST(WaveLocked, AForecastStopsSoonAfterTheCaptureARunToTheEndDoesNot) {
  CaseSpec cs = surf_riding_case();
  const Model m = build_model(cs.vessel, cs.coef, cs.wave, cs.build);
  for (const bool to_the_end : {false, true}) {
    RunOptions o;
    o.stop_when_steady = !to_the_end;
    double last_t = 0.0;
    o.observer = [&](const State& st, const Outputs&) { last_t = st.t; };
    EXPECT_THROW(run(m, rest_state(m), o), WaveLocked) << to_the_end;
    std::cout << "[measured] surf-riding at 0.45 m / 4 m following, " << (to_the_end ? "run to the end" : "forecast")
              << ": stopped at t = " << last_t << " s\n";
    if (to_the_end)
      EXPECT_NEAR(last_t, o.duration, o.dt);
    else
      EXPECT_LT(last_t, 100.0);
  }
}

TEST(WaveLocked, SimulateKeepsTheTimeHistoryThatShowsTheCapture) {
  const fs::path d = scratch();
  const CliRun r = run_wavecat("simulate --wave-height 0.45 --wavelength 4 --heading following --out h.csv", d);
  EXPECT_EQ(r.rc, 1);
  EXPECT_NE(r.err.find("(surf-riding)"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("(time history written to h.csv)"), std::string::npos) << r.err;
  const auto ls = wavecat_test::lines_of(slurp(d / "h.csv"));
  ASSERT_GT(ls.size(), 800u);  // simulate runs its 200 s: 5,000 rows at the default 0.04 s
  const auto cols = split_csv_line(ls[1]);
  ASSERT_EQ(cols[2], "u_mps");
  EXPECT_NEAR(std::stod(split_csv_line(ls.back())[2]), 2.4986, 0.002);
  EXPECT_FALSE(fs::exists(d / "h.csv.tmp"));
}

TEST(EnvelopeCli, OptimiseSaysWhetherItsSeaStatesWereFitted) {
  const fs::path d = scratch();
  const CliRun in = run_wavecat("optimise --vary foil1.x=0.4:0.6 --wave-height 0.25 --wavelength 8 --max-evals 2 --duration 30 --json", d);
  ASSERT_EQ(in.rc, 0) << in.err;
  EXPECT_EQ(nlohmann::json::parse(in.out)["in_calibration_range"], true);
  write(d / "seas.csv", "wave_height_m,wavelength_m,heading,weight\n0.25,8,head,1\n0.25,4,head,1\n0.2,6,following,1\n");
  const CliRun out = run_wavecat("optimise --vary foil1.x=0.4:0.6 --sea-states seas.csv --max-evals 2 --duration 30 --json", d);
  ASSERT_EQ(out.rc, 0) << out.err;
  const auto j = nlohmann::json::parse(out.out);
  EXPECT_EQ(j["in_calibration_range"], false);
  EXPECT_EQ(j["calibration_range_note"],
            "sea state H = 0.25 m, lambda = 4 m, head: lambda = 4 m is below the fitted 6-12 m "
            "(and 1 more sea state outside)");
}

TEST(EnvelopeCli, SweepRowOfACapturedBoatIsInvalidWithTheReasonAndColumnsStayAligned) {
  const fs::path d = scratch();
  const CliRun r = run_wavecat("sweep --wave-height 0.45 --wavelength 4,8 --heading following --threads 1 --out s.csv", d);
  ASSERT_EQ(r.rc, 0) << r.err;
  const auto ls = wavecat_test::lines_of(slurp(d / "s.csv"));
  ASSERT_EQ(ls.size(), 4u);
  const auto cols = split_csv_line(ls[1]);
  const auto a = split_csv_line(ls[2]), b = split_csv_line(ls[3]);
  ASSERT_EQ(a.size(), cols.size());
  ASSERT_EQ(b.size(), cols.size());
  EXPECT_EQ(a[cols.size() - 2], "invalid");
  EXPECT_NE(a.back().find("(surf-riding)"), std::string::npos) << a.back();
  EXPECT_EQ(b[cols.size() - 2], "ok");  // 8 m following waves pass the boat
  // Following seas were not fitted: both rows are outside, failed or not.
  const auto col = std::find(cols.begin(), cols.end(), "in_calibration_range") - cols.begin();
  EXPECT_EQ(a[col], "0");
  EXPECT_EQ(b[col], "0");
}

TEST(EnvelopeCli, SweepColumnIsEmptyWithoutAnEnvelopeAndSimulateJsonCarriesTheRange) {
  const fs::path d = scratch();
  write(d / "c.toml", "[coef]\nform_factor = 0.2\n");
  const CliRun r = run_wavecat("sweep --coefficients c.toml --wave-height 0.2 --wavelength 8 --duration 30 --out s.csv", d);
  ASSERT_EQ(r.rc, 0) << r.err;
  const auto ls = wavecat_test::lines_of(slurp(d / "s.csv"));
  ASSERT_EQ(ls.size(), 3u);
  const auto cols = split_csv_line(ls[1]);
  const auto col = std::find(cols.begin(), cols.end(), "in_calibration_range") - cols.begin();
  EXPECT_EQ(split_csv_line(ls[2])[col], "");
  const CliRun s = run_wavecat("simulate --wave-height 0.2 --wavelength 4 --duration 20 --out h.csv --json", d);
  ASSERT_EQ(s.rc, 0) << s.err;
  const auto j = nlohmann::json::parse(s.out);
  EXPECT_EQ(j["in_calibration_range"], false);
  EXPECT_EQ(j["calibration_range_note"], "lambda = 4 m is below the fitted 6-12 m");
  // A malformed envelope: simulate refuses before writing anything.
  write(d / "bad.toml", "[envelope]\nwave_height_m = [1, 2]\nwavelength_m = [6, 12]\nheadings = []\n");
  const CliRun bad = run_wavecat("simulate --coefficients bad.toml --wave-height 0.2 --wavelength 8 --out b.csv", d);
  EXPECT_EQ(bad.rc, 1);
  EXPECT_FALSE(fs::exists(d / "b.csv"));
  EXPECT_FALSE(fs::exists(d / "b.csv.tmp"));
}
