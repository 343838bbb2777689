#pragma once
// Quasi-steady force coefficients of a finite-span NACA 0012 foil over the full +-180 deg range.
// This is the one place to change the foil lift/drag model; sim/dynamics.cpp only turns the
// coefficients into forces at the foil's quarter chord.
//
// Model (all angles in rad):
//  * 2-D section: naca0012_section() (a sourced wind-tunnel polar through 180 deg).
//  * Finite span, lifting line: the effective angle alpha_e solves
//        alpha_e + g(alpha) k_L cl_2D(alpha_e) = alpha,   g = cos^2(alpha) / (pi e AR),
//    i.e. the induced angle alpha_i = alpha - alpha_e of Prandtl's lifting line, faded out toward
//    90 deg where the wake is a bluff-body wake, not a trailing vortex sheet. Solved with five
//    fixed-slope Newton steps, so the result is a smooth function of alpha.
//  * Post-stall: the 2-D coefficients are scaled by s = 1 - (1 - r) sin^2(alpha), with
//    r = C_Dmax,3D / C_Dmax,2D and C_Dmax,3D = 1.11 + 0.018 AR (Viterna & Corrigan 1982), so the
//    flat-plate normal force of a low aspect-ratio wing is ~1.15 rather than the 2-D ~2.
//  * Induced drag cd_i = cl tan(alpha_i).
//  * Spanwise spread of stall (optional, FoilModelParams::stall_spread): a low aspect-ratio wing
//    does not stall along its whole span at once. The tip vortices wash the outer sections down,
//    so the local effective angle varies along the span and the sections stall one after another
//    as alpha grows; measured CL(alpha) of AR ~2 wings has a broad, rounded maximum where the 2-D
//    section drops abruptly (e.g. Torres & Mueller 2004, AIAA J. 42(5); Prandtl's lifting line
//    with one effective angle cannot show this). Modelled as the average of the lifting-line
//    coefficients over a Gaussian distribution of local angles with standard deviation
//    stall_spread, applied to the table (a periodic convolution in alpha) to cl, cd, cm and
//    alpha_e. Attached flow is nearly unchanged (cl/alpha at small angles +0.24 % at 5 deg,
//    from the curvature of the polar toward stall); attached_slope() and the separation point's
//    reference slope stay those of the lifting-line polar. 0 = off, the lifting-line polar.
#include <algorithm>
#include <cmath>
#include <memory>
#include <vector>

#include "hydro/naca0012_polar.hpp"

namespace wavecat {

class FoilCoefficientTable;

struct FoilModelParams {
  double aspect_ratio = 2.29;    ///< span / chord of one foil
  double span_efficiency = 0.9;  ///< e
  double lift_factor = 1.0;      ///< k_L, multiplier on lift (calibration)
  double drag_factor = 1.0;      ///< k_D, multiplier on section drag (calibration)
  /// Test model: 2-D thin-airfoil theory, cl = 2 pi alpha, cd = cm = 0, no finite-span effects.
  bool thin_airfoil = false;
  /// When set (the simulator sets it, see foil_coefficient_table), circulatory_force reads the
  /// coefficients from this table instead of solving the lifting line at every call.
  std::shared_ptr<const FoilCoefficientTable> table;
  /// Standard deviation of the spanwise spread of local angle of attack, rad (see the header
  /// comment; table only, 0 = off).
  double stall_spread = 0.0;
};

struct FoilCoefficients {
  double cl = 0, cd = 0, cm = 0;  ///< cm about c/4, positive nose-up
  double alpha_effective = 0;     ///< rad
  /// Static trailing-edge separation point f_s (1 = attached, 0 = fully separated) by Kirchhoff's
  /// relation, from the table only (1 from finite_span_coefficients). See SeparationLag.
  double separation = 1.0;
};

FoilCoefficients finite_span_coefficients(double alpha, const FoilModelParams& p);

/// finite_span_coefficients() tabulated once over alpha in [-pi, pi] at 0.1 deg spacing and read
/// by monotone cubic Hermite (PCHIP) interpolation. The exact function costs six section
/// evaluations (a sin/cos pair and a cubic each) per call and was ~20 % of a right-hand side;
/// the table agrees with it to within 2e-4 where it is smooth and, at the stall break where the
/// lifting-line solution drops by 0.6 in cl within 0.3 deg, stays between its neighbouring
/// values (tested). Both are far inside the polar's own uncertainty. With stall_spread > 0 the
/// node values of cl, cd, cm and alpha_e are the Gaussian average over alpha (periodic
/// convolution on the 0.1 deg grid, kernel to +-3 sigma), and f_s is formed from the averaged
/// cl. Throws std::invalid_argument for a negative or non-finite stall_spread.
class FoilCoefficientTable {
 public:
  explicit FoilCoefficientTable(const FoilModelParams& p);
  FoilCoefficients operator()(double alpha) const;  ///< alpha in rad, any value (wrapped)
  /// Small-angle (attached-flow) lift slope of the finite foil, 1/rad.
  double attached_slope() const { return slope_; }
  static constexpr int kIntervals = 3600;

 private:
  struct Node { double v[5], d[5]; };  // cl, cd, cm, alpha_e, f_s and their alpha-derivatives
  double slope_ = 0.0;
  std::vector<Node> nodes_;
};

/// The table for these parameters, built on first use and shared (thread-safe cache of at most
/// 256 tables; a model keeps its table alive through FoilModelParams::table).
std::shared_ptr<const FoilCoefficientTable> foil_coefficient_table(const FoilModelParams& p);

/// Quasi-steady circulatory force on a foil in the vertical plane.
struct FoilForce {
  double fx = 0, fz = 0;  ///< earth-frame force, N (lift perpendicular to the force-direction flow D, drag along it; D = W unless given)
  double cl_attached = 0; ///< attached-flow lift coefficient slope * alpha (table only), -
  double separation = 1;  ///< static separation point f_s at alpha (table only), -
  double lx = 0, lz = 0;  ///< lift force per unit lift coefficient (q S e_L), N
  double dx = 0, dz = 0;  ///< drag force per unit drag coefficient (q S e_D, along D), N
  /// pi e AR, or 0 for thin-airfoil theory (no induced angle): the lifting-line induced-angle
  /// factor is kappa = cos^2(alpha) / (pi e AR), alpha_i ~ kappa c_L, formed in
  /// add_lift_increment, its only user (the shipped quasi-steady model never needs it, and the
  /// std::cos it took here was ~2 % of a right-hand side).
  double kappa_denominator = 0;
  double cl = 0;          ///< quasi-steady lift coefficient used in (fx, fz), -
  double speed = 0;       ///< |W|, m/s
  double moment = 0;      ///< about the quarter chord, N m, positive about +y (nose DOWN)
  double alpha = 0;       ///< angle of attack, rad

  /// Force of an unsteady model's lift increment dcl (lagged circulation, dynamic stall, vortex
  /// lift), N: dcl q S e_L plus the change of induced drag it brings. Lifting-line circulation
  /// acts perpendicular to the downwashed inflow, so the induced drag is that of the TOTAL lift,
  /// c_Di = c_L tan(kappa c_L) >= 0; the increment adds c_Dt(cl + dcl) - c_Dt(cl) along e_D (zero
  /// for dcl = 0, and the total stays ~ c_L,tot tan(kappa c_L,tot), never a thrust). kappa c_L is
  /// the quasi-steady induced angle exactly at small angles and approximately beyond (0.99 of it
  /// at 8 deg, 0.91 at 30, 0.82 at 45 deg: the post-stall scaling of finite_span_coefficients).
  /// The vortex lift, physically a chord-normal force, would add ~dcl tan(alpha) more. Until session
  /// 12 the increment went along e_L alone: the lagged lift of Wagner/Jones then kept the induced
  /// drag of the larger quasi-steady lift, and a towed bow foil made -0.6 N against +12.2 N
  /// quasi-steady (0.15 m / 8 m at 0.5 m/s; now +4.0 N, 0.33 x: Garrick's ~0.3 at k ~ 1.6).
  void add_lift_increment(double dcl, double& fx_out, double& fz_out) const {
    const double ct = cl + dcl;
    const double ca = std::cos(alpha);
    const double kappa = kappa_denominator > 0.0 ? ca * ca / kappa_denominator : 0.0;
    const double dcd = ct * std::tan(kappa * ct) - cl * std::tan(kappa * cl);
    fx_out += dcl * lx + dcd * dx;
    fz_out += dcl * lz + dcd * dz;
  }
};

/// Force on a foil of planform area `area` (m^2) and chord `chord` (m) whose chord (toward the
/// leading edge) points along the earth unit vector (chord_x, chord_z), in a relative flow W
/// (velocity of the water relative to the foil, earth frame, m/s). alpha = atan2(n.W, -e_c.W)
/// with n the foil normal (chord rotated +90 deg toward +z for a level foil).
FoilForce circulatory_force(double Wx, double Wz, double chord_x, double chord_z, double area,
                            double chord, double rho, const FoilModelParams& p);

/// The same with the force oriented on a second relative flow D (earth frame, m/s): lift
/// perpendicular to D, drag along it, while the angle of attack, the coefficients and the dynamic
/// pressure stay those of W. With coef.foil_force_midchord = 1 (the built-in default since
/// session 17, and the shipped calibration), sim/dynamics.cpp passes W at the 3/4 chord
/// (Pistolesi: with C(k) = 1 the circulation is set by the incidence there) and D at the
/// mid-chord (0, the model of sessions 1-15, passes D = W): the bound circulation
/// feels the Kutta-Joukowski force rho Gamma x V with the flow relative to the plate's centre,
/// where Kirchhoff's impulse (the added-mass forces) is formed too. Then the chordwise force of
/// lift plus Kirchhoff's term -m33 theta' v_n is Garrick's leading-edge suction, 2 pi rho b w_mid^2
/// per unit span (Garrick 1936, C = 1), and an ideal-fluid foil heaving and pitching at
/// quasi-steady C = 1 converts its input power into thrust power at efficiency 1. With lift
/// perpendicular to the 3/4-chord flow (D = W, the form above and the model of sessions 1-15)
/// the chordwise force carries an extra m33 theta' Q (Q the 3/4-chord normal velocity): an ideal
/// foil then takes energy from still water at some phases (efficiency up to 1.19 at 0.83 m/s and
/// 3.4 rad/s; physics review, session 16), +6 N of the session-15 fit's 47 N thrust at
/// 0.25 m / 8 m and +16-17 N at 0.3-0.5 m/s (README, "The foils' chordwise force").
/// attached_weight (0-1; coef.foil_force_attached_only, an experimental switch, 0 in the shipped
/// set): the suction argument holds for attached flow only; a separated plate's pressure force
/// stays normal to its chord. With w > 0, D is moved back toward W by the separated fraction of
/// the static polar, D = W + (1 - w (1 - f_s)) (D - W) (session-16 review).
FoilForce circulatory_force(double Wx, double Wz, double Dx, double Dz, double chord_x,
                            double chord_z, double area, double chord, double rho,
                            const FoilModelParams& p, double attached_weight = 0.0);

/// Dynamic stall by a lagged separation point (the trailing-edge separation part of the
/// Leishman-Beddoes model, in the first-order form of Goman & Khrabrov 1994). Kirchhoff's flat
/// plate relation cl = cl_att ((1 + sqrt f) / 2)^2 maps the static polar to a static separation
/// point f_s(alpha). The pressure distribution, and with it the separation, responds to a lagged
/// angle alpha_p (Leishman-Beddoes' leading-edge pressure lag, T_p = 1.7 semi-chords), and the
/// separation point lags behind its static value at that angle:
///     d alpha_p/dt = (alpha - alpha_p) / tau_p,   tau_p = T_p c / (2 U),
///     df/dt = (f_s(alpha_p) - f) / tau,           tau = T_f c / (2 U),
/// and the lift changes by  dcl = cl_att [K(f) - K(f_s(alpha))],  K(f) = ((1 + sqrt f) / 2)^2.
/// In steady flow f = f_s and the static polar is recovered exactly; a foil pitching up through
/// stall keeps attached lift for a while (stall delay, lift overshoot), and reattaches late on
/// the way down (hysteresis). Applied for |alpha| <= 30 deg and faded out by 40 deg: beyond that
/// the flow is a bluff-body wake that Kirchhoff's relation does not describe. Vortex shedding
/// and its lift/moment peak are not modelled, and only the lift changes: section drag and moment
/// stay at their static (at stall: separated) values, so a foil whose flow is still attached
/// keeps the static post-stall pressure drag, and one whose flow is still separated below stall
/// keeps the attached section drag. The induced drag follows the lagged lift (FoilForce::
/// add_lift_increment), so a lift deficit also lowers the drag: with the separation drag that
/// Leishman-Beddoes give (the loss of the chordwise suction, drag toward c_N sin alpha) left out,
/// a foil just released with separated flow has less drag than an attached one. Leishman-Beddoes
/// also restore the chordwise suction (eta cl_att alpha sqrt f) when attached; that is left out
/// too. Both are open for this variant (not the shipped model).
struct SeparationLag {
  static double kirchhoff(double f) {
    const double r = 0.5 * (1.0 + std::sqrt(std::clamp(f, 0.0, 1.0)));
    return r * r;
  }
  /// Weight of the model at angle of attack alpha (rad, any sign): 1 to 30 deg, cosine fade to 0
  /// at 40 deg.
  static double weight(double alpha) {
    constexpr double a0 = 30.0 * M_PI / 180.0, a1 = 40.0 * M_PI / 180.0;
    const double a = std::abs(alpha);
    if (a <= a0) return 1.0;
    if (a >= a1) return 0.0;
    return 0.5 * (1.0 + std::cos(M_PI * (a - a0) / (a1 - a0)));
  }
  /// Lift coefficient increment over the static polar for separation state f, -.
  static double lift_increment(double cl_attached, double f, double f_static, double alpha) {
    return weight(alpha) * cl_attached * (kirchhoff(f) - kirchhoff(f_static));
  }
  static constexpr double kTp = 1.7;  ///< pressure lag T_p, semi-chords (NACA 0012)
  /// df/dt, 1/s; speed floored at 0.05 m/s so the lag stays finite at rest.
  static double rate(double f, double f_static, double speed, double chord, double T_f) {
    return (f_static - f) * 2.0 * std::max(speed, 0.05) / (T_f * chord);
  }
  /// d alpha_p / dt, rad/s; the difference is wrapped so reversed flow (alpha through +-180 deg)
  /// is followed the short way.
  /// (std::remainder only when the difference is outside [-pi, pi], where it returns the
  /// difference itself: the same bits, without the ~3 % of a right-hand side the call cost.)
  static double angle_rate(double alpha_p, double alpha, double speed, double chord) {
    double d = alpha - alpha_p;
    if (!(std::abs(d) <= M_PI)) d = std::remainder(d, 2.0 * M_PI);
    return d * 2.0 * std::max(speed, 0.05) / (kTp * chord);
  }
};

/// Leading-edge-vortex lift of dynamic stall, in the spirit of the vortex-lift part of the
/// Leishman-Beddoes model (1989; T_v = 6 semi-chords for a NACA 0012). When separation spreads
/// faster than the flow can settle, the lift the separated flow loses, the deficit
///     d = w(alpha) cl_att (1 - K(f)),   K(f) = ((1 + sqrt f) / 2)^2 (SeparationLag),
/// is first kept as the circulation of a vortex over the suction side and lost only as that
/// vortex convects away. Leishman-Beddoes feed the vortex lift by the increments of d and let it
/// decay with T_v: C_v(t) = int exp(-(t - s)/tau_v) dd(s), which, integrated by parts, is
/// d - y with y the first-order lag of d, dy/dt = (d - y) / tau_v, tau_v = T_v c / (2 U). Here
/// only a GROWING deficit makes vortex lift (LB feed it while the angle rises and the vortex is
/// on the surface): C_v = sign(alpha) max(0, |d| - y), y lagging |d|. In steady flow y = |d|
/// and the static polar is recovered; a foil pitching or plunging through stall keeps up to the
/// attached-flow lift for ~tau_v (a lift overshoot that decays). f is the dynamic stall model's
/// lagged separation point when that model is on, else the static one. Not modelled: the
/// vortex's aft-moving centre of pressure (pitching-moment break), its shedding time T_vl and
/// secondary vortices. Scaled by Coefficients::foil_vortex_lift (0 = off).
struct VortexLift {
  static constexpr double kTv = 6.0;  ///< vortex decay time constant, semi-chords (NACA 0012)
  /// Magnitude of the lift deficit of separation state f at alpha (rad), -.
  static double deficit(double cl_attached, double f, double alpha) {
    return SeparationLag::weight(alpha) * std::abs(cl_attached) * (1.0 - SeparationLag::kirchhoff(f));
  }
  /// Vortex lift coefficient along the lift direction (sign of alpha), -.
  static double lift(double deficit, double y, double alpha) {
    return (alpha >= 0.0 ? 1.0 : -1.0) * std::max(0.0, deficit - y);
  }
  /// dy/dt, 1/s; speed floored at 0.05 m/s as in SeparationLag.
  static double rate(double deficit, double y, double speed, double chord) {
    return (deficit - y) * 2.0 * std::max(speed, 0.05) / (kTv * chord);
  }
};

/// Jones' (1938) two-term exponential approximation of Wagner's indicial lift function,
/// phi(s) = 1 - A1 exp(-b1 s) - A2 exp(-b2 s), s = 2 U t / c (semi-chords travelled). As a state
/// space: x_i' = -b_i (2U/c) x_i + cl_qs, cl_lag = (1 - A1 - A2) cl_qs + (2U/c)(A1 b1 x1 + A2 b2 x2),
/// so cl_lag = cl_qs in steady flow and the lift of an oscillating foil follows Theodorsen's C(k)
/// closely (|C| = 0.6 at reduced frequency k = 0.5). Applied to the full nonlinear cl (stall
/// included); a reduced-order stand-in for unsteady lift, not a dynamic-stall model.
struct WagnerJones {
  static constexpr double A1 = 0.165, A2 = 0.335, b1 = 0.0455, b2 = 0.3;
  /// The lagged lift coefficient from the quasi-steady cl and the states x1, x2 (CL s), with
  /// w = 2U/c, 1/s (U floored by the caller so the lag stays finite at rest).
  static double lagged_cl(double cl, double x1, double x2, double w) {
    return (1.0 - A1 - A2) * cl + w * (A1 * b1 * x1 + A2 * b2 * x2);
  }
  /// dx1/dt and dx2/dt, CL.
  static double rate1(double cl, double x1, double w) { return -b1 * w * x1 + cl; }
  static double rate2(double cl, double x2, double w) { return -b2 * w * x2 + cl; }
};

}  // namespace wavecat
