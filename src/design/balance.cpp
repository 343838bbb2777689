#include "design/balance.hpp"

#include <cmath>
#include <cstdio>
#include <stdexcept>

#include "calibration/calibration.hpp"  // parallel_for

namespace wavecat {

namespace {
std::string gs(double x) {
  char b[32];
  std::snprintf(b, sizeof b, "%g", x);
  return b;
}
}  // namespace

std::vector<Equilibrium> equilibria_of(const std::vector<double>& v, const std::vector<double>& f) {
  std::vector<Equilibrium> out;
  const std::size_t n = std::min(v.size(), f.size());
  for (std::size_t i = 0; i + 1 < n; ++i) {
    const double f0 = f[i], f1 = f[i + 1];
    if (!std::isfinite(f0) || !std::isfinite(f1) || !(v[i + 1] > v[i])) continue;
    const double slope = (f1 - f0) / (v[i + 1] - v[i]);
    if (f0 == 0.0) {
      // Counted once, from the interval that starts at it (or the last one when it ends the list).
      out.push_back({v[i], slope < 0.0, slope});
    } else if ((f0 > 0.0 && f1 < 0.0) || (f0 < 0.0 && f1 > 0.0)) {
      out.push_back({v[i] + f0 / (f0 - f1) * (v[i + 1] - v[i]), f1 < f0, slope});
    }
    if (i + 2 == n && f1 == 0.0) out.push_back({v[i + 1], slope < 0.0, slope});
  }
  return out;
}

std::vector<BalancePoint> towed_balance(const CaseSpec& base, const std::vector<double>& speeds,
                                        int threads) {
  if (speeds.empty()) throw std::invalid_argument("--speeds: at least one speed is needed");
  if (speeds.size() > kMaxBalanceSpeeds)
    throw std::invalid_argument("--speeds: " + std::to_string(speeds.size()) + " speeds, at most " +
                                std::to_string(kMaxBalanceSpeeds));
  for (std::size_t i = 0; i < speeds.size(); ++i) {
    if (!std::isfinite(speeds[i]) || speeds[i] < -5.0 || speeds[i] > 10.0)
      throw std::invalid_argument("--speeds: " + gs(speeds[i]) + " m/s: each must be in [-5, 10] m/s");
    if (i > 0 && !(speeds[i] > speeds[i - 1]))
      throw std::invalid_argument("--speeds: must increase (" + gs(speeds[i - 1]) + " then " + gs(speeds[i]) +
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
      p.ok = std::isfinite(p.net_force());
      if (!p.ok) p.message = "non-finite thrust or resistance";
    } catch (const std::exception& e) {
      p.message = e.what();
    }
  });
  return pts;
}

}  // namespace wavecat
