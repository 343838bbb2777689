// Tests of design-space sweeps (design/sweep.hpp and `wavecat sweep`): value-list expansion, rows
// equal to individual forecasts to the bit, identical files for any thread count, --resume after
// a torn write, one-line errors. Short --duration keeps the whole file to a few seconds.
#include <gtest/gtest.h>
#include <fcntl.h>
#include <sys/file.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "calibration/envelope.hpp"
#include "design/sweep.hpp"
#include "sim/forecast.hpp"
#include "support/cli_test_support.hpp"
#include "vessel/parameters.hpp"
#include "vessel/vessel_io.hpp"

namespace fs = std::filesystem;
using namespace wavecat;

namespace {

using wavecat_test::CliRun;
using wavecat_test::lines_of;
using wavecat_test::quote;
using wavecat_test::run_wavecat;
using wavecat_test::slurp;


fs::path scratch() { return wavecat_test::scratch("wavecat_sweep"); }



/// The file with the wall_time_ms column blanked (the only column that may differ between runs).
std::string without_wall_time(const std::string& text) {
  const auto ls = lines_of(text);
  if (ls.size() < 2) return text;
  const auto cols = split_csv_line(ls[1]);
  std::size_t wt = cols.size();
  for (std::size_t k = 0; k < cols.size(); ++k)
    if (cols[k] == "wall_time_ms") wt = k;
  std::string out = ls[0] + "\n" + ls[1] + "\n";
  for (std::size_t i = 2; i < ls.size(); ++i) {
    auto f = split_csv_line(ls[i]);
    if (wt < f.size()) f[wt] = "*";
    for (std::size_t k = 0; k < f.size(); ++k) out += (k ? "," : "") + f[k];
    out += "\n";
  }
  return out;
}

bool one_line(const std::string& err) {
  return !err.empty() && err.back() == '\n' && err.find('\n') == err.size() - 1;
}

/// The vessel `wavecat` uses by default (vessel file, coefficients file if present).
CaseSpec default_case() {
  CaseSpec cs;
  load_parameter_file(default_vessel_path(), false, cs.vessel, cs.coef);
  if (fs::exists(default_coefficients_path()))
    load_parameter_file(default_coefficients_path(), true, cs.vessel, cs.coef);
  return cs;
}

const std::string kSmall =
    "sweep --vary foil1.stiffness=150,300 --wave-height 0.2,0.3 --wavelength 8 --duration 30";

}  // namespace

TEST(SweepValues, RangeIncludesStopAndListsParse) {
  auto v = parse_value_list("0:1:0.1", "--x");
  ASSERT_EQ(v.size(), 11u);
  EXPECT_EQ(v.front(), 0.0);
  EXPECT_EQ(v.back(), 1.0);  // exactly STOP, not 0.9999999999999999
  EXPECT_EQ(v[3], 0.3);      // cleaned of the binary noise of 3 * 0.1
  v = parse_value_list("0:1:0.3", "--x");  // STOP off the grid: not included
  ASSERT_EQ(v.size(), 4u);
  EXPECT_EQ(v.back(), 0.9);
  v = parse_value_list("0:1.0000000001:0.1", "--x");  // on the grid within 1e-9 relative
  ASSERT_EQ(v.size(), 11u);
  EXPECT_EQ(v.back(), 1.0000000001);
  v = parse_value_list("0:1.00001:0.1", "--x");  // clearly beyond: floor
  ASSERT_EQ(v.size(), 11u);
  EXPECT_EQ(v.back(), 1.0);
  EXPECT_EQ(parse_value_list("2:2:0.5", "--x"), std::vector<double>{2.0});
  EXPECT_EQ(parse_value_list("-5:5:2.5", "--x"), (std::vector<double>{-5, -2.5, 0, 2.5, 5}));
  EXPECT_EQ(parse_value_list("3, 1,2", "--x"), (std::vector<double>{3, 1, 2}));
  EXPECT_EQ(parse_value_list("0.25", "--x"), std::vector<double>{0.25});
}

TEST(SweepValues, BadListsNameTheOption) {
  auto msg = [](const std::string& text) {
    try {
      parse_value_list(text, "--wave-height");
    } catch (const std::invalid_argument& e) {
      return std::string(e.what());
    }
    return std::string("(no error)");
  };
  EXPECT_NE(msg("0:1:0").find("STEP must be > 0"), std::string::npos);
  EXPECT_NE(msg("0:1:-0.1").find("STEP must be > 0"), std::string::npos);
  EXPECT_NE(msg("1:0:0.1").find("START must be <= STOP"), std::string::npos);
  EXPECT_NE(msg("0:1e7:1").find("more than 1000000"), std::string::npos);
  EXPECT_NE(msg("0:1").find("START:STOP:STEP"), std::string::npos);
  EXPECT_NE(msg("0.1,x").find("'x'"), std::string::npos);
  for (const char* t : {"0:1:0", "1:0:0.1", "0:1e7:1", "0:1", "0.1,x", ""})
    EXPECT_EQ(msg(t).rfind("--wave-height", 0), 0u) << msg(t);
  EXPECT_THROW(parse_vary("foil1.stiffness=6000"), std::invalid_argument);
  EXPECT_THROW(parse_vary("nope.x=1"), std::invalid_argument);
}

TEST(SweepCases, OrderAndCountLimit) {
  SweepSpec s;
  s.parameters = {{"foil1.x", {1, 2}}, {"foil2.stiffness", {10, 20, 30}}};
  s.headings = {Heading::Head, Heading::Following};
  s.wave_heights = {0.1, 0.2};
  s.wavelengths = {6, 8};
  const auto cs = expand_cases(s);
  ASSERT_EQ(cs.size(), 2u * 3u * 2u * 2u * 2u);
  // Outer: parameters in order given, then heading, height, wavelength (fastest).
  EXPECT_EQ(cs[0].parameter_values, (std::vector<double>{1, 10}));
  EXPECT_EQ(cs[1].sea.wavelength, 8);
  EXPECT_EQ(cs[2].sea.wave_height, 0.2);
  EXPECT_EQ(cs[4].sea.heading, Heading::Following);
  EXPECT_EQ(cs[8].parameter_values, (std::vector<double>{1, 20}));
  EXPECT_EQ(cs[24].parameter_values, (std::vector<double>{2, 10}));
  EXPECT_EQ(cs[24].design, 3u);
  for (std::size_t i = 0; i < cs.size(); ++i) EXPECT_EQ(cs[i].index, i);
  s.parameters = {{"foil1.x", std::vector<double>(1001, 1.0)}, {"foil2.x", std::vector<double>(1000, 3.0)}};
  EXPECT_THROW(expand_cases(s), std::invalid_argument);
}

// Every row equals the individual forecast() of its case, to the last bit (%.17g round-trips).
TEST(SweepCli, RowsEqualIndividualForecasts) {
  const fs::path d = scratch();
  const CliRun r = run_wavecat(kSmall + " --threads 2 --out s.csv", d);
  ASSERT_EQ(r.rc, 0) << r.err;
  const auto ls = lines_of(slurp(d / "s.csv"));
  ASSERT_EQ(ls.size(), 2u + 4u);
  EXPECT_EQ(ls[0].rfind("# wavecat sweep: ", 0), 0u);
  const auto cols = split_csv_line(ls[1]);
  std::vector<std::string> want = {"case", "wave_height_m", "wavelength_m", "heading", "foil1.stiffness"};
  for (const auto& kv : result_fields(ForecastResult{})) want.push_back(kv.first);
  want.push_back("velocity_std_mps");  // then the rest of forecast --json's keys, in its order
  want.push_back("in_calibration_range");
  want.push_back("calibration_range_note");
  want.push_back("status");
  want.push_back("message");
  EXPECT_EQ(cols, want);

  const double stiff[] = {150, 300}, height[] = {0.2, 0.3};
  for (int i = 0; i < 4; ++i) {
    const auto f = split_csv_line(ls[2 + i]);
    ASSERT_EQ(f.size(), cols.size());
    CaseSpec cs = default_case();
    set_parameter(*find_parameter("foil1.stiffness"), stiff[i / 2], cs.vessel, cs.coef);
    cs.wave.height = height[i % 2];
    cs.wave.wavelength = 8;
    cs.run.duration = 30;
    const ForecastResult fr = forecast(cs);
    EXPECT_EQ(f[0], std::to_string(i));
    EXPECT_EQ(std::strtod(f[1].c_str(), nullptr), height[i % 2]);
    EXPECT_EQ(std::strtod(f[4].c_str(), nullptr), stiff[i / 2]);
    std::size_t k = 5;
    for (const auto& [key, v] : result_fields(fr)) {
      if (key != "wall_time_ms") {
        EXPECT_EQ(f[k], format_value(v)) << "case " << i << " " << key;
        if (!f[k].empty()) EXPECT_EQ(std::strtod(f[k].c_str(), nullptr), v) << key;  // round trip
      }
      ++k;
    }
    EXPECT_EQ(f[cols.size() - 2], "ok");
    EXPECT_EQ(f[cols.size() - 1], "");
  }
}

// Reference: README (forecast --json): in still water the wave and encounter periods are null,
// and a sweep writes them as empty cells, not as a failed case. Found in session 12's review:
// the NaN periods first made every still-water row "diverged", with its results blanked.
TEST(SweepCli, StillWaterRowsAreOkWithEmptyPeriodCells) {
  const fs::path d = scratch();
  const CliRun r = run_wavecat("sweep --wave-height 0,0.2 --wavelength 8 --duration 40 --out s.csv", d);
  ASSERT_EQ(r.rc, 0) << r.err;
  const auto ls = lines_of(slurp(d / "s.csv"));
  ASSERT_EQ(ls.size(), 2u + 2u);
  const auto cols = split_csv_line(ls[1]);
  auto col = [&](const std::string& name) {
    return static_cast<std::size_t>(std::find(cols.begin(), cols.end(), name) - cols.begin());
  };
  const auto still = split_csv_line(ls[2]), wavy = split_csv_line(ls[3]);
  ASSERT_EQ(still.size(), cols.size());
  EXPECT_EQ(still[col("status")], "ok") << ls[2];
  EXPECT_EQ(still[col("wave_period_s")], "");
  EXPECT_EQ(still[col("encounter_period_s")], "");
  EXPECT_LT(std::abs(std::strtod(still[col("velocity_mean_mps")].c_str(), nullptr)), 1e-6);  // at rest
  EXPECT_EQ(wavy[col("status")], "ok");
  EXPECT_NEAR(std::strtod(wavy[col("wave_period_s")].c_str(), nullptr), 2.2636, 1e-3);  // 8 m at 10 m depth
}

// The sweep's defaults (dt, depth, duration, theory) are those of `forecast`, and a row holds every
// key of `forecast --json` with the same value: with --band the +-1 sigma band too (session 20:
// velocity_std_mps and calibration_range_note were missing), the note as the same text.
TEST(SweepCli, SameAsForecastCommand) {
  const fs::path d = scratch();
  const CliRun s = run_wavecat("sweep --band --vary foil1.stiffness=300 --wave-height 0.3 --wavelength 8 --duration 30 --out s.csv", d);
  ASSERT_EQ(s.rc, 0) << s.err;
  const CliRun f = run_wavecat("forecast --json --set foil1.stiffness=300 --wave-height 0.3 --wavelength 8 --duration 30", d);
  ASSERT_EQ(f.rc, 0) << f.err;
  const auto j = nlohmann::json::parse(f.out);
  const auto ls = lines_of(slurp(d / "s.csv"));
  ASSERT_EQ(ls.size(), 3u);
  const auto cols = split_csv_line(ls[1]);
  const auto row = split_csv_line(ls[2]);
  int compared = 0;
  for (const auto& [key, value] : j.items())
    EXPECT_NE(std::find(cols.begin(), cols.end(), key), cols.end()) << key << " has no sweep column";
  for (std::size_t k = 0; k < cols.size(); ++k) {
    if (!j.contains(cols[k]) || cols[k] == "wall_time_ms" || j[cols[k]].is_null()) continue;
    if (j[cols[k]].is_string()) {
      EXPECT_EQ(row[k], j[cols[k]].get<std::string>()) << cols[k];
      ++compared;
      continue;
    }
    const double v = j[cols[k]].is_boolean() ? (j[cols[k]].get<bool>() ? 1.0 : 0.0) : j[cols[k]].get<double>();
    EXPECT_EQ(std::strtod(row[k].c_str(), nullptr), v) << cols[k];
    ++compared;
  }
  EXPECT_GE(compared, 17);
  const auto band = std::find(cols.begin(), cols.end(), "velocity_std_mps") - cols.begin();
  EXPECT_GT(std::strtod(row[band].c_str(), nullptr), 0.0);  // the shipped fit has a covariance
}

TEST(SweepCli, ThreadCountDoesNotChangeTheFile) {
  const fs::path d = scratch();
  const std::string args = "sweep --vary foil1.stiffness=150,300 --vary foil1.x=1.2,1.5 --wave-height 0.25 "
                           "--wavelength 7,8 --heading head,following --duration 20";
  const CliRun a = run_wavecat(args + " --threads 1 --out a.csv", d);
  const CliRun b = run_wavecat(args + " --threads 2 --out b.csv", d);
  const CliRun c = run_wavecat(args + " --threads 5 --out c.csv", d);
  ASSERT_EQ(a.rc, 0) << a.err;
  ASSERT_EQ(b.rc, 0) << b.err;
  ASSERT_EQ(c.rc, 0) << c.err;
  const std::string fa = without_wall_time(slurp(d / "a.csv"));
  EXPECT_EQ(lines_of(fa).size(), 2u + 16u);
  EXPECT_EQ(fa, without_wall_time(slurp(d / "b.csv")));
  EXPECT_EQ(fa, without_wall_time(slurp(d / "c.csv")));
  EXPECT_EQ(a.err, "");  // no progress bar when stderr is not a terminal
}

// The engine directly: rows arrive in case order whatever the thread count.
TEST(SweepEngine, RowsInCaseOrderForAnyThreadCount) {
  SweepSpec s;
  s.base = default_case();
  s.base.run.duration = 10;
  s.parameters = {{"foil2.stiffness", {100, 400}}};
  s.wave_heights = {0.15, 0.3};
  s.wavelengths = {6, 9};
  s.headings = {Heading::Head};
  const auto cases = expand_cases(s);
  const auto cols = csv_columns(s);
  const std::size_t wt = std::find(cols.begin(), cols.end(), "wall_time_ms") - cols.begin();
  std::vector<std::string> ref;
  for (int threads : {1, 3, 8}) {
    std::vector<std::string> rows;
    std::vector<std::size_t> order;
    SweepRunOptions ro;
    ro.threads = threads;
    ro.on_row = [&](const SweepCase& c, const CaseOutcome& o) {
      order.push_back(c.index);
      auto f = split_csv_line(csv_row(s, c, o));
      ASSERT_EQ(f.size(), cols.size());
      if (wt < f.size()) f[wt] = "*";
      std::string r;
      for (const auto& x : f) r += x + ",";
      rows.push_back(r);
    };
    run_sweep(s, cases, ro);
    ASSERT_EQ(order.size(), cases.size());
    for (std::size_t i = 0; i < order.size(); ++i) EXPECT_EQ(order[i], i);
    if (ref.empty()) ref = rows;
    else EXPECT_EQ(rows, ref) << threads << " threads";
  }
}

// A sweep really killed (SIGTERM once some rows are in the file, as Ctrl-C or `kill` would) says
// on stderr how many of its cases are in the file and how to go on, and `--resume` then gives
// the file of an uninterrupted run (wall_time_ms aside). Reference: issue #4 ("--resume after a
// killed sweep gives the same file as an uninterrupted one"); the notice is from the session-9
// user walkthrough (the killed sweep used to end silently).
TEST(SweepCli, KilledSweepSaysWhatItKeptAndResumesToTheSameFile) {
  const fs::path d = scratch();
  const std::string sweep = "sweep --vary foil1.stiffness=100:400:50 --wave-height 0.15:0.3:0.05 --wavelength 6,8,10 "
                            "--duration 120 --threads 1";
  const CliRun full = run_wavecat(sweep + " --out full.csv", d);
  ASSERT_EQ(full.rc, 0) << full.err;
  // Starts the sweep into `out` with stderr sent to `err_redirect`, polls until at least 5 rows
  // (the comment, the header and 5 lines) are in the file, then SIGTERM; exit 2 if the file
  // never gets there within 60 s (nothing would be checked).
  auto killed_run = [&](const std::string& out, const std::string& err_redirect) {
    fs::remove(d / out);
    const std::string k = (d / out).string();
    return wavecat_test::signal_when_ready(
        "cd " + quote(d.string()) + " && " + quote(WAVECAT_BINARY) + " " + sweep + " --out " + out + " >k.out " +
            err_redirect,
        "[ \"$(grep -v '^#' " + quote(k) + " 2>/dev/null | wc -l)\" -ge 6 ]", "kill -TERM $pid; wait $pid; exit $?",
        60.0);
  };
  // With stderr closed (`2>&-`) the notice must not land in the CSV (the file would take
  // descriptor 2; main() holds 0-2 on /dev/null), and the file still resumes.
  {
    const int st = killed_run("c.csv", "2>&-");
    ASSERT_TRUE(WIFEXITED(st));
    ASSERT_NE(WEXITSTATUS(st), 2);
    EXPECT_EQ(slurp(d / "c.csv").find("interrupted"), std::string::npos);
    const CliRun r = run_wavecat(sweep + " --resume --out c.csv", d);
    ASSERT_EQ(r.rc, 0) << r.err;
    EXPECT_EQ(without_wall_time(slurp(d / "c.csv")), without_wall_time(slurp(d / "full.csv")));
  }
  const int st = killed_run("k.csv", "2>k.err");
  ASSERT_TRUE(WIFEXITED(st));
  const int rc = WEXITSTATUS(st);
  ASSERT_NE(rc, 2) << "the sweep never wrote 5 rows";
  if (rc == 0) GTEST_SKIP() << "the sweep finished before the signal (a very fast machine)";
  EXPECT_EQ(rc, 143);  // 128 + SIGTERM: it died of the signal, after the notice
  const std::string err = slurp(d / "k.err");
  const auto rows = lines_of(slurp(d / "k.csv"));
  std::size_t complete = 0;  // rows after the comment and the header
  for (std::size_t i = 2; i < rows.size(); ++i) ++complete;
  const std::string lead = "wavecat sweep: interrupted after at least ";
  const auto p = err.find(lead);
  ASSERT_NE(p, std::string::npos) << err;
  const std::size_t said = std::stoul(err.substr(p + lead.size()));
  // The notice counts the rows flushed in order; more may be in the file (stdio flushes a full
  // buffer itself), the last possibly torn, never fewer.
  EXPECT_LE(said, complete) << err << " rows " << complete;
  EXPECT_GE(said, 5u) << err;
  EXPECT_NE(err.find(" of 84 cases; the finished rows are in k.csv: run the same command with --resume"),
            std::string::npos) << err;
  const CliRun r = run_wavecat(sweep + " --resume --out k.csv", d);
  ASSERT_EQ(r.rc, 0) << r.err;
  EXPECT_EQ(without_wall_time(slurp(d / "k.csv")), without_wall_time(slurp(d / "full.csv")));
}

// A killed sweep (output torn mid-line after some rows) resumed gives the uninterrupted file.
TEST(SweepCli, ResumeAfterTornWriteGivesTheSameFile) {
  const fs::path d = scratch();
  const std::string sweep =
      "sweep --vary foil1.stiffness=150,300 --wave-height 0.2,0.3 --wavelength 6,8 --duration 20";
  const CliRun full = run_wavecat(sweep + " --threads 2 --out full.csv", d);
  ASSERT_EQ(full.rc, 0) << full.err;
  const std::string text = slurp(d / "full.csv");
  const std::string ref = without_wall_time(text);
  const auto ls = lines_of(text);
  ASSERT_EQ(ls.size(), 2u + 8u);
  // Cut points: inside row 3, right after row 5 ends, inside the header, inside the last row.
  std::size_t after_rows[4] = {0, 0, 0, 0};
  std::size_t off = 0;
  std::vector<std::size_t> line_end;
  for (const auto& l : ls) line_end.push_back(off += l.size() + 1);
  after_rows[0] = line_end[3] + 17;  // 2 rows complete + a torn third
  after_rows[1] = line_end[6];       // 5 rows complete, no torn tail
  after_rows[2] = line_end[0] + 20;  // torn header: starts afresh
  after_rows[3] = text.size() - 1;   // last line lacks only its '\n'
  for (const std::size_t cut : after_rows) {
    {
      std::ofstream f(d / "r.csv", std::ios::binary | std::ios::trunc);
      f << text.substr(0, cut);
    }
    const CliRun r = run_wavecat(sweep + " --threads 2 --resume --out r.csv", d);
    ASSERT_EQ(r.rc, 0) << r.err;
    EXPECT_EQ(without_wall_time(slurp(d / "r.csv")), ref) << "cut at " << cut;
  }
  // A file written before session 9 (numbers as %.17g: "0.20000000000000001" for 0.2) still
  // resumes: the fingerprint keeps that format and the case fields are compared as numbers.
  {
    std::string legacy = ls[0] + "\n" + ls[1] + "\n";
    for (std::size_t i = 2; i < 7; ++i) {  // five complete rows, every numeric field as %.17g
      std::string row;
      for (const auto& f : split_csv_line(ls[i])) {
        char* end = nullptr;
        const double x = std::strtod(f.c_str(), &end);
        char b[64];
        std::snprintf(b, sizeof b, "%.17g", x);
        const bool number = !f.empty() && *end == '\0' && f.find('.') != std::string::npos;
        // (text with a comma, the range note, keeps its quotes)
        const std::string text = f.find(',') != std::string::npos ? "\"" + f + "\"" : f;
        row += (row.empty() ? "" : ",") + (number ? std::string(b) : text);
      }
      legacy += row + "\n";
    }
    ASSERT_NE(legacy.find("0.20000000000000001"), std::string::npos) << legacy;
    // The session-9 number format must not change the fingerprint, or no older file would
    // resume. The same sweep built through the library gives the CLI's fingerprint; with the
    // steady tolerance that build had (0.3 %, the default up to session 10), it gives the one a
    // d2de896 build (session 8, %.17g everywhere) wrote for this sweep with the same vessel and
    // calibration files and --dt 0.025 --duration 20 (measured: d4e106f032435682; a regenerated
    // calibration changes it legitimately, then take the new value from a d2de896 build run on
    // the same files and options). Session 14 regenerated the calibration, and d2de896 can no
    // longer read today's coefficient file (it has coefficients that build does not know), so the
    // value is now this code's for the new file (sessions 14 and 15 did not touch the
    // fingerprint function; sessions 15, 16, 17 and 18 regenerated the calibration again); what the pin guards from here is that the function does not change, which
    // would orphan every partial sweep file.
    {
      SweepSpec spec;
      spec.parameters.push_back(parse_vary("foil1.stiffness=150,300"));
      spec.wave_heights = parse_value_list("0.2,0.3", "--wave-height");
      spec.wavelengths = parse_value_list("6,8", "--wavelength");
      spec.headings = {Heading::Head};
      load_parameter_file(default_vessel_path(), false, spec.base.vessel, spec.base.coef);
      load_parameter_file(default_coefficients_path(), true, spec.base.vessel, spec.base.coef);
      spec.base.wave.depth = 10.0;
      spec.base.wave.theory = WaveTheory::Airy;
      spec.base.run.dt = RunOptions{}.dt;  // the CLI's default step, as in the command above
      spec.base.run.duration = 20.0;
      spec.envelope = load_calibration_envelope(default_coefficients_path());
      const std::string now = sweep_fingerprint(spec, expand_cases(spec));
      EXPECT_NE(ls[0].find("[fingerprint " + now + "]"), std::string::npos) << ls[0] << " / " << now;
      // The pinned value is for the options of the sweep the comment above names (the 0.3 %
      // tolerance and --dt 0.025, the default step of sessions 10-21).
      spec.base.run.dt = 0.025;
      spec.base.run.steady_tolerance = 3e-3;
      // Session 20 added the velocity_std_mps and calibration_range_note columns (the rest of
      // forecast --json's keys) and the --band flag to what is fingerprinted: a new header, so a
      // new value (76cdfc85a98be8d3 before); files of older builds have the old columns and are
      // refused as "other columns" whatever their fingerprint. The shipped coefficients changed
      // in session 20 as well (dynamic stall): 0aaa14496171581b with the session-19 file, and in
      // session 21 (the stern pair's own spring): 2dd5028a90e197e6 with the session-20 file.
      // Session 22 added the results-version token (sweep.cpp kSweepResultsVersion: the same
      // options computed other numbers): 20448b050112fa41 before, so session-21 files are refused;
      // session 23 bumped it (whole periods in the fine phase): 029672255a417662 before.
      EXPECT_EQ(sweep_fingerprint(spec, expand_cases(spec)), "88d3935337c84357");
      // The hull's forward-speed terms off (a later switch, left out of the fingerprint at 0; the
      // built-in default is 1 since session 18): the same spec with variant N's coefficients
      // (hull_forward_speed_terms = 0) kept the fingerprint the session-17 build gave it
      // (39b1981dc3f6a011, measured on commit 3203f93 with that session's N file, which had no
      // such key) until session 20 changed the header (above), and session 22 the results token
      // (2b84f031c3fe4509 before), and session 23 (6ccd76de0779da40 before).
      // (The N file predates coef.hinge_stiffness_stern, a later switch: loaded over the shipped
      // set here, it would keep the shipped value; `--coefficients` starts from the defaults, 0.)
      spec.base.coef.hinge_stiffness_stern = 0.0;
      load_parameter_file(std::string(WAVECAT_SOURCE_ROOT) + "/calibration/variants/fitted/N_attached_only.toml", true,
                          spec.base.vessel, spec.base.coef);
      ASSERT_EQ(spec.base.coef.hull_forward_speed_terms, 0.0);
      EXPECT_EQ(sweep_fingerprint(spec, expand_cases(spec)), "1c23f0f1f99b8177");
    }
    std::ofstream(d / "legacy.csv", std::ios::binary) << legacy;
    const CliRun r = run_wavecat(sweep + " --threads 2 --resume --out legacy.csv", d);
    ASSERT_EQ(r.rc, 0) << r.err;
    EXPECT_NE(r.out.find("5 resumed"), std::string::npos) << r.out;
    EXPECT_EQ(lines_of(slurp(d / "legacy.csv")).size(), ls.size());
  }
  // Rows missing from the middle (a file edited by hand): resumed, the file is back in case
  // order, the same as the uninterrupted one.
  {
    std::string gap = ls[0] + "\n" + ls[1] + "\n" + ls[2] + "\n" + ls[3] + "\n" + ls[6] + "\n" + ls[7] + "\n";
    std::ofstream(d / "gap.csv", std::ios::binary) << gap;
    const CliRun r = run_wavecat(sweep + " --threads 2 --resume --out gap.csv", d);
    ASSERT_EQ(r.rc, 0) << r.err;
    EXPECT_EQ(without_wall_time(slurp(d / "gap.csv")), ref);
  }
  // Resuming a complete file runs nothing and changes nothing.
  const CliRun again = run_wavecat(sweep + " --resume --out full.csv", d);
  ASSERT_EQ(again.rc, 0);
  EXPECT_NE(again.out.find("8 resumed"), std::string::npos) << again.out;
  EXPECT_EQ(slurp(d / "full.csv"), text);
  // Other settings or columns: refused with one line, file untouched.
  for (const std::string other :
       {"sweep --vary foil1.stiffness=150,300 --wave-height 0.2,0.3 --wavelength 6,8 --duration 21",
        "sweep --vary foil1.damping=1,2 --wave-height 0.2,0.3 --wavelength 6,8 --duration 20",
        "sweep --vary foil1.stiffness=150,300 --wave-height 0.2,0.3 --wavelength 6,8 --duration 20 --set foil2.damping=7.5"}) {
    const CliRun bad = run_wavecat(other + " --resume --out full.csv", d);
    EXPECT_NE(bad.rc, 0) << other;
    EXPECT_TRUE(one_line(bad.err)) << bad.err;
    EXPECT_NE(bad.err.find("--resume"), std::string::npos) << bad.err;
    EXPECT_EQ(slurp(d / "full.csv"), text);
  }
  // A file that is not a sweep's output (a mistyped --out) is refused, not overwritten (before
  // session 6 a one-line "garbage" file was taken for a torn header and replaced).
  for (const std::string foreign : {std::string("garbage\n"), std::string("H,lambda\n0.2,8\n0.3,8\n"),
                                     std::string("a,\"b\nc\n")}) {  // unbalanced quote: not parsed first
    {
      std::ofstream f(d / "mine.csv", std::ios::binary | std::ios::trunc);
      f << foreign;
    }
    const CliRun bad = run_wavecat(sweep + " --resume --out mine.csv", d);
    EXPECT_NE(bad.rc, 0) << foreign;
    EXPECT_TRUE(one_line(bad.err)) << bad.err;
    EXPECT_NE(bad.err.find("not the output of a wavecat sweep"), std::string::npos) << bad.err;
    EXPECT_EQ(slurp(d / "mine.csv"), foreign);
  }
  // Without --resume an existing file is overwritten.
  const CliRun over = run_wavecat(sweep + " --out full.csv", d);
  ASSERT_EQ(over.rc, 0);
  EXPECT_EQ(without_wall_time(slurp(d / "full.csv")), ref);
}

TEST(SweepCli, BadVaryIsOneLineNamingTheOption) {
  const fs::path d = scratch();
  struct Bad {
    std::string vary, expect;
  } bads[] = {
      {"nosuch.param=1,2", "nosuch.param"},
      {"foil1.stiffness=100,6000", "[0.001, 5000]"},
      {"foil1.stiffness=0:100:0", "STEP"},
      {"foil1.stiffness=100:0:10", "START"},
      {"foil1.stiffness=-1:10:1", "[0.001, 5000]"},
      {"foil1.stiffness=1:x:1", "not a finite number"},
      {"foil1.stiffness", "NAME="},
      {"foil1.stiffness=1,2 --vary foil1.stiffness=3", "more than once"},
  };
  for (const auto& b : bads) {
    const CliRun r = run_wavecat("sweep --vary " + b.vary + " --wave-height 0.2 --wavelength 8 --out x.csv", d);
    EXPECT_NE(r.rc, 0) << b.vary;
    EXPECT_TRUE(one_line(r.err)) << r.err;
    EXPECT_EQ(r.err.rfind("wavecat: error: --vary ", 0), 0u) << r.err;
    EXPECT_NE(r.err.find(b.vary.substr(0, b.vary.find('='))), std::string::npos) << r.err;
    EXPECT_NE(r.err.find(b.expect), std::string::npos) << r.err;
    EXPECT_FALSE(fs::exists(d / "x.csv"));
  }
  for (const std::string args : {"--wave-height 0:1:0 --wavelength 8", "--wave-height 0.2 --wavelength 9:8:1",
                                 "--wave-height 0.2 --wavelength 0:1e9:0.5", "--wave-height 0.2"}) {
    const CliRun r = run_wavecat("sweep " + args + " --out x.csv", d);
    EXPECT_NE(r.rc, 0) << args;
    EXPECT_TRUE(one_line(r.err)) << r.err;
    EXPECT_TRUE(r.err.find("--wave-height") != std::string::npos || r.err.find("--wavelength") != std::string::npos) << r.err;
  }
}

// Two sweeps on one --out interleaved their rows (duplicated cases in the file) before the output
// lock: while another process holds the file's lock, a sweep, a --resume and an optimise
// --history on it stop with one line and leave the file as it was; once released, the sweep runs.
TEST(SweepCli, SecondWriterOfALockedOutputStopsAndLeavesItAlone) {
  const fs::path d = scratch();
  const fs::path f = d / "locked.csv";
  { std::ofstream(f) << "# wavecat sweep: someone else's rows\n"; }
  const std::string before = slurp(f);
  const int fd = ::open(f.c_str(), O_RDWR | O_CLOEXEC);
  ASSERT_GE(fd, 0);
  ASSERT_EQ(::flock(fd, LOCK_EX | LOCK_NB), 0);  // this test process is "the other writer"
  for (const std::string extra : {"", " --resume"}) {
    const CliRun r = run_wavecat(kSmall + " --out locked.csv" + extra, d);
    EXPECT_EQ(r.rc, 1) << extra;
    EXPECT_TRUE(one_line(r.err)) << r.err;
    EXPECT_NE(r.err.find("--out locked.csv: another process is writing this file"), std::string::npos) << r.err;
    EXPECT_EQ(slurp(f), before) << extra;
  }
  const CliRun o = run_wavecat("optimise --vary foil1.x=0.5:1.0 --wave-height 0.25 --wavelength 8 --max-evals 2 "
                               "--duration 20 --history locked.csv", d);
  EXPECT_EQ(o.rc, 1);
  EXPECT_TRUE(one_line(o.err)) << o.err;
  EXPECT_NE(o.err.find("--history locked.csv: another process is writing this file"), std::string::npos) << o.err;
  EXPECT_EQ(slurp(f), before);
  ::close(fd);  // released: the same sweep now writes the file
  const CliRun r = run_wavecat(kSmall + " --out locked.csv", d);
  ASSERT_EQ(r.rc, 0) << r.err;
  EXPECT_EQ(lines_of(slurp(f)).size(), 2u + 4u);
}

TEST(SweepCli, FailedCasesAreRowsAndWriteErrorsFail) {
  const fs::path d = scratch();
  // foil1.x = 3.2 overlaps foil #2: an invalid row; lambda 0.6 breaks H = 0.2: invalid rows too.
  const CliRun r = run_wavecat("sweep --vary foil1.x=1.2,3.2 --wave-height 0.2 --wavelength 0.6,8 --duration 10 --out f.csv", d);
  ASSERT_EQ(r.rc, 0) << r.err;
  const auto ls = lines_of(slurp(d / "f.csv"));
  ASSERT_EQ(ls.size(), 2u + 4u);
  const std::vector<std::string> want = {"invalid", "ok", "invalid", "invalid"};
  for (int i = 0; i < 4; ++i) {
    const auto f = split_csv_line(ls[2 + i]);
    EXPECT_EQ(f[f.size() - 2], want[i]) << ls[2 + i];
    EXPECT_EQ(f[f.size() - 1].empty(), want[i] == "ok") << ls[2 + i];
    if (want[i] != "ok") EXPECT_EQ(f[5], "") << "no results for a failed case";
    EXPECT_EQ(ls[2 + i].back(), '"');  // message is a quoted field
  }
  const CliRun full = run_wavecat("sweep --wave-height 0.2 --wavelength 8 --duration 12 --out /dev/full", d);
  EXPECT_NE(full.rc, 0);
  EXPECT_TRUE(one_line(full.err)) << full.err;
  EXPECT_NE(full.err.find("--out"), std::string::npos) << full.err;
  const CliRun nodir = run_wavecat("sweep --wave-height 0.2 --wavelength 8 --duration 12 --out no/such/dir.csv", d);
  EXPECT_NE(nodir.rc, 0);
  EXPECT_TRUE(one_line(nodir.err)) << nodir.err;
}

// Reference: the session-11 input review: a NUL byte in a weight cut the message at the byte
// ("seas.csv:2: weight '1" and nothing after it).
TEST(SweepCli, SeaStatesWithANulByteAreRefusedInOneWholeLine) {
  const fs::path d = scratch();
  {
    std::ofstream f(d / "nul.csv", std::ios::binary);
    f << "wave_height_m,wavelength_m,heading,weight\n0.25,8,head,1" << '\0' << "\n";
  }
  const CliRun r = run_wavecat("sweep --sea-states nul.csv --duration 20 --out s.csv", d);
  EXPECT_EQ(r.rc, 1);
  EXPECT_TRUE(one_line(r.err)) << r.err;
  EXPECT_NE(r.err.find("nul.csv:2: NUL byte at column 14: not a text CSV file"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(d / "s.csv"));
}

// --summary writes the weighted-mean table printed at the end to a file, whole; it needs
// --sea-states, may not be --out, and a bad path is refused before any case runs.
TEST(SweepCli, SummaryFileHoldsTheWeightedMeans) {
  const fs::path d = scratch();
  {
    std::ofstream f(d / "seas.csv");
    f << "wave_height_m,wavelength_m,heading,weight\n0.2,8,head,1\n0.3,8,head,3\n";
  }
  const std::string cmd = "sweep --vary foil1.stiffness=150,300 --sea-states seas.csv --duration 20 --out s.csv";
  const CliRun r = run_wavecat(cmd + " --summary w.csv", d);
  ASSERT_EQ(r.rc, 0) << r.err;
  const auto sum = lines_of(slurp(d / "w.csv"));
  ASSERT_EQ(sum.size(), 4u);
  EXPECT_EQ(sum[0].rfind("# wavecat sweep summary: weighted mean speed per design over 2 sea states", 0), 0u) << sum[0];
  EXPECT_EQ(sum[1], "design,foil1.stiffness,weighted_mean_speed_mps,failed_sea_states");
  // The same lines as on stdout, and each mean is 1/4 and 3/4 of the design's two rows.
  for (std::size_t i = 0; i < sum.size(); ++i) EXPECT_NE(r.out.find(sum[i] + "\n"), std::string::npos) << sum[i];
  const auto ls = lines_of(slurp(d / "s.csv"));
  ASSERT_EQ(ls.size(), 6u);
  const auto cols = split_csv_line(ls[1]);
  std::size_t vc = 0;
  for (std::size_t k = 0; k < cols.size(); ++k)
    if (cols[k] == "velocity_mean_mps") vc = k;
  for (int dsg = 0; dsg < 2; ++dsg) {
    const double v0 = std::strtod(split_csv_line(ls[2 + 2 * dsg])[vc].c_str(), nullptr);
    const double v1 = std::strtod(split_csv_line(ls[3 + 2 * dsg])[vc].c_str(), nullptr);
    const auto f = split_csv_line(sum[2 + dsg]);
    ASSERT_EQ(f.size(), 4u);
    EXPECT_NEAR(std::strtod(f[2].c_str(), nullptr), 0.25 * v0 + 0.75 * v1, 1e-12);
  }
  // Run again: the file it wrote is replaced (a wavecat output), not refused.
  EXPECT_EQ(run_wavecat(cmd + " --summary w.csv", d).rc, 0);
  for (const auto& [args, expect] : std::vector<std::pair<std::string, std::string>>{
           {"sweep --wave-height 0.2 --wavelength 8 --duration 20 --out n.csv --summary nw.csv", "--summary: needs --sea-states"},
           {"sweep --sea-states seas.csv --duration 20 --out n.csv --summary n.csv", "--summary n.csv: the same file as --out"},
           // (The same file by another name, before either exists: it overwrote the rows; review.)
           {"sweep --sea-states seas.csv --duration 20 --out n.csv --summary ./n.csv", "--summary ./n.csv: the same file as --out"},
           {"sweep --sea-states seas.csv --duration 20 --out n.csv --summary /proc/nw.csv", "--summary /proc/nw.csv: cannot write"}}) {
    const CliRun bad = run_wavecat(args, d);
    EXPECT_EQ(bad.rc, 1) << args;
    EXPECT_TRUE(one_line(bad.err)) << bad.err;
    EXPECT_NE(bad.err.find(expect), std::string::npos) << bad.err;
    EXPECT_FALSE(fs::exists(d / "n.csv")) << args;
    EXPECT_FALSE(fs::exists(d / "nw.csv")) << args;
  }
}

TEST(SweepCli, SeaStatesWeightedMeanSpeed) {
  const fs::path d = scratch();
  {
    std::ofstream f(d / "seas.csv");
    f << "# two sea states\nwave_height_m,wavelength_m,heading,weight\n0.2,8,head,1\n# mid comment\n0.3,8,following,3\n";
  }
  const CliRun r = run_wavecat("sweep --vary foil1.stiffness=150,300 --sea-states seas.csv --duration 20 --out s.csv", d);
  ASSERT_EQ(r.rc, 0) << r.err;
  const auto ls = lines_of(slurp(d / "s.csv"));
  ASSERT_EQ(ls.size(), 2u + 4u);
  const auto cols = split_csv_line(ls[1]);
  ASSERT_GT(cols.size(), 6u);
  EXPECT_EQ(cols[4], "weight");
  EXPECT_EQ(cols[5], "foil1.stiffness");
  std::size_t vc = 0;
  for (std::size_t k = 0; k < cols.size(); ++k)
    if (cols[k] == "velocity_mean_mps") vc = k;
  std::vector<double> v;
  for (int i = 0; i < 4; ++i) v.push_back(std::strtod(split_csv_line(ls[2 + i])[vc].c_str(), nullptr));
  EXPECT_EQ(split_csv_line(ls[3])[3], "following");
  EXPECT_EQ(split_csv_line(ls[3])[4], "3");
  // stdout: a comment, the header, one line per design.
  const auto out = lines_of(r.out);
  std::vector<std::string> table;
  for (const auto& l : out)
    if (l.rfind("0,", 0) == 0 || l.rfind("1,", 0) == 0) table.push_back(l);
  ASSERT_EQ(table.size(), 2u) << r.out;
  for (int dsg = 0; dsg < 2; ++dsg) {
    const auto f = split_csv_line(table[dsg]);
    ASSERT_EQ(f.size(), 4u);
    EXPECT_NEAR(std::strtod(f[2].c_str(), nullptr), 0.25 * v[2 * dsg] + 0.75 * v[2 * dsg + 1], 1e-12);
    EXPECT_EQ(f[3], "0");
  }
  const CliRun both = run_wavecat("sweep --sea-states seas.csv --wave-height 0.2 --out s.csv", d);
  EXPECT_NE(both.rc, 0);
  EXPECT_TRUE(one_line(both.err)) << both.err;
  // The same file as a spreadsheet saves it (UTF-8 byte-order mark, CRLF line ends) and with a
  // comment after the fields gives the same rows (session-9 walkthrough: the BOM made the header
  // "not match" and a trailing comment was read as part of the weight).
  {
    std::ofstream f(d / "seas2.csv", std::ios::binary);
    f << "\xEF\xBB\xBFwave_height_m,wavelength_m,heading,weight\r\n0.2,8,head,1 # calm\r\n0.3,8,following,3\r\n";
  }
  const CliRun r2 = run_wavecat("sweep --vary foil1.stiffness=150,300 --sea-states seas2.csv --duration 20 --out s2.csv", d);
  ASSERT_EQ(r2.rc, 0) << r2.err;
  const auto ls2 = lines_of(slurp(d / "s2.csv"));
  ASSERT_EQ(ls2.size(), ls.size());
  for (std::size_t i = 1; i < ls.size(); ++i) {
    auto a = split_csv_line(ls[i]), b = split_csv_line(ls2[i]);
    ASSERT_EQ(a.size(), b.size());
    for (std::size_t k = 0; k < a.size(); ++k)
      if (cols[k] != "wall_time_ms") EXPECT_EQ(a[k], b[k]) << cols[k];
  }
  // A parameter both fixed by --set and varied by --vary is refused (the list would silently win).
  const CliRun twice = run_wavecat("sweep --vary foil1.stiffness=150,300 --set foil1.stiffness=200 "
                                   "--wave-height 0.2 --wavelength 8 --out t.csv", d);
  EXPECT_EQ(twice.rc, 1);
  EXPECT_TRUE(one_line(twice.err)) << twice.err;
  EXPECT_NE(twice.err.find("--set foil1.stiffness: also varied by --vary foil1.stiffness"), std::string::npos) << twice.err;
  EXPECT_FALSE(fs::exists(d / "t.csv"));
  // optimise over a file with a wave above the breaking limit names the file and its line.
  {
    std::ofstream f(d / "steep.csv");
    f << "wave_height_m,wavelength_m,heading,weight\n0.25,8,head,1\n# next: 5 m in 8 m waves\n5,8,head,1\n";
  }
  const CliRun steep = run_wavecat("optimise --vary foil1.x=0.3:0.6 --sea-states steep.csv --max-evals 3", d);
  EXPECT_EQ(steep.rc, 1);
  EXPECT_TRUE(one_line(steep.err)) << steep.err;
  EXPECT_NE(steep.err.find("steep.csv:4: wave_height_m = 5: must be"), std::string::npos) << steep.err;
}

// A failed sea state of weight 0 is counted in failed_sea_states but does not void the weighted
// mean, in which it has no part: one surf-riding state (0.45 m / 4 m following) at weight 0 left
// every design's mean empty (session-23 probe). The mean is then the weighted state's speed.
TEST(SweepCli, AFailedSeaStateOfWeightZeroKeepsTheWeightedMean) {
  const fs::path d = scratch();
  {
    std::ofstream f(d / "seas0.csv");
    f << "wave_height_m,wavelength_m,heading,weight\n0.25,8,head,1\n0.45,4,following,0\n";
  }
  const CliRun r = run_wavecat("sweep --sea-states seas0.csv --out s0.csv --summary w0.csv", d);
  ASSERT_EQ(r.rc, 0) << r.err;
  const auto ls = lines_of(slurp(d / "s0.csv"));
  ASSERT_EQ(ls.size(), 4u);
  const auto cols = split_csv_line(ls[1]);
  std::size_t vc = 0, st = 0;
  for (std::size_t k = 0; k < cols.size(); ++k) {
    if (cols[k] == "velocity_mean_mps") vc = k;
    if (cols[k] == "status") st = k;
  }
  EXPECT_EQ(split_csv_line(ls[2])[st], "ok");
  EXPECT_NE(split_csv_line(ls[3])[st], "ok");  // surf-riding: no encounter period to average
  const auto sum = lines_of(slurp(d / "w0.csv"));
  ASSERT_EQ(sum.size(), 3u);
  const auto f = split_csv_line(sum[2]);
  ASSERT_EQ(f.size(), 3u);
  EXPECT_EQ(f[1], split_csv_line(ls[2])[vc]);
  EXPECT_EQ(f[2], "1");
}

// Reference: the session-13 input audit: an ok row whose speed had been damaged into text
// ("abc") was kept by --resume as a finished case. It is now refused, naming line and column,
// and the file is left as it was.
TEST(SweepCli, ResumeRefusesAnOkRowWithTextForANumber) {
  const fs::path d = scratch();
  const std::string sweep = "sweep --wave-height 0.25 --wavelength 8,10 --duration 20 --out r.csv";
  ASSERT_EQ(run_wavecat(sweep, d).rc, 0);
  auto ls = lines_of(slurp(d / "r.csv"));
  auto f = split_csv_line(ls[2]);
  ASSERT_EQ(f[f.size() - 2], "ok");
  const std::string old_speed = f[4];
  ls[2].replace(ls[2].find(old_speed), old_speed.size(), "abc");
  std::string text;
  for (const auto& l : ls) text += l + "\n";
  { std::ofstream(d / "r.csv", std::ios::binary | std::ios::trunc) << text; }
  const CliRun r = run_wavecat(sweep + " --resume", d);
  EXPECT_EQ(r.rc, 1);
  EXPECT_TRUE(one_line(r.err)) << r.err;
  EXPECT_NE(r.err.find("r.csv:3: case 0 has velocity_mean_mps = 'abc', not a number"), std::string::npos) << r.err;
  EXPECT_EQ(slurp(d / "r.csv"), text);
}

// Reference: the session-13 input audit: `--wavelength 8,8` ran the same cases twice. A value
// listed twice is now refused, naming it; a range never repeats a value.
TEST(SweepParsing, AValueListedTwiceIsRefused) {
  try {
    parse_value_list("6, 8,8", "--wavelength");
    ADD_FAILURE() << "no error";
  } catch (const std::invalid_argument& e) {
    EXPECT_EQ(std::string(e.what()), "--wavelength '6, 8,8': 8 is listed twice");
  }
  EXPECT_EQ(parse_value_list("6,8", "--wavelength").size(), 2u);
}

// `--set =5` used to say "--set : unknown parameter".
TEST(SweepParsing, AnAssignmentWithoutANameSaysSo) {
  Vessel v;
  Coefficients c;
  try {
    apply_assignment("=5", v, c);
    ADD_FAILURE() << "no error";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("--set =5: no parameter name before '='"), std::string::npos) << e.what();
  }
}

// Reference: the session-13 review: a sweep killed inside its first line ("# wavec") is resumed
// from scratch (the resume check accepts a prefix of the comment), not refused as "not a
// wavecat output" by the output rule.
TEST(SweepCli, ResumeOfATornFirstLineStartsAfresh) {
  const fs::path d = scratch();
  { std::ofstream(d / "t.csv", std::ios::binary | std::ios::trunc) << "# wavec"; }
  const CliRun r = run_wavecat("sweep --wave-height 0.25 --wavelength 8 --duration 20 --resume --out t.csv", d);
  EXPECT_EQ(r.rc, 0) << r.err;
  EXPECT_EQ(slurp(d / "t.csv").rfind("# wavecat sweep:", 0), 0u);
}

// Reference: the session-13 input audit: the varied parameters' columns (named as `wavecat
// params` names them, as the design issue asks) carried no unit. The comment line states them.
TEST(SweepCli, TheCommentLineGivesTheVariedParametersUnits) {
  const fs::path d = scratch();
  const CliRun r = run_wavecat("sweep --vary foil1.stiffness=150,300 --vary foil1.stop_angle=30 --wave-height 0.2 "
                               "--wavelength 8 --duration 20 --out u.csv", d);
  ASSERT_EQ(r.rc, 0) << r.err;
  const std::string first = lines_of(slurp(d / "u.csv"))[0];
  EXPECT_NE(first.find(" units: foil1.stiffness N m/rad; foil1.stop_angle deg [fingerprint "), std::string::npos) << first;
}

// An ok row whose period means do not balance carries force_balance_note's warning in its
// message column, and the sweep says how many rows of the run do (session 22). Case: ten times
// the viscous heave damping with the Wagner lift at --dt 0.1 (T_S 15.3 against R_hull 12.8 N),
// beside the same boat without the viscous damping, which balances.
TEST(SweepCli, OkRowsWhoseMeansDoNotBalanceCarryTheWarning) {
  const fs::path d = scratch();
  const CliRun r = run_wavecat("sweep --vary coef.hull_viscous_heave=0,10 --set coef.foil_unsteady=1 --wave-height 0.25 "
                               "--wavelength 8 --dt 0.1 --threads 1 --out s.csv", d);
  ASSERT_EQ(r.rc, 0) << r.err;
  EXPECT_NE(r.err.find("wavecat: warning: 1 ok row of this run carries a warning in its message column"),
            std::string::npos) << r.err;
  const auto ls = lines_of(slurp(d / "s.csv"));
  ASSERT_EQ(ls.size(), 4u);
  const auto cols = split_csv_line(ls[1]);
  const auto a = split_csv_line(ls[2]), b = split_csv_line(ls[3]);
  ASSERT_EQ(a.size(), cols.size());
  ASSERT_EQ(b.size(), cols.size());
  EXPECT_EQ(a[cols.size() - 2], "ok");
  EXPECT_EQ(a.back(), "");
  EXPECT_EQ(b[cols.size() - 2], "ok");
  EXPECT_EQ(b.back().rfind("the period means do not balance: thrust T_S ", 0), 0u) << b.back();
}
