// Regular waves: linear Airy theory and Fenton's fifth-order Stokes theory.
//
// References
//   J.D. Fenton (1985) "A fifth-order Stokes theory for steady waves", J. Waterway Port Coastal
//     Ocean Eng. 111(2):216-234, Table 1 as corrected in
//   J.D. Fenton (1990) "Nonlinear wave theories", The Sea vol. 9, Ocean Engineering Science.
// The coefficient expressions below (in S = sech(2kh)) were cross-checked numerically, to 9
// significant digits for kh = 0.5 ... 3, against an independent re-derivation written in
// cosh(n kh) form (C.-C. Tsai's FentonStokesClass), and the resulting solution reproduces the
// tabulated 5th-order output of that program for H/h = 0.3, lambda/h = 8 (see tests).
//
// Fenton's form of the expansion.  With theta the phase and eps = k H / 2,
//   k eta = eps cos(theta) + eps^2 B22 cos(2 theta) + eps^3 B31 (cos(theta) - cos(3 theta))
//         + eps^4 (B42 cos(2 theta) + B44 cos(4 theta))
//         + eps^5 (-(B53 + B55) cos(theta) + B53 cos(3 theta) + B55 cos(5 theta)),
// so crest minus trough is exactly 2 eps / k = H: in this form the "height relation"
// kH/2 = eps + eps^3 B33 + eps^5 (B35 + B55) of the Skjelbreia-Hendrickson form collapses to
// eps = kH/2 and needs no iteration.  The velocity potential (earth frame, zero mean Eulerian
// current, i.e. Stokes' first definition of the wave speed) is
//   phi = C0 sqrt(g/k^3) sum_i eps^i sum_j A_ij cosh(j k (z+h)) sin(j theta),
//   c sqrt(k/g) = C0 + eps^2 C2 + eps^4 C4,
// and the Bernoulli constant in the frame moving with the wave (height measured from the bed)
//   k R / g = k h + C0^2/2 + eps^2 E2 + eps^4 E4.
// The pressure follows from Bernoulli in that (steady) frame:
//   p/rho = R - g (z + h) - ((u - c)^2 + w^2)/2   =>   p_dyn = p + rho g z.
//
// Phase and heading.  With dir = +1 (following) or -1 (head seas),
//   theta = k dir (x - x_crest0) - omega t,
// so theta = 0 (a crest) sits at x = x_crest0 + dir c t: the crest starts at x_crest0 and moves
// in direction dir with speed c.  The series give the velocity U along the propagation direction
// and the vertical velocity W; in the earth frame u = dir U, w = W, so under a crest u points
// along dir.
//
// Numerics.  Depth factors are written as cosh(jk(z+h))/cosh(jkh) = (E^j + F^j)/(1 + q^j) with
// E = exp(kz), F = exp(-k(z+2h)), q = exp(-2kh), so nothing overflows for any kh; the potential
// coefficients are stored pre-multiplied by cosh(jkh) and evaluated in terms of q (finite deep
// water limits, e.g. A53 cosh(3kh) -> 1/12).  Harmonics cos(j theta), sin(j theta) come from the
// angle-addition recurrence.  flow() costs one sin/cos pair, one exp and one division.
#include "waves/regular_wave.hpp"
#include "io/format.hpp"

#include "core/lanes4.hpp"
#include "core/simd.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>

namespace wavecat {
namespace {

constexpr double kPi = 3.14159265358979323846;

// Limits documented in the header / task.
constexpr double kMinWavelength = 0.5, kMaxWavelength = 1000.0;  // m
constexpr double kMinDepth = 0.5, kMaxDepth = 10000.0;            // m
constexpr double kBreakingSteepness = 0.142;                      // H/lambda <= 0.142 tanh(kh)
// Fenton's Stokes-Ursell number (kH/2)/(kh)^3 above which Stokes theory is unreliable (it is
// 1/(8 pi^2) times the usual Ursell number H lambda^2 / h^3, i.e. U < ~40).
constexpr double kMaxStokesUrsell = 0.5;

std::string num(double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.6g", v);
  return buf;
}

/// An upper bound as num() prints it, rounded down where num() rounds up, for a limit that is
/// exact (the Stokes series' validity): the printed limit must itself be accepted (session-23
/// probe: "must be in [0, 0.0757986]" refused 0.0757986).
std::string num_at_most(double v) {
  const std::string s = num(v);
  if (!(v > 0.0) || !std::isfinite(v) || !(std::strtod(s.c_str(), nullptr) > v)) return s;
  const double unit = std::pow(10.0, std::floor(std::log10(v)) - 5.0);  // the 6th digit
  double d = std::floor(v / unit) * unit;
  for (int i = 0; i < 3 && std::strtod(num(d).c_str(), nullptr) > v; ++i) d -= unit;
  return num(d);
}

[[noreturn]] void fail(const std::string& msg) { throw std::invalid_argument(msg); }

double ipow(double x, int n) {
  double r = 1.0;
  for (int i = 0; i < n; ++i) r *= x;
  return r;
}

// Fenton's dimensionless coefficients at one value of kh.
struct Fenton5 {
  double a[6][6] = {};   // A_ij * cosh(j k h)   (finite for every kh)
  double A[6][6] = {};   // A_ij                  (Fenton's raw values; 0 where they underflow)
  double B[6][6] = {};   // k eta = sum B[i][j] eps^i cos(j theta)   (B[3][3] = -B31, ...)
  double C0 = 0, C2 = 0, C4 = 0, E2 = 0, E4 = 0;

  explicit Fenton5(double kh) {
    const double q = std::exp(-2.0 * kh);
    const double om = -std::expm1(-2.0 * kh);      // 1 - q, accurate for small kh
    const double S = 2.0 * q / (1.0 + q * q);      // sech(2kh)
    const double r = 2.0 / (1.0 + q * q);          // S = r q
    const double oms = om * om / (1.0 + q * q);    // 1 - S without cancellation
    const double th = om / (1.0 + q);              // tanh(kh)
    const double cth = (1.0 + q) / om;             // coth(kh)
    const double S2 = S * S, S3 = S2 * S, S4 = S3 * S, S5 = S4 * S, S6 = S5 * S, S7 = S6 * S,
                 S8 = S7 * S;
    const double m2 = oms * oms, m3 = m2 * oms, m4 = m3 * oms, m5 = m4 * oms, m6 = m5 * oms;
    const double t3 = 3.0 + 2.0 * S, t4 = 4.0 + S;

    // G(m, j) = S^m cosh(jkh) / sinh(kh) for odd j, S^m cosh(jkh) for even j, written so that
    // only non-negative powers of q appear (m is the lowest power of S in each numerator).
    auto G = [&](int m, int j) {
      const bool odd = (j % 2) == 1;
      const int p = odd ? (j - 1) / 2 : j / 2;
      return ipow(r, m) * ipow(q, m - p) * (1.0 + ipow(q, j)) / (odd ? om : 2.0);
    };

    a[1][1] = G(0, 1);
    a[2][2] = 3.0 / (2.0 * m2) * G(2, 2);
    a[3][1] = (-4.0 - 20.0 * S + 10.0 * S2 - 13.0 * S3) / (8.0 * m3) * G(0, 1);
    a[3][3] = (-2.0 + 11.0 * S) / (8.0 * m3) * G(2, 3);
    a[4][2] = (12.0 - 14.0 * S - 264.0 * S2 - 45.0 * S3 - 13.0 * S4) / (24.0 * m5) * G(1, 2);
    a[4][4] = (10.0 - 174.0 * S + 291.0 * S2 + 278.0 * S3) / (48.0 * t3 * m5) * G(3, 4);
    a[5][1] = (-1184.0 + 32.0 * S + 13232.0 * S2 + 21712.0 * S3 + 20940.0 * S4 + 12554.0 * S5 -
               500.0 * S6 - 3341.0 * S7 - 670.0 * S8) /
              (64.0 * t3 * t4 * m6) * G(0, 1);
    a[5][3] = (4.0 + 105.0 * S + 198.0 * S2 - 1376.0 * S3 - 1302.0 * S4 - 117.0 * S5 +
               58.0 * S6) /
              (32.0 * t3 * m6) * G(1, 3);
    a[5][5] = (-6.0 + 272.0 * S - 1552.0 * S2 + 852.0 * S3 + 2029.0 * S4 + 430.0 * S5) /
              (64.0 * t3 * t4 * m6) * G(3, 5);
    for (int i = 1; i <= 5; ++i)
      for (int j = 1; j <= i; ++j) {
        // 1/cosh(jkh) = 2 exp(-jkh) / (1 + q^j)
        A[i][j] = a[i][j] * 2.0 * std::exp(-j * kh) / (1.0 + ipow(q, j));
      }

    const double B22 = cth * (1.0 + 2.0 * S) / (2.0 * oms);
    const double B31 = -3.0 * (1.0 + 3.0 * S + 3.0 * S2 + 2.0 * S3) / (8.0 * m3);
    const double B42 = cth * (6.0 - 26.0 * S - 182.0 * S2 - 204.0 * S3 - 25.0 * S4 + 26.0 * S5) /
                       (6.0 * t3 * m4);
    const double B44 = cth * (24.0 + 92.0 * S + 122.0 * S2 + 66.0 * S3 + 67.0 * S4 + 34.0 * S5) /
                       (24.0 * t3 * m4);
    const double B53 = 9.0 *
                       (132.0 + 17.0 * S - 2216.0 * S2 - 5897.0 * S3 - 6292.0 * S4 -
                        2687.0 * S5 + 194.0 * S6 + 467.0 * S7 + 82.0 * S8) /
                       (128.0 * t3 * t4 * m6);
    const double B55 = 5.0 *
                       (300.0 + 1579.0 * S + 3176.0 * S2 + 2949.0 * S3 + 1188.0 * S4 +
                        675.0 * S5 + 1326.0 * S6 + 827.0 * S7 + 130.0 * S8) /
                       (384.0 * t3 * t4 * m6);
    B[1][1] = 1.0;
    B[2][2] = B22;
    B[3][1] = B31;
    B[3][3] = -B31;
    B[4][2] = B42;
    B[4][4] = B44;
    B[5][1] = -(B53 + B55);
    B[5][3] = B53;
    B[5][5] = B55;

    C0 = std::sqrt(th);
    C2 = C0 * (2.0 + 7.0 * S2) / (4.0 * m2);
    C4 = C0 * (4.0 + 32.0 * S - 116.0 * S2 - 400.0 * S3 - 71.0 * S4 + 146.0 * S5) / (32.0 * m5);
    E2 = th * (2.0 + 2.0 * S + 5.0 * S2) / (4.0 * m2);
    E4 = th * (8.0 + 12.0 * S - 152.0 * S2 - 308.0 * S3 - 42.0 * S4 + 77.0 * S5) / (32.0 * m5);
  }

  // Dimensionless harmonic amplitudes of k*eta for a given eps.
  void elevation_harmonics(double eps, double out[6]) const {
    for (int j = 1; j <= 5; ++j) {
      out[j] = 0.0;
      for (int i = j; i <= 5; ++i) out[j] += B[i][j] * ipow(eps, i);
    }
  }

  // The 5th-order series is usable: Stokes-Ursell number within Fenton's limit, every harmonic
  // finite and a single crest per wavelength (eta strictly decreasing from crest to trough;
  // beyond the limit spurious bumps appear in the trough).
  bool usable(double eps, double kh) const {
    if (eps < 1e-12) return true;  // linear to round-off
    if (!(eps / (kh * kh * kh) <= kMaxStokesUrsell)) return false;
    double e[6];
    elevation_harmonics(eps, e);
    for (int j = 1; j <= 5; ++j)
      if (!std::isfinite(e[j])) return false;
    constexpr int n = 256;
    for (int m = 1; m < n; ++m) {
      const double t = kPi * m / n;
      double d = 0.0;  // d(k eta)/d theta
      for (int j = 1; j <= 5; ++j) d -= j * e[j] * std::sin(j * t);
      if (!(d < 0.0)) return false;
    }
    return true;
  }
};

}  // namespace

RegularWave::RegularWave(const WaveSpec& spec) : spec_(spec) {
  const WaveSpec& s = spec_;
  if (s.theory != WaveTheory::Airy && s.theory != WaveTheory::Stokes5)
    fail("wave.theory = " + std::to_string(static_cast<int>(s.theory)) +
         ": must be Airy or Stokes5");
  if (s.heading != Heading::Head && s.heading != Heading::Following)
    fail("wave.heading = " + std::to_string(static_cast<int>(s.heading)) +
         ": must be Head or Following");
  if (!std::isfinite(s.wavelength) || s.wavelength < kMinWavelength ||
      s.wavelength > kMaxWavelength)
    fail("wave.wavelength = " + format_shortest(s.wavelength) + ": must be a finite number in [" +
         num(kMinWavelength) + ", " + num(kMaxWavelength) + "] m");
  if (!std::isfinite(s.depth) || s.depth < kMinDepth || s.depth > kMaxDepth)
    fail("wave.depth = " + format_shortest(s.depth) + ": must be a finite number in [" + num(kMinDepth) +
         ", " + num(kMaxDepth) + "] m");
  if (!std::isfinite(s.rho) || !(s.rho > 0.0))
    fail("wave.rho = " + format_shortest(s.rho) + ": must be a finite number > 0 kg/m^3");
  if (!std::isfinite(s.g) || !(s.g > 0.0))
    fail("wave.g = " + format_shortest(s.g) + ": must be a finite number > 0 m/s^2");
  if (!std::isfinite(s.x_crest0))
    fail("wave.x_crest0 = " + format_shortest(s.x_crest0) + ": must be a finite number (m)");

  const double h = s.depth, g = s.g, H = s.height;
  k_ = 2.0 * kPi / s.wavelength;
  const double kh = k_ * h;
  q_ = std::exp(-2.0 * kh);
  const double om = -std::expm1(-2.0 * kh);
  const double tanh_kh = om / (1.0 + q_);
  const double h_break = kBreakingSteepness * tanh_kh * s.wavelength;
  // Accepted up to the limit as the message prints it (6 digits: up to 5e-6 relative above it):
  // `--wave-height 1.136 --wavelength 8` was refused by "in [0, ... = 1.136]", the limit being
  // 1.1359997 m, and 0.568 at 4 m by "= 0.568" (session-23 probe; a first fix allowed 1e-6,
  // which still refused 1.35113 at 9.515 m; review). The 0.142 of the criterion is itself known
  // to three digits.
  const double h_break_printed = std::strtod(num(h_break).c_str(), nullptr);
  if (!std::isfinite(H) || H < 0.0 || H > std::max(h_break, h_break_printed))
    fail("wave.height = " + format_shortest(H) + ": must be a finite number in [0, 0.142*tanh(kh)*lambda = " +
         num(h_break) + "] m");

  dir_ = (s.heading == Heading::Following) ? 1.0 : -1.0;
  kdir_ = k_ * dir_;
  phase0_ = kdir_ * s.x_crest0;
  deep_ = kh > 300.0;
  for (int j = 1; j <= 5; ++j) den_[j] = 1.0 / (1.0 + ipow(q_, j));
  eps_ = 0.5 * k_ * H;

  if (s.theory == WaveTheory::Airy) {
    nharm_ = 1;
    omega_ = std::sqrt(g * k_ * tanh_kh);
    c_ = omega_ / k_;
    const double a = 0.5 * H;
    eta_amp_[1] = a;
    vel_amp_[1] = a * omega_ * (1.0 + q_) / om;  // a omega coth(kh)
    jvel_amp_[1] = vel_amp_[1];
    p_lin_ = s.rho * g * a;
    bernoulli_r_ = g * h + 0.5 * c_ * c_;
    return;
  }

  // Stokes 5th order.
  const Fenton5 f(kh);
  if (!f.usable(eps_, kh)) {
    // Largest usable height (bisection between a usable 0 and the requested height).
    double lo = 0.0, hi = H;
    for (int it = 0; it < 60; ++it) {
      const double mid = 0.5 * (lo + hi);
      (f.usable(0.5 * k_ * mid, kh) ? lo : hi) = mid;
    }
    fail("wave.height = " + format_shortest(H) + ": must be in [0, " + num_at_most(lo) +
         "] m for theory Stokes5 at this depth and wavelength (5th-order series invalid: "
         "Stokes-Ursell number kH/(2(kh)^3) above 0.5 or crest-to-trough profile not monotone); "
         "use a smaller height or theory Airy");
  }
  for (int i = 0; i < 6; ++i)
    for (int j = 0; j < 6; ++j) {
      A_[i][j] = f.A[i][j];
      B_[i][j] = f.B[i][j];
    }
  nharm_ = 5;
  const double e = eps_, e2 = e * e, e4 = e2 * e2;
  const double sgk = std::sqrt(g / k_);
  c_ = sgk * (f.C0 + e2 * f.C2 + e4 * f.C4);
  omega_ = k_ * c_;
  double eh[6];
  f.elevation_harmonics(e, eh);
  for (int j = 1; j <= 5; ++j) {
    eta_amp_[j] = eh[j] / k_;
    double sum = 0.0;
    for (int i = j; i <= 5; ++i) sum += f.a[i][j] * ipow(e, i);
    vel_amp_[j] = f.C0 * sgk * j * sum;
    jvel_amp_[j] = j * vel_amp_[j];
  }
  const double gk = g / k_;
  bernoulli_r_ = gk * (kh + 0.5 * f.C0 * f.C0 + e2 * f.E2 + e4 * f.E4);
  // R - g h - c^2/2 expanded so that the O(1) parts cancel analytically.
  bern0_ = gk * (e2 * (f.E2 - f.C0 * f.C2) + e4 * (f.E4 - f.C0 * f.C4 - 0.5 * f.C2 * f.C2) -
                 e4 * e2 * f.C2 * f.C4 - 0.5 * e4 * e4 * f.C4 * f.C4);
}

double RegularWave::elevation(double x, double t) const {
  const double th = kdir_ * x - phase0_ - omega_ * t;
  const double c1 = std::cos(th);
  if (nharm_ == 1) return eta_amp_[1] * c1;
  const double s1 = std::sin(th);
  double cj = c1, sj = s1, eta = eta_amp_[1] * c1;
  for (int j = 2; j <= nharm_; ++j) {
    const double cn = cj * c1 - sj * s1;
    sj = sj * c1 + cj * s1;
    cj = cn;
    eta += eta_amp_[j] * cj;
  }
  return eta;
}

FlowPoint RegularWave::flow(double x, double z, double t) const {
  const double th = kdir_ * x - phase0_ - omega_ * t;
  return flow_at(std::cos(th), std::sin(th), z, -1.0);
}

FlowPoint RegularWave::flow_at(double c1, double s1, double z, double E_unclamped) const {
  if (nharm_ == 1) return airy_at(c1, s1, z, E_unclamped);
  double cs[6], sn[6];
  cs[1] = c1;
  sn[1] = s1;
  double eta = eta_amp_[1] * c1;
  for (int j = 2; j <= nharm_; ++j) {
    cs[j] = cs[j - 1] * c1 - sn[j - 1] * s1;
    sn[j] = sn[j - 1] * c1 + cs[j - 1] * s1;
    eta += eta_amp_[j] * cs[j];
  }
  // Above the free surface: values at the surface; below the bed: values at the bed.
  double E = E_unclamped;
  if (z > eta || z < -spec_.depth || E <= 0.0) {
    if (z > eta) z = eta;
    if (z < -spec_.depth) z = -spec_.depth;
    E = std::exp(k_ * z);
  }
  const double F = deep_ ? 0.0 : q_ / E;  // exp(-k(z + 2h))
  double Ej = E, Fj = F;
  double U = 0, W = 0, Uth = 0, Wth = 0;
  for (int j = 1; j <= nharm_; ++j) {
    const double ch = (Ej + Fj) * den_[j];
    const double sh = (Ej - Fj) * den_[j];
    U += vel_amp_[j] * ch * cs[j];
    W += vel_amp_[j] * sh * sn[j];
    Uth -= jvel_amp_[j] * ch * sn[j];  // dU/dtheta
    Wth += jvel_amp_[j] * sh * cs[j];  // dW/dtheta
    Ej *= E;
    Fj *= F;
  }
  FlowPoint p = kinematics(U, W, Uth, Wth);
  p.p_dyn = spec_.rho * (bern0_ + U * c_ - 0.5 * (U * U + W * W));  // Stokes (Airy returned above)
  return p;
}

}  // namespace wavecat

namespace wavecat {

namespace {
using namespace lanes4;

/// Airy kinematics (airy_at's arithmetic, in its order) of the strip points, four at a time. The
/// phase (c, s) and the depth factors E = exp(k z), F = exp(-k (z + 2h)) of lane j advance by four
/// points per iteration (rotation by 4 dtheta, factors exp(4 k dz)): four independent recurrences
/// instead of one serial chain through all the points, which was latency-bound.
struct AiryConstants {
  double den, va, ja, omega, dir, k, kdir, p_lin, scale, eta_amp, depth;
  double za0, dza, zb0, dzb;
  double dc4, ds4, dEa4, dEb4, dFa4, dFb4;  // four-point steps
  alignas(32) double c1[4], s1[4], Ea[4], Fa[4], Eb[4], Fb[4];  // the first four points
};
__attribute__((target("avx2")))
unsigned long long airy_strip_kernel(const AiryConstants& K, int n, double* cs_out, double* p_dyn,
                                     double* w, double* wt, double* wx, double* wz,
                                     double* ut_b) {
  v4d c1 = load(K.c1), s1 = load(K.s1), Ea = load(K.Ea), Fa = load(K.Fa), Eb = load(K.Eb),
      Fb = load(K.Fb);
  unsigned long long clamp = 0;
  for (int i = 0; i < n; i += 4) {
    // Points airy_at would clamp (above the local surface, below the bed, an underflowed depth
    // factor) are flagged for the caller, with their phase and factors.
    const v4d lane{0.0, 1.0, 2.0, 3.0};
    const v4d za = K.za0 + (i + lane) * K.dza, zb = K.zb0 + (i + lane) * K.dzb;
    const v4d eta = K.eta_amp * c1;
    const v4l bad = (za > eta) | (za < -K.depth) | (Ea <= 0.0) | (zb > eta) | (zb < -K.depth) |
                    (Eb <= 0.0);
    for (int j = 0; j < 4; ++j)
      if (bad[j]) clamp |= 1ull << (i + j);
    store(cs_out + 6 * i, c1);
    store(cs_out + 6 * i + 4, s1);
    store(cs_out + 6 * i + 8, Ea);
    store(cs_out + 6 * i + 12, Fa);
    store(cs_out + 6 * i + 16, Eb);
    store(cs_out + 6 * i + 20, Fb);
    {
      const v4d ch = (Ea + Fa) * K.den, sh = (Ea - Fa) * K.den;
      const v4d W = K.va * sh * s1;
      const v4d Uth = -(K.ja * ch * s1), Wth = K.ja * sh * c1;
      store(w + i, K.scale * W);
      store(wt + i, K.scale * (-K.omega * Wth));
      store(wx + i, K.scale * (K.kdir * Wth));
      store(wz + i, K.scale * (-K.k * Uth));
      store(p_dyn + i, K.scale * (K.p_lin * ch * c1));
    }
    {
      const v4d ch = (Eb + Fb) * K.den;
      const v4d Uth = -(K.ja * ch * s1);
      store(ut_b + i, K.scale * (-K.omega * K.dir * Uth));
    }
    const v4d cn = c1 * K.dc4 - s1 * K.ds4;
    s1 = s1 * K.dc4 + c1 * K.ds4;
    c1 = cn;
    Ea *= K.dEa4;
    Eb *= K.dEb4;
    Fa *= K.dFa4;
    Fb *= K.dFb4;
  }
  return clamp;
}

/// airy_strip_kernel without AVX2: the same operations lane by lane (bit-identical results).
unsigned long long airy_strip_scalar(const AiryConstants& K, int n, double* cs_out, double* p_dyn,
                                     double* w, double* wt, double* wx, double* wz,
                                     double* ut_b) {
  double c1[4], s1[4], Ea[4], Fa[4], Eb[4], Fb[4];
  for (int j = 0; j < 4; ++j) {
    c1[j] = K.c1[j]; s1[j] = K.s1[j]; Ea[j] = K.Ea[j]; Fa[j] = K.Fa[j]; Eb[j] = K.Eb[j];
    Fb[j] = K.Fb[j];
  }
  unsigned long long clamp = 0;
  for (int i = 0; i < n; i += 4) {
    for (int j = 0; j < 4; ++j) {
      const double lane = j;
      const double za = K.za0 + (i + lane) * K.dza, zb = K.zb0 + (i + lane) * K.dzb;
      const double eta = K.eta_amp * c1[j];
      if ((za > eta) | (za < -K.depth) | (Ea[j] <= 0.0) | (zb > eta) | (zb < -K.depth) |
          (Eb[j] <= 0.0))
        clamp |= 1ull << (i + j);
      double* cs = cs_out + 6 * i + j;
      cs[0] = c1[j]; cs[4] = s1[j]; cs[8] = Ea[j]; cs[12] = Fa[j]; cs[16] = Eb[j]; cs[20] = Fb[j];
      {
        const double ch = (Ea[j] + Fa[j]) * K.den, sh = (Ea[j] - Fa[j]) * K.den;
        const double W = K.va * sh * s1[j];
        const double Uth = -(K.ja * ch * s1[j]), Wth = K.ja * sh * c1[j];
        w[i + j] = K.scale * W;
        wt[i + j] = K.scale * (-K.omega * Wth);
        wx[i + j] = K.scale * (K.kdir * Wth);
        wz[i + j] = K.scale * (-K.k * Uth);
        p_dyn[i + j] = K.scale * (K.p_lin * ch * c1[j]);
      }
      {
        const double ch = (Eb[j] + Fb[j]) * K.den;
        const double Uth = -(K.ja * ch * s1[j]);
        ut_b[i + j] = K.scale * (-K.omega * K.dir * Uth);
      }
      const double cn = c1[j] * K.dc4 - s1[j] * K.ds4;
      s1[j] = s1[j] * K.dc4 + c1[j] * K.ds4;
      c1[j] = cn;
      Ea[j] *= K.dEa4;
      Eb[j] *= K.dEb4;
      Fa[j] *= K.dFa4;
      Fb[j] *= K.dFb4;
    }
  }
  return clamp;
}
}  // namespace

void RegularWave::strip_sweep(double x0, double dx, double za0, double dza, double zb0,
                              double dzb, int n, double t, double scale, double* p_dyn, double* w,
                              double* wt, double* wx, double* wz, double* ut_b,
                              const double* b_exp) const {
  if (n <= 0) return;
  const int n4 = (n + 3) / 4 * 4;
  // Point i's fields from its flow on line a and on line b.
  auto put = [&](int i, const FlowPoint& a, const FlowPoint& b) {
    p_dyn[i] = scale * a.p_dyn;
    w[i] = scale * a.w;
    wt[i] = scale * a.wt;
    wx[i] = scale * a.wx;
    wz[i] = scale * a.wz;
    ut_b[i] = scale * b.ut;
  };
  if (nharm_ != 1) {
    for (int i = n; i < n4; ++i) p_dyn[i] = w[i] = wt[i] = wx[i] = wz[i] = ut_b[i] = 0.0;
    sweep_two_depths(x0, dx, za0, dza, zb0, dzb, n, t, put);
    return;
  }
  // The phase and depth factors of the first four points by sweep_two_depths' recurrence, then
  // four interleaved recurrences of four-point steps (airy_strip_kernel). Flagged points are
  // recomputed by airy_at itself.
  constexpr int N = 64;
  if (n4 > N) throw std::invalid_argument("strip_sweep: at most 64 points");
  const double th0 = kdir_ * x0 - phase0_ - omega_ * t, dth = kdir_ * dx;
  double cc, ss, dc, ds;
  fast_sincos(th0, ss, cc);
  fast_sincos(dth, ds, dc);
  double ea = std::exp(k_ * za0), eb = b_exp ? b_exp[0] : std::exp(k_ * zb0);
  const double dEa = std::exp(k_ * dza), dEb = b_exp ? b_exp[1] : std::exp(k_ * dzb);
  double fa = deep_ ? 0.0 : q_ / ea, fb = deep_ ? 0.0 : q_ / eb;
  const double dFa = deep_ ? 1.0 : 1.0 / dEa, dFb = deep_ ? 1.0 : 1.0 / dEb;
  AiryConstants K{den_[1], vel_amp_[1], jvel_amp_[1], omega_, dir_, k_, kdir_, p_lin_, scale,
                  eta_amp_[1], spec_.depth, za0, dza, zb0, dzb, 0, 0, 0, 0, 0, 0, {}, {}, {}, {},
                  {}, {}};
  for (int j = 0; j < 4; ++j) {
    K.c1[j] = cc; K.s1[j] = ss; K.Ea[j] = ea; K.Fa[j] = fa; K.Eb[j] = eb; K.Fb[j] = fb;
    const double cn = cc * dc - ss * ds;
    ss = ss * dc + cc * ds;
    cc = cn;
    ea *= dEa; eb *= dEb; fa *= dFa; fb *= dFb;
  }
  // Four-point steps by squaring the one-point steps twice (no further sin/cos or exp).
  const double dc2 = dc * dc - ds * ds, ds2 = 2.0 * dc * ds;
  K.dc4 = dc2 * dc2 - ds2 * ds2;
  K.ds4 = 2.0 * dc2 * ds2;
  auto pow4 = [](double x) { const double x2 = x * x; return x2 * x2; };
  K.dEa4 = pow4(dEa);
  K.dEb4 = pow4(dEb);
  K.dFa4 = pow4(dFa);
  K.dFb4 = pow4(dFb);
  alignas(32) double cs[6 * N];  // per block of four: c, s, Ea, Fa, Eb, Fb
  unsigned long long clamp =
      simd::avx2() ? airy_strip_kernel(K, n4, cs, p_dyn, w, wt, wx, wz, ut_b)
                   : airy_strip_scalar(K, n4, cs, p_dyn, w, wt, wx, wz, ut_b);
  clamp &= n >= 64 ? ~0ull : (1ull << n) - 1;  // padding lanes are ignored
  while (clamp) {
    const int i = __builtin_ctzll(clamp);
    clamp &= clamp - 1;
    const double* b = cs + 6 * (i & ~3) + (i & 3);
    put(i, airy_at(b[0], b[4], za0 + i * dza, b[8], b[12]),
        airy_at(b[0], b[4], zb0 + i * dzb, b[16], b[20]));
  }
}

}  // namespace wavecat
