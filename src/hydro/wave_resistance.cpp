#include "hydro/wave_resistance.hpp"

#include <algorithm>
#include <cmath>
#include <iterator>
#include <limits>
#include <map>
#include <memory>
#include <mutex>
#include <tuple>

#include "core/lanes4.hpp"
#include "core/simd.hpp"

namespace wavecat {

double WaveResistanceTable::resistance(double u, double rho) const {
  const double a = std::abs(u);
  if (!std::isfinite(a)) return std::numeric_limits<double>::quiet_NaN();  // diverged state: no table index
  double c;
  const double u0 = kWaveResistanceGrid[0].u_start;
  if (a <= u0) {
    // Below the table: wave resistance falls off steeply (C_W ~ U^4 is a gentle upper bound).
    const double r = a / u0;
    c = cw.front() * r * r * r * r;
  } else {
    // The segment holding a (kWaveResistanceGrid), then linear interpolation within it. Beyond
    // the table (6 m/s) C_W is held at its last value; the clamp also keeps the integer
    // conversion defined for any finite speed.
    constexpr int last = static_cast<int>(std::size(kWaveResistanceGrid)) - 1;
    int off = 0, sg = 0;
    while (sg < last && a >= kWaveResistanceGrid[sg + 1].u_start) off += kWaveResistanceGrid[sg++].intervals;
    const SpeedGridSegment& seg = kWaveResistanceGrid[sg];
    const double x = std::min((a - seg.u_start) / seg.du, static_cast<double>(seg.intervals));
    const int i = std::min(static_cast<int>(x), seg.intervals - 1);
    const double f = std::min(1.0, x - i);
    c = cw[off + i] + f * (cw[off + i + 1] - cw[off + i]);
  }
  return 0.5 * rho * u * a * wetted_surface * c;
}

int WaveResistanceTable::size() {
  int n = 1;
  for (const SpeedGridSegment& g : kWaveResistanceGrid) n += g.intervals;
  return n;
}

double WaveResistanceTable::speed(int i) {
  // Node j of a segment is u_start + j du; its last node is the next segment's first (so the
  // same speed whichever segment a lookup lands in), and the table ends at the last one's end.
  for (const SpeedGridSegment& g : kWaveResistanceGrid) {
    if (i < g.intervals) return g.u_start + i * g.du;
    i -= g.intervals;
  }
  const SpeedGridSegment& last = kWaveResistanceGrid[std::size(kWaveResistanceGrid) - 1];
  return last.u_start + last.intervals * last.du;
}

namespace {

/// Simpson's rule on n (even) intervals of width h from the node values fi(0..n).
template <class Fi>
double simpson_nodes(Fi fi, int n, double h) {
  double s = fi(0) + fi(n);
  for (int i = 1; i < n; ++i) s += fi(i) * (i % 2 ? 4.0 : 2.0);
  return s * h / 3.0;
}

/// Simpson's rule for f over [a, b] on n (even) intervals; the last node is b itself.
template <class F>
double simpson(F f, double a, double b, int n) {
  const double h = (b - a) / n;
  return simpson_nodes([&](int i) { return f(i == n ? b : a + i * h); }, n, h);
}

/// Wave angles advanced together by the Filon sums (two AVX2 registers).
constexpr int kBatch = 8;

/// The Filon sum X += sum_j slope_j (sin k x_{j+1} - sin k x_j) / k^2 for kBatch wave numbers,
/// sin/cos at the nodes by rotation (c, s) -> (c ch - s sh, s ch + c sh). Each lane's chain is
/// the arithmetic of one wave number alone, so the batching does not change the table.
void filon(const double* slope, int nx, const double* ch, const double* sh, const double* kk,
           double* c0, double* s0, double* X) {
  for (int j = 0; j < nx; ++j) {
    for (int b = 0; b < kBatch; ++b) {
      const double c1 = c0[b] * ch[b] - s0[b] * sh[b], s1 = s0[b] * ch[b] + c0[b] * sh[b];
      X[b] += slope[j] * (s1 - s0[b]) / kk[b];
      c0[b] = c1;
      s0[b] = s1;
    }
  }
}

/// filon on two sets of four lanes (two independent rotation chains hide each other's latency):
/// the same operations in the same order on every lane, so the same table bit for bit.
__attribute__((target("avx2"))) void filon_avx2(const double* slope, int nx, const double* ch,
                                                const double* sh, const double* kk, double* c0,
                                                double* s0, double* X) {
  using namespace lanes4;
  static_assert(kBatch == 8, "two v4d per batch");
  const v4d ch_a = load(ch), sh_a = load(sh), kk_a = load(kk);
  const v4d ch_b = load(ch + 4), sh_b = load(sh + 4), kk_b = load(kk + 4);
  v4d c_a = load(c0), s_a = load(s0), x_a = load(X);
  v4d c_b = load(c0 + 4), s_b = load(s0 + 4), x_b = load(X + 4);
  for (int j = 0; j < nx; ++j) {
    const v4d c1a = c_a * ch_a - s_a * sh_a, s1a = s_a * ch_a + c_a * sh_a;
    const v4d c1b = c_b * ch_b - s_b * sh_b, s1b = s_b * ch_b + c_b * sh_b;
    x_a += slope[j] * (s1a - s_a) / kk_a;
    x_b += slope[j] * (s1b - s_b) / kk_b;
    c_a = c1a;
    s_a = s1a;
    c_b = c1b;
    s_b = s1b;
  }
  store(c0, c_a);
  store(s0, s_a);
  store(X, x_a);
  store(c0 + 4, c_b);
  store(s0 + 4, s_b);
  store(X + 4, x_b);
}

WaveResistanceTable build(double L, double B, double T, double p, double n, double S, double g) {
  WaveResistanceTable t;
  t.wetted_surface = S;
  const int nu = WaveResistanceTable::size();
  t.cw.resize(nu);
  constexpr double rho = 1.0;  // C_W is independent of density
  constexpr int kNx = 200;
  std::vector<double> wp(kNx + 1);
  for (int j = 0; j <= kNx; ++j) {
    const double u = static_cast<double>(j) / kNx;  // 2x/L
    wp[j] = -(2.0 * p / L) * std::pow(u, p - 1.0);
  }
  // Filon slopes of w' (piecewise linear), the same for every speed and wave angle.
  const double h = 0.5 * L / kNx;
  std::vector<double> slope(kNx);
  for (int j = 0; j < kNx; ++j) slope[j] = (wp[j + 1] - wp[j]) / h;
  // Simpson over t in [0, acosh 30] with lambda = cosh t (removes the 1/sqrt singularity at
  // lambda = 1), 160 intervals.
  constexpr int kNt = 160;
  const double tmax = std::acosh(30.0), ht = tmax / kNt;
  std::vector<double> lam(kNt + 1);  // lambda at the nodes, the same for every speed
  for (int i = 0; i <= kNt; ++i) lam[i] = std::cosh(i == kNt ? tmax : 0.0 + i * ht);
  std::vector<double> f(kNt + 1);
  for (int iu = 0; iu < nu; ++iu) {
    const double U = WaveResistanceTable::speed(iu), k0 = g / (U * U);
    // X = 2 int_0^{L/2} w'(x) sin(k x) dx with w'(x) = -(2p/L)(2x/L)^(p-1) (odd in x),
    // k = k0 lam: Filon's method (w' piecewise linear, the oscillation integrated exactly),
    // so the cost does not grow with k; sin/cos at the nodes by rotation recurrence. The
    // recurrence is a latency chain, so kBatch wave angles advance together (independent
    // chains, each with the operations of one: the table does not depend on the batching).
    for (int i0 = 0; i0 <= kNt; i0 += kBatch) {
      const int nb = std::min(kBatch, kNt + 1 - i0);
      double k[kBatch], kk[kBatch], ch[kBatch], sh[kBatch], c0[kBatch], s0[kBatch], X[kBatch];
      for (int b = 0; b < kBatch; ++b) {
        // Past the last node the lanes repeat it (computed, not used).
        const int i = i0 + std::min(b, nb - 1);
        k[b] = k0 * lam[i];
        kk[b] = k[b] * k[b];
        ch[b] = std::cos(k[b] * h);
        sh[b] = std::sin(k[b] * h);
        c0[b] = 1.0;
        s0[b] = 0.0;
        X[b] = 0.0;
      }
      if (simd::avx2()) filon_avx2(slope.data(), kNx, ch, sh, kk, c0, s0, X);
      else filon(slope.data(), kNx, ch, sh, kk, c0, s0, X);
      for (int b = 0; b < nb; ++b) {
        double Xb = X[b] + -(wp[kNx] * c0[b] - wp[0] * 1.0) / k[b];
        Xb *= 2.0;
        // Z = int_{-T}^0 s(z) exp(k0 lam^2 z) dz, s = 1 - (-z/T)^n
        const double lb = lam[i0 + b];
        const double a = k0 * lb * lb;
        double Z;
        if (n == 2.0) {  // Wigley sections: closed form
          const double e = std::exp(-a * T);
          const double I0 = (1.0 - e) / a;
          const double I2 =
              2.0 / (a * a * a) - e * (T * T / a + 2.0 * T / (a * a) + 2.0 / (a * a * a));
          Z = I0 - I2 / (T * T);
        } else {
          Z = simpson([&](double z) { return (1.0 - std::pow(-z / T, n)) * std::exp(a * z); },
                      -T, 0.0, 60);
        }
        const double A = 0.5 * B * Xb * Z;
        f[i0 + b] = A * A * lb * lb;
      }
    }
    const double I = simpson_nodes([&](int i) { return f[i]; }, kNt, ht);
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
