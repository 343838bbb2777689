#pragma once
// The per-strip forces of the strip-theory hull, for all strips at once.
//
// Every right-hand-side evaluation computes, for each of the ~24 strips, the nonlinear
// hydrostatic + Froude-Krylov heave force, the added-mass, radiation and viscous heave forces and
// the linear Froude-Krylov surge force (the physics is documented at each line of the .cpp). The
// strips are independent of each other, so the kernel works on structure-of-arrays inputs and
// outputs; where the CPU has AVX2 it runs four strips per instruction (~2x faster than the
// scalar loop, which is the fallback). The lanes do exactly the scalar operations in the same
// order, and the sums over strips are left to the caller in strip order, so the result does not
// depend on which version runs.
//
// Frames and signs (multibody/planar.hpp): earth x forward, z up; hull pitch theta positive bow
// down; forces on the hull in the earth frame, N; generalized pitch moment about the hull CG, N m.
#include <cmath>

#include "hydro/hull.hpp"

namespace wavecat {

constexpr int kMaxStrips = 64;

/// The strips of both demihulls (each strip stands for both, through dx), structure of arrays.
struct StripArrays {
  int n = 0;
  alignas(64) double rx[kMaxStrips] = {};    ///< keel point in the hull body frame, m
  alignas(64) double rz[kMaxStrips] = {};
  alignas(64) double w[kMaxStrips] = {};     ///< waterline factor, -
  alignas(64) double dx[kMaxStrips] = {};    ///< strip length times number of demihulls, m
  alignas(64) double a33dx[kMaxStrips] = {}; ///< heave added mass of the strip, kg
  alignas(64) double area0[kMaxStrips] = {}; ///< still-water sectional area, m^2
  alignas(64) double bwl0[kMaxStrips] = {};  ///< still-water waterline breadth, m
  /// Immersion h of the strip at the model's rest state (static equilibrium), m: the zero of
  /// the relative displacement s_r = h_rest - h of the forward-speed terms (StripMotion::forward_speed).
  alignas(64) double h_rest[kMaxStrips] = {};
  /// Height above the keel of the still-water section's centroid, m (section_centroid_height:
  /// the same for every strip). The strip's forces act there, not at the keel point: its
  /// buoyancy acts at the centre of buoyancy, so the hull's pitch stiffness is W (BM_L + KB - KG),
  /// and the Froude-Krylov surge force of the section area has its centroid as line of action.
  /// The section's immersion is measured there too, h = kb - z_centroid (hull_strips.cpp), so the
  /// strip's hydrostatic potential, and with it the pitch stiffness, includes the rise of the
  /// centroid as the hull pitches. (Until session 14 forces and immersion were taken at the keel
  /// point: the pitch stiffness was W KB = 5.4 % low and the surge force's pitch arm 2.7 x too
  /// long; physics audit.)
  double kb = 0.0;
};

/// The (ramped) wave flow at each strip's sampling point: dynamic pressure, Pa; vertical velocity,
/// m/s; its time and space derivatives; and du/dt at the strip's rest depth (Froude-Krylov
/// surge), m/s^2.
struct StripFlow {
  alignas(64) double p_dyn[kMaxStrips];
  alignas(64) double w[kMaxStrips];
  alignas(64) double wt[kMaxStrips];
  alignas(64) double wx[kMaxStrips];
  alignas(64) double wz[kMaxStrips];
  alignas(64) double ut_rest[kMaxStrips];
};

/// The strips' 2-D radiation damping b33 = C rho g^2 A^2 / omega^3 with A = 2 sin(omega^2 b / 2g)
/// exp(-omega^2 T / g) has the prefactor C rho g^2 4 exp(-2 omega^2 T / g) / omega^3 (omega the
/// encounter frequency, rad/s; T the draft, m; C = Coefficients::hull_radiation_damping): the
/// right-hand side's StripMotion::damping_prefactor and the model's hull_rate bound share it.
inline double radiation_damping_prefactor(double C, double rho, double g, double omega, double draft) {
  const double w2 = omega * omega;
  const double e = std::exp(-w2 * draft / g);
  return C * rho * g * g * 4.0 * e * e / (w2 * omega);
}

/// Hull motion and the per-evaluation constants of the strip forces.
struct StripMotion {
  double z = 0, u = 0, w = 0, theta_dot = 0;  ///< hull CG heave (m), velocities (m/s, rad/s)
  double cos_theta = 1, sin_theta = 0;
  double rho = 1025, g = 9.81;
  double omega_sq = 0;          ///< encounter frequency squared (radiation damping), rad^2/s^2
  double damping_prefactor = 0; ///< rho g^2 4 exp(-2 omega^2 T/g) / omega^3 times the coefficient
  double viscous_heave = 0;     ///< quadratic viscous heave damping coefficient, -
  /// rho (1 + C_a11), kg/m^3: the surge wave force per unit sectional volume and fluid
  /// acceleration, Froude-Krylov (rho) plus its diffraction part (rho C_a11, the surge added mass
  /// a11 = C_a11 rho V spread over the strips by sectional area). G. I. Taylor's long-wave
  /// inertia force (rho V + a11) du/dt, Morison's C_M = 1 + C_a; the hull's own -a11 du_hull/dt
  /// is in the mass matrix. (Until session 15 the diffraction part was missing: ~5 % low.)
  /// Two simplifications, both left for the next refit (review, session 15; each ~1 % of this
  /// zero-mean force or less): (1) du/dt is the earth-fixed derivative at the strip, while the
  /// heave added-mass term takes its derivative along the strip's path as strip theory does
  /// (STF). The path form is the consistent one (the force is minus the rate of change of the
  /// disturbance momentum a11 (u_hull - u) along the hull's path); for any wave of permanent
  /// form, d/dx = -(dir/c) d/dt, so it is this term times 1 - u_hull dir / c = omega_e / omega in
  /// head seas, 1.23 at 0.83 m/s and lambda = 8 m: a scalar factor on the diffraction part.
  /// Tried in session 15 (that factor on rho C_a11): six refits from nearby starts (costs
  /// 86.8-93.7, CFD V_C 10.0-11.0 %) all had a cell flagged by the fit's consistency check
  /// (0.15 m / 6 or 8 m changing state with the step, or a metastable window), so it was not
  /// shipped; the shipped fit has none flagged.
  /// (2) The diffraction part acts at the section centroids like the Froude-Krylov part, so it
  /// pitches the hull (~1 N m) while a11 sits in the mass matrix at the CG, without the surge-
  /// pitch coupling a15 ~ a11 (z_B - z_G) ~ 3 kg m that would make the relative-acceleration
  /// form hold in pitch too.
  double surge_wave_density = 1025;
  /// Forward-speed terms of strip theory, m/s: coef.hull_forward_speed_terms times the surge
  /// speed U (0 = off; every term below is then an exact +0 or -0 and the forces are those of
  /// sessions 1-16 bit for bit). Salvesen, Tuck & Faltinsen (1970) take the force on a section
  /// as the rate of change of the momentum of the earth-fixed slab of water the hull passes
  /// through: -(d/dt - U d/dx)[a33 w_r + b33 s_r], with d/dt following the strip (as the terms
  /// above do). Two consequences, per strip:
  /// (1) the slab sees the hull's surface rise at U tan(theta) when the hull is trimmed bow
  ///     down, so w_r gains U tan(theta) (radiation and viscous damping, Gerritsma-Beukelman) and
  ///     the added-mass force -a33 d/dt of it, taken as -a33 U theta' (1 + tan^2 theta): STF's
  ///     B35 = +U A33 and A35 = -U B33 / omega_e^2. The U' tan(theta) part is left out: it
  ///     would put an asymmetric surge-heave entry into the mass matrix, and although it is ~1/4
  ///     of U theta' in amplitude (surge speed +-0.19 m/s, pitch +-3.7 deg at omega_e = 3.3
  ///     rad/s, 0.25 m / 8 m), it moves V_C by at most 0.25 % on the 16 paper cells (session 18,
  ///     a throw-away run with u' lagged by one evaluation: 0.6747 -> 0.6736 m/s at 0.25 m / 8 m),
  ///     below the forecast's 0.5 % time-step budget;
  /// (2) U d/dx integrated by parts against the pitch arm -x gives the pure generalized pitch
  ///     moment U (a33 w_r + b33 s_r) per strip, s_r the relative displacement: h_rest - h plus
  ///     the slab's own, the time integral of U tan(theta), taken for a motion at the encounter
  ///     frequency as -U theta' sec^2(theta) / omega_e^2 (heave sums U [a33 w_r + b33 s_r] over
  ///     the ends, zero where the breadth vanishes): STF's B53 = -U A33, A53 = U B33 / omega_e^2,
  ///     the Munk moment U^2 A33 theta (A55's U^2 A33 / omega_e^2) and B55's pitch damping
  ///     U^2 B33 / omega_e^2 (since session 17's review; in the time domain exact only for
  ///     harmonic pitch, which the forced motion is).
  /// The pair in (1) and (2) from a33 is antisymmetric, so it does no work over a motion (a
  /// gyroscopic coupling). tan(theta) is the absolute pitch and s_r is
  /// measured from the zero-speed rest state, so the mean trim and sinkage under way also give
  /// steady terms (-U b33 tan(mean theta) in heave, U b33 mean s_r in pitch, a (U mean theta)^2
  /// part in Gerritsma-Beukelman) that STF's zero-mean harmonic terms do not have; small at the
  /// paper's speeds (mean trim 0.16 deg against the +-3.7 deg swing at 0.25 m / 8 m, session 18).
  double forward_speed = 0.0;
  double tan_theta = 0.0;  ///< tan of the hull pitch, with forward_speed (the slab term)
};

/// Per-strip results.
struct StripForces {
  alignas(64) double fx[kMaxStrips];      ///< surge wave force (Froude-Krylov + diffraction), N
  alignas(64) double fz[kMaxStrips];      ///< heave force, N
  alignas(64) double moment[kMaxStrips];  ///< generalized pitch moment (dp/dtheta . F), N m
  alignas(64) double dz_dtheta[kMaxStrips]; ///< centroid point's dz/dtheta (mass-matrix coupling), m
  alignas(64) double b33_wr2[kMaxStrips]; ///< radiation damping power b33 w_r^2 (Gerritsma-Beukelman), W
};

/// Fills `out` for the first s.n strips (rounded up to a multiple of 4: the arrays are padded, and
/// the padding lanes hold finite garbage that callers ignore). The inputs beyond s.n must be
/// finite (zero-filled by the caller).
void strip_forces(const SectionShape& sec, const StripArrays& s, const StripFlow& f,
                  const StripMotion& m, StripForces& out);
/// The same, one strip at a time with the scalar section_area (the oracle of the vector kernel in
/// tests/test_hull_strips.cpp).
void strip_forces_reference(const SectionShape& sec, const StripArrays& s, const StripFlow& f,
                            const StripMotion& m, StripForces& out);

}  // namespace wavecat
