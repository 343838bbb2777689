#include "hydro/hull_strips.hpp"

#include "core/lanes4.hpp"
#include "core/simd.hpp"

#include <algorithm>
#include <cmath>

namespace wavecat {

namespace {

/// sin(x) for 0 <= x <= pi/2 by its Taylor series to x^13 (error < 1e-12): the radiation
/// damping of every strip needs one per evaluation, and a polynomial vectorises where libm's
/// sin does not.
inline double sin_quadrant(double x) {
  const double x2 = x * x;
  return x * (1.0 + x2 * (-1.0 / 6 + x2 * (1.0 / 120 + x2 * (-1.0 / 5040 + x2 * (1.0 / 362880 +
         x2 * (-1.0 / 39916800 + x2 * (1.0 / 6227020800.0)))))));
}

/// The reference strip loop, one strip at a time, for any section exponent. The physics of each
/// line is stated here; wigley_strips below is the same arithmetic on four strips at a time.
void strip_loop(const SectionShape& sec, const StripArrays& s, const StripFlow& f,
                const StripMotion& m, StripForces& out) {
  const double hc = m.cos_theta, hs = m.sin_theta, thd = m.theta_dot;
  const double rho = m.rho, g = m.g, rho_g = rho * g;
  // Reciprocals once per call: multiplications in the strip loop (divisions were a throughput
  // limit of the vector kernel), the same in both paths.
  const double inv_rho_g = 1.0 / rho_g, w2_2g = m.omega_sq / (2.0 * g);
  const double visc = 0.5 * rho * m.viscous_heave;
  const double kb = s.kb;  // a local: the stores to out.* could otherwise alias it
  const double U_fs = m.forward_speed, slab_w = U_fs * m.tan_theta;
  const double slab_rate = U_fs * thd * (1.0 + m.tan_theta * m.tan_theta);
  // The slab's displacement, the time integral of U tan(theta), for a motion at the encounter
  // frequency: -(its rate) / omega^2 (StripMotion::forward_speed).
  const double slab_disp = m.omega_sq > 0.0 ? -slab_rate / m.omega_sq : 0.0;
  for (int i = 0; i < s.n; ++i) {
    const double rx = s.rx[i], rzc = s.rz[i] + kb;
    // Section centroid r = (rx, rz + kb), where the strip's forces act: R r = (Rr_x, Rr_z) and
    // dp/dtheta = R' r = (Rr_z, -Rr_x) (multibody/planar.hpp point_kinematics, written out).
    const double Rr_z = -hs * rx + hc * rzc;
    const double dpx = Rr_z, dpz = -hc * rx - hs * rzc;
    // Immersion measured at the centroid: the section immersed as if upright with its centroid
    // where it is (h = T for a hull floating level at its design draft). So the hydrostatic force derives from the potential
    // rho g dx int_0^h A, whose generalized force acts at the centroid; measured at the tilted
    // keel point instead, the energy of a conservative run drifted (tests/test_dynamics.cpp).
    const double z_keel = m.z + Rr_z - kb;
    const double vx = m.u + thd * dpx, vz = m.w + thd * dpz;
    const double a_vp_z = -thd * thd * Rr_z;  // velocity-product (centripetal) acceleration
    // Hydrostatics + Froude-Krylov, nonlinear in the relative immersion: the section is immersed
    // to the dynamic-pressure head at its mean depth (Smith effect included through the decay).
    const double h = f.p_dyn[i] * inv_rho_g - z_keel;
    double Fz = rho_g * section_area(sec, s.w[i], h) * s.dx[i];
    // Relative motion: heave added mass on the relative acceleration along the strip's path
    // (material derivative of w), radiation damping and quadratic viscous damping on the
    // relative velocity. The path derivative is strip theory's: the diffraction force of a
    // section moving with the hull is d/dt along it of a33 w, i.e. a33 omega_0 omega_e times the
    // wave amplitude (Salvesen, Tuck & Faltinsen 1970), not the earth-fixed dw/dt (a33 omega_0^2).
    // Forward-speed terms (StripMotion::forward_speed): the slab's relative velocity U tan(theta)
    // and its rate, both exactly 0 when switched off.
    const double wr = vz - f.w[i] + slab_w;
    const double Du_z = f.wt[i] + vx * f.wx[i] + vz * f.wz[i];
    const double a33 = s.a33dx[i];
    Fz += a33 * (Du_z - a_vp_z - slab_rate);
    // 2-D radiation damping b33 = rho g^2 A^2 / omega^3, A = 2 sin(omega^2 b/2g) exp(-omega^2 T/g)
    // (the exponential and 1/omega^3 are in the prefactor).
    const double sn = sin_quadrant(std::min(0.5 * M_PI, w2_2g * s.bwl0[i]));
    const double b33 = m.damping_prefactor * sn * sn * s.dx[i];
    Fz -= b33 * wr;
    Fz -= visc * s.bwl0[i] * std::abs(wr) * wr * s.dx[i];
    out.b33_wr2[i] = b33 * wr * wr;
    // Surge wave force of the still-water sectional area, Froude-Krylov plus diffraction
    // (StripMotion::surge_wave_density), sampled at the centroid's depth at rest: ~zero mean
    // (the mean wave forces come from the added-resistance terms).
    const double Fx = m.surge_wave_density * s.area0[i] * s.dx[i] * f.ut_rest[i];
    out.fx[i] = Fx;
    out.fz[i] = Fz;
    out.moment[i] = dpx * Fx + dpz * Fz + U_fs * (a33 * wr + b33 * ((s.h_rest[i] - h) + slab_disp));
    out.dz_dtheta[i] = dpz;
  }
}

/// Four strips at a time, written with GCC vector extensions (the auto-vectoriser gave up on the
/// selects): 4 x double is one AVX2 register. Compiled for AVX2 only and used where the CPU has
/// it: lowered to SSE2, the 64-bit lane masks are scalarised and the kernel was slower than
/// strip_loop (the session-4 measurement: 10.4 against 5.8 ms per forecast).
using namespace lanes4;
constexpr int kLanes = 4;
static_assert(kMaxStrips % kLanes == 0, "strip arrays are padded to whole vectors");

/// sin_quadrant on four lanes (the same polynomial, the same operation order).
__attribute__((always_inline)) inline v4d sin_quadrant4(v4d x) {
  const v4d x2 = x * x;
  return x * (1.0 + x2 * (-1.0 / 6 + x2 * (1.0 / 120 + x2 * (-1.0 / 5040 + x2 * (1.0 / 362880 +
         x2 * (-1.0 / 39916800 + x2 * (1.0 / 6227020800.0)))))));
}

/// strip_loop for the Wigley section (n = 2) on four strips at a time: the
/// same operations in the same order on every lane, with section_area's branches as selects
/// (h <= 0 gives exactly 0 through r = 1, and dry or zero-breadth strips are masked to 0).
__attribute__((target("avx2")))
void wigley_strips(const SectionShape& sec, const StripArrays& s, const StripFlow& f,
                   const StripMotion& m, StripForces& out) {
  const v4d hc = splat(m.cos_theta), hs = splat(m.sin_theta), thd = splat(m.theta_dot);
  const double rho = m.rho, g = m.g, rho_g = rho * g;
  const double inv_rho_g = 1.0 / rho_g, w2_2g = m.omega_sq / (2.0 * g);  // as in strip_loop
  const double T = sec.draft;
  const double third_T = T / (sec.n + 1.0), G_full = 2.0 * T / 3.0;
  const double visc = 0.5 * rho * m.viscous_heave;
  const v4d zero = splat(0.0);
  const double kb = s.kb;  // as in strip_loop
  const double U_fs = m.forward_speed, slab_w = U_fs * m.tan_theta;
  const double slab_rate = U_fs * m.theta_dot * (1.0 + m.tan_theta * m.tan_theta);
  const double slab_disp = m.omega_sq > 0.0 ? -slab_rate / m.omega_sq : 0.0;  // as in strip_loop
  for (int i = 0; i < s.n; i += kLanes) {
    const v4d rx = load(s.rx + i), rzc = load(s.rz + i) + kb, w = load(s.w + i), dx = load(s.dx + i);
    const v4d bwl0 = load(s.bwl0 + i);
    const v4d Rr_z = -hs * rx + hc * rzc;
    const v4d dpx = Rr_z, dpz = -hc * rx - hs * rzc;
    const v4d z_keel = m.z + Rr_z - kb;
    const v4d vx = m.u + thd * dpx, vz = m.w + thd * dpz;
    const v4d a_vp_z = -thd * thd * Rr_z;
    const v4d h = load(f.p_dyn + i) * inv_rho_g - z_keel;
    // section_area(sec, w, h) for n = 2. Each select is written in the operand order of the
    // scalar code (std::min(a, b) = b < a ? b : a), so a NaN immersion propagates the same way.
    const v4d h0 = select(h <= 0.0, zero, h);
    const v4d hcl = select(sec.depth < h0, splat(sec.depth), h0);
    const v4d r = 1.0 - select(T < hcl, splat(T), hcl) / T;
    const v4d G_below = hcl - third_T * (1.0 - r * r * r);
    const v4d G_above = G_full + (hcl - T);
    const v4d G = select(hcl <= T, G_below, G_above);
    const v4d area = select((h <= 0.0) | (w <= 0.0), zero, sec.beam * w * G);
    v4d Fz = rho_g * area * dx;
    const v4d wr = vz - load(f.w + i) + slab_w;
    const v4d Du_z = load(f.wt + i) + vx * load(f.wx + i) + vz * load(f.wz + i);
    const v4d a33 = load(s.a33dx + i);
    Fz += a33 * (Du_z - a_vp_z - slab_rate);
    const v4d arg = w2_2g * bwl0;
    const v4d sn = sin_quadrant4(select(arg < 0.5 * M_PI, arg, splat(0.5 * M_PI)));
    const v4d b33 = m.damping_prefactor * sn * sn * dx;
    Fz -= b33 * wr;
    const v4d abs_wr = lanes4::abs(wr);
    Fz -= visc * bwl0 * abs_wr * wr * dx;
    store(out.b33_wr2 + i, b33 * wr * wr);
    const v4d Fx = m.surge_wave_density * load(s.area0 + i) * dx * load(f.ut_rest + i);
    store(out.fx + i, Fx);
    store(out.fz + i, Fz);
    store(out.moment + i, dpx * Fx + dpz * Fz + U_fs * (a33 * wr + b33 * ((load(s.h_rest + i) - h) + slab_disp)));
    store(out.dz_dtheta + i, dpz);
  }
}

}  // namespace

void strip_forces_reference(const SectionShape& sec, const StripArrays& s, const StripFlow& f,
                            const StripMotion& m, StripForces& out) {
  strip_loop(sec, s, f, m, out);
}

void strip_forces(const SectionShape& sec, const StripArrays& s, const StripFlow& f,
                  const StripMotion& m, StripForces& out) {
  if (sec.n == 2.0 && simd::avx2()) wigley_strips(sec, s, f, m, out);
  else strip_loop(sec, s, f, m, out);  // the same numbers, bit for bit (tests/test_hull_strips.cpp)
}

}  // namespace wavecat
