#include "design/balance.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <stdexcept>

#include "calibration/calibration.hpp"  // parallel_for
#include "io/format.hpp"

namespace wavecat {


std::vector<Equilibrium> equilibria_of(const std::vector<double>& v, const std::vector<double>& f) {
  const std::size_t n = std::min(v.size(), f.size());
  double fmax = 0.0;
  for (std::size_t i = 0; i < n; ++i)
    if (std::isfinite(f[i])) fmax = std::max(fmax, std::abs(f[i]));
  // Round-off zero: the still-water net force at rest is ~1e-17 N against ~10 N elsewhere.
  const double tol = 1e-9 * fmax;
  auto sign = [&](double x) { return std::abs(x) <= tol ? 0 : (x > 0.0 ? 1 : -1); };
  std::vector<Equilibrium> out;
  std::size_t i = 0;
  while (i < n) {
    if (!std::isfinite(f[i])) { ++i; continue; }
    // A segment of finite values [i, e), processed on its own: no crossing across a gap.
    std::size_t e = i;
    while (e < n && std::isfinite(f[e])) ++e;
    for (std::size_t k = i; k < e;) {
      if (sign(f[k]) != 0) {
        // Nonzero: a crossing to the next nonzero neighbour without zeros between.
        if (k + 1 < e && sign(f[k + 1]) != 0 && sign(f[k + 1]) != sign(f[k]) && v[k + 1] > v[k]) {
          const double slope = (f[k + 1] - f[k]) / (v[k + 1] - v[k]);
          out.push_back({v[k] + f[k] / (f[k] - f[k + 1]) * (v[k + 1] - v[k]), f[k + 1] < f[k], slope,
                         false});
        }
        ++k;
        continue;
      }
      // A run of zeros [k, z): one equilibrium at its middle, classified by the signs beside it.
      std::size_t z = k;
      while (z < e && sign(f[z]) == 0) ++z;
      const bool left = k > i, right = z < e;
      const int sl = left ? sign(f[k - 1]) : 0, sr = right ? sign(f[z]) : 0;
      if ((left || right) && !(left && right && sl == sr)) {  // a touch (+ 0 +) is no crossing
        const bool stable = left ? sl > 0 : sr < 0;
        const std::size_t a = left ? k - 1 : k, b = right ? z : z - 1;
        const double slope = v[b] > v[a] ? (f[b] - f[a]) / (v[b] - v[a]) : 0.0;
        out.push_back({0.5 * (v[k] + v[z - 1]), stable, slope, false});
      }
      k = z;
    }
    i = e;
  }
  return out;
}

Summary release_from_tow(const CaseSpec& base, double speed, double tow_time) {
  BuildOptions towed = base.build;
  towed.switches.tow_speed = speed;
  const Model mt = build_model(base.vessel, base.coef, base.wave, towed);
  RunOptions ro = base.run;
  ro.observer = nullptr;
  ro.stop_when_steady = false;
  ro.duration = tow_time;
  State held;
  TandemWake wake;  // the bow foils' wake (when that variant is on) goes on behind the released boat
  (void)run(mt, rest_state(mt), ro, &held, &wake);
  BuildOptions free = base.build;
  free.switches.tow_speed = std::numeric_limits<double>::quiet_NaN();
  const Model mf = build_model(base.vessel, base.coef, base.wave, free);
  RunOptions rf = base.run;
  rf.observer = nullptr;
  return run(mf, held, rf, nullptr, &wake);
}

std::vector<BalancePoint> towed_balance(const CaseSpec& base, const std::vector<double>& speeds,
                                        int threads) {
  if (speeds.empty()) throw std::invalid_argument("--speeds: at least one speed is needed");
  if (speeds.size() > kMaxBalanceSpeeds)
    throw std::invalid_argument("--speeds: " + std::to_string(speeds.size()) + " speeds, at most " +
                                std::to_string(kMaxBalanceSpeeds));
  for (std::size_t i = 0; i < speeds.size(); ++i) {
    if (!std::isfinite(speeds[i]) || speeds[i] < -5.0 || speeds[i] > 10.0)
      throw std::invalid_argument("--speeds: " + format_shortest(speeds[i]) + " m/s: each must be in [-5, 10] m/s");
    if (i > 0 && !(speeds[i] > speeds[i - 1]))
      throw std::invalid_argument("--speeds: must increase (" + format_g(speeds[i - 1], 6) + " then " + format_g(speeds[i], 6) +
                                  " m/s)");
  }
  std::vector<BalancePoint> pts(speeds.size());
  parallel_for(static_cast<int>(speeds.size()), threads, [&](int i) {
    CaseSpec cs = base;
    cs.build.switches.tow_speed = speeds[i];
    cs.run.observer = nullptr;
    BalancePoint& p = pts[i];
    p.tow_speed = speeds[i];
    try {
      p.result = forecast(cs);
      p.ok = std::isfinite(p.result.summary.thrust_total_mean - p.result.summary.hull_resistance_mean);
      if (!p.ok) p.message = "non-finite thrust or resistance";
    } catch (const std::exception& e) {
      p.message = e.what();
    }
  });
  return pts;
}

}  // namespace wavecat
