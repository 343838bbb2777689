// The hull's surge wave force rho (1 + C_a11) A0 du/dt, Froude-Krylov plus diffraction
// (src/sim/dynamics.cpp), is a linear force: its mean over whole encounter periods must vanish,
// because the model's mean wave forces come from
// the added-resistance terms (README, "hull"). The modelling notes warn that sampling it at moving
// points gives a spurious mean; this checks that it does not, and that the old sampling at the
// heaving and pitching points did (ModelSwitches::froude_krylov_surge_at_rest_depth = false).
#include <gtest/gtest.h>

#include <cmath>
#include <iostream>

#include "sim/model.hpp"
#include "sim/simulator.hpp"
#include "vessel/vessel_io.hpp"

namespace {

using namespace wavecat;

// Mean Froude-Krylov x-force on the hull towed at U through 0.25 m / 8 m head waves, over 20
// whole encounter periods after 30 s (the carriage holds the speed, so the period is exact).
double mean_fk_surge_force(bool at_rest_depth, double U) {
  Vessel v;
  Coefficients c;
  load_parameter_file(default_vessel_path(), false, v, c);
  WaveSpec w;
  w.height = 0.25;
  w.wavelength = 8.0;
  BuildOptions b;
  b.switches.tow_speed = U;
  b.switches.froude_krylov_surge_at_rest_depth = at_rest_depth;
  const Model m = build_model(v, c, w, b);
  const double Te = 2.0 * M_PI / m.wave.encounter_omega(U);
  const double t0 = 30.0, t1 = t0 + 20.0 * Te;
  RunOptions ro;
  ro.dt = 0.01;  // fine enough that the window's end fractions do not matter
  ro.duration = t1 + 0.1;
  ro.stop_when_steady = false;
  double sum = 0.0, prev_t = -1.0, prev_f = 0.0;
  ro.observer = [&](const State& s, const Outputs& o) {
    if (prev_t >= t0 && s.t <= t1) sum += 0.5 * (o.hull_froude_krylov_x + prev_f) * (s.t - prev_t);
    prev_t = s.t;
    prev_f = o.hull_froude_krylov_x;
  };
  run(m, rest_state(m), ro);
  return sum / (t1 - t0);
}

}  // namespace

// Measured (built-in coefficients, 0.4 m/s; session 13, sampled 2T/3 below the waterline): +0.44 N
// at the rest depth, the correlation of the strips' pitch-driven x-motion with du/dt, against
// +5.4 N at the moving points; the force itself oscillates with ~200 N amplitude, and the hull
// resistance at that speed is ~19 N. Since session 14 both sample at the section centroid (3T/8
// down): +0.35 N against +5.5 N (the test prints them).
TEST(FroudeKrylovSurge, HasNoMeanWhenSampledAtTheStripsRestDepth) {
  const double f = mean_fk_surge_force(true, 0.4);
  std::cout << "[measured] mean Froude-Krylov surge force at the rest depth: " << f << " N\n";
  EXPECT_LT(std::abs(f), 1.0);
}

TEST(FroudeKrylovSurge, SampledAtTheMovingPointsItHadASpuriousForwardMean) {
  const double f = mean_fk_surge_force(false, 0.4);
  std::cout << "[measured] mean Froude-Krylov surge force at the moving centroids: " << f << " N\n";
  EXPECT_GT(f, 3.0);
}
