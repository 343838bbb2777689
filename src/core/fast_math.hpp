#pragma once
// sin and cos of one argument together, inline, for the right-hand side's hot paths (body
// rotations, wave phases): glibc's sincos cost ~175 instructions per call there and a forecast
// makes ~11 calls per right-hand side. Accuracy: absolute error <= 2.3e-16 against
// std::sin/std::cos for |x| <= 1e5 rad (tests/test_fast_math.cpp); larger arguments (wave
// phases of very long runs) go to std::sin/std::cos, where the exact n P1, n P2 products of the
// reduction would no longer hold.
#include <cmath>

namespace wavecat {

/// s = sin(x), c = cos(x). Cody-Waite reduction by pi/2 with a three-part constant, then Taylor
/// polynomials on [-pi/4, pi/4] (sin to x^17, cos to x^18: a term more than double precision
/// needs; truncation far below 1e-17).
inline void fast_sincos(double x, double& s, double& c) {
  if (!(std::abs(x) <= 1e5)) {  // also NaN
    s = std::sin(x);
    c = std::cos(x);
    return;
  }
  constexpr double kTwoOverPi = 0.63661977236758134308;
  // pi/2 = P1 + P2 + P3 (fdlibm's pio2_1, pio2_2, pio2_2t: P1 and P2 have 33 significant bits,
  // so n P1 and n P2 are exact for |n| < 2^20).
  constexpr double P1 = 1.57079632673412561417e+00;
  constexpr double P2 = 6.07710050630396597660e-11;
  constexpr double P3 = 2.02226624879595063154e-21;
  // Round to the nearest integer by the 1.5 * 2^52 shift (no libm call, no SSE4.1 needed).
  constexpr double kShift = 6755399441055744.0;
  const double n = (x * kTwoOverPi + kShift) - kShift;
  const double r = ((x - n * P1) - n * P2) - n * P3;
  const double r2 = r * r, r4 = r2 * r2, r8 = r4 * r4;
  // Taylor series evaluated by Estrin's scheme (pairs, then pairs of pairs): the same terms as
  // Horner's rule with a third of its latency chain.
  const double sp = ((-1.0 / 6 + r2 * (1.0 / 120)) + r4 * (-1.0 / 5040 + r2 * (1.0 / 362880))) +
                    r8 * ((-1.0 / 39916800 + r2 * (1.0 / 6227020800.0)) +
                          r4 * (-1.0 / 1307674368000.0 + r2 * (1.0 / 355687428096000.0)));
  const double sr = r + r * r2 * sp;
  const double cp = ((-0.5 + r2 * (1.0 / 24)) + r4 * (-1.0 / 720 + r2 * (1.0 / 40320))) +
                    r8 * (((-1.0 / 3628800 + r2 * (1.0 / 479001600.0)) +
                           r4 * (-1.0 / 87178291200.0 + r2 * (1.0 / 20922789888000.0))) +
                          r8 * (-1.0 / 6402373705728000.0));
  const double cr = 1.0 + r2 * cp;
  // Quadrant: x = n pi/2 + r.
  const long q = static_cast<long>(n) & 3;
  switch (q) {
    case 0: s = sr; c = cr; break;
    case 1: s = cr; c = -sr; break;
    case 2: s = -sr; c = -cr; break;
    default: s = -cr; c = sr; break;
  }
}

/// atan2(y, x), inline: the foils' angle of attack needs two per right-hand side and glibc's
/// atan2 was ~5 % of a forecast. The ratio t = min(|x|, |y|) / max(|x|, |y|) in [0, 1] is
/// reduced to |r| <= 0.66 (r = (t - 1)/(t + 1), + pi/4, above 0.66) and atan(r) taken from the
/// Cephes double-precision rational approximation (S. L. Moshier, Cephes Math Library, atan.c:
/// r + r z P(z)/Q(z), z = r^2, relative error ~1e-16), then put in its octant and quadrant.
/// Zeros, infinities and NaN go to std::atan2 (its sign conventions). Accuracy: within 4e-16
/// of std::atan2 (tests/test_fast_math.cpp).
inline double fast_atan2(double y, double x) {
  const double ax = std::abs(x), ay = std::abs(y);
  const bool swap = ay > ax;
  const double hi = swap ? ay : ax, lo = swap ? ax : ay;
  if (!(hi > 0.0) || !(hi <= 1.7976931348623157e308) || !(lo <= hi)) return std::atan2(y, x);
  constexpr double kPi = 3.14159265358979323846, kMoreBits = 6.123233995736765886130e-17;
  const double t = lo / hi;
  const bool big = t > 0.66;
  const double r = big ? (t - 1.0) / (t + 1.0) : t;
  const double z = r * r;
  const double p = (((-8.750608600031904122785e-1 * z - 1.615753718733365076637e1) * z -
                     7.500855792314704667340e1) * z - 1.228866684490136173410e2) * z -
                   6.485021904942025371773e1;
  const double q = ((((z + 2.485846490142306297962e1) * z + 1.650270098316988542046e2) * z +
                     4.328810604912902668951e2) * z + 4.853903996359136964868e2) * z +
                   1.945506571482613964425e2;
  double a = r * z * (p / q) + r;
  if (big) a = 0.25 * kPi + (a + 0.5 * kMoreBits);
  if (swap) a = (0.5 * kPi - a) + kMoreBits;  // pi/2 = 0.5 kPi + kMoreBits
  if (x < 0.0) a = (kPi - a) + 2.0 * kMoreBits;
  return std::copysign(a, y);  // the sign of y, also of -0 (atan2(-0, -1) = -pi)
}

}  // namespace wavecat
