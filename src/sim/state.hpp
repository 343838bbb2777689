#pragma once
// The changing half of the simulation: generalized coordinates and velocities of the three
// bodies (hull, foil pair #1, foil pair #2), each (x, z, theta) of its CG in the earth frame.
#include <Eigen/Core>

namespace wavecat {

using Vec9 = Eigen::Matrix<double, 9, 1>;
using Vec4 = Eigen::Matrix<double, 4, 1>;
using VecAero = Eigen::Matrix<double, 10, 1>;  ///< foil flow states (State::aero)

enum Body { kHull = 0, kFoil1 = 1, kFoil2 = 2 };

struct State {
  double t = 0;   ///< s
  Vec9 q = Vec9::Zero();   ///< (x m, z m, theta rad) x 3 bodies
  Vec9 qd = Vec9::Zero();  ///< time derivatives
  /// Foil flow states: the circulation lags of the unsteady lift model (Jones' two-term
  /// approximation of the Wagner function), two per foil pair [foil1 x1, foil1 x2, foil2 x1,
  /// foil2 x2] in CL s, then the dynamic stall model's separation points [foil1 f, foil2 f]
  /// (1 = attached) and lagged angles of attack [foil1 alpha_p, foil2 alpha_p] (rad; hydro/foil.hpp
  /// SeparationLag), then the vortex-lift model's lagged lift deficits [foil1 y, foil2 y]
  /// (hydro/foil.hpp VortexLift).
  VecAero aero = (VecAero() << 0, 0, 0, 0, 1, 1, 0, 0, 0, 0).finished();
  /// Velocity induced by the bow foils' wake at the stern foils' 3/4-chord point (Model::wake_lead
  /// says which pair leads), m/s, earth
  /// frame (hydro/tandem_wake.hpp; zero unless Coefficients::foil_tandem_wake > 0). An input set
  /// by the simulator once per step from the wake it records, held through the step's stages.
  double wake_u = 0, wake_w = 0;
};

/// Quantities reported at one instant (for the time history and the averages).
struct Outputs {
  double thrust[2] = {0, 0};      ///< total hydrodynamic x-force on each foil pair, N (+ forward)
  double hull_resistance = 0;     ///< minus the hydrodynamic x-force on the hull, N (+ aft)
  /// Parts of the hull resistance, N (+ aft): R_hull = friction + wave_making + added_waves
  /// - froude_krylov_x + surge added mass x acceleration.
  double hull_friction = 0;       ///< ITTC-1957 friction with the form factor
  double hull_wave_making = 0;    ///< Michell calm-water wave making
  double hull_added_waves = 0;    ///< added resistance in waves (all three terms), along -x in head seas
  double hull_froude_krylov_x = 0;  ///< the hull's surge wave force, Froude-Krylov + diffraction (rho V + a11) du/dt, N (+ fwd)
  double hull_surge_added_mass = 0; ///< surge added-mass reaction a11 d(u_hull)/dt to the hull's own acceleration, N (+ aft; mean ~0 when steady)
  double hinge_force[2][2] = {};  ///< force of the hull on each foil pair (x, z), N
  double phi[2] = {0, 0};         ///< hinge angles, rad (+ = foil nose down relative to hull)
  double alpha[2] = {0, 0};       ///< foil angle of attack at 3/4 chord, rad
  /// Bound circulation per unit span of each foil pair, m^2/s (+ counter-clockwise in the x-z
  /// plane: lift up for water flowing aft), its trailing edge and quarter chord (earth x, z, m);
  /// filled only when Coefficients::foil_tandem_wake > 0 (the wake records the leading pair's).
  double circulation[2] = {0, 0};
  double trailing_edge[2][2] = {}, quarter_chord[2][2] = {};
  double eta_cg = 0;              ///< wave elevation at the hull CG's x, m
  double encounter_omega = 0;     ///< rad/s
};

}  // namespace wavecat
