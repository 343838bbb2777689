// fast_sincos (src/core/fast_math.hpp) replaces std::sin/std::cos in the body rotations and the
// wave phases; it must agree with them to round-off over every argument the simulator produces.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>

#include "core/fast_math.hpp"

namespace {

double worst_error(double range, int samples, unsigned seed) {
  std::mt19937_64 gen(seed);
  std::uniform_real_distribution<double> u(-range, range);
  double worst = 0.0;
  for (int i = 0; i < samples; ++i) {
    const double x = u(gen);
    double s, c;
    wavecat::fast_sincos(x, s, c);
    worst = std::max({worst, std::abs(s - std::sin(x)), std::abs(c - std::cos(x))});
  }
  return worst;
}

}  // namespace

// Absolute error against libm: one or two ulp of 1 (1.1e-16 measured up to |x| = 100, 2.2e-16
// up to 1e5) from body angles (|x| < 1) to wave phases omega t of a long run; a wrong quadrant,
// a wrong P1/P2 constant or a wrong polynomial coefficient shows up as 1e-12 or worse.
TEST(FastMath, SinCosAgreeWithLibmToRoundOff) {
  EXPECT_LE(worst_error(1.0, 200000, 1), 2.3e-16);
  EXPECT_LE(worst_error(100.0, 200000, 2), 2.3e-16);
  EXPECT_LE(worst_error(1e5, 200000, 3), 2.3e-16);
}

// Near large multiples of pi/2 the small component is ~1e-12 and its RELATIVE error shows the
// reduction's last part: without P3 (2e-21 per unit of n) it would be ~1e-4 at n = 63660; with
// it, 0 measured against libm at these points.
TEST(FastMath, ReductionKeepsRelativeAccuracyNearLargeMultiplesOfHalfPi) {
  // Even k: sin is the small component; odd k: cos is.
  for (long k : {12346L, 40000L, 63660L, 12345L, 40001L, 63659L}) {
    const double x = k * M_PI / 2;
    double s, c;
    wavecat::fast_sincos(x, s, c);
    const double got = k % 2 == 0 ? s : c, want = k % 2 == 0 ? std::sin(x) : std::cos(x);
    ASSERT_GT(std::abs(want), 1e-14);
    EXPECT_LT(std::abs(got - want) / std::abs(want), 1e-6) << k;
  }
}

// Quadrant boundaries and exact values.
TEST(FastMath, SinCosAtQuadrantBoundaries) {
  for (int k = -8; k <= 8; ++k) {
    const double x = k * M_PI / 2;
    double s, c;
    wavecat::fast_sincos(x, s, c);
    EXPECT_NEAR(s, std::sin(x), 2.3e-16) << k;
    EXPECT_NEAR(c, std::cos(x), 2.3e-16) << k;
  }
  double s, c;
  wavecat::fast_sincos(0.0, s, c);
  EXPECT_EQ(s, 0.0);
  EXPECT_EQ(c, 1.0);
}

// Beyond the fast range and for NaN the libm values are returned (no silent garbage).
TEST(FastMath, LargeAndNonFiniteArgumentsFallBackToLibm) {
  double s, c;
  wavecat::fast_sincos(3.0e7, s, c);
  EXPECT_EQ(s, std::sin(3.0e7));
  EXPECT_EQ(c, std::cos(3.0e7));
  wavecat::fast_sincos(std::numeric_limits<double>::quiet_NaN(), s, c);
  EXPECT_TRUE(std::isnan(s) && std::isnan(c));
}

// fast_atan2 against libm: relative error within 4e-16 (measured 2.4e-16 over 5e6 pairs of
// magnitudes 1e-8..1e8, all four quadrants and |y| ~ |x|, where the octant swap happens), and
// libm's own results at the axes, zeros, infinities and NaN.
TEST(FastMath, Atan2AgreesWithLibmToRoundOffInEveryQuadrant) {
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> u(-1.0, 1.0), e(-8.0, 8.0);
  double worst = 0.0;
  for (int i = 0; i < 400000; ++i) {
    const double y = u(rng) * std::pow(10.0, e(rng));
    const double x = i % 5 == 0 ? y * (1.0 + 1e-9 * u(rng)) : u(rng) * std::pow(10.0, e(rng));
    const double want = std::atan2(y, x);
    worst = std::max(worst, std::abs(wavecat::fast_atan2(y, x) - want) / std::abs(want));
  }
  EXPECT_LE(worst, 4e-16);
  const double inf = std::numeric_limits<double>::infinity();
  for (double y : {0.0, -0.0, 1.0, -1.0, inf, -inf})
    for (double x : {0.0, -0.0, 1.0, -1.0, inf, -inf}) {
      const double got = wavecat::fast_atan2(y, x), want = std::atan2(y, x);
      EXPECT_NEAR(got, want, 4e-16 * std::abs(want)) << y << " " << x;
      EXPECT_EQ(std::signbit(got), std::signbit(want)) << y << " " << x;
    }
  EXPECT_TRUE(std::isnan(wavecat::fast_atan2(std::nan(""), 1.0)));
  EXPECT_TRUE(std::isnan(wavecat::fast_atan2(1.0, std::nan(""))));
}
