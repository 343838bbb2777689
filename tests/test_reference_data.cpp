#include "calibration/reference_data.hpp"
#include "vessel/vessel_io.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

// Reference for the numbers below ("the paper"):
//   "Hydrodynamic Analysis of Self-Propulsion Performance of Wave-Driven Catamaran",
//   J. Mar. Sci. Eng. (JMSE) 2021, 9, 1221 -- Table 2 (grid study), Table 4 (time-step study),
//   Table 9 (mean foil thrust T_S), Table 10 (mean hull resistance R_hull), Table 11 (mean CFD
//   speed V_C), Tables 12 and 13 (towing-tank speed vs CFD). Bundled in data/reference/.

namespace {

namespace fs = std::filesystem;
using wavecat::ReferencePoint;
using wavecat::ReferenceSet;

const std::vector<double> kHeights = {0.15, 0.20, 0.25, 0.30};
const std::vector<double> kLambdas = {6, 8, 10, 12};

std::string bundled_dir() { return std::string(WAVECAT_SOURCE_ROOT) + "/data/reference"; }

const ReferenceSet& bundled() {
  static const ReferenceSet set = wavecat::load_reference_data(bundled_dir());
  return set;
}

// A fresh copy of the bundled directory under the gtest temp dir, named after the running test.
std::string copy_of_bundled() {
  const auto* info = testing::UnitTest::GetInstance()->current_test_info();
  const fs::path dir = fs::path(testing::TempDir()) / ("reference_data_" + std::string(info->name()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  for (const auto& e : fs::directory_iterator(bundled_dir()))
    if (e.path().extension() == ".csv") fs::copy_file(e.path(), dir / e.path().filename());
  return dir.string();
}

void write_file(const std::string& path, const std::string& text) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out << text;
  ASSERT_TRUE(out.good()) << path;
}

std::string read_file(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// The what() of the runtime_error thrown by loading `dir`, or "" if nothing is thrown.
std::string load_error(const std::string& dir) {
  try {
    wavecat::load_reference_data(dir);
  } catch (const std::runtime_error& e) {
    return e.what();
  }
  return "";
}

// Writes a one-dataset file `name` into a copy of the bundled data, loads it and returns the
// error message.
std::string error_with_file(const std::string& name, const std::string& text) {
  const std::string dir = copy_of_bundled();
  write_file(dir + "/" + name, text);
  return load_error(dir);
}

bool starts_with(const std::string& s, const std::string& prefix) {
  return s.rfind(prefix, 0) == 0;
}

#define EXPECT_ERROR_AT(message, prefix)                                               \
  do {                                                                                 \
    const std::string m_ = (message);                                                  \
    EXPECT_TRUE(starts_with(m_, prefix)) << "message: " << m_ << "\nexpected prefix: " \
                                         << (prefix);                                  \
    EXPECT_EQ(m_.find('\n'), std::string::npos) << "message must be one line: " << m_;  \
  } while (0)

const char* kVelocityHeader =
    "# test file\n"
    "wave_height_m,wavelength_m,velocity_mean_mps\n";

std::size_t count_at(const std::vector<ReferencePoint>& pts, double h, double l) {
  std::size_t n = 0;
  for (const auto& p : pts)
    if (std::abs(p.wave_height_m - h) < 1e-9 && std::abs(p.wavelength_m - l) < 1e-9) ++n;
  return n;
}

}  // namespace

// ---------------------------------------------------------------------------------------------
// The bundled files

TEST(ReferenceData, BundledFilesLoadWithTheExpectedRowCounts) {
  ReferenceSet set;
  ASSERT_NO_THROW(set = wavecat::load_reference_data(bundled_dir()));
  EXPECT_EQ(set.cfd_velocity.size(), 16u);       // Table 11: 4 heights x 4 wavelengths
  EXPECT_EQ(set.cfd_thrust.size(), 16u);         // Table 9 (one cell missing)
  EXPECT_EQ(set.cfd_resistance.size(), 16u);     // Table 10 (one cell missing)
  EXPECT_EQ(set.tank_velocity.size(), 6u);       // Tables 12 + 13, shared point once
  EXPECT_EQ(set.tank_velocity_cfd.size(), 6u);
  EXPECT_EQ(set.grid_study.size(), 4u);          // Table 2
  EXPECT_EQ(set.time_step_study.size(), 3u);     // Table 4
  EXPECT_EQ(set.directory, bundled_dir());
}

TEST(ReferenceData, DefaultDirectoryIsDataReferenceUnderTheDataRoot) {
  EXPECT_EQ(wavecat::default_reference_dir(), wavecat::data_root() + "/data/reference");
}

TEST(ReferenceData, CfdVelocityEqualsTable11AtAll16Cells) {
  // Table 11, rows H = 0.15, 0.20, 0.25, 0.30 m; columns lambda = 6, 8, 10, 12 m; m/s.
  const double table11[4][4] = {{0.22, 0.22, 0.17, 0.19},
                                {0.53, 0.52, 0.40, 0.31},
                                {0.70, 0.69, 0.53, 0.41},
                                {0.83, 0.82, 0.63, 0.49}};
  const auto& v = bundled().cfd_velocity;
  for (std::size_t i = 0; i < 4; ++i)
    for (std::size_t j = 0; j < 4; ++j) {
      const ReferencePoint* p = wavecat::find_point(v, kHeights[i], kLambdas[j]);
      ASSERT_NE(p, nullptr) << kHeights[i] << " m, " << kLambdas[j] << " m";
      ASSERT_TRUE(p->present());
      EXPECT_DOUBLE_EQ(*p->value, table11[i][j]) << kHeights[i] << " m, " << kLambdas[j] << " m";
      EXPECT_EQ(p->dataset, "cfd_velocity");
      EXPECT_EQ(p->source_table, "11");
    }
  // Spot checks quoted in the paper's text: 0.69 m/s at 0.25 m / 8 m, 0.83 m/s at 0.30 m / 6 m
  // (the maximum, Conclusions item 3).
  EXPECT_DOUBLE_EQ(*wavecat::find_point(v, 0.25, 8)->value, 0.69);
  EXPECT_DOUBLE_EQ(*wavecat::find_point(v, 0.30, 6)->value, 0.83);
}

TEST(ReferenceData, ThrustAndResistanceHave15ValuesAndOnlyTheCell015m12mMissing) {
  // Tables 9 and 10 print three values for H = 0.15 m; lambda = 12 m at 0.15 m is not given.
  for (const auto* pts : {&bundled().cfd_thrust, &bundled().cfd_resistance}) {
    int present = 0;
    std::vector<const ReferencePoint*> missing;
    for (const auto& p : *pts) {
      if (p.present()) {
        ++present;
        EXPECT_TRUE(std::isfinite(*p.value));
        EXPECT_GT(*p.value, 0.0);
      } else {
        missing.push_back(&p);
      }
    }
    EXPECT_EQ(present, 15);
    ASSERT_EQ(missing.size(), 1u);
    EXPECT_DOUBLE_EQ(missing[0]->wave_height_m, 0.15);
    EXPECT_DOUBLE_EQ(missing[0]->wavelength_m, 12.0);
  }
  // Spot checks: Table 9 and Table 10 at 0.25 m / 8 m (also grid 3 of Table 2).
  EXPECT_DOUBLE_EQ(*wavecat::find_point(bundled().cfd_thrust, 0.25, 8)->value, 65.95);
  EXPECT_DOUBLE_EQ(*wavecat::find_point(bundled().cfd_resistance, 0.25, 8)->value, 42.49);
  // The three printed 0.15 m values sit at 6, 8, 10 m.
  EXPECT_DOUBLE_EQ(*wavecat::find_point(bundled().cfd_thrust, 0.15, 6)->value, 43.81);
  EXPECT_DOUBLE_EQ(*wavecat::find_point(bundled().cfd_thrust, 0.15, 10)->value, 21.48);
  EXPECT_DOUBLE_EQ(*wavecat::find_point(bundled().cfd_resistance, 0.15, 6)->value, 30.96);
  EXPECT_DOUBLE_EQ(*wavecat::find_point(bundled().cfd_resistance, 0.15, 10)->value, 13.24);
}

TEST(ReferenceData, Row015mOfTables9And10IsAConstantMultipleOfRow020mAt6To10m) {
  // Documents the column assignment of the three 0.15 m values of Tables 9 and 10: against the
  // 0.20 m row at lambda = 6, 8, 10 m their ratios agree within 2 % (in fact 0.03 %); shifted
  // to 8, 10, 12 m they would not (0.99, 1.34, 1.17 for Table 9).
  for (const auto* pts : {&bundled().cfd_thrust, &bundled().cfd_resistance}) {
    std::vector<double> ratio;
    for (double l : {6.0, 8.0, 10.0})
      ratio.push_back(*wavecat::find_point(*pts, 0.15, l)->value /
                      *wavecat::find_point(*pts, 0.20, l)->value);
    const double mean = (ratio[0] + ratio[1] + ratio[2]) / 3.0;
    for (double r : ratio) EXPECT_NEAR(r / mean, 1.0, 0.02) << pts->front().dataset;

    std::vector<double> shifted;
    for (double l : {6.0, 8.0, 10.0})
      shifted.push_back(*wavecat::find_point(*pts, 0.15, l)->value /
                        *wavecat::find_point(*pts, 0.20, l + 2.0)->value);
    const double smean = (shifted[0] + shifted[1] + shifted[2]) / 3.0;
    double worst = 0;
    for (double r : shifted) worst = std::max(worst, std::abs(r / smean - 1.0));
    EXPECT_GT(worst, 0.10) << pts->front().dataset;
  }
}

TEST(ReferenceData, TankHasSixTestsAndThePoint025m8mOfTables12And13Once) {
  const auto& tank = bundled().tank_velocity;
  const auto& cfd = bundled().tank_velocity_cfd;
  ASSERT_EQ(tank.size(), 6u);
  ASSERT_EQ(cfd.size(), 6u);
  EXPECT_EQ(count_at(tank, 0.25, 8), 1u);
  const ReferencePoint* p = wavecat::find_point(tank, 0.25, 8);
  ASSERT_NE(p, nullptr);
  EXPECT_DOUBLE_EQ(*p->value, 0.704);  // Tables 12 and 13 (and Section 2.2's D = 0.704 m/s)
  EXPECT_EQ(p->source_table, "12;13");
  EXPECT_DOUBLE_EQ(*wavecat::find_point(cfd, 0.25, 8)->value, 0.692);
  // Table 12 (lambda = 8 m) and Table 13 (H = 0.25 m).
  EXPECT_DOUBLE_EQ(*wavecat::find_point(tank, 0.15, 8)->value, 0.201);
  EXPECT_DOUBLE_EQ(*wavecat::find_point(tank, 0.20, 8)->value, 0.498);
  EXPECT_DOUBLE_EQ(*wavecat::find_point(tank, 0.25, 6)->value, 0.709);
  EXPECT_DOUBLE_EQ(*wavecat::find_point(tank, 0.25, 10)->value, 0.544);
  EXPECT_DOUBLE_EQ(*wavecat::find_point(tank, 0.25, 12)->value, 0.386);
  EXPECT_DOUBLE_EQ(*wavecat::find_point(cfd, 0.25, 12)->value, 0.411);
  for (const auto& t : tank) {
    EXPECT_EQ(t.dataset, "tank_velocity");
    EXPECT_TRUE(t.source_table == "12" || t.source_table == "13" || t.source_table == "12;13");
  }
}

TEST(ReferenceData, TankTablesCfdSpeedsRoundToTable11) {
  // Tables 12/13 print the CFD speeds of the Table 11 runs to 3 decimals.
  for (const auto& p : bundled().tank_velocity_cfd) {
    const ReferencePoint* q =
        wavecat::find_point(bundled().cfd_velocity, p.wave_height_m, p.wavelength_m);
    ASSERT_NE(q, nullptr);
    EXPECT_NEAR(*p.value, *q->value, 0.005 + 1e-12) << p.wave_height_m << " m, " << p.wavelength_m;
  }
}

TEST(ReferenceData, ConvergenceStudiesMatchTables2And4AndTheAdopted025m8mRun) {
  const auto& g = bundled().grid_study;  // Table 2
  ASSERT_EQ(g.size(), 4u);
  EXPECT_EQ(g[2].grid, "grid3");
  EXPECT_DOUBLE_EQ(g[2].cells, 10768546.0);
  EXPECT_DOUBLE_EQ(g[0].thrust_total_mean_N, 54.36);
  EXPECT_DOUBLE_EQ(g[3].velocity_mean_mps, 0.694);
  const auto& t = bundled().time_step_study;  // Table 4
  ASSERT_EQ(t.size(), 3u);
  EXPECT_DOUBLE_EQ(t[0].time_step_s, 0.005);
  EXPECT_DOUBLE_EQ(t[0].hull_resistance_mean_N, 41.46);  // as printed (see the file comment)
  EXPECT_DOUBLE_EQ(t[2].wave_amplitude_m, 0.1257);
  // The adopted run (grid 3, 0.0025 s) is the 0.25 m / 8 m cell of Tables 9, 10 and 12.
  EXPECT_DOUBLE_EQ(g[2].thrust_total_mean_N, *wavecat::find_point(bundled().cfd_thrust, 0.25, 8)->value);
  EXPECT_DOUBLE_EQ(g[2].hull_resistance_mean_N,
                   *wavecat::find_point(bundled().cfd_resistance, 0.25, 8)->value);
  EXPECT_DOUBLE_EQ(g[2].velocity_mean_mps,
                   *wavecat::find_point(bundled().tank_velocity_cfd, 0.25, 8)->value);
  EXPECT_DOUBLE_EQ(t[1].thrust_total_mean_N, g[2].thrust_total_mean_N);
  EXPECT_DOUBLE_EQ(t[1].velocity_mean_mps, g[2].velocity_mean_mps);
}

TEST(ReferenceData, DatasetsAreReachableByName) {
  for (const std::string& name : wavecat::reference_dataset_names()) {
    const auto& pts = bundled().dataset(name);
    ASSERT_FALSE(pts.empty()) << name;
    for (const auto& p : pts) EXPECT_EQ(p.dataset, name);
  }
  EXPECT_THROW(bundled().dataset("no_such_dataset"), std::invalid_argument);
}

// ---------------------------------------------------------------------------------------------
// Strict reading: every error is one line "FILE:LINE:COL: message"

TEST(ReferenceData, MalformedNumberReportsLineAndColumnOfTheField) {
  const std::string dir = copy_of_bundled();
  const std::string f = dir + "/cfd_velocity.csv";
  write_file(f, std::string(kVelocityHeader) + "0.15,6,0.22\n0.25,8,0.6x9\n");
  EXPECT_ERROR_AT(load_error(dir), f + ":4:8: malformed number '0.6x9'");
}

// Reference: the session-11 input review. A NUL byte inside a field cut the message short at
// the byte ("malformed number '0.6" and nothing after it): what() is a C string.
TEST(ReferenceData, NulByteIsRefusedWithItsLineAndColumn) {
  const std::string dir = copy_of_bundled();
  const std::string f = dir + "/cfd_velocity.csv";
  write_file(f, std::string(kVelocityHeader) + "0.15,6,0.22\n0.25,8,0.6" + std::string(1, '\0') + "9\n");
  EXPECT_ERROR_AT(load_error(dir), f + ":4:11: NUL byte: not a text CSV file");
}

// Reference: the session-11 input review. A sea state the wave model cannot run (H = 5 m at
// lambda = 8 m is far above the 1.136 m breaking limit at 10 m depth) failed only at the first
// fitting forecast, with a message naming no file.
TEST(ReferenceData, ASeaStateAboveTheBreakingLimitIsRefusedWithItsLine) {
  const std::string dir = copy_of_bundled();
  const std::string f = dir + "/cfd_velocity.csv";
  write_file(f, std::string(kVelocityHeader) + "0.15,6,0.22\n5,8,0.69\n");
  const std::string m = load_error(dir);
  EXPECT_ERROR_AT(m, f + ":4:1: not a sea state the model can run: wave.height = 5");
  EXPECT_NE(m.find("1.136"), std::string::npos) << m;
}

TEST(ReferenceData, MalformedNumberColumnCountsLeadingBlanks) {
  const std::string dir = copy_of_bundled();
  const std::string f = dir + "/cfd_velocity.csv";
  write_file(f, std::string(kVelocityHeader) + "0.15,  six,0.22\n");
  EXPECT_ERROR_AT(load_error(dir), f + ":3:8: malformed number 'six'");
}

TEST(ReferenceData, NonFiniteAndSignedGarbageNumbersAreRejected) {
  for (const std::string bad : {"inf", "nan", "+-1", "1.0.0", "0x10", "1e"}) {
    const std::string dir = copy_of_bundled();
    const std::string f = dir + "/cfd_velocity.csv";
    write_file(f, std::string(kVelocityHeader) + "0.15,6," + bad + "\n");
    const std::string m = load_error(dir);
    EXPECT_TRUE(starts_with(m, f + ":3:")) << bad << " -> " << m;
  }
}

TEST(ReferenceData, TooManyFieldsPointsAtTheFirstExtraField) {
  const std::string dir = copy_of_bundled();
  const std::string f = dir + "/cfd_velocity.csv";
  write_file(f, std::string(kVelocityHeader) + "0.25,8,0.69,1\n");
  EXPECT_ERROR_AT(load_error(dir), f + ":3:13: expected 3 fields, found 4");
}

TEST(ReferenceData, TooFewFieldsPointsAtTheEndOfTheLine) {
  const std::string dir = copy_of_bundled();
  const std::string f = dir + "/cfd_velocity.csv";
  write_file(f, std::string(kVelocityHeader) + "0.25,8\r\n");  // CRLF is tolerated
  EXPECT_ERROR_AT(load_error(dir), f + ":3:7: expected 3 fields, found 2");
}

TEST(ReferenceData, EmptyValueIsAnErrorWhereTheColumnIsNotOptional) {
  // Velocity (Table 11) has no missing cell, so its value column is not optional.
  const std::string dir = copy_of_bundled();
  const std::string f = dir + "/cfd_velocity.csv";
  write_file(f, std::string(kVelocityHeader) + "0.15,12,\n");
  EXPECT_ERROR_AT(load_error(dir), f + ":3:9: empty value in column 'velocity_mean_mps'");
  // ...but an empty wave height is an error in the thrust file even though its value may be
  // empty.
  const std::string g = dir + "/cfd_thrust.csv";
  write_file(f, read_file(bundled_dir() + "/cfd_velocity.csv"));
  write_file(g, "wave_height_m,wavelength_m,thrust_total_mean_N\n,12,\n");
  EXPECT_ERROR_AT(load_error(dir), g + ":2:1: empty value in column 'wave_height_m'");
}

TEST(ReferenceData, UnknownHeaderColumnIsReported) {
  const std::string dir = copy_of_bundled();
  const std::string f = dir + "/cfd_velocity.csv";
  write_file(f, "# c\n# c\nwave_height_m,wavelength,velocity_mean_mps\n0.15,6,0.22\n");
  EXPECT_ERROR_AT(load_error(dir), f + ":3:15: unknown column 'wavelength'");
}

TEST(ReferenceData, MissingHeaderColumnIsReported) {
  const std::string dir = copy_of_bundled();
  const std::string f = dir + "/cfd_resistance.csv";
  write_file(f, "wave_height_m,wavelength_m\n0.15,6\n");
  EXPECT_ERROR_AT(load_error(dir), f + ":1:1: missing column 'hull_resistance_mean_N'");
}

TEST(ReferenceData, DuplicateHeaderColumnIsReported) {
  const std::string dir = copy_of_bundled();
  const std::string f = dir + "/cfd_velocity.csv";
  write_file(f, "wave_height_m,wave_height_m,velocity_mean_mps\n0.15,6,0.22\n");
  EXPECT_ERROR_AT(load_error(dir), f + ":1:15: duplicate column 'wave_height_m'");
}

TEST(ReferenceData, ColumnsMayComeInAnyOrder) {
  const std::string dir = copy_of_bundled();
  write_file(dir + "/cfd_velocity.csv",
             "velocity_mean_mps,wavelength_m,wave_height_m\n0.69,8,0.25\n");
  const ReferenceSet set = wavecat::load_reference_data(dir);
  ASSERT_EQ(set.cfd_velocity.size(), 1u);
  EXPECT_DOUBLE_EQ(set.cfd_velocity[0].wave_height_m, 0.25);
  EXPECT_DOUBLE_EQ(set.cfd_velocity[0].wavelength_m, 8.0);
  EXPECT_DOUBLE_EQ(*set.cfd_velocity[0].value, 0.69);
}

TEST(ReferenceData, DuplicateWaveRowIsReportedEvenWhenSpelledDifferently) {
  const std::string dir = copy_of_bundled();
  const std::string f = dir + "/cfd_velocity.csv";
  write_file(f, std::string(kVelocityHeader) + "0.25,8,0.69\n0.15,6,0.22\n0.250,8.0,0.70\n");
  EXPECT_ERROR_AT(load_error(dir),
                  f + ":5:1: duplicate row for wave_height_m = 0.250, wavelength_m = 8.0 "
                      "(first at line 3)");
}

TEST(ReferenceData, DuplicateTankRowIsReported) {
  // The 0.25 m / 8 m test of Tables 12 and 13 must be written once, not once per table.
  const std::string dir = copy_of_bundled();
  const std::string f = dir + "/tank_velocity.csv";
  write_file(f,
             "wave_height_m,wavelength_m,velocity_tank_mps,velocity_cfd_mps,source_table\n"
             "0.25,8,0.704,0.692,12\n"
             "0.25,8,0.704,0.692,13\n");
  EXPECT_ERROR_AT(load_error(dir), f + ":3:1: duplicate row for wave_height_m = 0.25");
}

TEST(ReferenceData, MalformedSourceTableIsReported) {
  const std::string dir = copy_of_bundled();
  const std::string f = dir + "/tank_velocity.csv";
  write_file(f,
             "wave_height_m,wavelength_m,velocity_tank_mps,velocity_cfd_mps,source_table\n"
             "0.25,8,0.704,0.692,12 and 13\n");
  EXPECT_ERROR_AT(load_error(dir), f + ":2:20: malformed source_table '12 and 13'");
}

// Reference: the session-13 input audit: a reference speed of 1e9 m/s was fitted against.
TEST(ReferenceData, AnImplausibleSpeedOrForceIsReported) {
  const std::string dir = copy_of_bundled();
  const std::string f = dir + "/cfd_velocity.csv";
  write_file(f, std::string(kVelocityHeader) + "0.25,8,1e9\n");
  EXPECT_ERROR_AT(load_error(dir), f + ":3:8: velocity_mean_mps = 1e9: must be at most 10 m/s");
}

TEST(ReferenceData, NonPositiveWaveHeightIsReported) {
  const std::string dir = copy_of_bundled();
  const std::string f = dir + "/cfd_velocity.csv";
  write_file(f, std::string(kVelocityHeader) + "-0.25,8,0.69\n");
  EXPECT_ERROR_AT(load_error(dir), f + ":3:1: wave_height_m must be positive");
}

TEST(ReferenceData, DuplicateGridAndTimeStepRowsAreReported) {
  const std::string dir = copy_of_bundled();
  const std::string g = dir + "/cfd_grid_study.csv";
  const std::string grid_header =
      "grid,cells,thrust_total_mean_N,hull_resistance_mean_N,velocity_mean_mps,wave_amplitude_m\n";
  write_file(g, grid_header + "grid1,4055474,54.36,35.02,0.773,0.112\n"
                              "grid1,6826876,60.87,39.22,0.727,0.121\n");
  EXPECT_ERROR_AT(load_error(dir), g + ":3:1: duplicate row for grid 'grid1'");
  write_file(g, grid_header + "grid1,4055474.5,54.36,35.02,0.773,0.112\n");
  EXPECT_ERROR_AT(load_error(dir), g + ":2:7: cells must be a whole number");

  write_file(g, read_file(bundled_dir() + "/cfd_grid_study.csv"));
  const std::string t = dir + "/cfd_time_step_study.csv";
  write_file(t,
             "time_step_s,thrust_total_mean_N,hull_resistance_mean_N,velocity_mean_mps,"
             "wave_amplitude_m\n0.005,65.92,41.46,0.688,0.1251\n5e-3,65.92,41.46,0.688,0.1251\n");
  EXPECT_ERROR_AT(load_error(dir), t + ":3:1: duplicate row for time_step_s = 5e-3");
}

TEST(ReferenceData, MissingFileIsReportedAsFileNotFound) {
  const std::string dir = copy_of_bundled();
  fs::remove(dir + "/cfd_thrust.csv");
  EXPECT_EQ(load_error(dir), dir + "/cfd_thrust.csv: file not found");
  const std::string nowhere = (fs::path(testing::TempDir()) / "no_such_reference_dir").string();
  // A directory that is not there is named as such (session 13; it used to be reported as its
  // first missing file).
  EXPECT_EQ(load_error(nowhere).rfind("reference data directory " + nowhere + " (--data): directory not found", 0), 0u)
      << load_error(nowhere);
}

TEST(ReferenceData, FileWithoutHeaderOrRowsIsReported) {
  const std::string dir = copy_of_bundled();
  const std::string f = dir + "/cfd_velocity.csv";
  write_file(f, "# only comments\n\n# here\n");
  EXPECT_ERROR_AT(load_error(dir), f + ":4:1: missing header row");
  write_file(f, kVelocityHeader);
  EXPECT_ERROR_AT(load_error(dir), f + ":3:1: no data rows");
}

TEST(ReferenceData, GenericReaderReturnsFieldsInExpectedOrderWithTheirColumns) {
  const std::string path = (fs::path(testing::TempDir()) / "reference_data_generic.csv").string();
  write_file(path, "# x\nb,a\n 2 ,x\n,y\n");
  const auto t = wavecat::read_csv_strict(
      path, {{"a", wavecat::CsvKind::Text}, {"b", wavecat::CsvKind::OptionalNumber}});
  ASSERT_EQ(t.rows.size(), 2u);
  EXPECT_EQ(t.rows[0].line, 3);
  EXPECT_EQ(t.rows[0].fields[0].text, "x");  // 'a' first, as expected, though second in file
  EXPECT_EQ(t.rows[0].fields[0].column, 5);
  ASSERT_TRUE(t.rows[0].fields[1].number.has_value());
  EXPECT_DOUBLE_EQ(*t.rows[0].fields[1].number, 2.0);
  EXPECT_EQ(t.rows[0].fields[1].column, 2);  // first non-blank character
  EXPECT_FALSE(t.rows[1].fields[1].number.has_value());  // optional and empty: missing
  EXPECT_EQ(t.rows[1].fields[0].text, "y");
  // A Text column may not be empty.
  write_file(path, "a,b\n,1\n");
  try {
    wavecat::read_csv_strict(path, {{"a", wavecat::CsvKind::Text}, {"b", wavecat::CsvKind::Number}});
    ADD_FAILURE() << "no error for an empty text field";
  } catch (const std::runtime_error& e) {
    EXPECT_ERROR_AT(std::string(e.what()), path + ":2:1: empty value in column 'a'");
  }
}

// ---------------------------------------------------------------------------------------------
// data_hash

TEST(ReferenceData, DataHashIsStableAcrossTwoLoads) {
  const std::string h1 = wavecat::data_hash(wavecat::load_reference_data(bundled_dir()));
  const std::string h2 = wavecat::data_hash(wavecat::load_reference_data(bundled_dir()));
  EXPECT_EQ(h1, h2);
  ASSERT_EQ(h1.size(), 16u);
  EXPECT_EQ(h1.find_first_not_of("0123456789abcdef"), std::string::npos) << h1;
  // Same data in another directory, with other comments and number spellings: same hash.
  const std::string dir = copy_of_bundled();
  std::string text = read_file(dir + "/cfd_velocity.csv");
  text.replace(text.find("0.20,6,0.53"), 11, "0.2,6.0,0.530");
  write_file(dir + "/cfd_velocity.csv", "# another comment\n" + text);
  EXPECT_EQ(wavecat::data_hash(wavecat::load_reference_data(dir)), h1);
}

TEST(ReferenceData, DataHashChangesWhenOneValueChanges) {
  const std::string h0 = wavecat::data_hash(bundled());
  const std::string dir = copy_of_bundled();
  std::string text = read_file(dir + "/cfd_velocity.csv");
  text.replace(text.find("0.25,8,0.69"), 11, "0.25,8,0.68");
  write_file(dir + "/cfd_velocity.csv", text);
  EXPECT_NE(wavecat::data_hash(wavecat::load_reference_data(dir)), h0);

  // Filling the missing thrust cell changes it too (missing != any number; 0 itself is refused,
  // see ZeroReferenceValueIsRefused).
  const std::string dir2 = copy_of_bundled();
  std::string thrust = read_file(dir2 + "/cfd_thrust.csv");
  thrust.replace(thrust.find("0.15,12,"), 8, "0.15,12,1");
  write_file(dir2 + "/cfd_thrust.csv", thrust);
  EXPECT_NE(wavecat::data_hash(wavecat::load_reference_data(dir2)), h0);
}

// A reference value of 0 cannot be the denominator of a relative error: validate printed +inf %
// for a row cut to "0.30,12,0.", while calibrate refused it later. The loader refuses it with
// FILE:LINE:COL (an empty cell stays a missing value).
TEST(ReferenceData, ZeroReferenceValueIsRefused) {
  const std::string dir = copy_of_bundled();
  std::string text = read_file(dir + "/cfd_velocity.csv");
  const std::size_t at = text.find("0.30,12,0.49");
  ASSERT_NE(at, std::string::npos);
  text.replace(at, 12, "0.30,12,0.");
  write_file(dir + "/cfd_velocity.csv", text);
  std::size_t line = 1;
  for (std::size_t i = 0; i < at; ++i) line += text[i] == '\n';
  try {
    (void)wavecat::load_reference_data(dir);
    FAIL() << "a zero V_C was accepted";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("cfd_velocity.csv:" + std::to_string(line) + ":9: velocity_mean_mps must be positive"),
              std::string::npos) << e.what();
  }
}

TEST(ReferenceData, Fnv1a64MatchesTheReferenceVectors) {
  EXPECT_EQ(wavecat::fnv1a64(""), 0xcbf29ce484222325ull);
  EXPECT_EQ(wavecat::fnv1a64("a"), 0xaf63dc4c8601ec8cull);
  EXPECT_EQ(wavecat::fnv1a64("foobar"), 0x85944171f73967e8ull);
}
