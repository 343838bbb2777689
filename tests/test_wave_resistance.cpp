// Michell thin-ship wave resistance (src/hydro/wave_resistance.*).
#include <gtest/gtest.h>

#include <cmath>
#include <iostream>

#include <vector>

#include "core/simd.hpp"
#include "hydro/wave_resistance.hpp"

namespace {
// The classical Wigley hull, L = 1 scaled to 4 m: B/L = 0.1, T/L = 0.0625, S/L^2 = 0.1487.
const wavecat::WaveResistanceTable& wigley() {
  const double L = 4.0;
  // Held here: the process-wide cache may evict its copy (it is bounded).
  static const auto table =
      wavecat::michell_table(L, 0.1 * L, 0.0625 * L, 2.0, 2.0, 0.1487 * L * L, 9.81);
  return *table;
}
double cw(double Fn) {
  const double L = 4.0, U = Fn * std::sqrt(9.81 * L);
  return wigley().resistance(U, 1000.0) / (0.5 * 1000.0 * U * U * 0.1487 * L * L);
}
}  // namespace

// Reference: Michell's integral for the Wigley hull has its last hump near Fn = 0.5 with
// C_W ~ 4.4e-3, a hollow near Fn = 0.35 and a smaller hump near Fn = 0.3 (e.g. Tuck 1989,
// J. Eng. Math. 23, Fig. 2; Kostyukov, Theory of Ship Waves and Wave Resistance, 1968).
TEST(MichellWaveResistance, WigleyHullHasTheClassicalHumpsAndHollow) {
  EXPECT_NEAR(cw(0.5), 4.4e-3, 0.5e-3);
  EXPECT_GT(cw(0.30), cw(0.35));  // hump before the hollow
  EXPECT_GT(cw(0.50), cw(0.40));
  EXPECT_LT(cw(0.15), 0.5e-3);    // negligible at the paper's Froude numbers
}

// A diverged state must not crash the table lookup (no out-of-range index from NaN or huge
// speeds; the simulator reports the divergence itself).
TEST(MichellWaveResistance, NonFiniteOrHugeSpeedsDoNotIndexOutOfTheTable) {
  EXPECT_TRUE(std::isnan(wigley().resistance(std::nan(""), 1000.0)));
  EXPECT_TRUE(std::isfinite(wigley().resistance(1e12, 1000.0)));
  EXPECT_LT(wigley().resistance(-3.0, 1000.0), 0.0);  // opposes a backward motion too
}

// The process-wide cache is bounded (256 tables, cleared when full); a table a model holds stays
// valid after its cache entry is gone (an optimiser varying the hull builds one per design).
TEST(WaveResistance, CachedTablesOutliveCacheEviction) {
  // A hull no other test uses (beam 0.41 m): wigley() above holds its own table for ever, so
  // its key would keep a second reference when the tests share one process.
  const auto held = wavecat::michell_table(4.0, 0.41, 0.25, 2.0, 2.0, 0.1487 * 16.0, 9.81);
  const double before = held->resistance(1.0, 1000.0);
  for (int i = 1; i <= 260; ++i)  // distinct keys: more than the cache holds
    (void)wavecat::michell_table(4.0 + 1e-3 * i, 0.41, 0.25, 2.0, 2.0, 0.1487 * 16.0, 9.81);
  EXPECT_EQ(held->resistance(1.0, 1000.0), before);
  EXPECT_EQ(held.use_count(), 1);  // the cache dropped its copy: it is bounded
  // A fresh lookup after eviction rebuilds an identical table.
  const auto again = wavecat::michell_table(4.0, 0.41, 0.25, 2.0, 2.0, 0.1487 * 16.0, 9.81);
  EXPECT_EQ(again->resistance(1.0, 1000.0), before);
}

namespace {
// The table's formulation before the Filon sums were batched (one wave angle at a time, the
// slope and k^2 formed inside the loop): the oracle for the batched and AVX2 builds. C_W at
// speed U for the n = 2 (Wigley-section) hull form.
double cw_unbatched(double U, double L, double B, double T, double p, double S, double g) {
  constexpr int kNx = 200;
  std::vector<double> wp(kNx + 1);
  for (int j = 0; j <= kNx; ++j) wp[j] = -(2.0 * p / L) * std::pow(static_cast<double>(j) / kNx, p - 1.0);
  const double k0 = g / (U * U);
  auto integrand = [&](double tt) {
    const double lam = std::cosh(tt);
    const double k = k0 * lam, h = 0.5 * L / kNx;
    const double ch = std::cos(k * h), sh = std::sin(k * h);
    double c0 = 1.0, s0 = 0.0, X = 0.0;
    for (int j = 0; j < kNx; ++j) {
      const double c1 = c0 * ch - s0 * sh, s1 = s0 * ch + c0 * sh;
      const double slope = (wp[j + 1] - wp[j]) / h;
      X += slope * (s1 - s0) / (k * k);
      c0 = c1;
      s0 = s1;
    }
    X += -(wp[kNx] * c0 - wp[0] * 1.0) / k;
    X *= 2.0;
    const double a = k0 * lam * lam;
    const double e = std::exp(-a * T);
    const double I0 = (1.0 - e) / a;
    const double I2 = 2.0 / (a * a * a) - e * (T * T / a + 2.0 * T / (a * a) + 2.0 / (a * a * a));
    const double Z = I0 - I2 / (T * T);
    const double A = 0.5 * B * X * Z;
    return A * A * lam * lam;
  };
  const double tmax = std::acosh(30.0);
  const int n = 160;
  const double hs = tmax / n;
  double s = integrand(0.0) + integrand(tmax);
  for (int i = 1; i < n; ++i) s += integrand(0.0 + i * hs) * (i % 2 ? 4.0 : 2.0);
  const double I = s * hs / 3.0;
  const double R = 4.0 * g * g / (M_PI * U * U) * I;
  return R / (0.5 * U * U * S);
}
}  // namespace

// The table build advances eight wave angles per Filon loop (on AVX2 CPUs as two 4-lane
// registers) to hide the rotation recurrence's latency; each angle's arithmetic is unchanged, so
// the table must equal the one-angle-at-a-time formulation bit for bit, on both paths.
TEST(MichellWaveResistance, BatchedTableEqualsTheOneAngleAtATimeSumsOnBothPaths) {
  const double L = 4.0, B = 0.43, T = 0.27, p = 2.0, S = 0.1487 * 16.0, g = 9.81;  // own key
  for (bool avx2 : {true, false}) {
    wavecat::simd::enable_avx2(avx2);
    // A fresh key per path (the cache would hand back the first table): the draft differs by
    // one part in 1e12, far below anything the comparison could blur.
    const double Tk = avx2 ? T : T * (1.0 + 1e-12);
    const auto table = wavecat::michell_table(L, B, Tk, p, 2.0, S, g);
    wavecat::simd::enable_avx2(true);
    ASSERT_EQ(static_cast<int>(table->cw.size()), wavecat::WaveResistanceTable::size());
    for (int iu : {0, 1, 7, 69, 70, 71, 150, 151, static_cast<int>(table->cw.size()) - 1}) {
      const double U = wavecat::WaveResistanceTable::speed(iu);
      EXPECT_EQ(table->cw[iu], cw_unbatched(U, L, B, Tk, p, S, g)) << "avx2 " << avx2 << " U " << U;
    }
  }
}

// Reference: the direct Michell integral (cw_unbatched above) between the grid speeds. The
// interference humps of the paper's 4 m demihull (B 0.5 m, T 0.3 m, waterline exponent 1.33)
// are ~0.05-0.3 m/s apart at 0.8-1.5 m/s; on the 0.1 m/s grid of sessions 1-16 linear
// interpolation missed them by up to 0.55-0.65 N per demihull (1.1-1.3 N for the pair) near 1.15
// and 1.35 m/s, 40-50 % of R_W there. The segmented grid must follow the integral to 0.05 N plus
// 1 % of R_W from 0.5 to 3 m/s (measured: 0.04 N at most below 2.2 m/s, where R_W is a few
// newtons; 0.07 N of ~60 N on the broad last hump, on the 0.05 m/s segment; a 0.1 m/s last
// segment starting at 2.2 m/s failed it there, 0.2 N of 13 N).
TEST(MichellWaveResistance, InterpolationFollowsTheHumpsBetweenGridSpeeds) {
  const double L = 4.0, B = 0.5, T = 0.3, p = 1.33, S = 1.9, g = 9.81, rho = 1025.0;
  const auto table = wavecat::michell_table(L, B, T, p, 2.0, S, g);
  double worst = 0.0, at = 0.0, worst_slow = 0.0;
  for (double U = 0.5; U <= 3.0; U += 0.00731) {  // off the grid, through every segment
    const double direct = 0.5 * rho * U * U * S * cw_unbatched(U, L, B, T, p, S, g);
    const double e = std::abs(table->resistance(U, rho) - direct);
    EXPECT_LT(e, 0.05 + 0.01 * direct) << "U " << U << " m/s, R_W " << direct << " N";
    if (e > worst) worst = e, at = U;
    if (U < 2.2) worst_slow = std::max(worst_slow, e);
  }
  std::cout << "[measured] Michell table vs direct integral: worst " << worst << " N at " << at
            << " m/s, below 2.2 m/s " << worst_slow << " N\n";
}
