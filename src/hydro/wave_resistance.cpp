#include "hydro/wave_resistance.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <memory>
#include <mutex>
#include <tuple>

namespace wavecat {

double WaveResistanceTable::resistance(double u, double rho) const {
  const double a = std::abs(u);
  if (!std::isfinite(a)) return std::numeric_limits<double>::quiet_NaN();  // diverged state: no table index
  double c;
  if (a <= u0) {
    // Below the table: wave resistance falls off steeply (C_W ~ U^4 is a gentle upper bound).
    const double r = a / u0;
    c = cw.front() * r * r * r * r;
  } else {
    // Beyond the table (6 m/s) C_W is held at its last value; the clamp also keeps the integer
    // conversion defined for any finite speed.
    const double x = std::min((a - u0) / du, static_cast<double>(cw.size() - 1));
    const int i = std::min(static_cast<int>(x), static_cast<int>(cw.size()) - 2);
    const double f = std::min(1.0, x - i);
    c = cw[i] + f * (cw[i + 1] - cw[i]);
  }
  return 0.5 * rho * u * a * wetted_surface * c;
}

namespace {

template <class F>
double simpson(F f, double a, double b, int n) {  // n even
  const double h = (b - a) / n;
  double s = f(a) + f(b);
  for (int i = 1; i < n; ++i) s += f(a + i * h) * (i % 2 ? 4.0 : 2.0);
  return s * h / 3.0;
}

WaveResistanceTable build(double L, double B, double T, double p, double n, double S, double g) {
  WaveResistanceTable t;
  t.wetted_surface = S;
  const double umax = 6.0;
  const int nu = static_cast<int>(std::round((umax - t.u0) / t.du)) + 1;
  t.cw.resize(nu);
  constexpr double rho = 1.0;  // C_W is independent of density
  constexpr int kNx = 200;
  std::vector<double> wp(kNx + 1);
  for (int j = 0; j <= kNx; ++j) {
    const double u = static_cast<double>(j) / kNx;  // 2x/L
    wp[j] = -(2.0 * p / L) * std::pow(u, p - 1.0);
  }
  for (int iu = 0; iu < nu; ++iu) {
    const double U = t.u0 + iu * t.du, k0 = g / (U * U);
    // Integrand over t with lambda = cosh t (removes the 1/sqrt singularity at lambda = 1).
    auto integrand = [&](double tt) {
      const double lam = std::cosh(tt);
      // X = 2 int_0^{L/2} w'(x) sin(k x) dx with w'(x) = -(2p/L)(2x/L)^(p-1) (odd in x),
      // k = k0 lam: Filon's method (w' piecewise linear, the oscillation integrated exactly),
      // so the cost does not grow with k; sin/cos at the nodes by rotation recurrence.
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
      // Z = int_{-T}^0 s(z) exp(k0 lam^2 z) dz, s = 1 - (-z/T)^n
      const double a = k0 * lam * lam;
      double Z;
      if (n == 2.0) {  // Wigley sections: closed form
        const double e = std::exp(-a * T);
        const double I0 = (1.0 - e) / a;
        const double I2 = 2.0 / (a * a * a) - e * (T * T / a + 2.0 * T / (a * a) + 2.0 / (a * a * a));
        Z = I0 - I2 / (T * T);
      } else {
        Z = simpson([&](double z) { return (1.0 - std::pow(-z / T, n)) * std::exp(a * z); }, -T,
                    0.0, 60);
      }
      const double A = 0.5 * B * X * Z;
      return A * A * lam * lam;
    };
    const double tmax = std::acosh(30.0);
    const double I = simpson(integrand, 0.0, tmax, 160);
    const double R = 4.0 * rho * g * g / (M_PI * U * U) * I;
    t.cw[iu] = R / (0.5 * rho * U * U * S);
  }
  return t;
}

}  // namespace

std::shared_ptr<const WaveResistanceTable> michell_table(double L, double B, double T, double p,
                                                         double n, double S, double g) {
  using Key = std::tuple<double, double, double, double, double, double, double>;
  static std::mutex mu;
  static std::map<Key, std::shared_ptr<const WaveResistanceTable>> cache;
  const Key key{L, B, T, p, n, S, g};
  std::lock_guard<std::mutex> lock(mu);
  auto it = cache.find(key);
  if (it != cache.end()) return it->second;
  if (cache.size() >= 256) cache.clear();  // live models keep their own tables
  auto t = std::make_shared<const WaveResistanceTable>(build(L, B, T, p, n, S, g));
  cache.emplace(key, t);
  return t;
}

}  // namespace wavecat
