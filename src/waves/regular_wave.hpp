#pragma once
#include <cmath>

#include "core/fast_math.hpp"
// Regular (monochromatic) progressive water waves: linear Airy and Fenton's 5th-order Stokes.
//
// Frame and sign conventions (shared by the whole project):
//   * Earth-fixed x points in the vessel's direction of travel (forward), z points up, z = 0 is the
//     still-water level, the sea bed is at z = -depth.
//   * Head seas: waves travel toward -x (the vessel sails into them). Following seas: toward +x.
//   * Phase: the wave crest passes x = x_crest0 at t = 0.
// All quantities SI: m, s, m/s, m/s^2, Pa (dynamic pressure, i.e. total pressure minus the
// hydrostatic rho*g*(-z) part and the atmospheric pressure).
#include <stdexcept>

namespace wavecat {

enum class WaveTheory { Airy, Stokes5 };
enum class Heading { Head, Following };
/// "head" / "following": the CLI's --heading words, the sweep CSV's heading column.
inline const char* heading_name(Heading h) { return h == Heading::Head ? "head" : "following"; }

/// What the user asks for. Wave height is crest-to-trough (H = 2 * amplitude for Airy).
struct WaveSpec {
  double height = 0.0;        ///< H, m; 0 means still water (valid)
  double wavelength = 8.0;    ///< lambda, m
  double depth = 10.0;        ///< water depth h, m (finite depth dispersion)
  WaveTheory theory = WaveTheory::Airy;
  Heading heading = Heading::Head;
  double x_crest0 = 0.0;      ///< x of a crest at t = 0, m
  double rho = 1025.0;        ///< water density, kg/m^3
  double g = 9.81;            ///< gravity, m/s^2
};

/// Flow quantities of the incident wave at one earth-fixed point and time.
struct FlowPoint {
  double u = 0, w = 0;          ///< velocity (x, z), m/s
  double ut = 0, wt = 0;        ///< local acceleration du/dt, dw/dt at the fixed point, m/s^2
  double ux = 0, uz = 0;        ///< velocity gradient du/dx, du/dz, 1/s
  double wx = 0, wz = 0;        ///< velocity gradient dw/dx, dw/dz, 1/s
  double p_dyn = 0;             ///< dynamic pressure, Pa (p - p_atm + rho*g*z)
};

/// An immutable regular wave. Construct with RegularWave(spec); throws std::invalid_argument with a
/// one-line message naming the field and its allowed range for bad input (negative/NaN height,
/// wavelength <= 0 or > 1000 m, depth <= 0, H/lambda above the breaking limit 0.142*tanh(kh), ...).
class RegularWave {
 public:
  explicit RegularWave(const WaveSpec& spec);

  const WaveSpec& spec() const { return spec_; }
  double wavenumber() const { return k_; }      ///< k = 2 pi / lambda, rad/m
  double omega() const { return omega_; }       ///< absolute angular frequency, rad/s
  double period() const { return 2.0 * 3.14159265358979323846 / omega_; }  ///< s
  double celerity() const { return omega_ / k_; }  ///< phase speed magnitude, m/s
  /// Direction of propagation along x: -1 for head seas, +1 for following seas.
  double direction() const { return dir_; }
  /// Encounter angular frequency for a vessel moving at speed U (m/s) along +x, rad/s.
  double encounter_omega(double U) const { return omega_ - dir_ * k_ * U; }

  /// Free-surface elevation eta(x, t), m.
  double elevation(double x, double t) const;
  /// Velocity, acceleration, gradient and dynamic pressure at (x, z, t). For z above the local
  /// free surface the values are those at the free surface (no extrapolation above the crest);
  /// for z below the sea bed those at the bed.
  FlowPoint flow(double x, double z, double t) const;
  /// flow() at the n equally spaced points (x0 + i dx, z0 + i dz), i = 0..n-1, handed to
  /// f(i, const FlowPoint&) in order. Same values as n calls of flow() (to round-off), but the
  /// phase and depth factors advance by recurrence: one sin/cos and one exp for the whole line.
  /// Defined here so that f is inlined and the fields it does not read are never computed.
  template <class F>
  void sweep_line(double x0, double z0, double dx, double dz, int n, double t, F&& f) const {
    if (n <= 0) return;
    const double th0 = kdir_ * x0 - phase0_ - omega_ * t, dth = kdir_ * dx;
    double c, s, dc, ds;
    fast_sincos(th0, s, c);
    fast_sincos(dth, ds, dc);
    double E = std::exp(k_ * z0);
    const double dE = std::exp(k_ * dz);
    // Image term exp(-k(z + 2h)) = q / E by the inverse recurrence (no division per point).
    double Fi = deep_ ? 0.0 : q_ / E;
    const double dFi = deep_ ? 1.0 : 1.0 / dE;
    for (int i = 0; i < n; ++i) {
      const double z = z0 + i * dz;
      f(i, nharm_ == 1 ? airy_at(c, s, z, E, Fi) : flow_at(c, s, z, E));
      const double cn = c * dc - s * ds;
      s = s * dc + c * ds;
      c = cn;
      E *= dE;
      Fi *= dFi;
    }
  }
  /// The fields of the hull strips, as arrays: at the points (x0 + i dx, za0 + i dza) the
  /// dynamic pressure, vertical velocity and its time and x/z derivatives, and at
  /// (x0 + i dx, zb0 + i dzb) du/dt, each times `scale` (the wave ramp), for i = 0..n-1 and up to
  /// the next multiple of 4 (padding: finite values, ignored). Same values as sweep_two_depths
  /// times scale to round-off (the Airy kinematics of four points at a time do airy_at's
  /// operations, but the phase and depth factors advance four points per step, in four
  /// interleaved recurrences; tests/test_hull_strips.cpp bounds the difference). Stokes 5th order
  /// goes through sweep_two_depths. The arrays must hold n rounded up to a multiple of 4.
  /// `b_exp` (optional): exp(k zb0) and exp(k dzb) when the caller keeps them (the hull's rest-
  /// depth line is fixed for a model), saving two exp per call; the same values either way.
  void strip_sweep(double x0, double dx, double za0, double dza, double zb0, double dzb, int n,
                   double t, double scale, double* p_dyn, double* w, double* wt, double* wx,
                   double* wz, double* ut_b, const double* b_exp = nullptr) const;
  /// Two lines of points at the same x positions (x0 + i dx) and different depths (za0 + i dza,
  /// zb0 + i dzb), handed to f(i, const FlowPoint& at_a, const FlowPoint& at_b): one phase
  /// recurrence for both (the hull strips' sampling points and their depths at rest).
  template <class F>
  void sweep_two_depths(double x0, double dx, double za0, double dza, double zb0, double dzb, int n,
                        double t, F&& f) const {
    if (n <= 0) return;
    const double th0 = kdir_ * x0 - phase0_ - omega_ * t, dth = kdir_ * dx;
    double c, s, dc, ds;
    fast_sincos(th0, s, c);
    fast_sincos(dth, ds, dc);
    double Ea = std::exp(k_ * za0), Eb = std::exp(k_ * zb0);
    const double dEa = std::exp(k_ * dza), dEb = std::exp(k_ * dzb);
    double Fa = deep_ ? 0.0 : q_ / Ea, Fb = deep_ ? 0.0 : q_ / Eb;
    const double dFa = deep_ ? 1.0 : 1.0 / dEa, dFb = deep_ ? 1.0 : 1.0 / dEb;
    for (int i = 0; i < n; ++i) {
      const double za = za0 + i * dza, zb = zb0 + i * dzb;
      if (nharm_ == 1) f(i, airy_at(c, s, za, Ea, Fa), airy_at(c, s, zb, Eb, Fb));
      else f(i, flow_at(c, s, za, Ea), flow_at(c, s, zb, Eb));
      const double cn = c * dc - s * ds;
      s = s * dc + c * ds;
      c = cn;
      Ea *= dEa;
      Eb *= dEb;
      Fa *= dFa;
      Fb *= dFb;
    }
  }

 private:
  /// Airy (nharm_ == 1) case of flow_at: its j = 1 term written out (without the harmonic
  /// bookkeeping). F_unclamped = exp(-k(z + 2h)) when known together with E_unclamped (line
  /// sweeps keep both by recurrence), or < 0 to have it computed.
  FlowPoint airy_at(double c1, double s1, double z, double E_unclamped,
                    double F_unclamped = -1.0) const {
    const double eta = eta_amp_[1] * c1;
    double E = E_unclamped, F = F_unclamped;
    if (z > eta || z < -spec_.depth || E <= 0.0) {
      if (z > eta) z = eta;
      if (z < -spec_.depth) z = -spec_.depth;
      E = std::exp(k_ * z);
      F = -1.0;
    }
    if (F < 0.0) F = deep_ ? 0.0 : q_ / E;
    const double ch = (E + F) * den_[1], sh = (E - F) * den_[1];
    const double va = vel_amp_[1], ja = jvel_amp_[1];
    FlowPoint p = kinematics(va * ch * c1, va * sh * s1, -(ja * ch * s1), ja * sh * c1);
    p.p_dyn = p_lin_ * ch * c1;
    return p;
  }
  /// Velocity, acceleration and gradients from the velocity along the propagation direction U,
  /// the vertical one W and their phase derivatives (p_dyn left to the caller). dU/dz =
  /// k dW/dtheta and dW/dz = -k dU/dtheta (potential flow); d theta/dx = k dir, d theta/dt =
  /// -omega; u = dir U, w = W.
  FlowPoint kinematics(double U, double W, double Uth, double Wth) const {
    FlowPoint p;
    p.u = dir_ * U;
    p.w = W;
    p.ut = -omega_ * dir_ * Uth;
    p.wt = -omega_ * Wth;
    p.ux = k_ * Uth;
    p.uz = kdir_ * Wth;
    p.wx = kdir_ * Wth;
    p.wz = -k_ * Uth;
    return p;
  }
  /// Kinematics from the fundamental phase (cos, sin) at depth z; E_unclamped = exp(k z) when
  /// known (z inside the fluid), or <= 0 to have it computed.
  FlowPoint flow_at(double c1, double s1, double z, double E_unclamped) const;
  WaveSpec spec_;
  double k_ = 0, omega_ = 0, dir_ = -1;
  // Stokes 5th-order coefficients (Fenton 1985), filled by the constructor when theory==Stokes5.
  double eps_ = 0;              // expansion parameter k*H/2 (exact in Fenton's form, see .cpp)
  double A_[6][6] = {};         // velocity potential coefficients A_ij (1-based use)
  double B_[6][6] = {};         // elevation: k*eta = sum_ij B_[i][j] eps^i cos(j theta)
  double c_ = 0;                // phase speed with zero mean Eulerian current, m/s
  double bernoulli_r_ = 0;      // Bernoulli constant R in the wave frame, measured from the bed

  // Precomputed series used by elevation()/flow() for both theories (Airy uses j = 1 only).
  // With theta the phase, ch_j(z) = cosh(jk(z+h))/cosh(jkh), sh_j(z) = sinh(jk(z+h))/cosh(jkh):
  //   eta = sum_j eta_amp_[j] cos(j theta)
  //   U   = sum_j vel_amp_[j] ch_j(z) cos(j theta)   (velocity along the propagation direction)
  //   W   = sum_j vel_amp_[j] sh_j(z) sin(j theta)
  int nharm_ = 1;               // number of harmonics (1 Airy, 5 Stokes5)
  double eta_amp_[6] = {};      // m
  double vel_amp_[6] = {};      // m/s
  double jvel_amp_[6] = {};     // j * vel_amp_[j], m/s
  double den_[6] = {};          // 1 / (1 + exp(-2 j k h))
  double q_ = 0;                // exp(-2 k h)
  bool deep_ = false;           // k h > 300: the exp(-k(z+2h)) image terms are negligible
  double p_lin_ = 0;            // Airy: rho g H/2, Pa
  double bern0_ = 0;            // Stokes5: R - g h - c^2/2, m^2/s^2 (pressure constant)
  double phase0_ = 0;           // k * dir * x_crest0
  double kdir_ = 0;             // k * dir
};

}  // namespace wavecat
