// The command-line program (src/app/cli.cpp) as a user runs it: WAVECAT_BINARY in a shell, stdout
// captured through popen, stderr redirected to a file.
#include <gtest/gtest.h>

#include "support/cli_test_support.hpp"
#include <fcntl.h>
#include <sys/file.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cmath>
#include <csignal>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

namespace {

namespace fs = std::filesystem;

struct Result {
  int status = -1;  ///< exit code, or -1 if the process did not exit normally
  std::string out, err;
};

using wavecat_test::lines_of;
using wavecat_test::quote;
using wavecat_test::read_file;
using wavecat_test::split;

/// A per-process temporary path (ctest runs tests in parallel processes).
std::string temp_path(const std::string& name) {
  return testing::TempDir() + "wavecat_cli_" + std::to_string(getpid()) + "_" + name;
}

/// Runs `wavecat ARGS` and returns its exit status, stdout and stderr.
Result wavecat(const std::string& args) {
  static int counter = 0;
  const wavecat_test::CliRun r =
      wavecat_test::run_wavecat_here(args, temp_path("stderr_" + std::to_string(counter++) + ".txt"));
  return Result{r.rc, r.out, r.err};
}

}  // namespace

// Reference: the `forecast --json` contract (result_fields() in sim/forecast.hpp, the keys the
// brief lists). Still water: an exact equilibrium, so speed and thrust are zero.
TEST(Cli, ForecastJsonInStillWaterHasEveryResultKey) {
  const Result r = wavecat("forecast --wave-height 0 --wavelength 8 --json");
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_EQ(r.err, "");
  const nlohmann::json j = nlohmann::json::parse(r.out);
  ASSERT_TRUE(j.is_object());
  for (const char* key :
       {"velocity_mean_mps", "thrust_total_mean_N", "thrust_foil1_mean_N", "thrust_foil2_mean_N",
        "hull_resistance_mean_N", "heave_amplitude_m", "pitch_amplitude_deg",
        "foil1_angle_min_deg", "foil1_angle_max_deg", "foil2_angle_min_deg",
        "foil2_angle_max_deg", "wave_period_s", "encounter_period_s", "steady",
        "time_to_steady_s", "constraint_residual_max_m", "wall_time_ms"}) {
    ASSERT_TRUE(j.contains(key)) << key;
    if (std::string(key) == "steady") {
      EXPECT_TRUE(j[key].is_boolean());
    } else if (std::string(key) == "time_to_steady_s") {
      EXPECT_TRUE(j[key].is_number() || j[key].is_null());
    } else if (std::string(key) == "wave_period_s" || std::string(key) == "encounter_period_s") {
      // No wave, no period: a number here (it was the period of the 8 m wave that is not there,
      // and an "encounter period" that was the heave natural period) misleads.
      EXPECT_TRUE(j[key].is_null()) << key;
    } else {
      EXPECT_TRUE(j[key].is_number()) << key;
    }
  }
  EXPECT_LT(std::abs(j["velocity_mean_mps"].get<double>()), 1e-6);
  EXPECT_LT(std::abs(j["thrust_total_mean_N"].get<double>()), 1e-6);
}

// Reference: the CLI's error contract: bad input exits non-zero with exactly one line on stderr
// (no stack of messages, no partial table on stdout) that names the offending field.
TEST(Cli, BadInputsExitNonZeroWithOneStderrLineNamingTheField) {
  const std::string malformed = temp_path("malformed.toml");
  { std::ofstream(malformed) << "[foil1\nx = 0.5\n"; }
  struct Case {
    std::string args, names;
  };
  const std::string ok = "--wave-height 0.1 --wavelength 8 ";
  const std::vector<Case> cases = {
      {"--wave-height -1 --wavelength 8", "--wave-height"},
      {"--wave-height nan --wavelength 8", "--wave-height"},
      {"--wave-height 0.1 --wavelength 0", "--wavelength"},
      {"--wave-height 0.1 --wavelength 1e9", "--wavelength"},
      // Above the breaking limit the wave model refuses the height; the user typed --wave-height
      // (it said "wave.height", a name no option has).
      {"--wave-height 0.7 --wavelength 4", "--wave-height = 0.7: must be a finite number in [0, 0.142*tanh(kh)*lambda = 0.568"},
      {ok + "--set foil1.x=99", "foil1.x"},
      {ok + "--set nosuch.param=1", "nosuch.param"},
      {ok + "--set foil1.chord=abc", "foil1.chord"},
      {ok + "--vessel /nonexistent.toml", "/nonexistent.toml"},
      {ok + "--vessel " + quote(std::filesystem::temp_directory_path().string()), "is a directory, not a file"},
      {ok + "--vessel " + quote(malformed), malformed + ":1:"},
      {ok + "--heading sideways", "--heading"},
      {ok + "--duration -5", "--duration"},  // was taken for "not given" (found in session 5)
      // A tiny step ran 2.4e11 steps (a hang, found in session 6); so would a huge step count.
      {ok + "--dt 1e-9", "--dt"},
      {ok + "--dt 0.001 --duration 100000", "--duration / --dt"},
      // Session-8 review: an empty value was read as 0 (a still-water run), water shallower
      // than the foils gave a plausible speed, and a repeated --set kept the last one silently.
      {"--wave-height '' --wavelength 8", "--wave-height: no value given"},
      {ok + "--tow-speed ''", "--tow-speed: no value given"},
      {ok + "--depth 0.5", "water depth = 0.5 m: must exceed 1.158 m"},
      {ok + "--set foil1.x=0.5 --set foil1.x=0.6", "--set foil1.x: given twice"},
      // Session-23 probe: CLI11's own conversion took hexadecimal ("0x10" ran a 16 m forecast);
      // the options now have the grammar of --set and the value lists.
      {"--wave-height 0.1 --wavelength 0x10", "--wavelength: '0x10' is not a finite decimal number"},
      {"--wave-height 0x0.4p0 --wavelength 8", "--wave-height: '0x0.4p0' is not a finite decimal number"},
      {ok + "--depth 1e400", "--depth: '1e400' is not a finite decimal number"},
  };
  for (const Case& c : cases) {
    const Result r = wavecat("forecast " + c.args + " --json");
    SCOPED_TRACE("wavecat forecast " + c.args + "\nstderr: " + r.err);
    EXPECT_NE(r.status, 0);
    EXPECT_GT(r.status, 0) << "did not exit normally";
    const std::vector<std::string> lines = lines_of(r.err);
    EXPECT_EQ(lines.size(), 1u);
    EXPECT_NE(r.err.find(c.names), std::string::npos);
    EXPECT_EQ(r.out, "");
  }
  std::remove(malformed.c_str());
  // Blanks around a number are ignored on both sides (a leading one was accepted and a trailing
  // one refused), and integers take decimal digits only.
  const Result lead = wavecat("forecast --no-band --json --wave-height 0.25 --wavelength ' 8' --duration 30");
  const Result trail = wavecat("forecast --no-band --json --wave-height 0.25 --wavelength '8 ' --duration 30");
  ASSERT_EQ(lead.status, 0) << lead.err;
  ASSERT_EQ(trail.status, 0) << trail.err;
  EXPECT_EQ(nlohmann::json::parse(lead.out)["velocity_mean_mps"], nlohmann::json::parse(trail.out)["velocity_mean_mps"]);
  const Result hex = wavecat("sweep --wave-height 0.25 --wavelength 8 --threads 0x10 --out " + temp_path("hex.csv"));
  EXPECT_EQ(hex.status, 2);
  EXPECT_NE(hex.err.find("--threads: '0x10' is not a decimal integer"), std::string::npos) << hex.err;
  // A leading zero is decimal, not octal (CLI11 read "010" as 8 and refused "08"; review).
  const Result octal = wavecat("optimise --wave-height 0.25 --wavelength 8 --vary foil1.x=0.3:0.6 --max-evals 3 --seed 010 --json");
  ASSERT_EQ(octal.status, 0) << octal.err;
  EXPECT_EQ(nlohmann::json::parse(octal.out)["seed"], 10);
  const Result eight = wavecat("sweep --wave-height 0.25 --wavelength 8 --duration 30 --threads 08 --out " + temp_path("eight.csv"));
  EXPECT_EQ(eight.status, 0) << eight.err;
}

// Reference: the session-20 review of the other commands' bad input. Each case fails at once,
// before any forecast, with one line that names the option (and the allowed range where a number
// was malformed), and writes nothing: the review found `calibrate --out /dev/null` writing
// /dev/REPORT.md, `calibrate --out /proc/x.toml` failing only after a 20 s fit (root may "write"
// /proc by access()), sweep's "'nan' is not a finite number" without the range, a --sea-states
// height named as --wave-height, and validate/calibrate file errors without their option.
TEST(Cli, OtherCommandsNameTheOptionAndTheAllowedRangeBeforeAnyWork) {
  const std::string dir = temp_path("opt_errors");
  std::filesystem::create_directories(dir);
  const std::string csv = dir + "/r.csv", seas = dir + "/seas.csv";
  { std::ofstream(seas) << "wave_height_m,wavelength_m,heading,weight\n5,8,head,1\n"; }
  struct Case {
    std::string args, names;
  };
  const std::vector<Case> cases = {
      {"calibrate --quiet --out /dev/null", "--out /dev/null: not a regular file, so the report has no default place"},
      {"calibrate --quiet --out /proc/wavecat_x.toml", "--out /proc/wavecat_x.toml: cannot write file (cannot create a file in /proc"},
      {"optimise --vary foil1.x=0.2:1 --wave-height 0.2 --wavelength 8 --out-vessel /proc/wavecat_x.toml",
       "--out-vessel /proc/wavecat_x.toml: cannot write file"},
      {"calibrate --quiet --start /nonexistent.toml --out " + quote(dir + "/c.toml"), "--start /nonexistent.toml: file not found"},
      {"calibrate --quiet --config /nonexistent.toml --out " + quote(dir + "/c.toml"), "--config /nonexistent.toml: file not found"},
      {"validate --thresholds /nonexistent.toml", "--thresholds /nonexistent.toml: file not found"},
      {"validate --coefficients /nonexistent.toml", "--coefficients /nonexistent.toml: file not found"},
      {"sweep --wave-height nan --wavelength 8 --out " + quote(csv), "'nan' is not a finite number (allowed: a number >= 0 m"},
      {"sweep --wave-height 0.2 --wavelength abc --out " + quote(csv), "(allowed: [0.5, 1000] m)"},
      {"sweep --vary foil1.chord=nan --wave-height 0.2 --wavelength 8 --out " + quote(csv), "(allowed: [0.05, 2] m)"},
      {"sweep --sea-states " + quote(seas) + " --out " + quote(csv), "--sea-states line 2: wave_height_m = 5: must be"},
      {"sweep --wave-height 0.2 --wavelength 8 --heading head,head --out " + quote(csv), "--heading head,head: head is listed twice"},
  };
  for (const Case& c : cases) {
    const Result r = wavecat(c.args);
    SCOPED_TRACE("wavecat " + c.args + "\nstderr: " + r.err);
    EXPECT_GT(r.status, 0);
    EXPECT_EQ(lines_of(r.err).size(), 1u);
    EXPECT_NE(r.err.find(c.names), std::string::npos);
  }
  EXPECT_FALSE(std::filesystem::exists("/dev/REPORT.md"));
  EXPECT_FALSE(std::filesystem::exists(csv));
  EXPECT_FALSE(std::filesystem::exists(dir + "/c.toml"));
  std::filesystem::remove_all(dir);
}

// Reference: `simulate` writes through F.tmp and renames (cli.cpp), so a failed run — rejected
// input, or an error raised after the temporary file was opened (a duration too short for one
// encounter period) — leaves neither F nor F.tmp, and does not clobber an existing F.
TEST(Cli, SimulateWithBadInputLeavesNoOutputOrTemporaryFile) {
  const std::string out = temp_path("bad_simulate.csv");
  fs::remove(out);
  fs::remove(out + ".tmp");
  for (const std::string args :
       {"--wave-height -1 --wavelength 8", "--wave-height 0.1 --wavelength 8 --set foil1.x=99",
        "--wave-height 0.1 --wavelength 8 --duration 0.5"}) {
    const Result r = wavecat("simulate " + args + " --out " + quote(out));
    SCOPED_TRACE(args + "\nstderr: " + r.err);
    EXPECT_NE(r.status, 0);
    EXPECT_EQ(lines_of(r.err).size(), 1u);
    EXPECT_FALSE(fs::exists(out));
    EXPECT_FALSE(fs::exists(out + ".tmp"));
  }
  // An existing file survives a failed run unchanged.
  { std::ofstream(out) << "previous results\n"; }
  const Result r = wavecat("simulate --wave-height 0.1 --wavelength 8 --duration 0.5 --out " +
                           quote(out));
  EXPECT_NE(r.status, 0);
  EXPECT_EQ(read_file(out), "previous results\n");
  EXPECT_FALSE(fs::exists(out + ".tmp"));
  fs::remove(out);
}

// Reference: cli.cpp's CSV layout: a '#' comment line, then a header whose every column carries
// its unit suffix, then one row per time step including t = 0: 10 s / 0.02 s + 1 = 501 rows (the
// step is given explicitly so the count does not depend on the default dt).
TEST(Cli, SimulateWritesCsvWithUnitSuffixedHeaderAndOneRowPerStep) {
  const std::string out = temp_path("good_simulate.csv");
  fs::remove(out);
  const Result r = wavecat(
      "simulate --wave-height 0.1 --wavelength 8 --duration 10 --dt 0.02 --out " + quote(out));
  ASSERT_EQ(r.status, 0) << r.err;
  ASSERT_TRUE(fs::exists(out));
  EXPECT_FALSE(fs::exists(out + ".tmp"));
  const std::vector<std::string> lines = lines_of(read_file(out));
  ASSERT_GE(lines.size(), 3u);
  EXPECT_EQ(lines[0].rfind("#", 0), 0u) << lines[0];
  const std::vector<std::string> header = split(lines[1], ',');
  ASSERT_GE(header.size(), 6u);
  EXPECT_EQ(header[0], "t_s");
  EXPECT_EQ(header[1], "x_m");
  EXPECT_EQ(header[2], "u_mps");
  for (const std::string& h : header) {
    bool unit = false;
    for (const char* suffix : {"_s", "_m", "_mps", "_deg", "_N"})
      unit = unit || (h.size() > std::string(suffix).size() &&
                      h.compare(h.size() - std::string(suffix).size(), std::string::npos,
                                suffix) == 0);
    EXPECT_TRUE(unit) << "column without a unit suffix: " << h;
  }
  const size_t rows = lines.size() - 2;
  EXPECT_GT(rows, 400u);
  EXPECT_EQ(rows, 501u);
  for (size_t i = 2; i < lines.size(); ++i)
    ASSERT_EQ(split(lines[i], ',').size(), header.size()) << "row " << i - 1 << ": " << lines[i];
  EXPECT_NEAR(std::stod(split(lines.back(), ',')[0]), 10.0, 1e-9);
  EXPECT_NEAR(std::stod(split(lines[2], ',')[0]), 0.0, 1e-12);
  fs::remove(out);
}

// Reference: Outputs in sim/state.hpp: R_hull = friction + wave making + added resistance in waves
// - Froude-Krylov surge + the surge added-mass reaction, at every instant. The CSV used to omit the
// last part, so its parts did not add up to R_hull row by row (by up to 33 N while the boat
// accelerates) although their means did.
TEST(Cli, SimulateResistancePartsAddUpToTheHullResistanceInEveryRow) {
  const std::string out = temp_path("parts_simulate.csv");
  fs::remove(out);
  const Result r = wavecat("simulate --wave-height 0.25 --wavelength 8 --duration 30 --out " + quote(out));
  ASSERT_EQ(r.status, 0) << r.err;
  const std::vector<std::string> lines = lines_of(read_file(out));
  ASSERT_GE(lines.size(), 100u);
  // The comment line names the inputs and the sign conventions.
  for (const char* part : {"depth=10 m", "vessel=", "coefficients=", "theta + bow down", "R_* + aft"})
    EXPECT_NE(lines[0].find(part), std::string::npos) << part << " in " << lines[0];
  const std::vector<std::string> header = split(lines[1], ',');
  auto col = [&](const std::string& name) {
    const auto it = std::find(header.begin(), header.end(), name);
    EXPECT_NE(it, header.end()) << name;
    return static_cast<size_t>(it - header.begin());
  };
  const size_t R = col("R_hull_N"), f = col("R_friction_N"), w = col("R_wave_making_N"),
               a = col("R_added_waves_N"), fk = col("F_froude_krylov_x_N"),
               am = col("R_surge_added_mass_N");
  double worst = 0.0, largest_added_mass = 0.0;
  for (size_t i = 2; i < lines.size(); ++i) {
    const std::vector<std::string> v = split(lines[i], ',');
    const double sum = std::stod(v[f]) + std::stod(v[w]) + std::stod(v[a]) - std::stod(v[fk]) + std::stod(v[am]);
    worst = std::max(worst, std::abs(std::stod(v[R]) - sum));
    largest_added_mass = std::max(largest_added_mass, std::abs(std::stod(v[am])));
  }
  EXPECT_LT(worst, 1e-4);  // 9 significant digits in the file
  EXPECT_GT(largest_added_mass, 1.0);  // the part is really there: the boat accelerates and heaves
  fs::remove(out);
}

// Reference: the session-15 README walkthrough. A misspelled required option was reported as the
// missing one ("--wavelength is required"), never naming what the user typed; the error now names
// the unknown option first, in one line, exit 2.
TEST(Cli, AMisspelledRequiredOptionIsNamed) {
  for (const std::string& typo : {"--wavelenght 8", "--wavelenght=8"}) {
    const Result r = wavecat("forecast --wave-height 0.25 " + typo);
    EXPECT_EQ(r.status, 2) << typo;
    EXPECT_EQ(lines_of(r.err).size(), 1u) << r.err;
    EXPECT_NE(r.err.find("unknown option --wavelenght"), std::string::npos) << r.err;
    EXPECT_NE(r.err.find("--wavelength is required"), std::string::npos) << r.err;
  }
  // A genuinely missing option is still just that.
  const Result m = wavecat("forecast --wave-height 0.25");
  EXPECT_EQ(m.status, 2);
  EXPECT_EQ(m.err.find("unknown option"), std::string::npos) << m.err;
}

// Reference: towing-tank mode (--tow-speed) imposes the speed, so the output says so, reports the
// net force the carriage takes (T_S - R_hull) and no +-1 sigma band on a speed nobody predicted.
TEST(Cli, TowedForecastIsLabelledAndReportsTheNetForceWithoutASpeedBand) {
  const Result t = wavecat("forecast --wave-height 0.25 --wavelength 8 --tow-speed 0.69");
  ASSERT_EQ(t.status, 0) << t.err;
  EXPECT_NE(t.out.find("towed at 0.69 m/s"), std::string::npos) << t.out;
  EXPECT_NE(t.out.find("net force T_S - R_hull"), std::string::npos) << t.out;
  EXPECT_EQ(t.out.find("+- 1 sigma"), std::string::npos) << t.out;
  const Result j = wavecat("forecast --wave-height 0.25 --wavelength 8 --tow-speed 0.69 --json");
  ASSERT_EQ(j.status, 0) << j.err;
  const nlohmann::json o = nlohmann::json::parse(j.out);
  EXPECT_TRUE(o["velocity_std_mps"].is_null());
  EXPECT_DOUBLE_EQ(o["tow_speed_mps"].get<double>(), 0.69);
  EXPECT_NEAR(o["net_force_N"].get<double>(),
              o["thrust_total_mean_N"].get<double>() - o["hull_resistance_mean_N"].get<double>(), 1e-9);
  EXPECT_NEAR(o["velocity_mean_mps"].get<double>(), 0.69, 0.005);  // the carriage holds it
  // A free forecast has neither key.
  const nlohmann::json f = nlohmann::json::parse(wavecat("forecast --wave-height 0.25 --wavelength 8 --json --no-band").out);
  EXPECT_FALSE(f.contains("tow_speed_mps"));
  EXPECT_FALSE(f.contains("net_force_N"));
  // simulate --json says the same of a towed run (session-15 README check: its text printed the
  // net force, its JSON did not).
  const std::string csv = temp_path("towed_sim.csv");
  const Result s = wavecat("simulate --wave-height 0.25 --wavelength 8 --tow-speed 0.5 --duration 30 --json --out " + quote(csv));
  ASSERT_EQ(s.status, 0) << s.err;
  const nlohmann::json so = nlohmann::json::parse(s.out);
  EXPECT_DOUBLE_EQ(so["tow_speed_mps"].get<double>(), 0.5);
  EXPECT_NEAR(so["net_force_N"].get<double>(),
              so["thrust_total_mean_N"].get<double>() - so["hull_resistance_mean_N"].get<double>(), 1e-9);
  // And it has forecast's keys: velocity_std_mps is there, null (simulate computes no band; the
  // key was missing, session-21 review).
  ASSERT_TRUE(so.contains("velocity_std_mps")) << s.out;
  EXPECT_TRUE(so["velocity_std_mps"].is_null());
  fs::remove(csv);
}

// Reference: the stops are soft (vessel.hpp stop_stiffness), so steep short waves drive a foil
// past its stop angle; the table says so rather than print a hinge range the design cannot have
// without comment. 0.4 m / 4 m (H/lambda = 0.1) drives foil #2 ~12 deg past its 35 deg stops;
// the paper's reference cell stays inside them.
TEST(Cli, AForecastSaysWhenAFoilSwingsPastItsStops) {
  const Result steep = wavecat("forecast --wave-height 0.4 --wavelength 4 --no-band");
  ASSERT_EQ(steep.status, 0) << steep.err;
  // Session 18's fit: the bow pair swings to +38.5 deg there (the stern pair to -34.4 deg, inside
  // its stops; until session 17 the stern pair reached -47 deg).
  const std::string lead = "note: foil #1 swung ";
  const std::size_t at = steep.out.find(lead);
  ASSERT_NE(at, std::string::npos) << steep.out;
  EXPECT_NE(steep.out.find("past its 35 deg stops"), std::string::npos) << steep.out;
  // The overshoot is the larger of the two sides beyond 35 deg (here the positive one).
  const nlohmann::json j = nlohmann::json::parse(wavecat("forecast --wave-height 0.4 --wavelength 4 --no-band --json").out);
  const double lo = j["foil1_angle_min_deg"].get<double>(), hi = j["foil1_angle_max_deg"].get<double>();
  EXPECT_GT(hi, 37.0);
  EXPECT_NEAR(std::stod(steep.out.substr(at + lead.size())), std::max(hi, -lo) - 35.0, 0.051);  // printed to 3 digits
  const Result ref = wavecat("forecast --wave-height 0.25 --wavelength 8 --no-band");
  ASSERT_EQ(ref.status, 0) << ref.err;
  EXPECT_EQ(ref.out.find("past its"), std::string::npos) << ref.out;
}

// Reference: README "The uncalibrated model": with the built-in physical defaults the boat sails
// at 2.141 m/s at 0.25 m / 8 m (CFD 0.69; the calibrated set 0.675; 1.936 m/s without the hull's
// forward-speed terms, the built-in default up to session 17; 1.870 m/s with the 3/4-chord force
// direction, the built-in default up to session 16; 1.83 m/s before the session-14 hull and foil
// physics fixes). `--coefficients none` selects
// those defaults without writing a file, and with no fit there is no band and no envelope.
TEST(Cli, CoefficientsNoneRunsTheUncalibratedModel) {
  const Result r = wavecat("forecast --wave-height 0.25 --wavelength 8 --coefficients none --json");
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_EQ(r.err, "");  // no partial-file warning: no file was read
  const nlohmann::json j = nlohmann::json::parse(r.out);
  EXPECT_NEAR(j["velocity_mean_mps"].get<double>(), 2.141, 0.02);
  EXPECT_TRUE(j["velocity_std_mps"].is_null());
  EXPECT_TRUE(j["in_calibration_range"].is_null());
  const nlohmann::json cal = nlohmann::json::parse(wavecat("forecast --wave-height 0.25 --wavelength 8 --json --no-band").out);
  EXPECT_LT(cal["velocity_mean_mps"].get<double>(), 1.0);  // the default is the calibrated set
  // "none" is not a file: an output of that name is not "the same file as --coefficients".
  const std::string dir = temp_path("coef_none_dir");
  fs::remove_all(dir);
  fs::create_directories(dir);
  const Result sim = wavecat("simulate --wave-height 0.25 --wavelength 8 --duration 12 --coefficients none --out " +
                             quote(dir + "/none"));
  EXPECT_EQ(sim.status, 0) << sim.err;
  EXPECT_TRUE(fs::exists(dir + "/none"));
  fs::remove_all(dir);
}

// Reference: `params --json` lists every registry parameter with unit, default and range
// (cli.cpp cmd_params); the foil geometry and hull mass are the ones sweeps and users rely on.
TEST(Cli, ParamsJsonListsFoilAndHullParametersWithUnitDefaultAndRange) {
  const Result r = wavecat("params --json");
  ASSERT_EQ(r.status, 0) << r.err;
  const nlohmann::json j = nlohmann::json::parse(r.out);
  ASSERT_TRUE(j.is_array());
  std::vector<std::string> wanted{"hull.mass"};
  for (const char* f : {"foil1.", "foil2."})
    for (const char* k : {"x", "depth", "chord", "span", "pivot", "stiffness"})
      wanted.push_back(std::string(f) + k);
  for (const std::string& name : wanted) {
    SCOPED_TRACE(name);
    const nlohmann::json* entry = nullptr;
    for (const auto& e : j)
      if (e.contains("name") && e["name"] == name) entry = &e;
    ASSERT_NE(entry, nullptr) << "missing";
    ASSERT_TRUE((*entry)["unit"].is_string());
    EXPECT_FALSE((*entry)["unit"].get<std::string>().empty());
    ASSERT_TRUE((*entry)["default"].is_number());
    ASSERT_TRUE((*entry)["min"].is_number());
    ASSERT_TRUE((*entry)["max"].is_number());
    const double d = (*entry)["default"], lo = (*entry)["min"], hi = (*entry)["max"];
    EXPECT_LE(lo, d);
    EXPECT_LE(d, hi);
  }
  for (const auto& e : j)
    if (e["name"] == "foil1.x") {
      EXPECT_EQ(e["unit"], "m");
      EXPECT_EQ(e["default"].get<double>(), 0.5);
    }
}

// --no-band skips the 12 perturbed runs of the +-1 sigma band: same V_C, null sigma; without it
// the shipped (calibrated) coefficients give a finite positive band.
TEST(Cli, NoBandGivesTheSameSpeedWithoutTheSigmaBand) {
  const Result a = wavecat("forecast --wave-height 0.25 --wavelength 8 --json --no-band");
  const Result b = wavecat("forecast --wave-height 0.25 --wavelength 8 --json");
  ASSERT_EQ(a.status, 0) << a.err;
  ASSERT_EQ(b.status, 0) << b.err;
  const nlohmann::json ja = nlohmann::json::parse(a.out), jb = nlohmann::json::parse(b.out);
  EXPECT_TRUE(ja["velocity_std_mps"].is_null());
  EXPECT_EQ(ja["velocity_mean_mps"].get<double>(), jb["velocity_mean_mps"].get<double>());
  // The shipped coefficients carry a covariance, so the default forecast has its band: 0.0148 m/s
  // at this cell (calibration/REPORT.md sigmas propagated; measured in session 21 with the
  // separate stern spring, 0.0287 in session 20, 0.0347 in sessions 18-19, 0.0356 in session 17,
  // 0.0611 in session 15), within 20 %.
  ASSERT_TRUE(jb["velocity_std_mps"].is_number()) << b.out;
  EXPECT_NEAR(jb["velocity_std_mps"].get<double>(), 0.0148, 0.2 * 0.0148);
  // coef.hinge_stiffness_stern = 0 switches the stern pair to the bow's multiplier: the band's
  // difference must not step across that switch (0.103 m/s when its lower point was 0, review;
  // 0.0248 m/s with the term left out there, session 21).
  const Result c = wavecat("forecast --wave-height 0.25 --wavelength 8 --json --set coef.hinge_stiffness_stern=0");
  ASSERT_EQ(c.status, 0) << c.err;
  const nlohmann::json jc = nlohmann::json::parse(c.out);
  EXPECT_LT(jc["velocity_std_mps"].get<double>(), 0.04) << c.out;
}

// `calibrate --out` into a directory that does not exist fails at once, naming the directory,
// before any forecast runs (it used to fit for seconds and then say only "cannot write file").
TEST(Cli, CalibrateIntoAMissingDirectoryFailsBeforeFittingAndNamesIt) {
  const std::string out = temp_path("no_such_dir") + "/sub/coefficients.toml";
  const Result r = wavecat("calibrate --out " + quote(out));
  EXPECT_EQ(r.status, 1);
  EXPECT_EQ(lines_of(r.err).size(), 1u) << r.err;  // no progress lines: nothing was fitted
  EXPECT_NE(r.err.find("no_such_dir/sub does not exist"), std::string::npos) << r.err;
}

// Reference: found by the session-11 input review. Whole-file outputs were written to FILE.tmp
// and renamed over FILE whatever FILE was: `simulate --out /dev/null` run as root turned
// /dev/null into a plain file, a symbolic link was replaced by a file, a read-only file was
// overwritten (the rename needs only the directory's permission) and lost its mode. Now a link's
// target is replaced, a device is written in place, and an existing file keeps its mode. The
// device is a private copy of /dev/null (mknod, root only), never the real one.
TEST(Cli, WholeFileOutputsKeepLinksDevicesAndModes) {
  const fs::path d = temp_path("outputs");
  fs::remove_all(d);
  fs::create_directories(d);
  const std::string sim = "simulate --wave-height 0.2 --wavelength 8 --duration 12 --out ";
  // A link: its target gets the history, the link stays a link.
  { std::ofstream(d / "target.csv") << "# wavecat simulate: an older run\n"; }
  fs::create_symlink("target.csv", d / "link.csv");
  Result r = wavecat(sim + quote((d / "link.csv").string()));
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_TRUE(fs::is_symlink(fs::symlink_status(d / "link.csv")));
  EXPECT_EQ(read_file((d / "target.csv").string()).rfind("# wavecat simulate:", 0), 0u);
  // An existing file's permission bits survive the replacement (balance --out, simulate --out).
  { std::ofstream(d / "mode.csv") << "# wavecat balance: an older run\n"; }
  fs::permissions(d / "mode.csv", fs::perms::owner_read | fs::perms::owner_write | fs::perms::group_read);
  r = wavecat("balance --wave-height 0.25 --wavelength 8 --speeds 0.5,0.6 --out " + quote((d / "mode.csv").string()));
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_EQ(fs::status(d / "mode.csv").permissions() & fs::perms::all,
            fs::perms::owner_read | fs::perms::owner_write | fs::perms::group_read);
  EXPECT_NE(read_file((d / "mode.csv").string()), "# wavecat balance: an older run\n");  // and it was replaced
  // A directory is refused at once, naming the option.
  fs::create_directories(d / "dir.csv");
  r = wavecat(sim + quote((d / "dir.csv").string()));
  EXPECT_EQ(r.status, 1);
  EXPECT_EQ(lines_of(r.err).size(), 1u) << r.err;
  EXPECT_NE(r.err.find("--out " + (d / "dir.csv").string() + ": is a directory"), std::string::npos) << r.err;
  // A dangling link creates its target and stays a link.
  fs::create_symlink("new_target.csv", d / "dangling.csv");
  r = wavecat(sim + quote((d / "dangling.csv").string()));
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_TRUE(fs::is_symlink(fs::symlink_status(d / "dangling.csv")));
  EXPECT_EQ(read_file((d / "new_target.csv").string()).rfind("# wavecat simulate:", 0), 0u);
  fs::remove_all(d);
}

// A character device is written in place and stays a device (a private copy of /dev/null made
// with mknod, never the real one; root only).
TEST(Cli, ADeviceOutputIsWrittenInPlace) {
  const fs::path d = temp_path("device_out");
  fs::remove_all(d);
  fs::create_directories(d);
  const std::string dev = (d / "null").string();
  if (std::system(("mknod " + quote(dev) + " c 1 3 2>/dev/null").c_str()) != 0)
    GTEST_SKIP() << "mknod needs root (CAP_MKNOD)";
  for (const std::string& cmd : {"simulate --wave-height 0.2 --wavelength 8 --duration 12 --out " + quote(dev),
                                 "balance --wave-height 0.25 --wavelength 8 --speeds 0.5 --out " + quote(dev),
                                 "sweep --wave-height 0.2 --wavelength 8 --duration 20 --out " + quote(dev)}) {
    const Result r = wavecat(cmd);
    EXPECT_EQ(r.status, 0) << cmd << "\n" << r.err;
    EXPECT_TRUE(fs::is_character_file(dev)) << cmd;
  }
  EXPECT_FALSE(fs::exists(dev + ".tmp"));
  // optimise reads its vessel file back: a device is refused before the search.
  const Result r = wavecat("optimise --vary foil1.x=0.5:1.0 --wave-height 0.25 --wavelength 8 --max-evals 2 "
                           "--duration 20 --out-vessel " + quote(dev));
  EXPECT_EQ(r.status, 1);
  EXPECT_NE(r.err.find("--out-vessel " + dev + ": not a regular file"), std::string::npos) << r.err;
  fs::remove_all(d);
}

// Reference: the session-11 code review. `--out /dev/stdout` with stdout redirected to a file
// (`>> log.txt`) resolved /dev/stdout -> /proc/self/fd/1 -> log.txt and renamed the CSV over it:
// the log's earlier contents were lost, and the summary printed afterwards went to the unlinked
// old file. Now the descriptor is written in place: the log keeps its head, then the CSV, then
// the summary. The same for a line-by-line output (sweep --out).
TEST(Cli, OutToDevStdoutAppendsToTheRedirectedFile) {
  const fs::path d = temp_path("stdout_out");
  fs::remove_all(d);
  fs::create_directories(d);
  for (const std::string& cmd : {std::string("simulate --wave-height 0.2 --wavelength 8 --duration 12"),
                                 std::string("sweep --wave-height 0.2 --wavelength 8 --duration 20")}) {
    const std::string log = (d / "log.txt").string();
    { std::ofstream(log) << "precious\n"; }
    const int st = std::system(("cd " + quote(d.string()) + " && " + quote(WAVECAT_BINARY) + " " + cmd +
                                " --out /dev/stdout >> log.txt 2>err.txt").c_str());
    ASSERT_TRUE(WIFEXITED(st)) << cmd;
    EXPECT_EQ(WEXITSTATUS(st), 0) << cmd << read_file((d / "err.txt").string());
    const std::string text = read_file(log);
    EXPECT_EQ(text.rfind("precious\n", 0), 0u) << cmd << "\n" << text.substr(0, 200);
    const std::string head = cmd.rfind("simulate", 0) == 0 ? "# wavecat simulate:" : "# wavecat sweep:";
    const auto csv = text.find(head), summary = text.find(cmd.rfind("simulate", 0) == 0 ? "wavecat simulate: H" : "wavecat sweep: 1 case");
    EXPECT_NE(csv, std::string::npos) << cmd;
    EXPECT_NE(summary, std::string::npos) << cmd << "\n" << text.substr(text.size() > 400 ? text.size() - 400 : 0);
    EXPECT_LT(csv, summary) << cmd;
  }
  // --resume reads and truncates its file: through /dev/stdout that would be the redirected log.
  const std::string log = (d / "log.txt").string();
  { std::ofstream(log) << "precious\n"; }
  const int st = std::system(("cd " + quote(d.string()) + " && " + quote(WAVECAT_BINARY) +
                              " sweep --wave-height 0.2 --wavelength 8 --duration 20 --resume --out /dev/stdout >> log.txt 2>err.txt").c_str());
  ASSERT_TRUE(WIFEXITED(st));
  EXPECT_EQ(WEXITSTATUS(st), 1);
  EXPECT_EQ(read_file(log), "precious\n");
  EXPECT_NE(read_file((d / "err.txt").string()).find("--resume: --out /dev/stdout is not a regular file"), std::string::npos);
  fs::remove_all(d);
}

// A read-only file is refused for a user who may not write it (the rename used to overwrite it).
// CI runs as root, which may write any file, so the command runs as `nobody` through setpriv.
TEST(Cli, AReadOnlyOutputIsRefusedForAUserWhoMayNotWriteIt) {
  const fs::path d = temp_path("readonly_out");
  fs::remove_all(d);
  fs::create_directories(d);
  const fs::path f = d / "ro.csv";
  { std::ofstream(f) << "keep\n"; }
  fs::permissions(f, fs::perms::owner_read | fs::perms::group_read | fs::perms::others_read);
  std::string prefix;
  if (::geteuid() == 0) {
    if (std::system("command -v setpriv >/dev/null 2>&1") != 0) GTEST_SKIP() << "root without setpriv";
    fs::permissions(d, fs::perms::all);  // nobody must reach the file (the refusal needs no write)
    prefix = "setpriv --reuid=65534 --regid=65534 --clear-groups ";
    // A checkout under /root (mode 700) is out of nobody's reach: nothing to test then.
    if (std::system((prefix + quote(WAVECAT_BINARY) + " params >/dev/null 2>&1").c_str()) != 0)
      GTEST_SKIP() << "nobody cannot run " << WAVECAT_BINARY << " or read its data files";
  }
  const int st = std::system((prefix + quote(WAVECAT_BINARY) + " simulate --wave-height 0.2 --wavelength 8 --duration 12 --out " +
                              quote(f.string()) + " >/dev/null 2>" + quote((d / "err.txt").string())).c_str());
  ASSERT_TRUE(WIFEXITED(st));
  EXPECT_EQ(WEXITSTATUS(st), 1) << read_file((d / "err.txt").string());
  EXPECT_NE(read_file((d / "err.txt").string()).find("cannot write file (Permission denied)"), std::string::npos)
      << read_file((d / "err.txt").string());
  EXPECT_EQ(read_file(f.string()), "keep\n");
  fs::remove_all(d);
}

// Reference: the session-11 input review. calibrate refused an explicit --config as its
// output but not the default one, nor the reference CSVs it had just read (`--data D --out
// D/cfd_velocity.csv` replaced Table 11 by TOML), and found an unwritable --report only after
// the fit, leaving the new coefficients written without their report.
TEST(Cli, CalibrateRefusesToWriteOverItsInputsAndFailsBeforeFitting) {
  const fs::path d = temp_path("calib_inputs");
  fs::remove_all(d);
  fs::create_directories(d);
  fs::copy(std::string(WAVECAT_SOURCE_ROOT) + "/data/reference", d / "data", fs::copy_options::recursive);
  const std::string table = read_file((d / "data" / "cfd_velocity.csv").string());
  Result r = wavecat("calibrate --quiet --data " + quote((d / "data").string()) + " --out " +
                     quote((d / "data" / "cfd_velocity.csv").string()));
  EXPECT_EQ(r.status, 1);
  EXPECT_EQ(lines_of(r.err).size(), 1u) << r.err;
  EXPECT_NE(r.err.find("the same file as a file of the reference data directory (--data)"), std::string::npos) << r.err;
  EXPECT_EQ(read_file((d / "data" / "cfd_velocity.csv").string()), table);
  // A report that is a directory: one line naming --report, before any forecast, and no
  // coefficients file either.
  fs::create_directories(d / "report_dir");
  r = wavecat("calibrate --out " + quote((d / "c.toml").string()) + " --report " + quote((d / "report_dir").string()));
  EXPECT_EQ(r.status, 1);
  EXPECT_EQ(lines_of(r.err).size(), 1u) << r.err;  // no progress lines: nothing was fitted
  EXPECT_NE(r.err.find("--report " + (d / "report_dir").string() + ": is a directory"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(d / "c.toml"));
  fs::remove_all(d);
}

// Reference: the session-11 input review, each a one-line error that did not say enough:
// an unknown command ("A subcommand is required"), a value of the wrong kind ("Could not
// convert: --threads = 1e3"), an out-of-range value printed rounded into the range
// ("--tow-speed = 10: must be in [-5, 10]"). `--version` was an unknown command too.
TEST(Cli, ErrorsNameTheCommandTheKindOfValueAndTheExactValue) {
  Result r = wavecat("bogus");
  EXPECT_EQ(r.status, 2);
  EXPECT_EQ(lines_of(r.err).size(), 1u) << r.err;
  EXPECT_NE(r.err.find("unknown command 'bogus': one of forecast, simulate"), std::string::npos) << r.err;
  // No command at all, or an option in its place (session-13 audit: "A subcommand is required").
  r = wavecat("--bogus");
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find("a command is required: forecast, simulate"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("got '--bogus'"), std::string::npos) << r.err;
  r = wavecat("--version");
  EXPECT_EQ(r.status, 0) << r.err;
  EXPECT_EQ(r.out.rfind("wavecat ", 0), 0u) << r.out;
  r = wavecat("optimize --help");  // the alias is a command too
  EXPECT_EQ(r.status, 0) << r.err;
  r = wavecat("sweep --wave-height 0.2 --wavelength 8 --threads 1e3 --out " + quote(temp_path("never.csv")));
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find("--threads: '1e3' is not a decimal integer"), std::string::npos) << r.err;
  r = wavecat("forecast --wave-height 0.2 --wavelength 8 --dt abc");
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find("--dt: 'abc' is not a finite decimal number"), std::string::npos) << r.err;
  r = wavecat("forecast --wave-height 0.2 --wavelength 8 --tow-speed 10.0000001");
  EXPECT_EQ(r.status, 1);
  EXPECT_NE(r.err.find("--tow-speed = 10.0000001: must be in [-5, 10] m/s"), std::string::npos) << r.err;
  r = wavecat("forecast --wave-height 0.2 --wavelength 1000.0001");
  EXPECT_NE(r.err.find("--wavelength = 1000.0001: must be in [0.5, 1000] m"), std::string::npos) << r.err;
}

// Reference: the session-11 input review. The forecast's start-up phase could use all of
// --duration and the fine phase then got ten wave periods on top (`--duration 5` simulated
// 27.7 s), and a run shorter than the wave ramp averaged a ramp period. Now --duration bounds
// the whole run (to within one step) and a run with no whole period after the ramp is refused.
TEST(Cli, DurationBoundsTheWholeForecast) {
  for (const double d : {8.0, 30.0, 60.0}) {
    const Result r = wavecat("forecast --no-band --json --wave-height 0.25 --wavelength 8 --duration " + std::to_string(d));
    ASSERT_EQ(r.status, 0) << r.err;
    const nlohmann::json j = nlohmann::json::parse(r.out);
    EXPECT_LE(j["simulated_time_s"].get<double>(), d + 0.04 + 1e-9) << d;  // one default step
    EXPECT_GE(j["simulated_time_s"].get<double>(), d - 0.08) << d;  // not steady: it ran to the end
  }
  const Result r = wavecat("forecast --no-band --wave-height 0.25 --wavelength 8 --duration 5");
  EXPECT_EQ(r.status, 1);
  EXPECT_NE(r.err.find("duration = 5 s: too short for one whole encounter period after start-up"), std::string::npos) << r.err;
  // Still water has neither a wave ramp nor a wave period to quote: its averaging periods are
  // heave natural periods (1.53 s for the bundled vessel; the message named a 2.26 s wave period
  // until session 23, probe).
  const Result calm = wavecat("simulate --wave-height 0 --wavelength 8 --duration 5 --out " + temp_path("calm5.csv"));
  EXPECT_EQ(calm.status, 1);
  EXPECT_NE(calm.err.find("too short for one whole averaging period in still water"), std::string::npos) << calm.err;
  EXPECT_NE(calm.err.find("heave periods of ~1.53 s"), std::string::npos) << calm.err;
  EXPECT_EQ(calm.err.find("wave ramp"), std::string::npos) << calm.err;
  EXPECT_FALSE(std::filesystem::exists(temp_path("calm5.csv")));  // no half-written output
}

// Reference: the session-11 input review. A coefficients file's [correlation] that is no
// correlation matrix (symmetric, unit diagonal, -0.9 elsewhere: eigenvalues down to -0.8 for 3
// coefficients) gave a band of "+- 0 m/s" (the negative variance floored), and a fractional
// [fit] average_periods was cast to 0; both were accepted outright with --no-band.
TEST(Cli, CoefficientFilesWithImpossibleCovarianceTablesAreRefused) {
  const std::string shipped = read_file(std::string(WAVECAT_SOURCE_ROOT) + "/calibration/coefficients.toml");
  auto variant = [&](const std::string& name, const std::string& from, const std::string& to) {
    std::string t = shipped;
    const auto p = t.find(from);
    EXPECT_NE(p, std::string::npos) << from;
    if (p != std::string::npos) t.replace(p, from.size(), to);
    const std::string path = temp_path(name);
    std::ofstream(path) << t;
    return path;
  };
  const std::string ap = variant("ap.toml", "average_periods = 12", "average_periods = 0.5");
  for (const std::string extra : {"", " --no-band"}) {
    const Result r = wavecat("forecast --wave-height 0.25 --wavelength 8 --coefficients " + quote(ap) + extra);
    EXPECT_EQ(r.status, 1) << extra;
    EXPECT_EQ(lines_of(r.err).size(), 1u) << r.err;
    EXPECT_NE(r.err.find("[fit] average_periods must be an integer in [1, 1000]"), std::string::npos) << r.err;
  }
  // Three coefficients with pairwise correlation -0.9: the smallest eigenvalue is 1 - 2 x 0.9.
  const std::string tbl =
      "[sigma]\nform_factor = 0.05\nfoil_drag = 0.1\nfoil_lift_slope = 0.01\n\n"
      "[correlation]\nnames = [\"form_factor\", \"foil_drag\", \"foil_lift_slope\"]\n"
      "form_factor = [1, -0.9, -0.9]\nfoil_drag = [-0.9, 1, -0.9]\nfoil_lift_slope = [-0.9, -0.9, 1]\n";
  const std::string np = temp_path("notpsd.toml");
  std::ofstream(np) << "[coef]\nform_factor = 0.2\nfoil_drag = 1.0\nfoil_lift_slope = 1.0\n\n" << tbl;
  const Result r = wavecat("forecast --wave-height 0.25 --wavelength 8 --coefficients " + quote(np));
  EXPECT_EQ(r.status, 1);
  EXPECT_EQ(lines_of(r.err).size(), 1u) << r.err;
  EXPECT_NE(r.err.find("[correlation] is not a correlation matrix: not positive semi-definite (smallest eigenvalue -0.8)"),
            std::string::npos) << r.err;
  std::remove(ap.c_str());
  std::remove(np.c_str());
}

// `simulate --out` and `sweep --out` into a missing directory fail with one line that names the
// directory (they used to say only "cannot open for writing"), and leave no file behind.
TEST(Cli, SimulateAndSweepIntoAMissingDirectoryNameIt) {
  const std::string dir = temp_path("no_such_dir_out") + "/sub";
  for (const std::string& cmd :
       {std::string("simulate --wave-height 0.2 --wavelength 8 --duration 5 --out "),
        std::string("sweep --wave-height 0.2 --wavelength 8 --out ")}) {
    const Result r = wavecat(cmd + quote(dir + "/x.csv"));
    EXPECT_EQ(r.status, 1) << cmd;
    EXPECT_EQ(lines_of(r.err).size(), 1u) << r.err;
    EXPECT_NE(r.err.find("no_such_dir_out/sub does not exist"), std::string::npos) << r.err;
    EXPECT_FALSE(std::filesystem::exists(dir)) << cmd;
  }
}

// `optimise --out-vessel` into a missing directory fails before the first evaluation (it used to
// fail only when writing the result, after the whole search): the --history file, opened just
// before the search starts, is never created.
TEST(Cli, OptimiseIntoAMissingDirectoryFailsBeforeSearching) {
  const std::string dir = temp_path("no_such_dir_opt") + "/sub";
  const std::string hist = temp_path("opt_history_never.csv");
  std::filesystem::remove(hist);
  const Result r = wavecat("optimise --vary foil1.x=0.3:1 --wave-height 0.2 --wavelength 8 --max-evals 50 --history " +
                           quote(hist) + " --out-vessel " + quote(dir + "/v.toml"));
  EXPECT_EQ(r.status, 1);
  EXPECT_EQ(lines_of(r.err).size(), 1u) << r.err;
  EXPECT_NE(r.err.find("--out-vessel"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("no_such_dir_opt/sub does not exist"), std::string::npos) << r.err;
  EXPECT_FALSE(std::filesystem::exists(hist));
  // An existing directory as --out-vessel is refused up front too.
  const std::string adir = temp_path("opt_out_is_a_dir");
  std::filesystem::create_directories(adir);
  const Result d = wavecat("optimise --vary foil1.x=0.3:1 --wave-height 0.2 --wavelength 8 --max-evals 50 --history " +
                           quote(hist) + " --out-vessel " + quote(adir));
  EXPECT_EQ(d.status, 1);
  EXPECT_NE(d.err.find("--out-vessel " + adir + ": is a directory"), std::string::npos) << d.err;
  EXPECT_FALSE(std::filesystem::exists(hist));
  std::filesystem::remove(adir);
}

// Reference: the session-8 review. A coefficients or vessel file that sets nothing (empty, or cut
// off before its first table) ran the built-in defaults unnoticed (1.83 m/s against the
// calibrated 0.83 m/s); now it is a one-line error. A partial file still runs, with a warning on
// stderr after the result that names what keeps its default.
TEST(Cli, EmptyParameterFilesAreRefusedAndPartialOnesWarned) {
  const std::string empty = temp_path("empty.toml"), header = temp_path("header_only.toml"),
                    part = temp_path("part.toml");
  { std::ofstream(empty) << ""; }
  { std::ofstream(header) << "[coef]\n"; }
  { std::ofstream(part) << "[coef]\nform_factor = 0.2\n"; }
  for (const std::string& f : {empty, header}) {
    const Result r = wavecat("forecast --wave-height 0.25 --wavelength 8 --coefficients " + quote(f));
    SCOPED_TRACE(r.err);
    EXPECT_EQ(r.status, 1);
    EXPECT_EQ(lines_of(r.err).size(), 1u);
    EXPECT_NE(r.err.find(f + ": sets no coefficients"), std::string::npos);
    EXPECT_EQ(r.out, "");
  }
  const Result v = wavecat("forecast --wave-height 0.25 --wavelength 8 --vessel " + quote(empty));
  EXPECT_EQ(v.status, 1);
  EXPECT_NE(v.err.find(empty + ": sets no vessel parameters"), std::string::npos) << v.err;
  const Result p = wavecat("forecast --wave-height 0.1 --wavelength 8 --duration 60 --no-band --coefficients " + quote(part));
  EXPECT_EQ(p.status, 0) << p.err;
  EXPECT_NE(p.err.find("warning: " + part + " does not set "), std::string::npos) << p.err;
  EXPECT_NE(p.err.find("built-in defaults used"), std::string::npos) << p.err;
  for (const std::string& f : {empty, header, part}) std::remove(f.c_str());
}

// Reference: the session-8 review. An output naming one of the command's inputs (or another of
// its outputs) replaced the input with exit 0; now the command refuses before running, and the
// input is unchanged.
TEST(Cli, AnOutputThatIsAnInputOrAnotherOutputIsRefused) {
  const std::string vessel = temp_path("v_in.toml");
  fs::copy_file(std::string(WAVECAT_SOURCE_ROOT) + "/data/vessels/wave-controller.toml", vessel,
                fs::copy_options::overwrite_existing);
  const std::string before = read_file(vessel);
  const Result s = wavecat("simulate --wave-height 0.2 --wavelength 8 --duration 5 --vessel " + quote(vessel) +
                           " --out " + quote(vessel));
  EXPECT_EQ(s.status, 1);
  EXPECT_EQ(lines_of(s.err).size(), 1u) << s.err;
  EXPECT_NE(s.err.find("the same file as --vessel"), std::string::npos) << s.err;
  EXPECT_EQ(read_file(vessel), before);
  const std::string cx = temp_path("cx.toml");
  fs::remove(cx);
  const Result c = wavecat("calibrate --out " + quote(cx) + " --report " + quote(cx));
  EXPECT_EQ(c.status, 1);
  EXPECT_NE(c.err.find("the same file as"), std::string::npos) << c.err;
  EXPECT_FALSE(fs::exists(cx));
  // calibrate's default report (REPORT.md beside --out) is checked too.
  const std::string rep = temp_path("REPORT.md");
  const Result d = wavecat("calibrate --out " + quote(fs::path(rep).parent_path().string() + "/REPORT.md"));
  EXPECT_EQ(d.status, 1);
  EXPECT_NE(d.err.find("--report"), std::string::npos) << d.err;
  fs::remove(vessel);
}

// Reference: the session-8 review. A sweep in which no case finished exited 0; it now exits 1
// (the CSV keeps each row's reason), while a sweep with some failed rows still exits 0.
TEST(Cli, SweepWithNoFinishedCaseExitsNonZero) {
  const std::string out = temp_path("allfail.csv");
  fs::remove(out);
  // foil1.x = 3.2 m puts the bow foils onto the stern foils: every case is an invalid row. (A
  // too-short duration, the case used until session 13, is now refused before the sweep.)
  const Result r = wavecat("sweep --vary foil1.x=3.2 --wave-height 0.25 --wavelength 8 --duration 20 --threads 1 --out " + quote(out));
  EXPECT_EQ(r.status, 1) << r.err;
  EXPECT_NE(r.err.find("no case finished"), std::string::npos) << r.err;
  EXPECT_NE(read_file(out).find("invalid"), std::string::npos);
  fs::remove(out);
}

// Reference: the session-8 review. optimise checked the sea state only inside each evaluation:
// a wave above the breaking limit ran 8 designs "scored -100" and wrote the history. It is now
// refused before the first evaluation, in one line, with no file written. A negative --seed (CLI11
// wrapped it to 2^64 - 1) is refused too.
TEST(Cli, OptimiseRefusesABreakingWaveAndANegativeSeedBeforeRunning) {
  const std::string hist = temp_path("h5.csv");
  fs::remove(hist);
  const Result r = wavecat("optimise --vary foil1.x=0.2:1.5 --wave-height 5 --wavelength 8 --history " + quote(hist));
  EXPECT_EQ(r.status, 1);
  EXPECT_EQ(lines_of(r.err).size(), 1u) << r.err;
  EXPECT_NE(r.err.find("--wave-height = 5"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(hist));
  const Result s = wavecat("optimise --vary foil1.x=0.2:1.5 --wave-height 0.2 --wavelength 8 --seed -1 --history " + quote(hist));
  EXPECT_NE(s.status, 0);
  EXPECT_NE(s.err.find("--seed"), std::string::npos) << s.err;
  EXPECT_FALSE(fs::exists(hist));
}

// Reference: the session-8 review. A simulate ended by a signal (Ctrl-C, `timeout`) left its
// multi-GB F.tmp behind; files.hpp TempFileGuard removes it on SIGINT/SIGTERM/SIGHUP.
TEST(Cli, SimulateKilledMidRunLeavesNoTemporaryFile) {
  const std::string out = temp_path("killed.csv");
  fs::remove(out);
  fs::remove(out + ".tmp");
  // 10^6 steps (~10 s of computing), ended by SIGTERM once its .tmp file exists (polled, so a
  // slow machine cannot send the signal before the file and its guard are there; exit 2 if the
  // file never appears within 30 s). 143 = 128 + SIGTERM: the guard removes the file, then lets
  // the signal end the process as it would have.
  // Since session 11 also SIGUSR1 and SIGALRM (the input review found them leaving the .tmp):
  // 138 = 128 + 10, 142 = 128 + 14 on Linux.
  for (const auto& [sig, code] : {std::pair<std::string, int>{"TERM", 143}, {"USR1", 138}, {"ALRM", 142}}) {
    const int st = wavecat_test::signal_when_ready(
        quote(WAVECAT_BINARY) + " simulate --wave-height 0.25 --wavelength 8 --dt 0.001 --duration 1000 --out " +
            quote(out) + " >/dev/null 2>&1",
        "[ -e " + quote(out + ".tmp") + " ]", "kill -" + sig + " $pid; wait $pid; exit $?");
    ASSERT_TRUE(WIFEXITED(st)) << sig;
    EXPECT_EQ(WEXITSTATUS(st), code) << sig << " (2: the .tmp file never appeared)";
    EXPECT_FALSE(fs::exists(out + ".tmp")) << sig;
    EXPECT_FALSE(fs::exists(out)) << sig;
  }
}

// Reference: the session-8 code review. (1) The .tmp guard must leave an ignored signal ignored:
// `nohup wavecat simulate ...` has to survive SIGHUP, and a killed run still leaves no .tmp.
// (2) The default coefficients file is an input too: `simulate --out calibration/coefficients.toml`
// overwrote the calibration (checked on a copy of the data root, WAVECAT_DATA_DIR). (3) A
// same-kind update in place (optimise --vessel v --out-vessel v) is allowed, and optimise's
// up-front check is of the wave only: a baseline too deep for --depth 1.1 m is clipped into
// bounds that fit (foil depths 0.55-0.6 m), as before.
TEST(Cli, SignalGuardKeepsIgnoredSignalsIgnored) {
  const std::string out = temp_path("nohup.csv");
  fs::remove(out);
  fs::remove(out + ".tmp");
  const int st = wavecat_test::signal_when_ready(
      "trap '' HUP; " + quote(WAVECAT_BINARY) +
          " simulate --wave-height 0.25 --wavelength 8 --dt 0.001 --duration 1000 --out " + quote(out) +
          " >/dev/null 2>&1",
      "[ -e " + quote(out + ".tmp") + " ]",
      "kill -HUP $pid; sleep 0.5; if kill -0 $pid 2>/dev/null; then kill -TERM $pid; wait $pid; exit 0; else exit 1; fi");
  ASSERT_TRUE(WIFEXITED(st));
  // 0: alive after SIGHUP; 1: died of it; 2: its .tmp file never appeared (nothing checked).
  EXPECT_EQ(WEXITSTATUS(st), 0) << "1: the run died of an ignored SIGHUP; 2: no .tmp file";
  EXPECT_FALSE(fs::exists(out + ".tmp"));
}

// Reference: the session-13 input audit. Every command wrote over any existing file it was
// given: `sweep --out data/reference/cfd_velocity.csv`, `balance --out calibration/thresholds.toml`,
// `calibrate --report calibration/coefficients.toml` (every later forecast then failed to parse
// it), `simulate --out` over a source file or the program itself. Now an existing file is
// replaced only when wavecat wrote it (its first line), and a file another process holds the
// output lock on (a running sweep) is not replaced at all.
// Reference: the session-21 review. A file wavecat wrote could be replaced by any other wavecat
// output: `simulate --out calibration/coefficients.toml` turned the shipped calibration into a
// CSV (every later forecast then failed), `balance --out best.toml` an optimised vessel. Now an
// existing wavecat output is replaced only by one of its own kind (its first line).
TEST(Cli, OutputsReplaceOnlyWavecatFilesOfTheirOwnKind) {
  const fs::path d = temp_path("kinds");
  fs::remove_all(d);
  fs::create_directories(d);
  const std::string coef = (d / "coefficients.toml").string(), vessel = (d / "best.toml").string(),
                    table = (d / "s.csv").string();
  fs::copy_file(std::string(WAVECAT_SOURCE_ROOT) + "/calibration/coefficients.toml", coef);
  const std::string coef_text = read_file(coef);
  const std::string opt = "optimise --vary foil1.x=0.4:0.6 --wave-height 0.2 --wavelength 8 --max-evals 2 --duration 30";
  ASSERT_EQ(wavecat(opt + " --out-vessel " + quote(vessel)).status, 0);
  ASSERT_EQ(wavecat("simulate --wave-height 0.2 --wavelength 8 --duration 12 --out " + quote(table)).status, 0);
  const std::string vessel_text = read_file(vessel), table_text = read_file(table);
  const struct { std::string cmd, expect; } refused[] = {
      {"simulate --wave-height 0.2 --wavelength 8 --duration 12 --out " + quote(coef), "is a wavecat coefficients file"},
      {"balance --wave-height 0.25 --wavelength 8 --speeds 0.5 --out " + quote(vessel), "is a wavecat vessel file"},
      {"sweep --wave-height 0.2 --wavelength 8 --duration 20 --out " + quote(coef), "is a wavecat coefficients file"},
      {opt + " --out-vessel " + quote(table), "is a wavecat time history (simulate)"},
      // Session-23 probe: each command's CSV is its own kind (`balance --out` silently replaced
      // a sweep's file, `sweep --out` a time history).
      {"balance --wave-height 0.25 --wavelength 8 --speeds 0.5 --out " + quote(table), "is a wavecat time history (simulate), and this writes a force balance"},
      {"sweep --wave-height 0.2 --wavelength 8 --duration 20 --out " + quote(table), "is a wavecat time history (simulate), and this writes a sweep table"},
      {opt + " --history " + quote(table), "is a wavecat time history (simulate), and this writes a convergence history"},
      {opt + " --history " + quote(vessel), "is a wavecat vessel file"},
      {"calibrate --out " + quote(vessel) + " --report " + quote((d / "R.md").string()), "is a wavecat vessel file"},
  };
  for (const auto& r : refused) {
    const Result x = wavecat(r.cmd);
    EXPECT_EQ(x.status, 1) << r.cmd;
    EXPECT_EQ(lines_of(x.err).size(), 1u) << r.cmd << ": " << x.err;
    EXPECT_NE(x.err.find(r.expect), std::string::npos) << r.cmd << ": " << x.err;
  }
  EXPECT_EQ(read_file(coef), coef_text);
  EXPECT_EQ(read_file(vessel), vessel_text);
  EXPECT_EQ(read_file(table), table_text);
  EXPECT_FALSE(fs::exists(d / "R.md"));
  // The same kind is replaced as before.
  EXPECT_EQ(wavecat("simulate --wave-height 0.25 --wavelength 8 --duration 12 --out " + quote(table)).status, 0);
  EXPECT_EQ(wavecat(opt + " --out-vessel " + quote(vessel)).status, 0);
  fs::remove_all(d);
}

TEST(Cli, OutputsReplaceOnlyFilesWavecatWrote) {
  const fs::path d = temp_path("foreign");
  fs::remove_all(d);
  fs::create_directories(d);
  const std::string foreign = "# Source: Table 11 of the paper\nH_m,lambda_m,V_C_mps\n0.25,8,0.69\n";
  const std::string csv = (d / "table.csv").string(), toml = (d / "thresholds.toml").string();
  { std::ofstream(csv) << foreign; }
  { std::ofstream(toml) << foreign; }
  for (const std::string& cmd :
       {"simulate --wave-height 0.2 --wavelength 8 --duration 12 --out " + quote(csv),
        "sweep --wave-height 0.2 --wavelength 8 --duration 20 --out " + quote(csv),
        "balance --wave-height 0.25 --wavelength 8 --speeds 0.5 --out " + quote(csv),
        "optimise --vary foil1.x=0.4:0.6 --wave-height 0.2 --wavelength 8 --max-evals 2 --history " + quote(csv),
        "optimise --vary foil1.x=0.4:0.6 --wave-height 0.2 --wavelength 8 --max-evals 2 --out-vessel " + quote(toml),
        "calibrate --out " + quote((d / "c.toml").string()) + " --report " + quote(toml)}) {
    const Result r = wavecat(cmd);
    EXPECT_EQ(r.status, 1) << cmd;
    EXPECT_EQ(lines_of(r.err).size(), 1u) << cmd << ": " << r.err;
    EXPECT_NE(r.err.find("is not a wavecat output"), std::string::npos) << cmd << ": " << r.err;
  }
  EXPECT_EQ(read_file(csv), foreign);
  EXPECT_EQ(read_file(toml), foreign);
  EXPECT_FALSE(fs::exists(d / "c.toml"));
  // A binary's first "line" holds NUL bytes, which cut the message short before its advice
  // (session-15 README walkthrough, `--out build/wavecat`): the whole line must still come out.
  const std::string bin = (d / "program").string();
  { std::ofstream(bin, std::ios::binary) << std::string("\x7F" "ELF\x02\x01\0\0\0\0 more", 14) << "\n"; }
  const Result rb = wavecat("simulate --wave-height 0.2 --wavelength 8 --duration 12 --out " + quote(bin));
  EXPECT_EQ(rb.status, 1);
  EXPECT_EQ(lines_of(rb.err).size(), 1u) << rb.err;
  EXPECT_NE(rb.err.find("remove it or choose another name"), std::string::npos) << rb.err;
  // A file being written by another process under its output lock (a running sweep) is left
  // alone by a whole-file writer too (simulate replaced a running sweep's rows).
  const std::string locked = (d / "sweep.csv").string();
  { std::ofstream(locked) << "# wavecat sweep: running\n"; }
  const int fd = ::open(locked.c_str(), O_RDWR);
  ASSERT_GE(fd, 0);
  const pid_t child = ::fork();
  if (child == 0) {  // another process holds the lock, as a running sweep does
    ::flock(fd, LOCK_EX);
    ::sleep(30);
    ::_exit(0);
  }
  ::close(fd);
  ::usleep(200000);
  const Result r = wavecat("simulate --wave-height 0.2 --wavelength 8 --duration 12 --out " + quote(locked));
  ::kill(child, SIGKILL);
  ::waitpid(child, nullptr, 0);
  EXPECT_EQ(r.status, 1);
  EXPECT_NE(r.err.find("another process is writing this file"), std::string::npos) << r.err;
  EXPECT_EQ(read_file(locked), "# wavecat sweep: running\n");
  fs::remove_all(d);
}

// Reference: the session-13 input audit: `forecast --json > /dev/full` and `params > /dev/full`
// exited 0 with nothing written. A full disk behind stdout is now an error (exit 1, one line).
TEST(Cli, AFailedWriteToStandardOutputIsAnError) {
  if (!fs::exists("/dev/full")) GTEST_SKIP() << "no /dev/full";
  const std::string err = temp_path("full_err.txt");
  for (const std::string cmd : {"forecast --wave-height 0.25 --wavelength 8 --json --no-band", "params"}) {
    const int st = std::system((quote(WAVECAT_BINARY) + " " + cmd + " > /dev/full 2> " + quote(err)).c_str());
    ASSERT_TRUE(WIFEXITED(st)) << cmd;
    EXPECT_EQ(WEXITSTATUS(st), 1) << cmd;
    const std::string text = read_file(err);
    EXPECT_EQ(lines_of(text).size(), 1u) << text;
    EXPECT_NE(text.find("cannot write to standard output"), std::string::npos) << text;
  }
  // simulate writes its summary before it puts the time history in place: with stdout failing
  // it exits 1 and leaves no CSV (session-21 review: the CSV was left behind).
  const std::string sim_csv = temp_path("full_sim.csv");
  fs::remove(sim_csv);
  const int ss = std::system((quote(WAVECAT_BINARY) + " simulate --wave-height 0.25 --wavelength 8 --duration 12 --out " +
                              quote(sim_csv) + " > /dev/full 2> " + quote(err)).c_str());
  ASSERT_TRUE(WIFEXITED(ss));
  EXPECT_EQ(WEXITSTATUS(ss), 1);
  EXPECT_EQ(lines_of(read_file(err)).size(), 1u) << read_file(err);
  EXPECT_NE(read_file(err).find("cannot write to standard output"), std::string::npos) << read_file(err);
  EXPECT_FALSE(fs::exists(sim_csv));
  EXPECT_FALSE(fs::exists(sim_csv + ".tmp"));
  // Started with stdout closed (`>&-`) the result has nowhere to go: that is the same failed
  // write, not a success (session 15; it used to exit 0 with the result thrown away). A sweep
  // still writes its whole CSV; only its summary line on stdout is lost, and it says so.
  const std::string csv = temp_path("closed_stdout.csv");
  for (const std::string cmd : {"forecast --wave-height 0.25 --wavelength 8 --json --no-band", "params"}) {
    const int st = std::system((quote(WAVECAT_BINARY) + " " + cmd + " >&- 2> " + quote(err)).c_str());
    ASSERT_TRUE(WIFEXITED(st)) << cmd;
    EXPECT_EQ(WEXITSTATUS(st), 1) << cmd;
    EXPECT_NE(read_file(err).find("cannot write to standard output"), std::string::npos) << read_file(err);
  }
  const int st = std::system((quote(WAVECAT_BINARY) + " sweep --wave-height 0.2 --wavelength 8 --duration 40 --out " +
                              quote(csv) + " >&- 2> " + quote(err)).c_str());
  ASSERT_TRUE(WIFEXITED(st));
  EXPECT_EQ(WEXITSTATUS(st), 1) << read_file(err);
  EXPECT_NE(read_file(err).find("cannot write to standard output"), std::string::npos) << read_file(err);
  EXPECT_EQ(lines_of(read_file(csv)).size(), 3u) << read_file(csv);  // comment, header, one row
  fs::remove(csv);
  fs::remove(err);
}

// Reference: the session-13 input audit. A duration too short for one wave period after the
// ramp (3 s at lambda = 8 m: ramp 4.5 s, period 2.3 s) failed every optimiser evaluation (a
// page of "scored -100" notes) and filled a sweep file with "invalid" rows; forecast refused it
// at once. Now both refuse it before the first case, in one line, writing nothing.
TEST(Cli, ADurationTooShortForEverySeaStateIsRefusedUpFront) {
  const std::string out = temp_path("short.csv"), hist = temp_path("short_hist.csv");
  fs::remove(out);
  fs::remove(hist);
  for (const std::string& cmd :
       {"sweep --wave-height 0.25 --wavelength 8,10 --duration 3 --out " + quote(out),
        "optimise --vary foil1.x=0.4:0.6 --wave-height 0.25 --wavelength 8 --duration 3 --history " + quote(hist)}) {
    const Result r = wavecat(cmd);
    EXPECT_EQ(r.status, 1) << cmd;
    EXPECT_EQ(lines_of(r.err).size(), 1u) << cmd << ": " << r.err;
    EXPECT_NE(r.err.find("duration = 3 s: too short"), std::string::npos) << r.err;
  }
  EXPECT_FALSE(fs::exists(out));
  EXPECT_FALSE(fs::exists(hist));
  // Too short for some sea states only: those rows are "invalid" and the sweep goes on.
  const Result some = wavecat("sweep --wave-height 0.25 --wavelength 4,12 --duration 6 --out " + quote(out));
  EXPECT_EQ(some.status, 0) << some.err;  // some rows ok: the sweep succeeded
  const std::string text = read_file(out);
  EXPECT_NE(text.find(",invalid,"), std::string::npos) << text;
  EXPECT_NE(text.find(",ok,"), std::string::npos) << text;
  fs::remove(out);
}

// Reference: the session-13 review. `calibrate --start F --out F` continues a fit in place
// (README) also when F was written by hand; the replace-only-wavecat-outputs rule refused it.
// A one-iteration fit on the tank cells with 40 s runs keeps the test short.
TEST(Cli, CalibrateContinuesAHandWrittenStartFileInPlace) {
  const fs::path d = temp_path("cal_inplace");
  fs::remove_all(d);
  fs::create_directories(d);
  std::string decl = read_file(std::string(WAVECAT_SOURCE_ROOT) + "/calibration/calibration.toml");
  decl.replace(decl.find("duration = 300.0"), 16, "duration = 40.0");
  decl.replace(decl.find("max_iterations = 15"), 19, "max_iterations = 1");
  // Data paths in the declaration are relative to it: point them at the bundled data.
  { std::ofstream(d / "decl.toml") << decl; }
  const std::string start = (d / "c.toml").string();
  { std::ofstream(start) << "[coef]\nfoil_lift_slope = 0.93\n"; }
  const Result r = wavecat("calibrate --config " + quote((d / "decl.toml").string()) + " --data " +
                           quote(std::string(WAVECAT_SOURCE_ROOT) + "/data/reference") + " --fit tank --start " +
                           quote(start) + " --out " + quote(start) + " --report " + quote((d / "r.md").string()));
  EXPECT_EQ(r.status, 0) << r.err;
  EXPECT_EQ(read_file(start).rfind("# Model coefficients fitted by `wavecat calibrate`", 0), 0u);
  // The summary names the report it wrote (it said REPORT.md whatever --report was; review).
  EXPECT_NE(r.out.find("CFD cells (r.md)"), std::string::npos) << r.out;
  fs::remove_all(d);
}

TEST(Cli, DefaultInputsAreProtectedAndInPlaceUpdatesAllowed) {
  const fs::path root = temp_path("data_root");
  fs::remove_all(root);
  fs::create_directories(root / "data/vessels");
  fs::create_directories(root / "calibration");
  fs::copy_file(std::string(WAVECAT_SOURCE_ROOT) + "/data/vessels/wave-controller.toml",
                root / "data/vessels/wave-controller.toml");
  fs::copy_file(std::string(WAVECAT_SOURCE_ROOT) + "/calibration/coefficients.toml",
                root / "calibration/coefficients.toml");
  const std::string coef = (root / "calibration/coefficients.toml").string();
  const std::string before = read_file(coef);
  ::setenv("WAVECAT_DATA_DIR", root.c_str(), 1);  // the copy is the default data root
  const Result r = wavecat("simulate --wave-height 0.2 --wavelength 8 --duration 5 --out " + quote(coef));
  ::unsetenv("WAVECAT_DATA_DIR");
  EXPECT_EQ(r.status, 1);
  EXPECT_NE(r.err.find("the same file as the default coefficients"), std::string::npos) << r.err;
  EXPECT_EQ(read_file(coef), before);

  const std::string v = temp_path("inplace.toml");
  fs::copy_file(std::string(WAVECAT_SOURCE_ROOT) + "/data/vessels/wave-controller.toml", v,
                fs::copy_options::overwrite_existing);
  const Result o = wavecat("optimise --vary foil1.x=0.4:0.6 --wave-height 0.2 --wavelength 8 --max-evals 3 "
                           "--duration 60 --vessel " + quote(v) + " --out-vessel " + quote(v));
  EXPECT_EQ(o.status, 0) << o.err;
  const Result d = wavecat("optimise --vary foil1.depth=0.55:0.6 --vary foil2.depth=0.55:0.6 --depth 1.1 "
                           "--wave-height 0.2 --wavelength 8 --max-evals 3 --duration 60");
  EXPECT_EQ(d.status, 0) << d.err;
  fs::remove_all(root);
  fs::remove(v);
}

// Reference: the session-13 input audit: towed at 10 m/s the carriage (a 30 /s speed spring)
// held 9.757 m/s, 2.4 % low, with the forces of that speed printed under the 10 m/s heading and
// no word. The note now says so; at the paper's 0.5 m/s the lag is ~1 mm/s and nothing is said.
// Session 18: with the hull's forward-speed terms the hull towed in these waves diverges above
// ~7 m/s (Fn > 1.1 on the 4 m hull: their pitch moment U^2 a33 tan(theta), a negative pitch
// stiffness, beats the hydrostatic one at ~7.5 m/s, and strip theory has no planing lift; the run
// says it diverged; calibration/README.md, "Session 18"), so the fast tow is 5 m/s (Fn 0.8),
// where the carriage holds 4.929 m/s, 1.4 % low.
TEST(Cli, ATowedForecastOffItsSetSpeedSaysSo) {
  const Result fast = wavecat("forecast --wave-height 0.25 --wavelength 8 --tow-speed 5 --no-band");
  ASSERT_EQ(fast.status, 0) << fast.err;
  EXPECT_NE(fast.out.find("note: the carriage held 4.9"), std::string::npos) << fast.out;
  const Result slow = wavecat("forecast --wave-height 0.25 --wavelength 8 --tow-speed 0.5 --no-band");
  ASSERT_EQ(slow.status, 0) << slow.err;
  EXPECT_EQ(slow.out.find("the carriage held"), std::string::npos) << slow.out;
}

/// Runs `wavecat ARGS` (shell redirections allowed) as a background job of a bash script, sends
/// it SIGTERM after `seconds` (such a job ignores SIGINT) and returns the script's exit status,
/// the job's as bash reports it (128 + the signal when it died of one).
int wavecat_terminated_after(const std::string& args, const char* seconds) {
  const std::string cmd = quote(WAVECAT_BINARY) + " " + args + " & pid=$!; sleep " + seconds +
                          "; kill -TERM $pid; wait $pid; exit $?";
  return std::system(("bash -c " + quote(cmd)).c_str());
}

// Reference: the session-13 input audit: a calibrate killed during its fit printed nothing.
// It now says how far it got and that neither output was written (both are written together
// at the end), then dies of the signal.
TEST(Cli, AnInterruptedCalibrationSaysNothingWasWritten) {
  const fs::path d = temp_path("cal_intr");
  fs::remove_all(d);
  fs::create_directories(d);
  const std::string out = (d / "c.toml").string(), err = (d / "err.txt").string();
  const int st = wavecat_terminated_after("calibrate --out " + quote(out) + " 2> " + quote(err), "2");
  ASSERT_TRUE(WIFEXITED(st));
  EXPECT_EQ(WEXITSTATUS(st), 143);  // 128 + SIGTERM (a background job of a script ignores SIGINT)
  const std::string text = read_file(err);
  EXPECT_NE(text.find("wavecat calibrate: interrupted after "), std::string::npos) << text;
  EXPECT_NE(text.find(" of 15 iterations; nothing written (" + out), std::string::npos) << text;
  EXPECT_FALSE(fs::exists(out));
  EXPECT_FALSE(fs::exists(d / "REPORT.md"));
  fs::remove_all(d);
}

// Reference: the session-13 audit ("validate prints nothing when killed"): validate prints its
// report at the end, so a killed run said nothing at all. It now says how many model runs it had
// done and that nothing was printed. A full validate takes ~2.5 s of 300 s runs on 2 cores, so at
// 0.8 s it is still running.
TEST(Cli, AnInterruptedValidationSaysHowFarItGot) {
  const fs::path d = temp_path("val_intr");
  fs::remove_all(d);
  fs::create_directories(d);
  const std::string out = (d / "out.txt").string(), err = (d / "err.txt").string();
  const int st = wavecat_terminated_after("validate > " + quote(out) + " 2> " + quote(err), "0.8");
  ASSERT_TRUE(WIFEXITED(st));
  EXPECT_EQ(WEXITSTATUS(st), 143);  // 128 + SIGTERM
  const std::string text = read_file(err);
  EXPECT_NE(text.find("wavecat validate: interrupted after "), std::string::npos) << text;
  EXPECT_NE(text.find(" model runs; nothing was printed"), std::string::npos) << text;
  EXPECT_EQ(text.find(" of "), std::string::npos) << text;  // no total: it is not known up front
  // The count is real: by 0.8 s the first 22 fixed-window runs (~0.1 s each on 2 threads) are
  // done (measured: 20-38 at 0.5-1 s).
  const auto at = text.find("interrupted after ");
  ASSERT_NE(at, std::string::npos);
  EXPECT_GT(std::stoi(text.substr(at + std::string("interrupted after ").size())), 0) << text;
  EXPECT_EQ(read_file(out), "");
  fs::remove_all(d);
}

// A run whose step does not resolve its motion says so (session-22 probe: ten times the viscous
// heave damping with the Wagner/Jones lift at --dt 0.1 reports a steady 0.102 m/s with T_S 15.3 N
// against R_hull 12.8 N; 0.01 s: 12.7 against 12.5 N): a note in the table, a warning on stderr
// with --json (whose keys stay a sweep row's). Nothing at the default step (11.8 against 12.6 N).
TEST(Cli, AnUnderResolvedRunWarnsThatItsMeansDoNotBalance) {
  const std::string args = "forecast --no-band --wave-height 0.25 --wavelength 8 --set coef.hull_viscous_heave=10 "
                           "--set coef.foil_unsteady=1 --dt 0.1";
  const Result t = wavecat(args);
  ASSERT_EQ(t.status, 0) << t.err;
  EXPECT_NE(t.out.find("note: the period means do not balance"), std::string::npos) << t.out;
  const Result j = wavecat(args + " --json");
  ASSERT_EQ(j.status, 0) << j.err;
  EXPECT_NE(j.err.find("wavecat: warning: the period means do not balance"), std::string::npos) << j.err;
  EXPECT_TRUE(nlohmann::json::accept(j.out)) << j.out;
  EXPECT_NE(j.err.find("% apart; they agree within a few per cent"), std::string::npos) << j.err;
  EXPECT_NE(j.err.find("check with a smaller --dt\n"), std::string::npos) << j.err;  // whole, not cut short
  // simulate --json warns as well (its table shares forecast's notes; review).
  const std::string csv = (std::filesystem::temp_directory_path() / "wavecat_unbalanced_sim.csv").string();
  const Result sj = wavecat("simulate --json --duration 200 --wave-height 0.25 --wavelength 8 "
                            "--set coef.hull_viscous_heave=10 --set coef.foil_unsteady=1 --dt 0.1 --out " + quote(csv));
  std::filesystem::remove(csv);
  ASSERT_EQ(sj.status, 0) << sj.err;
  EXPECT_NE(sj.err.find("wavecat: warning: the period means do not balance"), std::string::npos) << sj.err;
  const Result ok = wavecat("forecast --no-band --wave-height 0.25 --wavelength 8");
  EXPECT_EQ(ok.out.find("do not balance"), std::string::npos) << ok.out;
}

// Error messages quote the offending input cut short: a 50 MB weight field of a sea-states file
// made a 50 MB "one-line" error, and a 100 kB --set value a 100 kB one (session-23 probe); the
// quotes are cut to 60 bytes where they are made and every message at 600 bytes where it is
// printed (a 1 MB heading field, a 100 kB --seed or --heading; review).
TEST(Cli, ErrorsQuoteLongInputShortened) {
  const std::string junk = std::string(100000, '9') + "x", nines = std::string(100000, '9');
  const std::string seas = temp_path("long_weight.csv"), heads = temp_path("long_heading.csv");
  { std::ofstream(seas) << "wave_height_m,wavelength_m,heading,weight\n0.25,8,head," << junk << "\n"; }
  { std::ofstream(heads) << "wave_height_m,wavelength_m,heading,weight\n0.25,8," << std::string(1000000, 'h') << ",1\n"; }
  const std::string w = "--wave-height 0.25 --wavelength 8 ";
  for (const std::string& args : {"sweep --sea-states " + quote(seas) + " --out " + quote(temp_path("lw.csv")),
                                  "sweep --sea-states " + quote(heads) + " --out " + quote(temp_path("lh.csv")),
                                  "forecast " + w + "--set foil1.stiffness=" + junk,
                                  "forecast " + w + "--set " + std::string(100000, 'a') + "=1",
                                  "forecast " + w + "--set " + nines,
                                  "forecast " + w + "--heading " + std::string(100000, 'x'),
                                  "optimise " + w + "--vary foil1.x=0.3:0.6 --seed " + nines,
                                  "sweep --wave-height 0.25," + junk + " --wavelength 8 --out " + quote(temp_path("lw2.csv"))}) {
    const Result r = wavecat(args);
    SCOPED_TRACE(args.substr(0, 80));
    EXPECT_GT(r.status, 0);
    EXPECT_EQ(lines_of(r.err).size(), 1u);
    EXPECT_LT(r.err.size(), 700u);
    EXPECT_NE(r.err.find("..."), std::string::npos) << r.err;
  }
  std::remove(seas.c_str());
  std::remove(heads.c_str());
}

// A coefficients file without a covariance ([sigma], [correlation]; e.g. from `calibrate --fit
// tank`) gives no band, and the forecast says so instead of dropping the band line without a
// word (session-23 probe; `sweep --band` refuses such a file).
TEST(Cli, AForecastWithoutACovarianceSaysItHasNoBand) {
  std::string text = read_file(std::string(WAVECAT_SOURCE_ROOT) + "/calibration/coefficients.toml");
  for (const std::string section : {"\n[sigma]\n", "\n[correlation]\n"}) {  // the tables, not comments
    const auto b = text.find(section);
    ASSERT_NE(b, std::string::npos) << section;
    const auto e = text.find("\n[", b + 1);
    text.erase(b + 1, e == std::string::npos ? std::string::npos : e - b);
  }
  const std::string path = temp_path("no_covariance.toml");
  std::ofstream(path) << text;
  const Result r = wavecat("forecast --wave-height 0.25 --wavelength 8 --json --coefficients " + quote(path));
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_TRUE(nlohmann::json::parse(r.out)["velocity_std_mps"].is_null());
  EXPECT_NE(r.err.find("no +-1 sigma band: " + path + " has no coefficient covariance"), std::string::npos) << r.err;
  const Result shipped = wavecat("forecast --wave-height 0.25 --wavelength 8 --json");
  EXPECT_EQ(shipped.err, "");  // the shipped file has one: no note
  std::remove(path.c_str());
}
