// Michell thin-ship wave resistance (src/hydro/wave_resistance.*).
#include <gtest/gtest.h>

#include <cmath>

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
