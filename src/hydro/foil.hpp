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
};

struct FoilCoefficients {
  double cl = 0, cd = 0, cm = 0;  ///< cm about c/4, positive nose-up
  double alpha_effective = 0;     ///< rad
};

FoilCoefficients finite_span_coefficients(double alpha, const FoilModelParams& p);

/// finite_span_coefficients() tabulated once over alpha in [-pi, pi] at 0.1 deg spacing and read
/// by monotone cubic Hermite (PCHIP) interpolation. The exact function costs six section
/// evaluations (a sin/cos pair and a cubic each) per call and was ~20 % of a right-hand side;
/// the table agrees with it to ~1e-5 where it is smooth and, at the stall break where the
/// lifting-line solution drops by 0.6 in cl within 0.3 deg, stays between its neighbouring
/// values (tested). Both are far inside the polar's own uncertainty.
class FoilCoefficientTable {
 public:
  explicit FoilCoefficientTable(const FoilModelParams& p);
  FoilCoefficients operator()(double alpha) const;  ///< alpha in rad, any value (wrapped)
  static constexpr int kIntervals = 3600;

 private:
  struct Node { double v[4], d[4]; };  // cl, cd, cm, alpha_e and their alpha-derivatives
  std::vector<Node> nodes_;
};

/// The table for these parameters, built on first use and shared (thread-safe cache of at most
/// 256 tables; a model keeps its table alive through FoilModelParams::table).
std::shared_ptr<const FoilCoefficientTable> foil_coefficient_table(const FoilModelParams& p);

/// Quasi-steady circulatory force on a foil in the vertical plane.
struct FoilForce {
  double fx = 0, fz = 0;  ///< earth-frame force, N (lift perpendicular to the inflow, drag along it)
  double lx = 0, lz = 0;  ///< lift force per unit lift coefficient (q S e_L), N
  double cl = 0;          ///< quasi-steady lift coefficient used in (fx, fz), -
  double speed = 0;       ///< |W|, m/s
  double moment = 0;      ///< about the quarter chord, N m, positive about +y (nose DOWN)
  double alpha = 0;       ///< angle of attack, rad
};

/// Force on a foil of planform area `area` (m^2) and chord `chord` (m) whose chord (toward the
/// leading edge) points along the earth unit vector (chord_x, chord_z), in a relative flow W
/// (velocity of the water relative to the foil, earth frame, m/s). alpha = atan2(n.W, -e_c.W)
/// with n the foil normal (chord rotated +90 deg toward +z for a level foil).
FoilForce circulatory_force(double Wx, double Wz, double chord_x, double chord_z, double area,
                            double chord, double rho, const FoilModelParams& p);

/// Jones' (1938) two-term exponential approximation of Wagner's indicial lift function,
/// phi(s) = 1 - A1 exp(-b1 s) - A2 exp(-b2 s), s = 2 U t / c (semi-chords travelled). As a state
/// space: x_i' = -b_i (2U/c) x_i + cl_qs, cl_lag = (1 - A1 - A2) cl_qs + (2U/c)(A1 b1 x1 + A2 b2 x2),
/// so cl_lag = cl_qs in steady flow and the lift of an oscillating foil follows Theodorsen's C(k)
/// closely (|C| = 0.6 at reduced frequency k = 0.5). Applied to the full nonlinear cl (stall
/// included); a reduced-order stand-in for unsteady lift, not a dynamic-stall model.
struct WagnerJones {
  static constexpr double A1 = 0.165, A2 = 0.335, b1 = 0.0455, b2 = 0.3;
};

}  // namespace wavecat
