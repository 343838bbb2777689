// Foil-layout optimisation (design/optimise.hpp, design/constraints.hpp, `wavecat optimise`):
// the optimiser against a dense sweep of the same variable, constraints at the returned design,
// the written vessel reproducing the objective exactly through `wavecat forecast --vessel`,
// one-line errors for bad bounds, and searches that meet infeasible or diverging designs.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <random>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "design/constraints.hpp"
#include "support/cli_test_support.hpp"
#include "design/optimise.hpp"
#include "sim/forecast.hpp"
#include "vessel/parameters.hpp"
#include "vessel/vessel_io.hpp"

namespace {

using wavecat_test::CliRun;
using wavecat_test::lines_of;
using wavecat_test::run_wavecat;
using wavecat_test::slurp;
using wavecat_test::split;

using namespace wavecat;
namespace fs = std::filesystem;


fs::path scratch() { return wavecat_test::scratch("wavecat_optimise"); }




/// The bundled vessel and coefficients, as `wavecat` loads them, at H = 0.25 m, lambda = 8 m.
CaseSpec bundled_case(double duration) {
  CaseSpec cs;
  load_parameter_file(default_vessel_path(), false, cs.vessel, cs.coef);
  if (fs::exists(default_coefficients_path())) load_parameter_file(default_coefficients_path(), true, cs.vessel, cs.coef);
  cs.wave.height = 0.25;
  cs.wave.wavelength = 8.0;
  cs.run.duration = duration;
  return cs;
}

OptimiseSpec one_variable_spec(const std::string& name, double lo, double hi, double duration) {
  OptimiseSpec s;
  s.base = bundled_case(duration);
  s.variables = {DesignVariable{name, lo, hi}};
  return s;
}

bool consistent(const Vessel& v) {
  try {
    check_vessel_consistency(v);
    return true;
  } catch (const std::invalid_argument&) {
    return false;
  }
}

// ---- constraints ------------------------------------------------------------------------------

// The constraint functions are the geometry of check_vessel_consistency, not an approximation:
// on random vessels (many near or on a boundary) feasibility agrees with the check in every case.
TEST(OptimiseConstraints, AgreeWithCheckVesselConsistency) {
  std::mt19937_64 rng(12345);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  int feasible = 0, infeasible = 0, on_boundary = 0;
  for (int k = 0; k < 20000; ++k) {
    Vessel v;
    v.hull.length = 2.0 + 4.0 * u(rng);
    v.hull.depth = 0.3 + 0.6 * u(rng);
    v.hull.design_draft = 0.1 + 0.6 * u(rng);
    v.hull.lcg = -0.2 + (v.hull.length + 0.4) * u(rng);
    for (auto& f : v.foil) {
      f.x = -0.3 + (v.hull.length + 0.6) * u(rng);
      f.chord = 0.1 + 0.6 * u(rng);
      f.pivot = 0.5 * u(rng);
      f.stop_angle = (5.0 + 75.0 * u(rng)) * M_PI / 180.0;
      f.depth = 0.2 + 1.3 * u(rng);
    }
    // Every few cases, put one quantity exactly on its limit (strict and non-strict comparisons).
    switch (k % 5) {
      case 1: v.foil[0].x = v.hull.length; break;
      case 2: v.foil[1].x = 0.0; break;
      case 3: v.hull.lcg = v.hull.length; break;
      case 4: v.foil[1].depth = v.hull.design_draft + foil_swept_radius(v.foil[1]) * std::sin(v.foil[1].stop_angle); break;
      default: break;
    }
    const auto g = vessel_constraints(v);
    ASSERT_EQ(g.size(), vessel_constraint_count());
    const bool ours = constraints_feasible(g);
    ASSERT_EQ(ours, consistent(v)) << "case " << k;
    (ours ? feasible : infeasible)++;
    for (const auto& c : g) on_boundary += c.value == 0.0;
    EXPECT_EQ(total_violation(g) > 0.0 || std::any_of(g.begin(), g.end(), [](const ConstraintValue& c) { return c.value == 0.0 && c.strict; }), !ours);
  }
  EXPECT_GT(feasible, 1000);
  EXPECT_GT(infeasible, 1000);
  EXPECT_GT(on_boundary, 100);
  // The bundled vessel: every margin negative, the keel clearance of the default foils 0.216 m.
  const auto g = vessel_constraints(bundled_case(40).vessel);
  EXPECT_TRUE(constraints_feasible(g));
  EXPECT_NEAR(g[5].value, 0.30 + 0.48 * 0.85 * std::sin(35.0 * M_PI / 180.0) - 0.75, 1e-12);
  EXPECT_EQ(g[5].name, "foil1.keel_clearance");
}

// ---- the optimum of one variable ------------------------------------------------------------

// foil1.pivot at H = 0.25 m, lambda = 8 m, full duration (the hinge position sets how far the
// foil weathervanes into the flow; V_C is a smooth hump over it). A dense sweep of the same
// variable with forecast() over its whole range [0, 0.5] (step h = 0.01) locates the optimum to
// h. COBYLA (the default) then searches a bracket of +-5 sweep steps around the sweep's best
// point, from the baseline 0.15 clipped into it, and must land within h of the sweep's best
// point with an objective at least the sweep's best minus 0.5 % (the forecast's time-step
// budget): the optimiser sees the same deterministic function the sweep does, so it must find a
// point at least as fast as the best the sweep saw. (The hump has a cliff beside its peak, a
// change of stable state between neighbouring sweep points, so "minus the neighbour change"
// would allow a 30 % shortfall.) The bracket keeps the test about the optimiser's accuracy,
// not about where a model version puts its peak.
// Measured (shipped calibration, d2de896): sweep best 0.24 (V_C 0.86999 m/s, next point down
// 0.2745 m/s slower), COBYLA 0.24879 (0.87221 m/s) in 17 evaluations.
TEST(Optimise, FindsTheOneVariableOptimumOfADenseSweep) {
  const double h = 0.01;
  const ParamInfo* p = find_parameter("foil1.pivot");
  const CaseSpec base = bundled_case(RunOptions{}.duration);
  std::vector<double> xs, fs_;
  for (int i = 0; i <= 50; ++i) {
    CaseSpec cs = base;
    const double x = i == 50 ? p->max : i * h;
    set_parameter(*p, x, cs.vessel, cs.coef);
    xs.push_back(x);
    fs_.push_back(forecast(cs).summary.velocity_mean);
  }
  const std::size_t k = std::max_element(fs_.begin(), fs_.end()) - fs_.begin();
  const std::size_t a = k >= 5 ? k - 5 : 0, b = std::min<std::size_t>(k + 5, xs.size() - 1);
  double step_change = 0;
  if (k > 0) step_change = std::max(step_change, std::abs(fs_[k] - fs_[k - 1]));
  if (k + 1 < xs.size()) step_change = std::max(step_change, std::abs(fs_[k + 1] - fs_[k]));

  OptimiseSpec spec;
  spec.base = base;
  spec.variables = {DesignVariable{"foil1.pivot", xs[a], xs[b]}};
  spec.max_evals = 40;
  const OptimiseResult r = optimise(spec);
  ASSERT_TRUE(r.found);
  std::printf("[ measured ] sweep best foil1.pivot = %.4f (V_C %.5f m/s, neighbour change %.5f); bracket [%.2f, %.2f]: "
              "optimiser %.5f (V_C %.5f m/s) in %d evaluations (%s), baseline %.5f m/s\n",
              xs[k], fs_[k], step_change, xs[a], xs[b], r.best_x[0], r.best.objective, r.evaluations,
              r.stop_reason.c_str(), r.baseline.objective);
  EXPECT_NEAR(r.best_x[0], xs[k], h);
  EXPECT_GE(r.best.objective, fs_[k] * (1.0 - 0.005));
  EXPECT_LE(r.evaluations, spec.max_evals);
  // The history is in evaluation order with a non-decreasing best.
  ASSERT_EQ(static_cast<int>(r.history.size()), r.evaluations);
  for (std::size_t i = 0; i < r.history.size(); ++i) {
    EXPECT_EQ(r.history[i].index, static_cast<int>(i) + 1);
    if (i > 0) EXPECT_GE(r.history[i].best_objective, r.history[i - 1].best_objective);
  }
  EXPECT_EQ(r.history.back().best_objective, r.best.objective);
  // The first evaluation is the (clipped) start, the baseline itself when it lies in the bracket.
  EXPECT_EQ(r.history[0].x[0], r.start_x[0]);
  if (r.baseline_in_bounds) {
    EXPECT_TRUE(r.history[0].cached);
    EXPECT_EQ(r.history[0].score.objective, r.baseline.objective);
  }
}

// ---- constraints at the returned design ------------------------------------------------------

// Bounds chosen so that most of the box is infeasible whatever the physics prefers: both foil
// depths on [0.3, 0.56] m (the keel limit draft + r sin(stop) is 0.534 m) and foil2.x on
// [0.5, 1.6] m next to foil1.x = 0.5 m (the swept circles, radius 0.408 m each, overlap below
// |dx| = 0.816 m at equal depth). The start is clipped to the upper corner; the search runs into
// the infeasible part and must come back: the returned design satisfies every constraint and
// the vessel check, and infeasible evaluations are flagged, penalised and never simulated.
TEST(Optimise, ConstraintsHoldAtTheReturnedDesign) {
  OptimiseSpec spec;
  spec.base = bundled_case(RunOptions{}.duration);
  spec.variables = {{"foil1.depth", 0.3, 0.56}, {"foil2.depth", 0.3, 0.56}, {"foil2.x", 0.5, 1.6}};
  spec.max_evals = 40;
  const OptimiseResult r = optimise(spec);
  ASSERT_TRUE(r.found);
  const auto g = vessel_constraints(r.best_vessel);
  EXPECT_TRUE(constraints_feasible(g));
  EXPECT_TRUE(consistent(r.best_vessel));
  double worst = -1e9;
  for (const auto& c : g) worst = std::max(worst, c.value);
  std::printf("[ measured ] best foil1.depth = %.6f, foil2.depth = %.6f, foil2.x = %.6f m, V_C %.5f m/s "
              "(baseline %.5f, outside the box); largest g = %.3g m; %d evaluations, %d infeasible\n",
              r.best_x[0], r.best_x[1], r.best_x[2], r.best.objective, r.baseline.objective, worst, r.evaluations,
              r.infeasible_evaluations);
  EXPECT_LT(worst, 0.0);
  EXPECT_GE(r.infeasible_evaluations, 1);
  for (std::size_t i = 0; i < spec.variables.size(); ++i) {
    EXPECT_GE(r.best_x[i], spec.variables[i].lo);
    EXPECT_LE(r.best_x[i], spec.variables[i].hi);
  }
  for (const auto& e : r.history) {
    const bool ok_geometry = constraints_feasible(e.score.constraints);
    EXPECT_EQ(e.score.status == EvalStatus::Infeasible, !ok_geometry);
    if (!ok_geometry) {
      EXPECT_EQ(e.score.objective, kInfeasibleBase - e.score.violation);
      EXPECT_TRUE(e.score.results.empty());
      EXPECT_FALSE(e.score.note.empty());
    }
  }
}

// ---- the written vessel reproduces the objective ---------------------------------------------

TEST(OptimiseCli, WrittenVesselReproducesTheObjectiveExactly) {
  const fs::path d = scratch();
  const std::string common = "--wave-height 0.25 --wavelength 8 --duration 40";
  const CliRun r = run_wavecat("optimise --vary foil1.x=0.2:1.5 --vary foil2.x=2.5:3.8 " + common +
                                   " --max-evals 15 --out-vessel best.toml --history h.csv --json",
                               d);
  ASSERT_EQ(r.rc, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  for (const char* key : {"objective", "baseline_objective", "evaluations", "stop_reason", "best"})
    ASSERT_TRUE(j.contains(key)) << key;
  ASSERT_TRUE(j["best"].is_object());
  ASSERT_TRUE(j["best"].contains("foil1.x"));
  ASSERT_TRUE(j["best"].contains("foil2.x"));
  const double objective = j["objective"].get<double>();
  const int evaluations = j["evaluations"].get<int>();
  EXPECT_LE(evaluations, 15);
  EXPECT_FALSE(j["stop_reason"].get<std::string>().empty());

  // forecast --vessel reads the file unchanged and gives the same V_C, bit for bit.
  const CliRun f = run_wavecat("forecast --vessel best.toml " + common + " --json", d);
  ASSERT_EQ(f.rc, 0) << f.err;
  const auto fj = nlohmann::json::parse(f.out);
  EXPECT_EQ(fj["velocity_mean_mps"].get<double>(), objective);
  // ... and so does the reproduce command the optimiser prints (its settings spelled out).
  const CliRun again = run_wavecat(j["reproduce"].get<std::string>(), d);
  ASSERT_EQ(again.rc, 0) << again.err;
  EXPECT_EQ(nlohmann::json::parse(again.out)["velocity_mean_mps"].get<double>(), objective);
  // The baseline is the bundled vessel's own forecast.
  const CliRun b = run_wavecat("forecast " + common + " --json", d);
  ASSERT_EQ(b.rc, 0) << b.err;
  EXPECT_EQ(nlohmann::json::parse(b.out)["velocity_mean_mps"].get<double>(), j["baseline_objective"].get<double>());
  // The file holds the reported values and a header comment.
  Vessel v;
  Coefficients c;
  load_parameter_file((d / "best.toml").string(), false, v, c);
  EXPECT_EQ(v.foil[0].x, j["best"]["foil1.x"].get<double>());
  EXPECT_EQ(v.foil[1].x, j["best"]["foil2.x"].get<double>());
  EXPECT_EQ(slurp(d / "best.toml").rfind("# wavecat optimise:", 0), 0u);

  // History: the format tools/plot reads, one row per evaluation in order.
  const auto lines = lines_of(slurp(d / "h.csv"));
  ASSERT_EQ(static_cast<int>(lines.size()), evaluations + 2);
  EXPECT_EQ(lines[0].rfind("# wavecat optimise: ", 0), 0u);
  EXPECT_NE(lines[0].find("objective=velocity_mean_mps"), std::string::npos);
  EXPECT_EQ(lines[1], "evaluation,objective,best_objective,feasible,steady,foil1.x,foil2.x");
  double last_best = -1e300;
  for (int i = 0; i < evaluations; ++i) {
    const auto f2 = split(lines[i + 2], ',');
    ASSERT_EQ(f2.size(), 7u) << lines[i + 2];
    EXPECT_EQ(f2[0], std::to_string(i + 1));
    // steady: 1/0 for a simulated design, empty for one not simulated (infeasible)
    EXPECT_TRUE(f2[3] == "1" ? (f2[4] == "1" || f2[4] == "0") : f2[4].empty()) << lines[i + 2];
    if (!f2[2].empty()) {
      EXPECT_GE(std::stod(f2[2]), last_best);
      last_best = std::stod(f2[2]);
    }
  }
  EXPECT_EQ(last_best, objective);
  std::printf("[ measured ] baseline %.5f m/s -> %.5f m/s at foil1.x = %.4f, foil2.x = %.4f m in %d evaluations (%s)\n",
              j["baseline_objective"].get<double>(), objective, j["best"]["foil1.x"].get<double>(),
              j["best"]["foil2.x"].get<double>(), evaluations, j["stop_reason"].get<std::string>().c_str());
  fs::remove_all(d);
}

// Weighted speed over sea states: the sea states of a design run in parallel, yet the history is
// identical for 1 and 3 threads, and the objective is the weight-normalised mean of forecast().
TEST(Optimise, WeightedSpeedIsThreadIndependentAndTheWeightedMean) {
  OptimiseSpec spec = one_variable_spec("foil1.stiffness", 40, 300, 40);
  spec.objective = ObjectiveKind::WeightedSpeed;
  spec.sea_states = {{0.15, 6.0, Heading::Head, 1.0}, {0.25, 8.0, Heading::Head, 2.0}, {0.2, 12.0, Heading::Following, 0.5}};
  spec.max_evals = 8;
  spec.threads = 1;
  const OptimiseResult a = optimise(spec);
  spec.threads = 3;
  const OptimiseResult b = optimise(spec);
  ASSERT_TRUE(a.found);
  ASSERT_EQ(a.history.size(), b.history.size());
  for (std::size_t i = 0; i < a.history.size(); ++i) EXPECT_EQ(history_row(a.history[i]), history_row(b.history[i]));
  double acc = 0, wsum = 3.5;
  for (std::size_t k = 0; k < spec.sea_states.size(); ++k) {
    CaseSpec cs = spec.base;
    cs.vessel = a.best_vessel;
    cs.wave.height = spec.sea_states[k].wave_height;
    cs.wave.wavelength = spec.sea_states[k].wavelength;
    cs.wave.heading = spec.sea_states[k].heading;
    acc += spec.sea_states[k].weight / wsum * forecast(cs).summary.velocity_mean;
  }
  EXPECT_EQ(acc, a.best.objective);
}

// ---- bad bounds --------------------------------------------------------------------------------

TEST(OptimiseCli, BadBoundsAreOneLineErrorsNamingTheOption) {
  const fs::path d = scratch();
  struct Bad {
    std::string args, must_contain;
  };
  const std::string wave = " --wave-height 0.25 --wavelength 8";
  const std::vector<Bad> bad = {
      {"--vary foil1.x=1.5:0.2", "--vary foil1.x"},            // LO > HI
      {"--vary foil1.x=1:1", "LO must be < HI"},               // LO = HI
      {"--vary foil1.x=-1:2", "allowed range [0, 20]"},        // outside the parameter's range
      {"--vary foil1.depth=0.1:1", "--vary foil1.depth"},      // below the range [0.2, 5]
      {"--vary foil1.stiffness=100:6000", "--vary foil1.stiffness"},
      {"--vary foil9.x=0:1", "unknown parameter"},
      {"--vary foil1.x=0.2", "expected LO:HI"},
      {"--vary foil1.x=a:b", "--vary foil1.x"},
      {"--vary foil1.x", "expected NAME=LO:HI"},
      {"--vary foil1.x=0.2:1 --vary foil1.x=0.3:1", "given more than once"},
      {"--vary foil1.x=0.2:1 --algorithm newton", "--algorithm newton"},
      {"--vary foil1.x=0.2:1 --max-evals 0", "--max-evals"},
      {"--vary foil1.x=0.2:1 --xtol 0", "--xtol"},
      {"--vary foil1.x=0.2:1 --objective weighted-speed", "--sea-states"},
      {"--vary foil1.x=0.2:1 --objective fastest", "--objective"},
  };
  for (const auto& b : bad) {
    const CliRun r = run_wavecat("optimise " + b.args + wave, d);
    EXPECT_EQ(r.rc, 1) << b.args;
    const auto l = lines_of(r.err);
    ASSERT_EQ(l.size(), 1u) << b.args << "\n" << r.err;
    EXPECT_EQ(l[0].rfind("wavecat: error: ", 0), 0u) << l[0];
    EXPECT_NE(l[0].find(b.must_contain), std::string::npos) << l[0];
    EXPECT_TRUE(r.out.empty()) << b.args;
  }
  const CliRun nowave = run_wavecat("optimise --vary foil1.x=0.2:1", d);
  EXPECT_EQ(nowave.rc, 1);
  EXPECT_NE(nowave.err.find("--wave-height"), std::string::npos);
  // A seed beyond 2^64 - 1 was clamped to 2^64 - 1 without a word (session-11 input review);
  // like "-1" it is now a command-line error naming the range.
  const CliRun seed = run_wavecat("optimise --vary foil1.x=0.2:1 --seed 18446744073709551617" + wave, d);
  EXPECT_EQ(seed.rc, 2);
  EXPECT_NE(seed.err.find("--seed: must be an integer in [0, 18446744073709551615], got '18446744073709551617'"),
            std::string::npos) << seed.err;
  fs::remove_all(d);
}

// ---- infeasible and diverging designs ---------------------------------------------------------

// Start with foil #1 inside the hull (depth 0.35 m < 0.534 m keel limit): the baseline is
// infeasible (scored, noted, not simulated), the search moves out of it and returns a feasible
// design.
TEST(Optimise, InfeasibleStartDoesNotAbort) {
  OptimiseSpec spec = one_variable_spec("foil1.depth", 0.3, 0.6, 40);
  spec.base.vessel.foil[0].depth = 0.35;
  spec.max_evals = 25;
  const OptimiseResult r = optimise(spec);
  EXPECT_EQ(r.baseline.status, EvalStatus::Infeasible);
  EXPECT_NE(r.baseline.note.find("foil1.keel_clearance"), std::string::npos) << r.baseline.note;
  EXPECT_LT(r.baseline.objective, kInfeasibleBase);
  ASSERT_TRUE(r.found);
  EXPECT_GE(r.infeasible_evaluations, 1);
  EXPECT_EQ(r.history[0].score.status, EvalStatus::Infeasible);
  EXPECT_TRUE(consistent(r.best_vessel));
  const double limit = 0.30 + 0.48 * 0.85 * std::sin(35.0 * M_PI / 180.0);
  std::printf("[ measured ] infeasible start 0.35 m -> foil1.depth = %.6f m (limit %.6f), V_C %.5f m/s, %d evaluations (%d infeasible)\n",
              r.best_x[0], limit, r.best.objective, r.evaluations, r.infeasible_evaluations);
  EXPECT_GT(r.best_x[0], limit);
}

// Stops at 5 deg and a spring whose neutral angle (20 deg) lies beyond them: above ~1000 N m/rad
// the spring holds the foil on its stop for good, which the simulator reports as diverged ("resting
// on its stop"); softer springs let the flow move it and the boat sails. Searching foil1.stiffness
// on [5, 5000] from 100 N m/rad, COBYLA's first step lands among jammed designs: they are scored,
// noted on stderr and in the JSON, have an empty objective in the history, and the search goes on
// to designs that run to the end (with the stops at 5 deg none of them sails well: the best
// reaches a few cm/s at most); the CLI exits 0.
TEST(OptimiseCli, DivergingDesignsDoNotAbort) {
  const fs::path d = scratch();
  const CliRun r = run_wavecat("optimise --vary foil1.stiffness=5:5000 --set foil1.stop_angle=5 --set foil1.neutral_angle=20 "
                               "--wave-height 0.25 --wavelength 8 --duration 40 --max-evals 20 --json --history h.csv",
                               d);
  ASSERT_EQ(r.rc, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  ASSERT_GE(j["failed_evaluations"].get<int>(), 1) << "precondition: some design in the range must diverge";
  EXPECT_GT(j["evaluations"].get<int>(), j["failed_evaluations"].get<int>());
  EXPECT_TRUE(j["objective"].is_number());
  // One note per failed evaluation, and one more when the best design's 40 s forecast has not
  // settled (it has not here: a start-up transient, said so rather than passed off as steady).
  ASSERT_TRUE(j["best_steady"].is_boolean());
  EXPECT_EQ(j["notes"].size(), static_cast<std::size_t>(j["failed_evaluations"].get<int>()) +
                                   (j["best_steady"].get<bool>() ? 0u : 1u));
  EXPECT_NE(r.err.find("diverged"), std::string::npos);
  EXPECT_NE(r.err.find("wavecat optimise: note: evaluation"), std::string::npos);
  // Failed rows have an empty objective but are geometrically feasible.
  const auto lines = lines_of(slurp(d / "h.csv"));
  int failed_rows = 0;
  for (std::size_t i = 2; i < lines.size(); ++i) {
    const auto f = split(lines[i], ',');
    ASSERT_EQ(f.size(), 6u);
    if (f[1].empty()) {
      ++failed_rows;
      EXPECT_EQ(f[3], "1");
      EXPECT_EQ(f[4], "");  // not simulated to the end: no steady flag
    }
  }
  EXPECT_EQ(failed_rows, j["failed_evaluations"].get<int>());
  std::printf("[ measured ] %d evaluations, %d diverged, best %.5f m/s at foil1.stiffness = %.1f N m/rad (%s)\n",
              j["evaluations"].get<int>(), j["failed_evaluations"].get<int>(), j["objective"].get<double>(),
              j["best"]["foil1.stiffness"].get<double>(), j["stop_reason"].get<std::string>().c_str());
  fs::remove_all(d);
}

// A diverging simulation scores far below every sailing design, higher the longer it survived.
TEST(Optimise, DivergedDesignScoresBelowSailingOnes) {
  // A hinge spring that holds the foil on its stop for good (see DivergingDesignsDoNotAbort).
  OptimiseSpec spec = one_variable_spec("foil1.stiffness", 5, 5000, 40);
  spec.base.vessel.foil[0].stop_angle = 5.0 * M_PI / 180.0;
  spec.base.vessel.foil[0].neutral_angle = 20.0 * M_PI / 180.0;
  Vessel v = spec.base.vessel;
  v.foil[0].stiffness = 5000;
  const DesignScore s = evaluate_design(spec, v, spec.base.coef);
  ASSERT_EQ(s.status, EvalStatus::Failed) << "precondition: this design must diverge";
  EXPECT_NE(s.note.find("diverged"), std::string::npos) << s.note;
  EXPECT_GE(s.objective, kFailedObjective);
  EXPECT_LE(s.objective, kFailedObjective + kFailedSurvivalCredit);
  EXPECT_TRUE(std::isnan(s.speed));
}

// ---- algorithms --------------------------------------------------------------------------------

// Every algorithm name runs (with AUGLAG where it needs it), stays within --max-evals and keeps
// the constraints; the stochastic ones repeat exactly with the same seed.
TEST(Optimise, EveryAlgorithmRunsWithinItsBudget) {
  OptimiseSpec spec;
  spec.base = bundled_case(40);
  spec.variables = {{"foil1.x", 0.2, 1.5}, {"foil2.x", 2.5, 3.8}};
  spec.max_evals = 12;
  for (const auto& name : algorithm_names()) {
    spec.algorithm = parse_algorithm(name);
    const OptimiseResult r = optimise(spec);
    EXPECT_LE(r.evaluations, spec.max_evals) << name;
    EXPECT_GE(r.evaluations, 2) << name;
    ASSERT_TRUE(r.found) << name;
    EXPECT_TRUE(consistent(r.best_vessel)) << name;
    EXPECT_FALSE(r.stop_reason.empty()) << name;
    if (algorithm_is_stochastic(spec.algorithm)) {
      const OptimiseResult again = optimise(spec);
      ASSERT_EQ(again.history.size(), r.history.size()) << name;
      for (std::size_t i = 0; i < r.history.size(); ++i)
        EXPECT_EQ(history_row(again.history[i]), history_row(r.history[i])) << name;
    }
  }
  EXPECT_THROW(parse_algorithm("newton"), std::invalid_argument);
}

}  // namespace

// Reference: the session-9 user walkthrough. In short steep waves (0.14 m / 5 m) the fastest
// layouts COBYLA finds have forecasts that never settle within 240 s (measured: the best,
// 0.2425 m/s at foil1.x = 0.2 m, is averaged over its last periods; with the 360 s default of
// session 10 the best one settles, so the test kept --duration 240, measured 0.2462 m/s
// unsettled; after the session-15 refit the best design settles within 240 s too, so the test
// runs 180 s, measured 0.2234 m/s unsettled at foil1.x = 0.2 m; the session-16 fit settles
// there within 90 s, so the test asks for 40 s at 0.25 m / 8 m: best 0.773 m/s, unsettled). The optimum is still the
// forecast's number for that design, but the output must say it is not a steady speed: a note
// (stderr and JSON), best_steady = false, "(NOT steady)" in the text, and the history's steady
// column 0 at the best evaluation.
TEST(OptimiseCli, AnUnsettledOptimumIsSaidSo) {
  const fs::path d = scratch();
  // 40 s is too short for any design here to settle (the session-15 fit crept for 180 s at
  // 0.14 m / 5 m; the session-16 one settles there within 90 s).
  const std::string args = "optimise --vary foil1.x=0.2:1.5 --vary foil2.x=2.5:3.8 --wave-height 0.25 "
                           "--wavelength 8 --max-evals 10 --duration 40 --history h.csv";
  const CliRun r = run_wavecat(args + " --json", d);
  ASSERT_EQ(r.rc, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  ASSERT_EQ(j["best_steady"], false) << "precondition: the best design here does not settle";
  bool noted = false;
  for (const auto& n : j["notes"]) noted = noted || n.get<std::string>().find("did not reach a steady state") != std::string::npos;
  EXPECT_TRUE(noted) << j["notes"].dump();
  EXPECT_NE(r.err.find("note: the best design's forecast did not reach a steady state"), std::string::npos) << r.err;
  const auto lines = lines_of(slurp(d / "h.csv"));
  const int best = j["best_evaluation"].get<int>();
  ASSERT_GT(static_cast<int>(lines.size()), best + 1);
  EXPECT_EQ(split(lines[best + 1], ',')[4], "0") << lines[best + 1];
  const CliRun t = run_wavecat(args, d);
  ASSERT_EQ(t.rc, 0) << t.err;
  EXPECT_NE(t.out.find("(NOT steady)"), std::string::npos) << t.out;
}

// Reference: the session-13 input audit: the history's variable columns carried no unit. The
// comment line states them next to the objective's (objective=NAME stays last for tools/plot).
TEST(OptimiseCli, TheHistoryCommentGivesTheVariablesUnits) {
  const std::string h = (std::filesystem::temp_directory_path() / ("wavecat_hist_units_" + std::to_string(::getpid()) + ".csv")).string();
  std::filesystem::remove(h);
  const std::string cmd = std::string(WAVECAT_BINARY) + " optimise --vary foil1.x=0.4:0.6 --vary foil1.stiffness=80:120 "
                          "--wave-height 0.25 --wavelength 8 --max-evals 2 --duration 60 --history " + h + " > /dev/null 2>&1";
  ASSERT_EQ(std::system(cmd.c_str()), 0);
  std::ifstream f(h);
  std::string first;
  std::getline(f, first);
  EXPECT_NE(first.find("(maximised, m/s; foil1.x in m; foil1.stiffness in N m/rad) objective=velocity_mean_mps"),
            std::string::npos) << first;
  std::filesystem::remove(h);
}

// A sea state of weight 0 has no part in the weighted speed, so its failure must not fail the
// design: with a surf-riding state (0.45 m / 4 m following, WaveLocked) at weight 0 the baseline
// scored as failed and the returned "optimum" was below the baseline (session-23 probe). Now the
// objective is the speed of the weighted state alone, the baseline's included.
TEST(Optimise, AFailedSeaStateOfWeightZeroDoesNotFailTheDesign) {
  OptimiseSpec spec = one_variable_spec("foil1.stiffness", 40, 300, 40);
  spec.objective = ObjectiveKind::WeightedSpeed;
  spec.sea_states = {{0.25, 8.0, Heading::Head, 1.0}, {0.45, 4.0, Heading::Following, 0.0}};
  spec.max_evals = 3;
  const OptimiseResult r = optimise(spec);
  ASSERT_TRUE(r.found);
  CaseSpec cs = spec.base;
  cs.wave.height = 0.25;
  cs.wave.wavelength = 8.0;
  EXPECT_EQ(r.baseline.objective, forecast(cs).summary.velocity_mean);
  EXPECT_GE(r.best.objective, r.baseline.objective);
  // The failure is kept, for the report, and does not make the design "not steady" (review).
  ASSERT_EQ(r.best.ignored_failures.size(), 2u);
  EXPECT_EQ(r.best.ignored_failures[0], "");
  EXPECT_NE(r.best.ignored_failures[1].find("the waves stopped passing the boat"), std::string::npos);
  EXPECT_EQ(all_steady(r.best), r.best.results[0].summary.steady);  // the weighted state decides
}
