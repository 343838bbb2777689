// The parameter registry (vessel/parameters.hpp) and the vessel/coefficient files
// (vessel/vessel_io.hpp): ranges, messages, exact round trips and file:line:col diagnostics.
#include <gtest/gtest.h>
#include <iterator>
#include <csignal>
#include <sys/wait.h>
#include <sys/file.h>
#include <fcntl.h>

#include <filesystem>
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <limits>
#include <regex>
#include <set>
#include <sstream>
#include <stdexcept>
#include <string>

#include "io/files.hpp"
#include "vessel/parameters.hpp"
#include "vessel/vessel_io.hpp"

using namespace wavecat;

namespace {

/// How the registry prints numbers in messages (6 significant digits, default float format).
std::string fmt6(double x) {
  std::ostringstream o;
  o.precision(6);
  o << x;
  return o.str();
}

std::string range_text(const ParamInfo& p) {
  return "[" + fmt6(p.min) + ", " + fmt6(p.max) + "]";
}

/// A per-process temporary path (ctest runs tests in parallel processes).
std::string temp_path(const std::string& name) {
  return testing::TempDir() + "wavecat_params_" + std::to_string(getpid()) + "_" + name;
}

std::string temp_file(const std::string& name, const std::string& contents) {
  const std::string path = temp_path(name);
  std::ofstream f(path);
  f << contents;
  return path;
}

/// Message of the exception `fn` throws (as type E); fails the test if it throws nothing.
template <class E, class F>
std::string error_of(F&& fn) {
  try {
    fn();
  } catch (const E& e) {
    return e.what();
  }
  ADD_FAILURE() << "expected an exception";
  return {};
}

const ParamInfo& param(const char* name) {
  const ParamInfo* p = find_parameter(name);
  if (!p) throw std::logic_error(std::string("no parameter ") + name);
  return *p;
}

}  // namespace

// Reference: the registry's contract (parameters.hpp): every parameter documented with a unit and
// a meaning, a non-empty range, and built-in defaults that the registry itself would accept.
TEST(ParameterRegistry, EveryParameterHasUnitDescriptionAndDefaultInsideItsRange) {
  const Vessel v0;
  const Coefficients c0;
  std::set<std::string> names;
  ASSERT_GT(parameter_table().size(), 30u);
  for (const ParamInfo& p : parameter_table()) {
    SCOPED_TRACE(p.name);
    EXPECT_TRUE(names.insert(p.name).second) << "duplicate name";
    EXPECT_FALSE(p.unit.empty());
    EXPECT_FALSE(p.description.empty());
    EXPECT_LT(p.min, p.max);
    EXPECT_EQ(find_parameter(p.name), &p);
    const double d = get_parameter(p, v0, c0);
    EXPECT_GE(d, p.min);
    EXPECT_LE(d, p.max);
  }
  EXPECT_EQ(find_parameter("nosuch.param"), nullptr);
  // Angles are shown in degrees and stored in radians.
  EXPECT_EQ(param("foil1.stop_angle").unit, "deg");
  EXPECT_NEAR(get_parameter(param("foil1.stop_angle"), v0, c0), v0.foil[0].stop_angle * 180 / M_PI,
              1e-12);
}

// Reference: set_parameter's contract: out-of-range or non-finite values throw
// std::invalid_argument with a one-line message naming the parameter and its allowed range, and
// leave the value unchanged.
TEST(ParameterRegistry, SetParameterRejectsOutOfRangeAndNonFiniteNamingNameAndRange) {
  for (const char* name : {"foil1.x", "hull.mass", "foil2.stop_angle", "coef.form_factor"}) {
    const ParamInfo& p = param(name);
    const double span = p.max - p.min;
    for (double bad : {p.min - 0.01 * span, p.max + 0.01 * span,
                       std::numeric_limits<double>::quiet_NaN(),
                       std::numeric_limits<double>::infinity()}) {
      Vessel v;
      Coefficients c;
      const double before = get_parameter(p, v, c);
      const std::string msg =
          error_of<std::invalid_argument>([&] { set_parameter(p, bad, v, c); });
      SCOPED_TRACE(std::string(name) + " = " + fmt6(bad) + ": " + msg);
      EXPECT_NE(msg.find(p.name), std::string::npos);
      EXPECT_NE(msg.find(range_text(p)), std::string::npos);
      EXPECT_EQ(msg.find('\n'), std::string::npos);
      EXPECT_EQ(get_parameter(p, v, c), before);
    }
    // The bounds themselves are allowed (inclusive range).
    Vessel v;
    Coefficients c;
    EXPECT_NO_THROW(set_parameter(p, p.min, v, c));
    EXPECT_NO_THROW(set_parameter(p, p.max, v, c));
    EXPECT_DOUBLE_EQ(get_parameter(p, v, c), p.max);
  }
}

// Reference: apply_assignment's contract ("NAME=VALUE" in display units, strict number parse).
TEST(ParameterRegistry, ApplyAssignmentSetsDisplayUnitsAndRejectsUnknownNamesAndMalformedValues) {
  Vessel v;
  Coefficients c;
  apply_assignment("foil1.chord=0.4", v, c);
  EXPECT_EQ(v.foil[0].chord, 0.4);
  apply_assignment("foil2.stop_angle=30", v, c);  // degrees in, radians stored
  EXPECT_NEAR(v.foil[1].stop_angle, 30.0 * M_PI / 180.0, 1e-15);
  apply_assignment("coef.foil_drag=1.5", v, c);
  EXPECT_EQ(c.foil_drag, 1.5);

  const std::string unknown =
      error_of<std::invalid_argument>([&] { apply_assignment("nosuch.param=1", v, c); });
  EXPECT_NE(unknown.find("nosuch.param"), std::string::npos) << unknown;
  const Vessel before = v;
  for (const char* bad : {"foil1.chord=abc", "foil1.chord=", "foil1.chord", "foil1.chord=0.4x",
                          "foil1.chord=1.2.3", "foil1.chord=nan", "foil1.chord=inf",
                          "foil1.chord=0x1p-2", "foil1.chord=0.4 0.5"}) {
    const std::string msg = error_of<std::invalid_argument>([&] { apply_assignment(bad, v, c); });
    EXPECT_NE(msg.find("foil1.chord"), std::string::npos) << bad << " -> " << msg;
    EXPECT_EQ(v.foil[0].chord, before.foil[0].chord) << bad;
  }
  const std::string range =
      error_of<std::invalid_argument>([&] { apply_assignment("foil1.x=99", v, c); });
  EXPECT_NE(range.find("foil1.x"), std::string::npos) << range;
  EXPECT_NE(range.find(range_text(param("foil1.x"))), std::string::npos) << range;
}

// Reference: write_vessel_file's contract: "a vessel file that load_parameter_file reads back to
// the same values". Every vessel parameter is set to an awkward non-default value (17 significant
// digits needed, angles through the deg/rad conversion) and must come back bit-identical in SI.
// (write_vessel_file writes vessel parameters only; coefficient files have no writer.)
TEST(VesselFile, WriteThenLoadRoundTripsEveryVesselParameterExactly) {
  Vessel v;
  Coefficients c;
  int k = 0;
  for (const ParamInfo& p : parameter_table()) {
    if (p.kind != ParamKind::Vessel) continue;
    const double frac = 0.1 + 0.8 * std::fmod(0.6180339887498949 * (k++ + 1), 1.0);
    set_parameter(p, p.min + frac * (p.max - p.min) + 1e-13 * p.max / 3.0, v, c);
  }
  const std::string path = temp_path("roundtrip.toml");
  write_vessel_file(path, v, "round-trip test\nsecond header line");
  Vessel back;
  Coefficients cb;
  ASSERT_NO_THROW(load_parameter_file(path, false, back, cb));
  for (const ParamInfo& p : parameter_table()) {
    if (p.kind != ParamKind::Vessel) continue;
    Vessel a = v, b = back;
    const double si_a = p.ref(a, c), si_b = p.ref(b, cb);
    EXPECT_EQ(si_a, si_b) << p.name << ": wrote " << fmt6(si_a) << ", read " << fmt6(si_b)
                          << " (difference " << si_b - si_a << ")";
  }
  std::ifstream tmp(path + ".tmp");
  EXPECT_FALSE(tmp.good()) << "temporary file left behind";
  std::remove(path.c_str());
}

// Reference: vessel_io.hpp: errors are one line, "FILE:LINE:COL: message", for syntax errors,
// unknown names and out-of-range values; LINE is where the offending text is.
TEST(VesselFile, LoadReportsFileLineColumnForSyntaxUnknownKeyAndRangeErrors) {
  struct Case {
    const char* name;
    const char* text;
    int line;
    const char* must_contain;
  };
  const Case cases[] = {
      {"syntax.toml", "[foil1]\nx = 0.5\nchord = = 0.4\n", 3, ""},
      {"unclosed.toml", "[foil1\nx = 0.5\n", 1, ""},
      {"unknown.toml", "# comment\n[foil1]\nx = 0.5\nbogus = 1\n", 4, "foil1.bogus"},
      {"section.toml", "[hull]\nmass = 400\n[nosuch]\nx = 1\n", 4, "nosuch.x"},
      {"range.toml", "[hull]\nmass = 400\n\n[foil1]\nchord = 99\n", 5, "foil1.chord"},
      {"type.toml", "[foil2]\nspan = \"long\"\n", 2, "foil2.span"},
      {"coef_in_vessel.toml", "[coef]\nform_factor = 0.3\n", 2, "coef.form_factor"},
  };
  for (const Case& k : cases) {
    const std::string path = temp_file(k.name, k.text);
    Vessel v;
    Coefficients c;
    const std::string msg =
        error_of<std::runtime_error>([&] { load_parameter_file(path, false, v, c); });
    SCOPED_TRACE(std::string(k.name) + ": " + msg);
    const std::regex where("^" + std::regex_replace(path, std::regex(R"([.^$|()\[\]{}*+?\\])"),
                                                    R"(\$&)") +
                           R"(:(\d+):(\d+): .+)");
    std::smatch m;
    ASSERT_TRUE(std::regex_match(msg, m, where)) << "not FILE:LINE:COL: message";
    EXPECT_EQ(std::stoi(m[1].str()), k.line);
    EXPECT_GE(std::stoi(m[2].str()), 1);
    EXPECT_NE(msg.find(k.must_contain), std::string::npos);
    EXPECT_EQ(msg.find('\n'), std::string::npos);
    std::remove(path.c_str());
  }
  // The out-of-range message also gives the range.
  const std::string path = temp_file("range2.toml", "[foil1]\nchord = 99\n");
  Vessel v;
  Coefficients c;
  const std::string msg =
      error_of<std::runtime_error>([&] { load_parameter_file(path, false, v, c); });
  EXPECT_NE(msg.find(range_text(param("foil1.chord"))), std::string::npos) << msg;
  std::remove(path.c_str());
}

// Reference: vessel_io.hpp: a missing file is an error naming the file (not an empty vessel).
TEST(VesselFile, MissingFileIsAnErrorNamingTheFile) {
  const std::string path = temp_path("no_such_vessel_file.toml");
  Vessel v;
  Coefficients c;
  const std::string msg =
      error_of<std::runtime_error>([&] { load_parameter_file(path, false, v, c); });
  EXPECT_NE(msg.find(path), std::string::npos) << msg;
}

// Reference: the bundled vessel file must load and equal the documented Table 1 values it cites.
TEST(VesselFile, BundledVesselLoadsWithTable1Values) {
  Vessel v;
  Coefficients c;
  ASSERT_NO_THROW(load_parameter_file(default_vessel_path(), false, v, c));
  EXPECT_EQ(v.hull.length, 4.0);
  EXPECT_EQ(v.hull.beam, 0.5);
  EXPECT_EQ(v.hull.design_draft, 0.30);
  EXPECT_EQ(v.foil[0].x, 0.5);
  EXPECT_EQ(v.foil[1].x, 3.5);
  EXPECT_EQ(v.foil[0].chord, 0.48);
  EXPECT_EQ(v.foil[0].span, 1.1);
  EXPECT_EQ(v.foil[0].depth, 0.75);
  EXPECT_NEAR(v.foil[0].stop_angle, 35.0 * M_PI / 180.0, 1e-15);
  EXPECT_NO_THROW(check_vessel_consistency(v));
}

// Reference: check_vessel_consistency's contract: foil shafts inside the hull length, foils
// clear of the keel over their swing (depth > draft + reach sin(stop_angle), reach = the larger
// of pivot and 1 - pivot times chord: 0.534 m for the default foil), foil pairs clear of each
// other; the message names the offending parameter.
TEST(VesselConsistency, RejectsFoilBeyondHullFoilHittingKeelAndOverlappingFoils) {
  Vessel v0;
  Coefficients c;
  load_parameter_file(default_vessel_path(), false, v0, c);
  ASSERT_NO_THROW(check_vessel_consistency(v0));

  Vessel v = v0;
  v.foil[0].x = 4.2;  // hull.length = 4 m; 4.2 m is inside the parameter's own range
  EXPECT_NE(error_of<std::invalid_argument>([&] { check_vessel_consistency(v); }).find("foil1.x"),
            std::string::npos);
  v = v0;
  v.foil[0].x = 4.0;  // at the stern: still on the hull
  v.foil[1].x = 1.5;
  EXPECT_NO_THROW(check_vessel_consistency(v));

  const double reach = v0.foil[0].chord * std::max(v0.foil[0].pivot, 1.0 - v0.foil[0].pivot);
  const double need = v0.hull.design_draft + reach * std::sin(v0.foil[0].stop_angle);
  v = v0;
  v.foil[0].depth = need - 0.01;
  const std::string keel =
      error_of<std::invalid_argument>([&] { check_vessel_consistency(v); });
  EXPECT_NE(keel.find("foil1.depth"), std::string::npos) << keel;
  v.foil[0].depth = need + 0.01;
  EXPECT_NO_THROW(check_vessel_consistency(v));
  v = v0;
  v.foil[1].depth = 0.35;
  EXPECT_NE(
      error_of<std::invalid_argument>([&] { check_vessel_consistency(v); }).find("foil2.depth"),
      std::string::npos);

  v = v0;
  v.foil[1].x = v0.foil[0].x + 0.3;  // swept circles (radius 0.41 m each) overlap
  // Both positions are named (a sweep varying foil1.x was told only about foil2.x), and the
  // distance needed: 2 x 0.48 m x 0.85 = 0.816 m.
  const std::string overlap = error_of<std::invalid_argument>([&] { check_vessel_consistency(v); });
  EXPECT_NE(overlap.find("foil1.x = 0.5 m and foil2.x = 0.8 m"), std::string::npos) << overlap;
  EXPECT_NE(overlap.find("more than 0.816 m apart"), std::string::npos) << overlap;
}

// Reference: parse_number's contract (parameters.hpp): a strict parse of the whole string as one
// finite number.
TEST(ParameterRegistry, ParseNumberIsStrict) {
  EXPECT_EQ(parse_number("0.25"), 0.25);
  EXPECT_EQ(parse_number(" -3e2 "), -300.0);
  EXPECT_EQ(parse_number("+7"), 7.0);
  for (const char* bad : {"", " ", "abc", "1,5", "1e999", "nan", "-inf", "++1", "-+1", "0.5m"})
    EXPECT_FALSE(parse_number(bad).has_value()) << "'" << bad << "'";
}

// Reference: as above; a doubled sign is malformed text.
TEST(ParameterRegistry, ParseNumberRejectsPlusFollowedByMinus) {
  EXPECT_FALSE(parse_number("+-5").has_value());
  Vessel v;
  Coefficients c;
  EXPECT_THROW(apply_assignment("foil1.neutral_angle=+-5", v, c), std::invalid_argument);
}

// Reference: vessel_io.hpp — coefficient files hold [coef] plus the fit-result tables; a
// misspelled table must not be skipped silently.
TEST(ParameterFiles, MisspelledCoefficientTableIsAnError) {
  const std::string path = testing::TempDir() + "/wavecat_bad_coef_table.toml";
  {
    std::ofstream f(path);
    f << "[cof]\nform_factor = 1.9\n";
  }
  Vessel v;
  Coefficients c;
  try {
    load_parameter_file(path, true, v, c);
    FAIL() << "expected an error";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find(":1:1: unknown table [cof]"), std::string::npos) << e.what();
  }
}

// A write into a directory that does not exist names the directory, and leaves no file behind.
TEST(AtomicWrite, MissingDirectoryIsNamedInTheError) {
  const std::string path = ::testing::TempDir() + "wavecat_no_such_dir/sub/out.toml";
  try {
    wavecat::write_file_atomically(path, "x = 1\n");
    FAIL() << "expected an error";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("wavecat_no_such_dir/sub does not exist"), std::string::npos)
        << e.what();
  }
  EXPECT_FALSE(std::filesystem::exists(path));
}

// Reference: vessel.hpp — the built-in vessel is the bundled Wave Controller
// (data/vessels/wave-controller.toml), so a partial vessel file fills its gaps with that boat. The
// session-8 review found the built-in foil2.x at 0.5 m, on top of foil1: the "default" column of
// `wavecat params` described a vessel that could not be built.
TEST(ParameterFiles, BuiltInVesselIsTheBundledOneAndCanBeBuilt) {
  const Vessel builtin;
  EXPECT_NO_THROW(check_vessel_consistency(builtin));
  Vessel bundled;
  Coefficients c;
  load_parameter_file(default_vessel_path(), false, bundled, c);
  for (const auto& p : parameter_table()) {
    if (p.kind != ParamKind::Vessel) continue;
    EXPECT_NEAR(get_parameter(p, builtin, c), get_parameter(p, bundled, c),
                1e-12 * std::max(1.0, std::abs(get_parameter(p, bundled, c))))
        << p.name;
  }
}

// Reference: vessel_io.hpp — a parameter file that sets nothing is refused (it would run the
// built-in values unnoticed), and a partial one reports what it left unset.
TEST(ParameterFiles, EmptyFileIsRefusedAndPartialFileListsWhatItLeavesUnset) {
  const std::string dir = testing::TempDir() + "wavecat_pio_" + std::to_string(getpid());
  std::filesystem::create_directories(dir);
  const std::string empty = dir + "/empty.toml", part = dir + "/part.toml";
  { std::ofstream(empty) << "# nothing\n"; }
  { std::ofstream(part) << "[coef]\nform_factor = 0.3\n"; }
  Vessel v;
  Coefficients c;
  EXPECT_THROW(load_parameter_file(empty, true, v, c), std::runtime_error);
  EXPECT_THROW(load_parameter_file(empty, false, v, c), std::runtime_error);
  std::vector<std::string> unset;
  load_parameter_file(part, true, v, c, &unset);
  EXPECT_DOUBLE_EQ(c.form_factor, 0.3);
  std::size_t n_coef = 0;
  for (const auto& p : parameter_table()) n_coef += p.kind == ParamKind::Coefficient;
  EXPECT_EQ(unset.size(), n_coef - 5);  // neither form_factor (set) nor foil_vortex_lift, foil_tandem_wake, foil_force_attached_only, hinge_stiffness_stern (newer switches, default 0 = the model before them)
  // foil_force_midchord's default is 1 since session 17 and hull_forward_speed_terms' since
  // session 18, while the files that omit them (written before) meant 0: such a file must be told
  // that it keeps the new defaults, and how to run it as fitted.
  EXPECT_EQ(std::count(unset.begin(), unset.end(), "coef.foil_force_midchord"), 1);
  EXPECT_EQ(std::count(unset.begin(), unset.end(), "coef.hull_forward_speed_terms"), 1);
  EXPECT_NE(partial_file_warning(part, true, unset).find("add foil_force_midchord = 0 under [coef]"), std::string::npos);
  EXPECT_NE(partial_file_warning(part, true, unset).find("add hull_forward_speed_terms = 0 under [coef]"), std::string::npos);
  EXPECT_EQ(std::count(unset.begin(), unset.end(), "coef.form_factor"), 0);
  EXPECT_NE(partial_file_warning(part, true, unset).find("does not set " + std::to_string(n_coef - 5) + " coefficients"),
            std::string::npos);
  std::filesystem::remove_all(dir);
}

namespace {
std::string slurp_text(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(f), std::istreambuf_iterator<char>());
}
}  // namespace

// Reference: the session-13 review: `simulate --out F` checked F's lock when it started and
// renamed over F at the end although a sweep had begun writing F meanwhile (its rows were lost
// in an unlinked inode). commit_temporary checks again just before the rename.
TEST(OutputFiles, TheFinalRenameChecksTheLockAgain) {
  const std::string path = (std::filesystem::temp_directory_path() / ("wavecat_late_lock_" + std::to_string(::getpid()) + ".csv")).string(), tmp = path + ".tmp";
  { std::ofstream(path) << "# wavecat sweep: started after the simulate\n"; }
  const OutputTarget target = resolve_output(path, "--out");  // free at the start
  const int fd = ::open(path.c_str(), O_RDWR);
  ASSERT_GE(fd, 0);
  const pid_t child = ::fork();
  if (child == 0) {
    ::flock(fd, LOCK_EX);
    ::sleep(30);
    ::_exit(0);
  }
  ::close(fd);
  ::usleep(200000);
  { std::ofstream(tmp) << "# wavecat simulate: the history\n"; }
  EXPECT_THROW(commit_temporary(tmp, target, "--out"), std::runtime_error);
  ::kill(child, SIGKILL);
  ::waitpid(child, nullptr, 0);
  EXPECT_EQ(slurp_text(path), "# wavecat sweep: started after the simulate\n");
  EXPECT_FALSE(std::filesystem::exists(tmp));
  std::filesystem::remove(path);
}


// Reference: the session-13 input audit: `[[hull]]` (one bracket too many) was reported as
// "'hull' must be inside a [section]", which reads as if the section were missing.
TEST(ParameterFiles, AnArrayOfTablesIsNamedAsSuch) {
  const std::string f = temp_file("aot.toml", "[[hull]]\nlength = 4\n");
  Vessel v;
  Coefficients c;
  const std::string e = error_of<std::runtime_error>([&] { load_parameter_file(f, false, v, c); });
  EXPECT_NE(e.find(":1:1: [[hull]] is an array of tables; write the section as [hull]"), std::string::npos) << e;
  std::filesystem::remove(f);
}

// An output name of 251-255 bytes is valid, but NAME.tmp is not (NAME_MAX 255): the write failed
// with "File name too long" after the work was done, e.g. a 40 s calibration (session-23 probe).
// The temporary is then a short name in the same directory, and nothing is left beside the file.
TEST(AtomicWrites, AnOutputNameAtTheFileSystemsLimitIsWritten) {
  namespace fs = std::filesystem;
  const fs::path dir = fs::temp_directory_path() / ("wavecat_long_name_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  for (std::size_t n : {250u, 252u, 255u}) {
    const std::string path = (dir / std::string(n, 'n')).string();
    ASSERT_NO_THROW(wavecat::write_file_atomically(path, "# wavecat test\n1,2\n", "--out")) << n;
    std::ifstream f(path);
    std::string first;
    std::getline(f, first);
    EXPECT_EQ(first, "# wavecat test") << n;
    const std::string tmp = wavecat::temporary_path(path);
    EXPECT_LE(fs::path(tmp).filename().string().size(), 255u) << tmp;
    EXPECT_EQ(fs::path(tmp).parent_path(), dir);  // same file system: the rename is atomic
  }
  std::size_t entries = 0;
  for (const auto& e : fs::directory_iterator(dir)) entries += e.is_regular_file();
  EXPECT_EQ(entries, 3u);  // the three outputs, no temporary
  EXPECT_EQ(wavecat::temporary_path((dir / "short.csv").string()), (dir / "short.csv.tmp").string());
  // A name that does not fit at all is refused before any work (it failed after the run, at the
  // write, once the temporary had a short name; review).
  EXPECT_THROW(wavecat::resolve_output((dir / std::string(256, 'n')).string(), "--out", true, wavecat::OutputKind::Table),
               std::runtime_error);
  fs::remove_all(dir);
}
