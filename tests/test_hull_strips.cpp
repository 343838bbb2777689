// The vectorised hull-strip path (RegularWave::strip_sweep + hydro/hull_strips strip_forces) is
// an optimisation of the scalar one (sweep_two_depths + the reference strip loop). The strip
// forces must be the same bit for bit, and the sweep the same to round-off (its phase recurrence
// is interleaved four ways), including the points that airy_at clamps to the free surface, the
// strips that are dry or immersed past the draft, and any strip count (padding lanes).
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>

#include "core/simd.hpp"
#include "hydro/hull_strips.hpp"
#include "multibody/planar.hpp"
#include "sim/forecast.hpp"
#include "vessel/vessel_io.hpp"
#include "waves/regular_wave.hpp"

namespace wavecat {
namespace {

bool same_bits(double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; }
/// Same bits, or both NaN (the sign and payload of a NaN are not part of the contract).
bool same_value(double a, double b) { return same_bits(a, b) || (std::isnan(a) && std::isnan(b)); }

/// Switches the AVX2 kernels for a scope and restores them (also when a test throws).
struct Avx2Scope {
  explicit Avx2Scope(bool on) { simd::enable_avx2(on); }
  ~Avx2Scope() { simd::enable_avx2(true); }
};

/// |a - b| within 1e-13 of the field's amplitude `scale` (a few ulps per recurrence step over 64
/// points; a wrong phase step or depth factor is off by O(1)).
::testing::AssertionResult close(double a, double b, double scale) {
  if (std::abs(a - b) <= 1e-13 * scale) return ::testing::AssertionSuccess();
  return ::testing::AssertionFailure() << a << " vs " << b << " (amplitude " << scale << ")";
}

WaveSpec wave(WaveTheory th, double depth) {
  WaveSpec s;
  s.height = 0.30;  // steep (H / lambda = 0.05) so that points near the crest are clamped
  s.wavelength = 6.0;
  s.depth = depth;
  s.theory = th;
  return s;
}

TEST(StripSweep, EqualsSweepTwoDepthsToRoundOffIncludingClampedPoints) {
  for (WaveTheory th : {WaveTheory::Airy, WaveTheory::Stokes5}) {
    for (double depth : {10.0, 2000.0}) {  // finite depth and the deep-water branch
      const RegularWave w(wave(th, depth));
      for (int n : {1, 5, 24, 63}) {
        // A line from above the crest (z = +0.2 m) down to -0.5 m, and the rest-depth line.
        const double x0 = -1.3, dx = 4.0 / n, za0 = 0.2, dza = -0.7 / n, zb0 = -0.15,
                     dzb = -0.01 / n, t = 3.7, scale = 0.8;
        alignas(64) double p[64], ww[64], wt[64], wx[64], wz[64], ut[64];
        w.strip_sweep(x0, dx, za0, dza, zb0, dzb, n, t, scale, p, ww, wt, wx, wz, ut);
        int clamped = 0, i_checked = 0;
        w.sweep_two_depths(x0, dx, za0, dza, zb0, dzb, n, t,
                           [&](int i, const FlowPoint& a, const FlowPoint& b) {
                             ++i_checked;
                             if (za0 + i * dza > w.elevation(x0 + i * dx, t)) ++clamped;
                             // amplitudes: rho g H/2 (Pa), omega H/2 (m/s), omega^2 H/2, k omega H/2
                             const double om = w.omega(), k = w.wavenumber(), A = 0.15;
                             EXPECT_TRUE(close(p[i], scale * a.p_dyn, 1025 * 9.81 * A)) << i;
                             EXPECT_TRUE(close(ww[i], scale * a.w, om * A)) << i;
                             EXPECT_TRUE(close(wt[i], scale * a.wt, om * om * A)) << i;
                             EXPECT_TRUE(close(wx[i], scale * a.wx, k * om * A)) << i;
                             EXPECT_TRUE(close(wz[i], scale * a.wz, k * om * A)) << i;
                             EXPECT_TRUE(close(ut[i], scale * b.ut, om * om * A)) << i;
                           });
        EXPECT_EQ(i_checked, n);
        if (n >= 24) EXPECT_GT(clamped, 0) << "the test line must cross the free surface";
      }
    }
  }
}

TEST(StripForces, VectorKernelEqualsScalarReferenceBitForBit) {
  SectionShape sec;  // Wigley section, B 0.5 m, T 0.3 m, D 0.65 m
  // Both without and with the forward-speed terms of strip theory (StripMotion::forward_speed).
  for (double fs : {0.0, 1.0})
  for (int n : {3, 24, 61}) {
    StripArrays s;
    StripFlow f;
    s.n = n;
    s.kb = section_centroid_height(sec);  // the forces act at the centroid, 5T/8 above the keel
    for (int i = 0; i < 64; ++i) {
      const double x = -2.0 + 4.0 * (i + 0.5) / n;
      s.rx[i] = x;
      s.rz[i] = -0.35;
      s.w[i] = i < n ? 1.0 - std::pow(x / 2.0, 2) : 0.0;
      s.dx[i] = 2.0 * 4.0 / n;
      s.a33dx[i] = 80.0 * s.w[i] * s.w[i] * s.dx[i];
      s.area0[i] = 0.1 * s.w[i];
      s.bwl0[i] = 0.5 * s.w[i];
      // Immersions from dry (h < 0) through the draft to above the deck, and both signs of the
      // relative velocity (the |w_r| w_r damping).
      f.p_dyn[i] = 1025.0 * 9.81 * (-0.6 + 1.5 * i / n);
      f.w[i] = 0.3 * std::sin(1.7 * i);
      f.wt[i] = 0.9 * std::cos(1.3 * i);
      f.wx[i] = 0.2 * std::sin(0.7 * i);
      f.wz[i] = -0.2 * std::cos(0.4 * i);
      f.ut_rest[i] = 0.5 * std::sin(0.9 * i + 0.3);
      s.h_rest[i] = 0.3 + 0.01 * std::cos(0.5 * i);
    }
    f.p_dyn[1] = std::nan("");  // a diverging state: NaN must come out on both paths
    StripMotion m;
    m.z = -0.05;
    m.u = 0.7;
    m.w = 0.12;
    m.theta_dot = -0.08;
    m.cos_theta = std::cos(0.05);
    m.sin_theta = std::sin(0.05);
    m.omega_sq = 3.4 * 3.4;
    m.damping_prefactor = 2.3 * 1025.0 * 9.81 * 9.81 * 4.0 * std::exp(-2 * 3.4 * 3.4 * 0.3 / 9.81) /
                          (3.4 * 3.4 * 3.4);
    m.viscous_heave = 0.55;
    m.surge_wave_density = 1025.0 * 1.05;  // Froude-Krylov + diffraction, C_a11 = 0.05
    m.forward_speed = fs * m.u;
    m.tan_theta = std::tan(0.05);
    StripForces a, b;
    strip_forces(sec, s, f, m, a);
    strip_forces_reference(sec, s, f, m, b);
    int dry = 0;
    EXPECT_TRUE(std::isnan(a.fz[1]) && std::isnan(b.fz[1]));
    for (int i = 0; i < n; ++i) {
      EXPECT_TRUE(same_value(a.fx[i], b.fx[i])) << i;
      EXPECT_TRUE(same_value(a.fz[i], b.fz[i])) << i;
      EXPECT_TRUE(same_value(a.moment[i], b.moment[i])) << i;
      EXPECT_TRUE(same_value(a.dz_dtheta[i], b.dz_dtheta[i])) << i;
      EXPECT_TRUE(same_value(a.b33_wr2[i], b.b33_wr2[i])) << i;
      if (i == 1) continue;
      // Independent oracle: the formulation before the kernel (multibody/planar.hpp point
      // kinematics and generalized force, hydro/hull.hpp section area), so an error common to
      // both kernel paths (a sign in dz/dtheta, the centripetal term, a33 dx, the centroid offset)
      // is caught. The strip's point is its section centroid, kb above the keel, and the
      // immersion is h = kb - z_centroid (hydro/hull_strips.hpp).
      const Vec3 q(0.0, m.z, std::atan2(m.sin_theta, m.cos_theta)), qd(m.u, m.w, m.theta_dot);
      const Rot2 R(m.cos_theta, m.sin_theta);
      const PointKinematics pk = point_kinematics(q, qd, R, Vec2(s.rx[i], s.rz[i] + s.kb));
      const double rho = m.rho, g = m.g;
      const double h = f.p_dyn[i] / (rho * g) - (pk.p[1] - s.kb);
      double Fz = rho * g * section_area(sec, s.w[i], h) * s.dx[i];
      // Forward-speed terms (Salvesen-Tuck-Faltinsen): the earth-fixed slab sees the trimmed
      // hull's surface rise at U tan(theta), and d/dt of that along the strip is U theta' sec^2.
      const double U = m.forward_speed, slab = U * std::tan(0.05);
      const double wr = pk.v[1] - f.w[i] + slab;
      const double Du_z = f.wt[i] + pk.v[0] * f.wx[i] + pk.v[1] * f.wz[i];
      Fz += s.a33dx[i] * (Du_z - pk.a_vp[1] - U * m.theta_dot / (std::cos(0.05) * std::cos(0.05)));
      const double A = std::sin(std::min(0.5 * M_PI, m.omega_sq * s.bwl0[i] / (2.0 * g)));
      const double b33 = m.damping_prefactor * A * A * s.dx[i];
      Fz -= b33 * wr + 0.5 * rho * m.viscous_heave * s.bwl0[i] * std::abs(wr) * wr * s.dx[i];
      const double Fx = m.surge_wave_density * s.area0[i] * s.dx[i] * f.ut_rest[i];
      const Vec3 gf = generalized_force(Vec2(Fx, Fz), pk.dp_dtheta);
      const double tol = 1e-12 * (1.0 + std::abs(Fz));
      EXPECT_NEAR(a.fz[i], gf[1], tol) << i;
      EXPECT_NEAR(a.fx[i], gf[0], 1e-12 * (1.0 + std::abs(Fx))) << i;
      // ... and U d/dx of the sectional momentum, integrated by parts against the pitch arm: a
      // pure pitch moment U (a33 w_r + b33 s_r), s_r = h_rest - h.
      // The slab's displacement at the encounter frequency: -U theta' sec^2 / omega^2.
      const double slab_disp = -U * m.theta_dot / (std::cos(0.05) * std::cos(0.05)) / m.omega_sq;
      const double M_fs = U * (s.a33dx[i] * wr + b33 * ((s.h_rest[i] - h) + slab_disp));
      EXPECT_NEAR(a.moment[i], gf[2] + M_fs, tol + 1e-12 * std::abs(M_fs)) << i;
      EXPECT_NEAR(a.dz_dtheta[i], pk.dp_dtheta[1], 1e-14) << i;
      EXPECT_NEAR(a.b33_wr2[i], b33 * wr * wr, 1e-12 * (1.0 + b33 * wr * wr)) << i;
      if (h < 0.0) ++dry;
    }
    EXPECT_GT(dry, 0) << "some strips must be dry";
  }
}

// Reference: Salvesen, Tuck & Faltinsen (1970), forward-speed coupling coefficients for pitch
// positive bow down (generalized moment -x F_z): B53 = -U A33 and A53 = +U B33 / omega^2 (so a
// heaving hull at speed U feels a pitch moment +U a33 z' + U b33 z), B35 = +U A33 and A35 =
// -U B33 / omega^2 (a pitching one a heave force -U a33 theta' - U b33 theta), no term linear
// in U in B55 (the pitch moment of a pure pitch rate cancels), and B55's U^2 B33 / omega^2. The energy test of
// tests/test_dynamics.cpp cannot see a sign flip of a whole antisymmetric pair; this checks each
// sign on one strip (a33 dx = 100 kg, 1 m ahead of the CG), as the difference between the
// kernel with the terms on (U = 1 m/s) and off, in still water.
TEST(StripForces, ForwardSpeedTermsHaveTheSignsOfSalvesenTuckFaltinsen) {
  SectionShape sec;
  StripArrays s;
  s.n = 1;
  s.kb = section_centroid_height(sec);
  s.rx[0] = 1.0;
  s.rz[0] = -s.kb;  // the centroid at the CG's height: dp/dtheta = (0, -1) for a level hull
  s.w[0] = 1.0;
  s.dx[0] = 0.1;
  s.a33dx[0] = 100.0;
  s.bwl0[0] = 0.5;
  s.area0[0] = 0.1;
  StripFlow f{};
  auto diff = [&](double z, double w, double theta, double theta_dot, double prefactor, double h_rest) {
    s.h_rest[0] = h_rest;
    StripMotion m;
    m.z = z;
    m.u = 1.0;
    m.w = w;
    m.theta_dot = theta_dot;
    m.cos_theta = std::cos(theta);
    m.sin_theta = std::sin(theta);
    m.omega_sq = 3.0 * 3.0;
    m.damping_prefactor = prefactor;
    m.viscous_heave = 0.0;
    StripForces off, on;
    strip_forces_reference(sec, s, f, m, off);
    m.forward_speed = 1.0;
    m.tan_theta = std::tan(theta);
    strip_forces_reference(sec, s, f, m, on);
    struct { double fz, moment, b33; } d{on.fz[0] - off.fz[0], on.moment[0] - off.moment[0],
                                          w != 0.0 ? off.b33_wr2[0] / (w * w) : 0.0};
    return d;
  };
  // Its immersion is h = kb - z (hull_strips.cpp: measured at the centroid, here at height z):
  // that is the rest immersion at z = 0.
  const double T = s.kb;
  // Heave rate 0.1 m/s, no damping: pitch moment +U a33 z' = +10 N m, no heave force.
  auto a = diff(0.0, 0.1, 0.0, 0.0, 0.0, T);
  EXPECT_NEAR(a.moment, 10.0, 1e-9);
  EXPECT_NEAR(a.fz, 0.0, 1e-9);
  // Pitch rate 0.2 rad/s: heave force -U a33 theta' = -20 N, and the pitch moment of the pure
  // pitch rate cancels (+U a33 x theta' from that force's arm, -U a33 x theta' from the moment).
  auto b = diff(0.0, 0.0, 0.0, 0.2, 0.0, T);
  EXPECT_NEAR(b.fz, -20.0, 1e-9);
  EXPECT_NEAR(b.moment, 0.0, 1e-9);
  // With radiation damping, the hull 2 cm above its rest immersion and heaving at 0.1 m/s:
  // moment +U (a33 z' + b33 z); trimmed 0.02 rad bow down at rest: heave force -U b33 tan(theta).
  auto c = diff(0.02, 0.1, 0.0, 0.0, 5000.0, T);
  ASSERT_GT(c.b33, 1.0);
  EXPECT_NEAR(c.moment, 10.0 + c.b33 * 0.02, 1e-9 * (1.0 + c.b33));
  auto d = diff(0.0, 1e-3, 0.02, 0.0, 5000.0, T);  // a small heave rate to read b33
  EXPECT_NEAR(d.fz, -d.b33 * std::tan(0.02), 1e-6 * d.b33);
  // Pitch rate 0.2 rad/s with damping: B55's U^2 B33 / omega^2, a moment -U^2 b33 theta' / omega^2
  // (omega = 3 rad/s), on top of the a33 parts (which cancel) and U a33 z' of the small heave rate.
  auto e = diff(0.0, 1e-3, 0.0, 0.2, 5000.0, T);
  EXPECT_NEAR(e.moment, 100.0 * 1e-3 - d.b33 * 0.2 / 9.0, 1e-9 * (1.0 + d.b33));  // b33 as in d
}

// The AVX2 kernels and their scalar fallbacks (CPUs without AVX2) give the same numbers bit for
// bit: the sweep arrays directly, and a whole forecast (determinism across machines).
TEST(StripSweep, ScalarFallbackEqualsAvx2KernelBitForBit) {
  if (!__builtin_cpu_supports("avx2")) GTEST_SKIP() << "no AVX2 on this CPU: only the fallback runs";
  const RegularWave w(wave(WaveTheory::Airy, 10.0));
  const int n = 24;
  alignas(64) double a[6][64], b[6][64];
  {
    Avx2Scope on(true);
    w.strip_sweep(-1.3, 4.0 / n, 0.2, -0.7 / n, -0.15, -0.01 / n, n, 3.7, 0.8, a[0], a[1], a[2],
                  a[3], a[4], a[5]);
  }
  {
    Avx2Scope off(false);
    w.strip_sweep(-1.3, 4.0 / n, 0.2, -0.7 / n, -0.15, -0.01 / n, n, 3.7, 0.8, b[0], b[1], b[2],
                  b[3], b[4], b[5]);
  }
  for (int k = 0; k < 6; ++k)
    for (int i = 0; i < n; ++i) EXPECT_TRUE(same_bits(a[k][i], b[k][i])) << k << " " << i;
}

TEST(StripForces, ForecastIsBitIdenticalWithAndWithoutAvx2) {
  if (!__builtin_cpu_supports("avx2")) GTEST_SKIP() << "no AVX2 on this CPU: only the fallback runs";
  CaseSpec cs;
  load_parameter_file(default_vessel_path(), false, cs.vessel, cs.coef);
  load_parameter_file(default_coefficients_path(), true, cs.vessel, cs.coef);
  cs.wave.height = 0.25;
  cs.wave.wavelength = 8.0;
  Summary a, b;
  {
    Avx2Scope on(true);
    a = forecast(cs).summary;
  }
  {
    Avx2Scope off(false);
    b = forecast(cs).summary;
  }
  EXPECT_TRUE(same_bits(a.velocity_mean, b.velocity_mean)) << a.velocity_mean << " " << b.velocity_mean;
  EXPECT_TRUE(same_bits(a.thrust_total_mean, b.thrust_total_mean));
  EXPECT_TRUE(same_bits(a.hull_resistance_mean, b.hull_resistance_mean));
  EXPECT_EQ(a.rhs_evaluations, b.rhs_evaluations);
}

}  // namespace
}  // namespace wavecat
