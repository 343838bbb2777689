// `wavecat validate` and the calibration CLI as a user runs them (WAVECAT_BINARY through popen),
// plus the thresholds loader. validate's exit code must agree with its own verdict: 1 with a
// deliberately bad coefficient file, and for the shipped file whatever it reports (0 exactly when
// every check holds); a loose thresholds file must pass.
#include <gtest/gtest.h>

#include "support/cli_test_support.hpp"
#include "calibration/validation.hpp"
#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>

#include "calibration/validation.hpp"
#include "vessel/vessel_io.hpp"

namespace {

namespace fs = std::filesystem;

struct Result {
  int status = -1;
  std::string out, err;
};

using wavecat_test::quote;
using wavecat_test::read_file;

void write_text(const std::string& path, const std::string& text) {
  std::ofstream f(path);
  f << text;
}

std::string temp_path(const std::string& name) {
  return testing::TempDir() + "wavecat_valid_" + std::to_string(getpid()) + "_" + name;
}

Result wavecat(const std::string& args) {
  static int counter = 0;
  const wavecat_test::CliRun r =
      wavecat_test::run_wavecat_here(args, temp_path("stderr_" + std::to_string(counter++) + ".txt"));
  return Result{r.rc, r.out, r.err};
}

int lines(const std::string& s) {
  int n = 0;
  for (char c : s) n += c == '\n';
  return n;
}

TEST(Validate, FailsWithABadCoefficientFile) {
  // Foils with half their lift slope barely propel the boat: every speed far below the data.
  const std::string bad = temp_path("bad.toml");
  write_text(bad, "[coef]\nfoil_lift_slope = 0.5\n");
  const Result r = wavecat("validate --json --threads 2 --coefficients " + quote(bad));
  ASSERT_EQ(r.status, 1) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_FALSE(j["pass"].get<bool>());
  EXPECT_FALSE(j["failed"].empty());
  EXPECT_GT(j["datasets"]["cfd_velocity"]["mean_abs_rel_error"].get<double>(), 0.05);
  EXPECT_EQ(j["datasets"]["cfd_velocity"]["rows"].size(), 16u);
  EXPECT_EQ(j["datasets"]["cfd_thrust"]["rows"].size(), 15u);  // the missing 0.15 m / 12 m cell skipped
  EXPECT_EQ(j["tank_validation"].size(), 6u);
  EXPECT_NE(r.err.find("failed"), std::string::npos) << r.err;
  std::remove(bad.c_str());
}

// `--holdout tank` fits on the CFD tables alone and predicts the six tank points. Reference: the
// session-18 review: from the shipped declaration's starts (the all-data optimum) that fit found
// no descent step, so its "prediction" was the in-sample value, which the output must say. Since
// session 19 it starts from the declaration's tank-blind holdout_start values instead, and the
// note is kept for declarations without them (checked on a report built here).
TEST(Validate, HoldoutTankStartsTankBlindAndSaysWhichStartsItUsed) {
  const Result r = wavecat("validate --holdout tank --json --threads 2");
  ASSERT_TRUE(r.status == 0 || r.status == 1) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  ASSERT_TRUE(j.contains("holdout_tank")) << r.out;
  const auto& h = j["holdout_tank"];
  ASSERT_EQ(h["rows"].size(), 6u);
  ASSERT_TRUE(h["fit_moved"].is_boolean());
  // Since session 19 the shipped declaration has tank-blind holdout_start values (found by
  // `calibrate --fit cfd --ignore-declared-starts --global-search 2500 --out F`, calibration/README.md
  // "Session 19"), so the hold-out is an out-of-sample test: its prediction is not the in-sample one.
  ASSERT_TRUE(h["tank_blind_start"].get<bool>());
  const double held = h["mean_abs_rel_error"].get<double>();
  const double in = j["datasets"]["tank_velocity"]["mean_abs_rel_error"].get<double>();
  EXPECT_NE(held, in);
  EXPECT_NEAR(held, 0.032, 0.005);  // 3.2 % in session 21 (stern spring; 4.1 % in session 20, 4.2 % in session 19), calibration/README.md
  bool listed = false;
  for (const auto& c : j["checks"]) listed = listed || c["name"].get<std::string>().find("tank held out") != std::string::npos;
  EXPECT_TRUE(listed);
  // The text report's note, on a report built here (a second validate run would cost 11 s):
  // present exactly when no fitted coefficient left its start.
  wavecat::ValidationReport rep;
  rep.holdout = wavecat::DatasetSummary{};
  rep.holdout_fit = wavecat::FitResult{};
  wavecat::FittedCoefficient fc;
  fc.name = "coef.form_factor";
  fc.start = fc.value = 1.5;
  rep.holdout_fit->parameters.push_back(fc);
  const std::string note = "found no descent step from the declared starts";
  EXPECT_FALSE(wavecat::fit_moved(*rep.holdout_fit));
  EXPECT_NE(wavecat::format_validation(rep).find(note), std::string::npos);
  rep.holdout_tank_blind_start = true;  // from tank-blind starts not moving is no reason to warn
  EXPECT_EQ(wavecat::format_validation(rep).find(note), std::string::npos);
  EXPECT_NE(wavecat::format_validation(rep).find("tank-blind holdout_start"), std::string::npos);
  rep.holdout_tank_blind_start = false;
  rep.holdout_fit->parameters[0].value = 1.6;
  EXPECT_TRUE(wavecat::fit_moved(*rep.holdout_fit));
  EXPECT_EQ(wavecat::format_validation(rep).find(note), std::string::npos);
}

TEST(Validate, ExitCodeMatchesItsVerdictForTheShippedCoefficients) {
  const Result r = wavecat("validate --json --threads 2");
  ASSERT_TRUE(r.status == 0 || r.status == 1) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  const bool pass = j["pass"].get<bool>();
  EXPECT_EQ(r.status, pass ? 0 : 1);
  bool all = true;
  for (const auto& c : j["checks"]) all = all && c["pass"].get<bool>();
  EXPECT_EQ(all, pass);
  // The closed-balance floor on the force errors (validation.hpp; 42.1 % on Tables 9/10).
  EXPECT_EQ(j["closed_balance_force_floor"]["cells"].get<int>(), 15);
  EXPECT_NEAR(j["closed_balance_force_floor"]["sum_of_mean_abs_rel_errors"].get<double>(), 0.4215, 0.0005);
  // The shipped fit's agreement, as calibration/REPORT.md states it (measured in session 18 with
  // the hull's forward-speed terms of strip theory in the fit, fit and runs at the 0.025 s step:
  // CFD V_C 4.5 %, tank V_C 2.7 %, T_S 47.5 %, R_hull 32.1 % since session 21 (the stern pair's
  // own hinge spring); session 20 (dynamic stall) 8.9 / 3.6 / 54.8 / 34.2 %;
  // sessions 18-19 8.8 / 4.1 / 55.4 / 33.7 %; session 16 after the foils' force
  // direction was corrected and the vortex lift went into the fit, and session 17:
  // 10.3 / 3.0 / 45.9 / 33.7 %; session 15:
  // 11.1 / 11.9 / 50.9 / 30.0 %; session 14: 10.5 / 11.2 / 50.3 / 30.2 %; sessions 10-13:
  // 10.7 / 11.7 / 49.4 / 30.7 %):
  // pinned to +-1 point, so a change that makes the shipped model worse (or better, which then belongs in the report) is seen here;
  // the branch noise of refits is +-1.5 points, of a fixed coefficient set far less.
  const struct { const char* name; double err; } fit[] = {
      {"cfd_velocity", 0.0453}, {"tank_velocity", 0.0269}, {"cfd_thrust", 0.4754}, {"cfd_resistance", 0.3210}};
  for (const auto& f : fit)
    EXPECT_NEAR(j["datasets"][f.name]["mean_abs_rel_error"].get<double>(), f.err, 0.01) << f.name;
  // Table 6 quantities for the tank points: E = D - S, U_V^2 = U_D^2 + U_SN^2, U_D = 2.5 % D.
  for (const auto& t : j["tank_validation"]) {
    const double D = t["D"], S = t["S"], E = t["E"], UD = t["U_D"];
    EXPECT_DOUBLE_EQ(E, D - S);
    EXPECT_NEAR(UD, 0.025 * D, 1e-12);
    const double USN = t["U_SN"], UV = t["U_V"];
    EXPECT_NEAR(UV * UV, UD * UD + USN * USN, 1e-12);
  }
  // The paper's own validation point (0.25 m, 8 m): E_cfd = 0.704 - 0.692 = 0.012 m/s, U_V 0.231.
  bool found = false;
  for (const auto& t : j["tank_validation"])
    if (std::abs(t["wave_height_m"].get<double>() - 0.25) < 1e-9 && std::abs(t["wavelength_m"].get<double>() - 8) < 1e-9) {
      found = true;
      EXPECT_NEAR(t["E_cfd"].get<double>(), 0.012, 1e-9);
      EXPECT_NEAR(t["U_V_cfd"].get<double>(), 0.231, 0.001);
      EXPECT_TRUE(t["validated_cfd"].get<bool>());
    }
  EXPECT_TRUE(found);
  // What `forecast` reports at each CFD cell, next to the fixed window: every cell is there, the
  // flag follows the 2.5 % rule, and no cell of the shipped fit is flagged: a fit whose fixed
  // windows describe a state the forecast then leaves fits a plateau nobody is shown. (The
  // session-14 refit chose its start so: from another start, at cost 89.4, 0.20 m / 8 m was
  // 0.515 m/s in the 300 s window and 0.681 m/s in the forecast. Measured with the shipped fit:
  // all 16 within 1.6 %.)
  //
  // Next to them, a 1200 s run from rest (validation.hpp kLongRunDuration): its flag follows the
  // same 2.5 % rule. Session 20: with the session-18/19 set one cell, 0.20 m / 6 m, was a plateau
  // that forecast and window both reported (0.530 / 0.539 m/s) and the boat left after ~400 s
  // for 0.600 m/s (+13 %; test_fit_consistency.cpp keeps that case); with the shipped set (dynamic
  // stall) every long run was within 0.5 % of its forecast; session 21's set (the stern pair's own
  // spring) within 0.6 % (0.15 m / 12 m: 0.1776 against 0.1787 m/s).
  // Every value names its unit (session-20 review: the JSON had none).
  EXPECT_EQ(j["datasets"]["cfd_velocity"]["unit"], "m/s");
  EXPECT_EQ(j["datasets"]["cfd_thrust"]["unit"], "N");
  EXPECT_EQ(j["datasets"]["cfd_resistance"]["unit"], "N");
  EXPECT_EQ(j["datasets"]["tank_velocity"]["unit"], "m/s");
  EXPECT_TRUE(j["units"].contains("tank_validation"));
  ASSERT_EQ(j["forecast_consistency"].size(), 16u);
  int leaves = 0;
  for (const auto& f : j["forecast_consistency"]) {
    ASSERT_TRUE(f["forecast_mps"].is_number()) << f.dump();
    const double d = f["rel_difference"];
    EXPECT_EQ(f["metastable"].get<bool>(), std::abs(d) > 0.025) << f.dump();
    EXPECT_FALSE(f["metastable"].get<bool>()) << f.dump();
    if (std::abs(f["wave_height_m"].get<double>() - 0.25) < 1e-9 && std::abs(f["wavelength_m"].get<double>() - 8) < 1e-9)
      EXPECT_LT(std::abs(d), 0.025) << f.dump();
    ASSERT_TRUE(f["long_run_mps"].is_number()) << f.dump();
    const double dl = f["long_run_rel_difference"];
    // The forecast relative to the long run, the sign convention of rel_difference (forecast
    // relative to the window).
    EXPECT_NEAR(dl, f["forecast_mps"].get<double>() / f["long_run_mps"].get<double>() - 1.0, 1e-12);
    EXPECT_EQ(f["long_run_differs"].get<bool>(), std::abs(dl) > 0.025) << f.dump();
    leaves += f["long_run_differs"].get<bool>();
    EXPECT_LT(std::abs(dl), 0.01) << f.dump();
  }
  EXPECT_EQ(leaves, 0);
  // T_S and R_hull over the CFD's own window (wave periods 5-12 from rest), from the same runs:
  // one row per Table 9 cell, the boat still speeding up there (thrust above resistance, speed
  // below its steady value), and the missing cell 0.15 m / 12 m without a reference.
  ASSERT_EQ(j["startup_window"]["rows"].size(), 16u);
  int missing = 0;
  for (const auto& w : j["startup_window"]["rows"]) {
    ASSERT_TRUE(w["thrust_model_N"].is_number()) << w.dump();
    EXPECT_GT(w["thrust_model_N"].get<double>(), w["resistance_model_N"].get<double>()) << w.dump();
    if (w["thrust_reference_N"].is_null()) ++missing;
  }
  EXPECT_EQ(missing, 1);
  EXPECT_TRUE(j["startup_window"]["thrust_mean_abs_rel_error"].is_number());
  if (!pass) {
    // The shipped model misses the targets (see calibration/REPORT.md): with thresholds that any
    // finite result meets and no trend requirement, the same run passes and exits 0.
    const std::string loose = temp_path("loose.toml");
    write_text(loose, "cfd_velocity_mean_abs = 100\ntank_velocity_mean_abs = 100\nholdout_tank_mean_abs = 100\n"
                      "cfd_thrust_mean_abs = 100\ncfd_resistance_mean_abs = 100\ntrends = false\n");
    const Result l = wavecat("validate --threads 2 --thresholds " + quote(loose));
    EXPECT_EQ(l.status, 0) << l.out << l.err;
    EXPECT_NE(l.out.find("validate: PASS"), std::string::npos) << l.out;
    std::remove(loose.c_str());
  }
}

TEST(Validate, BrokenInputsGiveOneLineErrors) {
  // Coefficient file: FILE:LINE:COL naming the bad key.
  const std::string cf = temp_path("typo.toml");
  write_text(cf, "[coef]\nform_factor = 0.3\nfoil_drgg = 1.0\n");
  Result r = wavecat("validate --coefficients " + quote(cf));
  EXPECT_EQ(r.status, 1);
  EXPECT_EQ(lines(r.err), 1) << r.err;
  EXPECT_NE(r.err.find(cf + ":3:13: unknown parameter 'coef.foil_drgg'"), std::string::npos) << r.err;
  write_text(cf, "[coef]\nform_factor = 0.3\n[sigma]\nform_factor = \"small\"\n");
  r = wavecat("validate --coefficients " + quote(cf));
  EXPECT_EQ(r.status, 1);
  // The bad table is the one line (since session 11 the covariance tables are checked before
  // the partial [coef] would be warned about: the warning came first, as a second line).
  EXPECT_EQ(lines(r.err), 1) << r.err;
  EXPECT_NE(r.err.find(cf + ":4:15: [sigma] form_factor must be a finite number > 0"), std::string::npos) << r.err;
  // A sigma wider than the whole allowed range (session-13 audit: 1e6 on [0, 2] gave a band of
  // +-1e5 m/s) is refused too.
  write_text(cf, "[coef]\nform_factor = 0.3\n[sigma]\nform_factor = 1e6\n");
  r = wavecat("validate --coefficients " + quote(cf));
  EXPECT_EQ(r.status, 1);
  EXPECT_NE(r.err.find(cf + ":4:15: [sigma] form_factor = 1e+06: must be at most the width of its allowed range [0, 2]"),
            std::string::npos) << r.err;
  std::remove(cf.c_str());

  // Reference data: a copy of data/reference with one malformed number.
  const std::string dir = temp_path("ref");
  fs::create_directories(dir);
  for (const auto& e : fs::directory_iterator(wavecat::default_reference_dir()))
    fs::copy_file(e.path(), dir + "/" + e.path().filename().string(), fs::copy_options::overwrite_existing);
  std::string csv = read_file(dir + "/cfd_velocity.csv");
  const auto pos = csv.find("0.25,8,0.69");
  ASSERT_NE(pos, std::string::npos);
  csv.replace(pos, 11, "0.25,8,0.6x9");
  write_text(dir + "/cfd_velocity.csv", csv);
  int line = 1;
  for (std::size_t i = 0; i < pos; ++i) line += csv[i] == '\n';
  const std::string where = dir + "/cfd_velocity.csv:" + std::to_string(line) + ":8:";
  for (const std::string cmd : {"calibrate --out " + quote(temp_path("never.toml")), std::string("validate")}) {
    r = wavecat(cmd + " --data " + quote(dir));
    EXPECT_EQ(r.status, 1) << cmd;
    EXPECT_EQ(lines(r.err), 1) << r.err;
    EXPECT_NE(r.err.find(where), std::string::npos) << r.err;
  }
  EXPECT_FALSE(fs::exists(temp_path("never.toml")));
  fs::remove_all(dir);

  // Options.
  r = wavecat("calibrate --fit everything");
  EXPECT_EQ(r.status, 2);
  r = wavecat("calibrate --exclude cfd_speed --out " + quote(temp_path("never.toml")));
  EXPECT_EQ(r.status, 1);
  EXPECT_NE(r.err.find("--exclude cfd_speed: unknown dataset"), std::string::npos) << r.err;
  // Session 11: a dataset excluded twice is a typo for another one, as --set given twice is.
  r = wavecat("calibrate --exclude cfd_thrust --exclude cfd_thrust --out " + quote(temp_path("never.toml")));
  EXPECT_EQ(r.status, 1);
  EXPECT_NE(r.err.find("--exclude cfd_thrust: given twice"), std::string::npos) << r.err;
  r = wavecat("validate --holdout cfd");
  EXPECT_EQ(r.status, 2);
}

TEST(Validate, ThresholdsFile) {
  const wavecat::Thresholds t = wavecat::load_thresholds(wavecat::default_thresholds_path());
  EXPECT_DOUBLE_EQ(t.cfd_velocity_mean_abs, 0.05);
  EXPECT_DOUBLE_EQ(t.tank_velocity_mean_abs, 0.05);
  EXPECT_DOUBLE_EQ(t.holdout_tank_mean_abs, 0.08);
  EXPECT_DOUBLE_EQ(t.cfd_thrust_mean_abs, 0.15);
  EXPECT_DOUBLE_EQ(t.cfd_resistance_mean_abs, 0.15);
  EXPECT_TRUE(t.trends);
  const std::string p = temp_path("th.toml");
  // The loader's error for a thresholds file with `text` ("" if it loads).
  auto error_of = [&](const std::string& text) {
    write_text(p, text);
    try {
      wavecat::load_thresholds(p);
    } catch (const std::runtime_error& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  std::string m = error_of("cfd_velocity_mean_abs = 0.05\ntank_velocity = 0.05\n");
  EXPECT_EQ(m.rfind(p + ":2:17: unknown key 'tank_velocity'", 0), 0u) << m;
  EXPECT_NE(error_of("cfd_velocity_mean_abs = -1\n"), "");
  // A limit left out is an error naming it, not a built-in value the file does not show
  // (session-20 review: a file without cfd_thrust_mean_abs was checked at 15 %).
  m = error_of("cfd_velocity_mean_abs = 0.05\ntank_velocity_mean_abs = 0.05\nholdout_tank_mean_abs = 0.08\n"
               "cfd_resistance_mean_abs = 0.15\ntrends = true\n");
  EXPECT_EQ(m.rfind(p + ": missing key 'cfd_thrust_mean_abs'", 0), 0u) << m;
  EXPECT_EQ(error_of("cfd_velocity_mean_abs = 0.05\ntank_velocity_mean_abs = 0.05\nholdout_tank_mean_abs = 0.08\n"
                     "cfd_thrust_mean_abs = 0.15\ncfd_resistance_mean_abs = 0.15\ntrends = true\n"),
            "");  // cross_validation_mean_abs stays optional
  // An empty (truncated) file is an error, not the built-in thresholds (session-11 review).
  m = error_of("# nothing\n");
  EXPECT_EQ(m.rfind(p + ": sets no thresholds", 0), 0u) << m;
  std::remove(p.c_str());
}

TEST(Forecast, VelocityStdFromTheCoefficientCovariance) {
  // Without [sigma] the band is null.
  const std::string p = temp_path("nocov.toml");
  write_text(p, "[coef]\nform_factor = 0.25\n");
  Result r = wavecat("forecast --wave-height 0.25 --wavelength 8 --duration 60 --json --coefficients " + quote(p));
  ASSERT_EQ(r.status, 0) << r.err;
  auto j = nlohmann::json::parse(r.out);
  ASSERT_TRUE(j.contains("velocity_std_mps"));
  EXPECT_TRUE(j["velocity_std_mps"].is_null());
  // With a covariance (short fixed-window runs for the gradient, from [fit]) it is a number > 0.
  write_text(p, "[coef]\nform_factor = 0.25\nfoil_drag = 1.0\n\n[sigma]\nform_factor = 0.05\nfoil_drag = 0.02\n\n"
                "[correlation]\nnames = [\"form_factor\", \"foil_drag\"]\nform_factor = [1.0, 0.3]\nfoil_drag = [0.3, 1.0]\n\n"
                "[fit]\nduration = 20.0\naverage_periods = 4\n");
  r = wavecat("forecast --wave-height 0.25 --wavelength 6 --duration 60 --json --coefficients " + quote(p));
  ASSERT_EQ(r.status, 0) << r.err;
  j = nlohmann::json::parse(r.out);
  ASSERT_TRUE(j["velocity_std_mps"].is_number()) << r.out;
  EXPECT_GT(j["velocity_std_mps"].get<double>(), 0.0);
  std::remove(p.c_str());
}

// `validate --variants` measures each piece of physics instead of assuming it: one row per
// variant with the four dataset errors, and the shipped row equal to the main report's error.
TEST(Validate, VariantsAreComparedSideBySide) {
  const Result r = wavecat("validate --variants");
  ASSERT_TRUE(r.status == 0 || r.status == 1) << r.err;
  for (const char* name : {"shipped (stern spring, dyn. stall, LEV, STF)", "stern pair with the bow's spring (<= s20)",
                           "unsteady lift (Wagner/Jones)",
                           "no dynamic stall (quasi-steady, <= s19)",
                           "no empirical added resistance", "no Gerritsma-Beukelman added resistance",
                           "no Michell wave making", "spanwise stall spread 5 deg (low-AR stall)",
                           "no vortex lift (quasi-steady stall)", "lift/drag on the 3/4-chord flow (<= s15)"})
    EXPECT_NE(r.out.find(name), std::string::npos) << name;
  // Each row's CFD V_C error (first column after the name), in per cent.
  const auto cfd_err = [&](const std::string& name) {
    const auto p = r.out.find(name);
    if (p == std::string::npos) return -1.0;
    return std::stod(r.out.substr(p + name.size()));
  };
  // The shipped row is the main report's figure (calibration/REPORT.md: 4.5 %, session 21; 8.9 %
  // in session 20).
  EXPECT_NEAR(cfd_err("shipped (stern spring, dyn. stall, LEV, STF)"), 4.5, 1.0);
  // The stern pair back on the bow pair's spring multiplier (the model up to session 20) at these
  // coefficients: the stern pair's spring goes from 17 to 106 N m/rad and the speeds fall apart
  // (24.1 %, one trend fails; session 21). Refitted, that structure is Q_dynamic_stall below (8.9 %).
  EXPECT_NEAR(cfd_err("stern pair with the bow's spring (<= s20)"), 24.1, 3.0);
  // Switching off the fitted empirical added resistance must make the speeds much worse: the fit
  // put it there for a reason (89.1 % in session 21, 73.0 % in session 20, 69.6 % in session 18;
  // a variant switch that silently did nothing would leave the shipped 4.5 %). The
  // Gerritsma-Beukelman term is nearly off in this fit (its factor 0.034; 0.03 in session 20,
  // 0.14 in sessions 18-19, 3.2 in session 17): without it 4.8 % (session 21; 8.8 % in session
  // 20, 10.0 % in session 18), so this row cannot tell a dead switch any more.
  EXPECT_GT(cfd_err("no empirical added resistance"), 25.0);
  EXPECT_NEAR(cfd_err("no Gerritsma-Beukelman added resistance"), 4.8, 0.5);
  // The Michell wave making is ~0.1 N of ~30 N at these speeds: a small change either way.
  EXPECT_NEAR(cfd_err("no Michell wave making"), 4.6, 1.0);  // session 21 (9.0 in session 20)
  // The pieces of the shipped model structure switched back, measured in session 21: without
  // dynamic stall (shipped since session 20) 4.6 % (tank 2.9 %, pinned below), without the vortex
  // lift (session 16) 4.5 % (with the lagged separation of dynamic stall feeding it, the vortex
  // lift adds almost nothing at this fit; 14.3 % without it in session 18, before dynamic
  // stall), the 3/4-chord force direction of sessions 1-15 adds its spurious chordwise thrust to
  // this fit (47.9 %; 54.4 % in session 20; README, "The foils' lift direction"), and without the
  // hull's forward-speed terms of strip theory (shipped since session 18, Salvesen-Tuck-Faltinsen
  // with B55's U^2 B33 / omega^2) the boat of this fit is 20-30 % slower (23.5 %). The unsteady
  // and stall variants, not refitted (Wagner/Jones 86.1 %, 70.3 % in session 20; the stall spread
  // 30.1 %): pinned to +-3 points, so a change in the Wagner/Jones states, the separation lag or
  // the stall spread is seen here.
  // (At this fit the row equals the shipped one to the printed 0.1 point in all four columns,
  // so it cannot tell a dead vortex-lift switch; tests/test_foil_unsteady.cpp checks the term.)
  EXPECT_NEAR(cfd_err("no vortex lift (quasi-steady stall)"), 4.5, 1.0);
  EXPECT_NEAR(cfd_err("lift/drag on the 3/4-chord flow (<= s15)"), 47.9, 3.0);
  EXPECT_NEAR(cfd_err("no hull forward-speed terms (<= s17)"), 23.5, 3.0);
  EXPECT_NEAR(cfd_err("unsteady lift (Wagner/Jones)"), 86.1, 3.0);
  EXPECT_NEAR(cfd_err("no dynamic stall (quasi-steady, <= s19)"), 4.6, 3.0);
  EXPECT_NEAR(cfd_err("spanwise stall spread 5 deg (low-AR stall)"), 30.1, 3.0);
  // The tandem wake at the shipped coefficients (fitted without it): 74.5 % in session 21 with the
  // soft stern spring, the pair that meets the wake (32.6 % in session 20, 29.7 % in session 18,
  // 36.7 % in session 17, 39.6 % in session 16; its runs are chaotic with the mid-chord
  // direction, README "Variants", so it moves more than the others).
  EXPECT_NEAR(cfd_err("tandem wake (bow wake at the stern foils)"), 74.5, 3.0);
  // The same switches with their own fitted coefficients (calibration/variants/fitted/, one row
  // per file), I025-L refitted in session 15 with the 3/4-chord force direction (their files set
  // coef.foil_force_midchord = 0): the stall spread refitted to 600 s runs is the one with better
  // CFD speeds than the shipped fit (9.6 against 10.3 %; tank 9.3 against 3.0 %), dynamic
  // stall and the vortex lift of that structure stay far worse (30.5 and 31.9 %; 31.5 and 38.9 %
  // in session 14). Pinned to +-1.5 points: a refitted variant
  // file that stopped loading (its switches silently off) or a model change that lost J's gain
  // shows here.
  const auto after = [&](const std::string& name, int column) {
    const auto p = r.out.find(name);
    if (p == std::string::npos) return -1.0;
    std::istringstream in(r.out.substr(p + name.size()));
    double x = -1.0;
    std::string pct;
    for (int k = 0; k <= column; ++k) in >> x >> pct;
    return x;
  };
  EXPECT_NE(r.out.find("Model variants with their own fitted coefficients"), std::string::npos) << r.out;
  EXPECT_NEAR(after("J600_stall_spread_long_runs", 0), 9.6, 1.5) << r.out;
  EXPECT_NEAR(after("J600_stall_spread_long_runs", 1), 9.3, 1.5) << r.out;
  EXPECT_NEAR(after("I025_dynamic_stall_refit", 0), 30.5, 1.5) << r.out;
  EXPECT_NEAR(after("K025_vortex_lift", 0), 31.9, 1.5) << r.out;
  // Session 13: the bow foils' wake at the stern foils, refitted (variants/L_tandem_wake.toml;
  // 15.3 % in session 13, 16.6 % refitted in session 14, 17.2 % in session 15).
  EXPECT_NEAR(after("L_tandem_wake", 0), 17.2, 1.5) << r.out;
  // Session 16: the mid-chord force direction refitted WITHOUT the vortex lift
  // (variants/M_midchord_force.toml): 16.4 % on the CFD speeds and 17.5 % on the tank.
  EXPECT_NEAR(after("M_midchord_force", 0), 16.4, 1.5) << r.out;
  EXPECT_NEAR(after("M_midchord_force", 1), 17.5, 1.5) << r.out;
  // Session 16, experimental: only the attached part of the force on the mid-chord flow
  // (variants/N_attached_only.toml): 12.0 % and 6.5 % (11.7 and 6.3 % before session 17's Michell
  // grid), with the lift slope at a physical 0.81
  // but four flagged cells in its REPORT (not shipped).
  EXPECT_NEAR(after("N_attached_only", 0), 12.0, 1.5) << r.out;
  EXPECT_NEAR(after("N_attached_only", 1), 6.5, 1.5) << r.out;
  // Session 17: the forward-speed terms refitted, alone (variants/O_forward_speed.toml: 8.8 %,
  // tank 4.1 %, cost 103.3 against session 17's shipped 118.7; the shipped set since session 18,
  // so its row is the shipped row) and, refitted in session 18 from the shipped optimum, with N's
  // attached-only direction (variants/P_attached_forward_speed.toml: 6.5 %, tank 7.1 %, cost
  // 55.2, lift slope 0.83, one flagged cell; session 17's file: 9.9 / 9.6 %).
  EXPECT_NEAR(after("O_forward_speed", 0), 8.8, 1.5) << r.out;
  EXPECT_NEAR(after("O_forward_speed", 1), 4.1, 1.5) << r.out;
  EXPECT_NEAR(after("P_attached_forward_speed", 0), 6.5, 1.5) << r.out;
  EXPECT_NEAR(after("P_attached_forward_speed", 1), 7.1, 1.5) << r.out;
  // Session 18: the foil variants refitted on the shipped structure from the shipped optimum
  // (calibration/variants/README.md, "Session 18"): dynamic stall on top gains nothing (8.9 %,
  // tank 3.6 %), the fitted stall spread (1.1 deg) fits worse (10.5 %, tank 5.3 %), and the
  // tandem wake's chaotic runs fit far worse (28.3 %, tank 30.3 %; +-3 points, as chaotic runs
  // move more with any change).
  EXPECT_NEAR(after("Q_dynamic_stall", 0), 8.9, 1.5) << r.out;
  EXPECT_NEAR(after("Q_dynamic_stall", 1), 3.6, 0.2) << r.out;  // O's 4.1 % would fail
  // (Q is the shipped structure since session 20, whose refit from Q's values converged at 102.32
  // against Q's 102.35: the same figures.)
  // Rows whose CFD figure lies within the wide tolerances above of the shipped 4.5 % (a switch
  // that silently did nothing would pass them), pinned where they differ from the shipped row
  // (fixed coefficients: deterministic to the printed 0.1 point): without dynamic stall at the
  // shipped coefficients the tank is at 2.9 % (shipped 2.7), no Michell wave making the CFD
  // speeds at 4.6 % (4.5) (session 21).
  EXPECT_NEAR(after("no dynamic stall (quasi-steady, <= s19)", 1), 2.9, 0.15) << r.out;
  EXPECT_NEAR(after("no Michell wave making", 0), 4.6, 0.05) << r.out;
  EXPECT_NEAR(after("R_stall_spread", 0), 10.5, 1.5) << r.out;
  EXPECT_NEAR(after("R_stall_spread", 1), 5.3, 1.5) << r.out;
  EXPECT_NEAR(after("S_tandem_wake", 0), 28.3, 3.0) << r.out;
  // Session 19: the attached-only weight fitted as a 9th coefficient, 0.26 (variants/
  // T_attached_weight.toml): 7.3 % and tank 4.8 %, one metastable cell. Pinned tighter than the
  // others on the tank: the shipped 4.1 % and P's 7.1 % would both fail it.
  EXPECT_NEAR(after("T_attached_weight", 0), 7.3, 1.0) << r.out;
  EXPECT_NEAR(after("T_attached_weight", 1), 4.8, 0.3) << r.out;
  // Session 19: T's declaration fitted by calibrate --global-search from the defaults
  // (variants/U_attached_weight_global.toml, weight 0.37): 6.3 % and tank 4.2 %.
  EXPECT_NEAR(after("U_attached_weight_global", 0), 6.3, 0.3) << r.out;  // T's 7.3 % would fail
  EXPECT_NEAR(after("U_attached_weight_global", 1), 4.2, 0.3) << r.out;
}

// Reference: found while writing the session-9 cross-validation test. A --data directory
// without some cell of the paper's 4 x 4 grid (here 0.30 m / 12 m removed from Tables 9-11)
// crashed validate (segfault in the trend checks, which looked every grid cell up); the checks
// that need a missing cell are now skipped and said to be, and the rest runs.
TEST(Validate, ATrimmedDataDirectorySkipsTheTrendsItCannotJudge) {
  const fs::path dir = temp_path("trimmed_data");
  fs::remove_all(dir);
  fs::copy(std::string(WAVECAT_SOURCE_ROOT) + "/data/reference", dir, fs::copy_options::recursive);
  for (const char* f : {"cfd_velocity.csv", "cfd_thrust.csv", "cfd_resistance.csv"}) {
    std::ifstream in(dir / f);
    std::string text, line;
    while (std::getline(in, line))
      if (line.rfind("0.30,12,", 0) != 0) text += line + "\n";
    in.close();
    std::ofstream(dir / f, std::ios::trunc) << text;
  }
  const Result r = wavecat("validate --threads 2 --data " + quote(dir.string()));
  EXPECT_EQ(r.status, 1) << r.err;  // the accuracy targets still fail, as with the full data
  // V_C and T_S and R_hull rising with H at 12 m, and V_C falling to 12 m at 0.30 m: 4 checks.
  EXPECT_NE(r.out.find("(4 trend checks skipped: a cell of the paper's 4 x 4 grid it needs is not in the reference data)"),
            std::string::npos) << r.out;
  EXPECT_NE(r.out.find("V_C rises with H at lambda = 6 m"), std::string::npos) << r.out;
  fs::remove_all(dir);
}

}  // namespace

