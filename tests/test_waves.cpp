// Tests of the regular-wave module (Airy and Fenton 5th-order Stokes).
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <string>

#include "waves/regular_wave.hpp"

using wavecat::FlowPoint;
using wavecat::Heading;
using wavecat::RegularWave;
using wavecat::WaveSpec;
using wavecat::WaveTheory;

namespace {

constexpr double kPi = 3.14159265358979323846;

WaveSpec spec(double H, double lambda, double depth, WaveTheory th = WaveTheory::Airy,
              Heading hd = Heading::Following, double x0 = 0.0) {
  WaveSpec s;
  s.height = H;
  s.wavelength = lambda;
  s.depth = depth;
  s.theory = th;
  s.heading = hd;
  s.x_crest0 = x0;
  return s;
}

// Cosine Fourier coefficient j of f over one wavelength (exact for trigonometric polynomials of
// degree < n/2).
template <class F>
double cos_coeff(F f, int j, int n = 32) {
  double s = 0;
  for (int m = 0; m < n; ++m) {
    const double th = 2.0 * kPi * m / n;
    s += f(th) * std::cos(j * th);
  }
  return 2.0 * s / n;
}

// Total pressure (minus atmospheric) and kinematic residual eta_t + u eta_x - w at the free
// surface at (x, t).
struct SurfaceResidual {
  double pressure, kinematic;
};
SurfaceResidual surface_residual(const RegularWave& w, double x, double t) {
  const double eta = w.elevation(x, t);
  const FlowPoint f = w.flow(x, eta, t);
  const double dx = 1e-5 / w.wavenumber(), dt = 1e-5 / w.omega();
  const double eta_x = (w.elevation(x + dx, t) - w.elevation(x - dx, t)) / (2 * dx);
  const double eta_t = (w.elevation(x, t + dt) - w.elevation(x, t - dt)) / (2 * dt);
  const double rho = w.spec().rho, g = w.spec().g;
  return {f.p_dyn - rho * g * eta, eta_t + f.u * eta_x - f.w};
}

double max_surface_pressure(const RegularWave& w) {
  double m = 0;
  const double lambda = w.spec().wavelength;
  for (int i = 0; i < 64; ++i)
    m = std::max(m, std::fabs(surface_residual(w, lambda * i / 64.0, 0.3).pressure));
  return m;
}

double max_surface_kinematic(const RegularWave& w) {
  double m = 0;
  const double lambda = w.spec().wavelength;
  for (int i = 0; i < 64; ++i)
    m = std::max(m, std::fabs(surface_residual(w, lambda * i / 64.0, 0.3).kinematic));
  return m;
}

}  // namespace

// ---------------------------------------------------------------------------------------------
// Airy

TEST(RegularWave, AiryDeepWaterPeriodIsSqrtTwoPiLambdaOverG) {
  // Deep-water dispersion omega^2 = g k  =>  T = sqrt(2 pi lambda / g); the paper's rule of thumb
  // tau = 0.8 sqrt(lambda) gives 2.26 s for lambda = 8 m.
  const RegularWave w(spec(0.5, 8.0, 1000.0));
  EXPECT_NEAR(w.period(), std::sqrt(2 * kPi * 8.0 / 9.81), 1e-12);
  EXPECT_NEAR(w.period(), 0.8 * std::sqrt(8.0), 0.01);
  EXPECT_NEAR(w.period(), 2.26, 0.005);
  EXPECT_NEAR(w.celerity() * w.period(), 8.0, 1e-12);
}

TEST(RegularWave, AiryFiniteDepthDispersionMatchesClosedForm) {
  // omega^2 = g k tanh(k h) for a few depths, from near-deep to shallow water.
  const double cases[][2] = {{8.0, 10.0}, {50.0, 10.0}, {200.0, 5.0}, {1000.0, 0.5}};
  for (const auto& c : cases) {
    const double lambda = c[0], h = c[1], k = 2 * kPi / lambda;
    const RegularWave w(spec(0.1, lambda, h));
    const double T = 2 * kPi / std::sqrt(9.81 * k * std::tanh(k * h));
    EXPECT_NEAR(w.period(), T, 1e-6 * T) << "lambda " << lambda << " h " << h;
    EXPECT_NEAR(w.wavenumber(), k, 1e-15 * k);
  }
  // Shallow water limit: c -> sqrt(g h).
  const RegularWave shallow(spec(0.01, 1000.0, 0.5));
  EXPECT_NEAR(shallow.celerity(), std::sqrt(9.81 * 0.5), 1e-4 * std::sqrt(9.81 * 0.5));
}

TEST(RegularWave, AiryKinematicsMatchClosedForms) {
  // Textbook linear theory (e.g. Dean & Dalrymple ch. 4), written out independently here.
  const double H = 1.0, lambda = 40.0, h = 8.0, rho = 1025.0, g = 9.81, x0 = 3.0;
  for (Heading hd : {Heading::Following, Heading::Head}) {
    const RegularWave w(spec(H, lambda, h, WaveTheory::Airy, hd, x0));
    const double dir = hd == Heading::Following ? 1.0 : -1.0;
    const double a = H / 2, k = 2 * kPi / lambda, om = std::sqrt(g * k * std::tanh(k * h));
    const double pts[][3] = {
        {0.0, -0.6, 0.0}, {7.3, -2.0, 1.1}, {-12.0, -7.9, 3.7}, {25.0, -4.4, -2.2}};
    for (const auto& pt : pts) {
      const double x = pt[0], z = pt[1], t = pt[2];
      const double th = k * dir * (x - x0) - om * t;
      const double C = std::cosh(k * (z + h)) / std::sinh(k * h);
      const double S = std::sinh(k * (z + h)) / std::sinh(k * h);
      const FlowPoint f = w.flow(x, z, t);
      const double tol = 1e-12;
      EXPECT_NEAR(w.elevation(x, t), a * std::cos(th), tol);
      EXPECT_NEAR(f.u, dir * a * om * C * std::cos(th), tol);
      EXPECT_NEAR(f.w, a * om * S * std::sin(th), tol);
      EXPECT_NEAR(f.ut, dir * a * om * om * C * std::sin(th), tol);
      EXPECT_NEAR(f.wt, -a * om * om * S * std::cos(th), tol);
      EXPECT_NEAR(f.ux, -a * om * k * C * std::sin(th), tol);
      EXPECT_NEAR(f.uz, dir * a * om * k * S * std::cos(th), tol);
      EXPECT_NEAR(f.wx, dir * a * om * k * S * std::cos(th), tol);
      EXPECT_NEAR(f.wz, a * om * k * C * std::sin(th), tol);
      EXPECT_NEAR(f.p_dyn, rho * g * a * std::cosh(k * (z + h)) / std::cosh(k * h) * std::cos(th),
                  1e-8);
    }
  }
}

TEST(RegularWave, AiryFlowIsIncompressibleAndIrrotational) {
  const RegularWave w(spec(1.2, 30.0, 6.0, WaveTheory::Airy, Heading::Head, 1.0));
  for (double x : {-4.0, 0.0, 2.5, 11.0})
    for (double z : {-5.9, -3.0, -0.7}) {
      const FlowPoint f = w.flow(x, z, 0.37);
      const double scale = std::fabs(f.ux) + std::fabs(f.uz) + 1e-3;
      EXPECT_NEAR(f.ux + f.wz, 0.0, 1e-12 * scale);
      EXPECT_NEAR(f.uz - f.wx, 0.0, 1e-12 * scale);
    }
}

TEST(RegularWave, AiryLocalAccelerationMatchesFiniteDifference) {
  const RegularWave w(spec(1.0, 40.0, 8.0, WaveTheory::Airy, Heading::Head));
  const double dt = 1e-5;
  for (double x : {0.0, 5.0, 13.0})
    for (double z : {-6.0, -1.0}) {
      const double t = 0.9;
      const FlowPoint f = w.flow(x, z, t), fp = w.flow(x, z, t + dt), fm = w.flow(x, z, t - dt);
      const double amp = w.omega() * 0.5 * w.omega();  // a omega^2 scale
      EXPECT_NEAR(f.ut, (fp.u - fm.u) / (2 * dt), 1e-6 * amp);
      EXPECT_NEAR(f.wt, (fp.w - fm.w) / (2 * dt), 1e-6 * amp);
    }
}

TEST(RegularWave, AiryIsFiniteAndDeepWaterLikeForHugeDepth) {
  // kh = 2 pi 10000 / 8 ~ 7854: cosh(kh) overflows; the flow must still be a e^{kz} ... .
  const RegularWave w(spec(0.6, 8.0, 10000.0));
  const double a = 0.3, k = w.wavenumber(), om = std::sqrt(9.81 * k);
  EXPECT_NEAR(w.omega(), om, 1e-12 * om);
  for (double z : {-10000.0, -50.0, -1.0, -0.3}) {
    const FlowPoint f = w.flow(0.7, z, 0.0);
    const double th = k * 0.7;
    EXPECT_TRUE(std::isfinite(f.u) && std::isfinite(f.w) && std::isfinite(f.p_dyn));
    EXPECT_NEAR(f.u, a * om * std::exp(k * z) * std::cos(th), 1e-12);
    EXPECT_NEAR(f.w, a * om * std::exp(k * z) * std::sin(th), 1e-12);
    EXPECT_NEAR(f.p_dyn, 1025.0 * 9.81 * a * std::exp(k * z) * std::cos(th), 1e-8);
  }
}

// ---------------------------------------------------------------------------------------------
// Direction and phase conventions (header: head seas travel toward -x, crest at x_crest0, t = 0)

TEST(RegularWave, HeadSeasCrestMovesTowardNegativeX) {
  for (WaveTheory th : {WaveTheory::Airy, WaveTheory::Stokes5}) {
    const RegularWave w(spec(0.5, 8.0, 10.0, th, Heading::Head, 2.0));
    EXPECT_EQ(w.direction(), -1.0);
    const double c = w.celerity(), dt = 0.37;
    for (double x : {-1.0, 0.3, 2.0, 5.5})
      EXPECT_NEAR(w.elevation(x - c * dt, 0.5 + dt), w.elevation(x, 0.5), 1e-12);
    // The crest is at x_crest0 at t = 0 and at x_crest0 - c t later.
    const double crest = w.elevation(2.0, 0.0);
    EXPECT_GT(crest, w.elevation(2.1, 0.0));
    EXPECT_GT(crest, w.elevation(1.9, 0.0));
    EXPECT_NEAR(w.elevation(2.0 - c * 1.3, 1.3), crest, 1e-12);
    // Encounter frequency increases when sailing into the waves.
    EXPECT_NEAR(w.encounter_omega(5.0), w.omega() + w.wavenumber() * 5.0, 1e-12);
  }
}

TEST(RegularWave, FollowingSeasCrestMovesTowardPositiveX) {
  for (WaveTheory th : {WaveTheory::Airy, WaveTheory::Stokes5}) {
    const RegularWave w(spec(0.5, 8.0, 10.0, th, Heading::Following, -1.0));
    EXPECT_EQ(w.direction(), 1.0);
    const double c = w.celerity(), dt = 0.37;
    for (double x : {-1.0, 0.3, 2.0, 5.5})
      EXPECT_NEAR(w.elevation(x + c * dt, 0.5 + dt), w.elevation(x, 0.5), 1e-12);
    EXPECT_NEAR(w.elevation(-1.0 + c * 2.1, 2.1), w.elevation(-1.0, 0.0), 1e-12);
    EXPECT_LT(w.encounter_omega(1.0), w.omega());
  }
}

TEST(RegularWave, VelocityUnderCrestPointsAlongPropagation) {
  for (WaveTheory th : {WaveTheory::Airy, WaveTheory::Stokes5}) {
    const RegularWave head(spec(0.8, 10.0, 10.0, th, Heading::Head, 0.0));
    const RegularWave foll(spec(0.8, 10.0, 10.0, th, Heading::Following, 0.0));
    EXPECT_LT(head.flow(0.0, -0.5, 0.0).u, 0.0);
    EXPECT_GT(foll.flow(0.0, -0.5, 0.0).u, 0.0);
    EXPECT_GT(head.flow(5.0, -0.5, 0.0).u, 0.0);  // under the trough: opposite to travel
    EXPECT_LT(foll.flow(5.0, -0.5, 0.0).u, 0.0);
    // Ahead of the crest (in the direction of travel) the water rises: w > 0.
    EXPECT_GT(head.flow(-1.0, -0.5, 0.0).w, 0.0);
    EXPECT_GT(foll.flow(1.0, -0.5, 0.0).w, 0.0);
  }
}

// ---------------------------------------------------------------------------------------------
// Stokes 5th order (Fenton 1985/1990)

// Reference case H/h = 0.3, lambda/h = 8 (kh = pi/4, kH = 0.2356), zero Eulerian current.
// Numbers from the output files of C.-C. Tsai's FentonStokesClass (a C++ port of Fenton's
// programs with re-derived coefficients): Solution(Stokes5).res (5th-order Stokes) and
// Solution(Fourier).res (Fenton's Fourier method, 20 terms, i.e. the "exact" solution).
namespace {
WaveSpec tsai_case() { return spec(3.0, 80.0, 10.0, WaveTheory::Stokes5, Heading::Following, 0.0); }
}  // namespace

TEST(RegularWave, Stokes5MatchesPublishedFentonCaseHeightThreeTenthsDepth) {
  const RegularWave w(tsai_case());
  const double d = 10.0, g = 9.81, k = w.wavenumber();
  // Dimensionless period tau sqrt(g/d): 8.5184 (5th-order Stokes), 8.5153 (Fourier method).
  EXPECT_NEAR(w.period() * std::sqrt(g / d), 8.5184, 6e-5);
  EXPECT_NEAR(w.period() * std::sqrt(g / d), 8.5153, 1e-3 * 8.5153);
  // Wave speed c/sqrt(gd): 0.9391 (Stokes), 0.9395 (Fourier).
  EXPECT_NEAR(w.celerity() / std::sqrt(g * d), 0.9391, 6e-5);
  EXPECT_NEAR(w.celerity() / std::sqrt(g * d), 0.9395, 1e-3);

  // Surface elevation Fourier coefficients k*eta_j ("E[j]" column of the same file).
  const double E[6] = {0, 1.1085623e-001, 2.7030818e-002, 6.3316832e-003, 2.1243859e-003,
                       6.2180771e-004};
  for (int j = 1; j <= 5; ++j) {
    const double ej = cos_coeff([&](double th) { return k * w.elevation(th / k, 0.0); }, j);
    EXPECT_NEAR(ej, E[j], 1e-7 * std::fabs(E[j])) << "harmonic " << j;  // 8 digits printed
  }
  // Potential coefficients ("B[j]": u = sqrt(g/k) sum_j j B_j cosh(jky)/cosh(jkd) cos(j theta)),
  // checked through the velocity at the bed.
  const double Bp[6] = {0, 1.3411476e-001, 1.5378594e-002, 1.4247651e-003, 3.5681394e-005,
                        -2.3287527e-005};
  const double kd = k * d;
  for (int j = 1; j <= 5; ++j) {
    const double uj = cos_coeff([&](double th) { return w.flow(th / k, -d, 0.0).u; }, j);
    const double expected = std::sqrt(g / k) * j * Bp[j] / std::cosh(j * kd);
    EXPECT_NEAR(uj, expected, 1e-7 * std::fabs(expected)) << "harmonic " << j;
  }
}

TEST(RegularWave, Stokes5FlowMatchesPublishedFlowfield) {
  // Flowfield(Stokes5).res of the same case: y measured from the bed, everything scaled by g, d.
  // Columns used: X/d, y/d, u, v (=w), du/dt, dv/dt, du/dx, du/dy; 4 decimals.
  const RegularWave w(tsai_case());
  const double d = 10.0, g = 9.81, V = std::sqrt(g * d), G = std::sqrt(g / d);
  struct Row {
    double X, y, u, v, ut, vt, ux, uy;
  };
  const Row rows[] = {
      {0.0, 0.0000, 0.1290, 0.0000, 0.0000, 0.0000, 0.0000, 0.0000},
      {0.0, 1.1867, 0.2207, 0.0000, 0.0000, -0.1708, 0.0000, 0.1819},
      {1.0, 0.0000, 0.0801, 0.0000, 0.0814, 0.0000, -0.0867, 0.0000},
      {1.0, 0.5456, 0.0870, 0.0501, 0.0963, -0.0239, -0.1026, 0.0254},
      {2.0, 0.9683, -0.0330, 0.0910, 0.0995, 0.0440, -0.1059, -0.0469},
      {3.0, 0.4517, -0.0849, 0.0194, 0.0400, 0.0199, -0.0425, -0.0212},
      {4.0, 0.8875, -0.1171, 0.0000, 0.0000, 0.0324, 0.0000, -0.0345},
  };
  const double tol = 1e-4;  // table rounding (5e-5) plus a little
  for (const Row& r : rows) {
    const FlowPoint f = w.flow(r.X * d, r.y * d - d, 0.0);
    EXPECT_NEAR(f.u / V, r.u, tol) << "X/d " << r.X << " y/d " << r.y;
    EXPECT_NEAR(f.w / V, r.v, tol) << "X/d " << r.X << " y/d " << r.y;
    EXPECT_NEAR(f.ut / g, r.ut, tol) << "X/d " << r.X << " y/d " << r.y;
    EXPECT_NEAR(f.wt / g, r.vt, tol) << "X/d " << r.X << " y/d " << r.y;
    EXPECT_NEAR(f.ux / G, r.ux, tol) << "X/d " << r.X << " y/d " << r.y;
    EXPECT_NEAR(f.uz / G, r.uy, tol) << "X/d " << r.X << " y/d " << r.y;
  }
}

TEST(RegularWave, Stokes5DeepWaterLimitsOfFentonCoefficients) {
  // kh = 7854. Fenton's Table 1 with S = sech(2kh) -> 0, coth(kh) -> 1:
  //   B22 = 1/2, B31 = -3/8, B42 = 1/3, B44 = 1/3, B53 = 99/128, B55 = 125/384,
  //   C0 = 1, C2 = 1/2, C4 = 1/8,
  //   A11 cosh(kh) -> 1, A31 cosh(kh) -> -1/2, A51 cosh(kh) -> -37/24, A42 cosh(2kh) -> 1/2,
  //   A53 cosh(3kh) -> 1/12, all other A_ij cosh(jkh) -> 0.
  const double lambda = 8.0, H = 0.8;
  const RegularWave w(spec(H, lambda, 10000.0, WaveTheory::Stokes5));
  const double k = w.wavenumber(), e = k * H / 2, g = 9.81;
  const double e2 = e * e, e3 = e2 * e, e4 = e3 * e, e5 = e4 * e;
  const double E[6] = {0,
                       e - 3.0 / 8 * e3 - (99.0 / 128 + 125.0 / 384) * e5,
                       e2 / 2 + e4 / 3,
                       3.0 / 8 * e3 + 99.0 / 128 * e5,
                       e4 / 3,
                       125.0 / 384 * e5};
  for (int j = 1; j <= 5; ++j) {
    const double ej = cos_coeff([&](double th) { return k * w.elevation(th / k, 0.0); }, j);
    EXPECT_NEAR(ej, E[j], 1e-13) << "harmonic " << j;
  }
  EXPECT_NEAR(w.celerity(), std::sqrt(g / k) * (1 + e2 / 2 + e4 / 8), 1e-13);
  // Velocity harmonics at z = -1 m (below the trough): u_j = sqrt(g/k) j a_j e^{jkz}.
  const double z = -1.0, s = std::sqrt(g / k);
  const double U[6] = {0, s * (e - e3 / 2 - 37.0 / 24 * e5) * std::exp(k * z),
                       s * 2 * (e4 / 2) * std::exp(2 * k * z),
                       s * 3 * (e5 / 12) * std::exp(3 * k * z), 0, 0};
  for (int j = 1; j <= 5; ++j) {
    const double uj = cos_coeff([&](double th) { return w.flow(th / k, z, 0.0).u; }, j);
    EXPECT_NEAR(uj, U[j], 1e-13) << "harmonic " << j;
  }
  for (double zz : {-10000.0, -100.0, -1.0, 0.0}) {
    const FlowPoint f = w.flow(0.3, zz, 0.2);
    EXPECT_TRUE(std::isfinite(f.u) && std::isfinite(f.w) && std::isfinite(f.ut) &&
                std::isfinite(f.p_dyn));
  }
}

TEST(RegularWave, Stokes5CrestToTroughIsHeightAndCrestIsSharper) {
  const WaveSpec cases[] = {tsai_case(), spec(0.8, 8.0, 10000.0, WaveTheory::Stokes5),
                            spec(1.0, 8.0, 10.0, WaveTheory::Stokes5)};
  for (const WaveSpec& s : cases) {
    const RegularWave w(s);
    const double crest = w.elevation(0.0, 0.0), trough = w.elevation(s.wavelength / 2, 0.0);
    EXPECT_NEAR(crest - trough, s.height, 1e-6 * s.height);
    EXPECT_GT(crest, 0.5 * s.height * 1.05);  // a Stokes crest is higher than H/2
    EXPECT_GT(trough, -0.5 * s.height * 0.95);
    // Mean water level is the still-water level (zero mean of the cosine series).
    const double k = w.wavenumber();
    EXPECT_NEAR(cos_coeff([&](double th) { return w.elevation(th / k, 0.0); }, 0) / 2, 0.0,
                1e-12);
  }
}

TEST(RegularWave, Stokes5ReducesToAiryForSmallSteepness) {
  // H / lambda = 1e-4: the nonlinear corrections are O(kH/2) = 3e-4 relative.
  for (double h : {8.0, 1000.0}) {
    const double lambda = 40.0, H = 1e-4 * lambda;
    const RegularWave st(spec(H, lambda, h, WaveTheory::Stokes5, Heading::Head, 1.0));
    const RegularWave ai(spec(H, lambda, h, WaveTheory::Airy, Heading::Head, 1.0));
    EXPECT_NEAR(st.period(), ai.period(), 1e-3 * ai.period());
    const double a = H / 2, vscale = a * ai.omega() / std::tanh(ai.wavenumber() * h);
    const double pscale = 1025.0 * 9.81 * a;
    for (double x : {0.0, 3.0, 11.0, 25.0}) {
      EXPECT_NEAR(st.elevation(x, 0.4), ai.elevation(x, 0.4), 1e-3 * a);
      for (double z : {-0.5, -3.0, -7.5}) {
        const FlowPoint fs = st.flow(x, z, 0.4), fa = ai.flow(x, z, 0.4);
        EXPECT_NEAR(fs.u, fa.u, 1e-3 * vscale);
        EXPECT_NEAR(fs.w, fa.w, 1e-3 * vscale);
        EXPECT_NEAR(fs.ut, fa.ut, 1e-3 * vscale * ai.omega());
        EXPECT_NEAR(fs.p_dyn, fa.p_dyn, 1e-3 * pscale);
      }
    }
  }
}

TEST(RegularWave, Stokes5PhaseSpeedIncreasesWithSteepnessInDeepWater) {
  // Deep water: c^2 k / g = (1 + eps^2/2 + eps^4/8)^2 = 1 + eps^2 + eps^4/2 + O(eps^6).
  double prev = 0;
  for (double steep : {0.0, 0.02, 0.05, 0.08, 0.11, 0.14}) {
    const double lambda = 8.0;
    const RegularWave w(spec(steep * lambda, lambda, 5000.0, WaveTheory::Stokes5));
    const double k = w.wavenumber(), e = k * steep * lambda / 2, c = w.celerity();
    const double ratio = c * c * k / 9.81;
    EXPECT_NEAR(ratio, 1 + e * e + std::pow(e, 4) / 2, 0.2 * std::pow(e, 6) + 1e-14);
    EXPECT_GT(c, prev);
    prev = c;
  }
}

TEST(RegularWave, Stokes5FlowIsIncompressibleIrrotationalAndDerivativesMatchFiniteDifferences) {
  const RegularWave w(spec(1.0, 12.0, 6.0, WaveTheory::Stokes5, Heading::Head, 0.5));
  const double t = 0.8, hx = 1e-5, ht = 1e-5;
  for (double x : {-3.0, 0.0, 2.2, 7.0})
    for (double z : {-5.5, -2.0, -0.6}) {
      const FlowPoint f = w.flow(x, z, t);
      const double gs = std::fabs(f.ux) + std::fabs(f.uz) + std::fabs(f.wx) + 1e-3;
      EXPECT_NEAR(f.ux + f.wz, 0.0, 1e-6 * gs);
      EXPECT_NEAR(f.uz - f.wx, 0.0, 1e-6 * gs);
      const FlowPoint xp = w.flow(x + hx, z, t), xm = w.flow(x - hx, z, t);
      const FlowPoint zp = w.flow(x, z + hx, t), zm = w.flow(x, z - hx, t);
      const FlowPoint tp = w.flow(x, z, t + ht), tm = w.flow(x, z, t - ht);
      EXPECT_NEAR(f.ux, (xp.u - xm.u) / (2 * hx), 1e-6 * gs);
      EXPECT_NEAR(f.wx, (xp.w - xm.w) / (2 * hx), 1e-6 * gs);
      EXPECT_NEAR(f.uz, (zp.u - zm.u) / (2 * hx), 1e-6 * gs);
      EXPECT_NEAR(f.wz, (zp.w - zm.w) / (2 * hx), 1e-6 * gs);
      const double as = std::fabs(f.ut) + std::fabs(f.wt) + 1e-3;
      EXPECT_NEAR(f.ut, (tp.u - tm.u) / (2 * ht), 1e-6 * as);
      EXPECT_NEAR(f.wt, (tp.w - tm.w) / (2 * ht), 1e-6 * as);
    }
}

TEST(RegularWave, Stokes5SurfaceConditionsHoldToFifthOrder) {
  // At z = eta the total pressure p = p_dyn - rho g eta must vanish and the surface must move
  // with the fluid (eta_t + u eta_x = w). A 5th-order theory leaves O(eps^6) residuals, so
  // halving H must shrink them ~2^6 = 64-fold (a wrong coefficient would leave O(eps^2..5)).
  // Deep water, H/lambda = 0.08 (eps = 0.25) and the published case (eps = 0.118, kh = pi/4).
  const WaveSpec cases[] = {spec(0.64, 8.0, 50.0, WaveTheory::Stokes5, Heading::Head),
                            tsai_case()};
  for (WaveSpec s : cases) {
    const RegularWave w(s);
    const double rgH = s.rho * s.g * s.height;
    const double p1 = max_surface_pressure(w), k1 = max_surface_kinematic(w);
    // Tsai's surface-pressure check for the published case is <= 1e-3 g d, i.e. 3.3e-3 rho g H
    // (we get 3.0e-3 there and 7.5e-4 in the deep case); the kinematic residual is 2.7% resp.
    // 0.8% of the orbital velocity omega H/2 (it involves eta_x, dominated by high harmonics).
    EXPECT_LT(p1, 4e-3 * rgH);
    EXPECT_LT(k1, 0.035 * w.omega() * s.height / 2);
    s.height /= 2;
    const RegularWave w2(s);
    const double p2 = max_surface_pressure(w2), k2 = max_surface_kinematic(w2);
    EXPECT_GT(p1 / p2, 40.0);
    EXPECT_LT(p1 / p2, 100.0);
    EXPECT_GT(k1 / k2, 40.0);
    EXPECT_LT(k1 / k2, 100.0);
  }
}

// ---------------------------------------------------------------------------------------------
// Clamping, still water, bad input

TEST(RegularWave, PointsAboveSurfaceUseSurfaceValuesAndBelowBedUseBedValues) {
  for (WaveTheory th : {WaveTheory::Airy, WaveTheory::Stokes5}) {
    const RegularWave w(spec(1.0, 20.0, 5.0, th, Heading::Head));
    for (double x : {0.0, 4.0, 10.0}) {
      const double eta = w.elevation(x, 0.2);
      const FlowPoint s = w.flow(x, eta, 0.2), a = w.flow(x, eta + 3.0, 0.2);
      EXPECT_EQ(a.u, s.u);
      EXPECT_EQ(a.w, s.w);
      EXPECT_EQ(a.ut, s.ut);
      EXPECT_EQ(a.uz, s.uz);
      EXPECT_EQ(a.p_dyn, s.p_dyn);
      const FlowPoint b = w.flow(x, -5.0, 0.2), bb = w.flow(x, -9.0, 0.2);
      EXPECT_EQ(bb.u, b.u);
      EXPECT_EQ(bb.p_dyn, b.p_dyn);
      EXPECT_NEAR(b.w, 0.0, 1e-14);  // no flow through the bed
    }
  }
}

TEST(RegularWave, StillWaterGivesZeroElevationAndFlow) {
  for (WaveTheory th : {WaveTheory::Airy, WaveTheory::Stokes5}) {
    const RegularWave w(spec(0.0, 8.0, 10.0, th));
    const double k = w.wavenumber();
    EXPECT_NEAR(w.period(), 2 * kPi / std::sqrt(9.81 * k * std::tanh(k * 10.0)), 1e-12);
    for (double x : {0.0, 1.3, 5.0})
      for (double z : {-10.0, -2.0, 0.0, 1.0}) {
        EXPECT_EQ(w.elevation(x, 0.7), 0.0);
        const FlowPoint f = w.flow(x, z, 0.7);
        for (double v : {f.u, f.w, f.ut, f.wt, f.ux, f.uz, f.wx, f.wz, f.p_dyn}) EXPECT_EQ(v, 0.0);
      }
  }
}

namespace {
void expect_throw_naming(const WaveSpec& s, const std::string& field) {
  try {
    RegularWave w(s);
    ADD_FAILURE() << "no exception for " << field;
  } catch (const std::invalid_argument& e) {
    const std::string msg = e.what();
    EXPECT_NE(msg.find(field), std::string::npos) << msg;
    EXPECT_EQ(msg.find('\n'), std::string::npos) << msg;
  }
}
}  // namespace

TEST(RegularWave, InvalidInputThrowsNamingTheField) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double inf = std::numeric_limits<double>::infinity();
  for (double H : {-1.0, nan, inf, 1.2 /* > 0.142 * 8 = 1.136 */})
    expect_throw_naming(spec(H, 8.0, 10.0), "wave.height");
  for (double L : {0.0, -3.0, 0.4, 1001.0, nan, inf})
    expect_throw_naming(spec(0.0, L, 10.0), "wave.wavelength");
  for (double h : {0.0, -1.0, 0.4, 10001.0, nan})
    expect_throw_naming(spec(0.0, 8.0, h), "wave.depth");
  WaveSpec s = spec(0.1, 8.0, 10.0);
  s.rho = 0.0;
  expect_throw_naming(s, "wave.rho");
  s.rho = nan;
  expect_throw_naming(s, "wave.rho");
  s = spec(0.1, 8.0, 10.0);
  s.g = -9.81;
  expect_throw_naming(s, "wave.g");
  s.g = nan;
  expect_throw_naming(s, "wave.g");
  s = spec(0.1, 8.0, 10.0);
  s.x_crest0 = nan;
  expect_throw_naming(s, "wave.x_crest0");

  // The message quotes the breaking limit to 6 digits, and the value it prints is itself
  // accepted: at 8 m in 10 m of water the limit is 1.1359997 m, printed "= 1.136", which was
  // refused until session 23 (probe).
  auto quoted_limit = [](const WaveSpec& w) {
    try {
      RegularWave r(w);
    } catch (const std::invalid_argument& e) {
      const std::string m = e.what();
      const auto p = m.rfind("= "), q = m.rfind(']');
      if (p != std::string::npos && q != std::string::npos && q > p) return std::stod(m.substr(p + 2, q - p - 2));
    }
    return std::nan("");
  };
  const double quoted = quoted_limit(spec(-1.0, 8.0, 10.0));
  EXPECT_EQ(quoted, 1.136);
  EXPECT_NO_THROW(RegularWave(spec(quoted, 8.0, 10.0)));
  expect_throw_naming(spec(1.1360012, 8.0, 10.0), "wave.height");  // above the printed limit
  // Where 6 digits round up by nearly 5e-6 (review): 9.515 m in 10 m of water, printed 1.35113.
  const double quoted2 = quoted_limit(spec(-1.0, 9.515, 10.0));
  EXPECT_EQ(quoted2, 1.35113);
  EXPECT_NO_THROW(RegularWave(spec(quoted2, 9.515, 10.0)));
  // Breaking limit is inclusive and depends on depth through tanh(kh).
  EXPECT_NO_THROW(RegularWave(spec(0.142 * 8.0, 8.0, 1000.0)));  // tanh(kh) == 1 exactly
  const double k = 2 * kPi / 100.0, lim = 0.142 * std::tanh(k * 3.0) * 100.0;
  EXPECT_NO_THROW(RegularWave(spec(0.999 * lim, 100.0, 3.0)));
  expect_throw_naming(spec(1.001 * lim, 100.0, 3.0), "wave.height");
}

TEST(RegularWave, Stokes5RejectsHeightsWhereTheSeriesIsInvalid) {
  // lambda = 100 m in 2 m of water (kh = 0.126): Stokes-Ursell number for H = 1 m is ~16, far
  // beyond the 0.5 limit; Airy accepts it (it is below breaking).
  EXPECT_NO_THROW(RegularWave(spec(1.0, 100.0, 2.0, WaveTheory::Airy)));
  expect_throw_naming(spec(1.0, 100.0, 2.0, WaveTheory::Stokes5), "wave.height");
  try {
    RegularWave w(spec(1.0, 100.0, 2.0, WaveTheory::Stokes5));
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("Stokes5"), std::string::npos) << e.what();
    // The largest usable height it quotes (rounded down) is accepted.
    const std::string m = e.what();
    const auto p = m.find("in [0, "), q = m.find("] m", p);
    ASSERT_NE(p, std::string::npos) << m;
    EXPECT_NO_THROW(RegularWave(spec(std::stod(m.substr(p + 7, q - p - 7)), 100.0, 2.0, WaveTheory::Stokes5))) << m;
  }
  // Just inside the quoted limit is accepted: H <= (kh)^3 / k = 0.0315 m here.
  const double k = 2 * kPi / 100.0, hmax = std::pow(k * 2.0, 3) / k;
  EXPECT_NO_THROW(RegularWave(spec(0.99 * hmax, 100.0, 2.0, WaveTheory::Stokes5)));
  // Near kh = 1 the breaking-limit wave has spurious trough bumps in the 5th-order series.
  const double k1 = 2 * kPi / 10.0, hb = 0.142 * std::tanh(k1 * 1.6) * 10.0;
  expect_throw_naming(spec(0.99 * hb, 10.0, 1.6, WaveTheory::Stokes5), "wave.height");
}
