#pragma once
// The vessel description: a plain value type, the immutable "what is the boat" half of the model
// (cf. MuJoCo's mjModel). Everything here is SI (m, kg, s, rad, N); the vessel file and the CLI show
// angles in degrees and the parameter registry (parameters.hpp) converts.
//
// Body frame of the hull: origin at the hull centre of gravity, x forward (toward the bow), z up,
// y to port. Pitch theta is a rotation about +y, so positive pitch is bow DOWN (the paper's sign).
// Positions along the hull in this file are measured aft from the bow, heights above the keel.
#include <algorithm>

namespace wavecat {

/// Twin demihulls, treated together in the vertical plane (both see the same wave).
struct HullParams {
  double length = 4.0;              ///< demihull length L, m (Table 1)
  double beam = 0.5;                ///< demihull breadth B, m (Table 1)
  double depth = 0.65;              ///< demihull height keel to deck, m (Table 1)
  double design_draft = 0.30;       ///< draft T defining the section shape, m (Table 1)
  double spacing = 2.5;             ///< centreline distance between demihulls, m (Table 1; planar model: no effect)
  double waterline_exponent = 1.33; ///< p in half-breadth (B/2)(1-|2x/L|^p), -
  double section_exponent = 2.0;    ///< n in (1-(1-s/T)^n) section shape, - (2 = Wigley)
  double mass = 468.0;              ///< hull body mass without the foil pairs, kg
  double lcg = 2.0;                 ///< centre of gravity aft of the bow, m
  double vcg = 0.30;                ///< centre of gravity above the keel, m
  double pitch_gyradius = 1.0;      ///< pitch radius of gyration about the CG, m
};

/// One foil pair (the port and starboard foil under each demihull move together).
struct FoilParams {
  double x = 0.5;               ///< shaft (hinge) position aft of the bow, m
  double depth = 0.75;          ///< hinge depth below the design waterline (design_draft above the keel), m
  double span = 1.1;            ///< span of ONE foil, m (Table 1)
  double chord = 0.48;          ///< chord, m (Table 1)
  double pivot = 0.15;          ///< hinge position aft of the leading edge, fraction of chord
  double cg = 0.42;             ///< foil centre of gravity aft of the leading edge, fraction of chord
  double mass = 16.0;           ///< mass of the pair (both foils), kg
  double displaced_volume = 0.0156; ///< water displaced by the pair, m^3
  double inertia = 0.35;        ///< pitch inertia of the pair about its own CG, kg m^2
  double stiffness = 100.0;      ///< hinge spring of the pair, N m/rad
  double neutral_angle = 0.0;   ///< spring neutral angle relative to the hull, rad (+ = nose down)
  double damping = 2.0;         ///< hinge viscous damping of the pair, N m s/rad
  double stop_angle = 0.6108652381980153;  ///< |hinge angle| where the stops engage, rad (35 deg)
  double stop_stiffness = 2000; ///< stiffness of the (soft) stops, N m/rad
  int count = 2;                ///< foils in the pair, - (Table 1: four foils in two pairs)
};

/// Swept radius of a foil pair about its hinge: chord * max(pivot, 1 - pivot), m. The farthest
/// any point of the chord gets from the hinge over the swing (the overlap, keel-clearance and
/// water-depth checks all use it).
inline double foil_swept_radius(const FoilParams& f) { return f.chord * std::max(f.pivot, 1.0 - f.pivot); }

struct Vessel {
  HullParams hull;
  /// [0] = foil #1 (bow), [1] = foil #2 (stern). The defaults are the bundled Wave Controller's
  /// (foil #2 at 3.5 m; with both at 0.5 m, as before, the default vessel could not be built).
  FoilParams foil[2] = {FoilParams{}, FoilParams{.x = 3.5}};
};

/// Empirical model coefficients: what calibration fits. Dimensionless unless stated.
struct Coefficients {
  double form_factor = 0.20;            ///< ITTC-1957 form factor k in (1+k) C_F, -
  double wave_making = 1.0;             ///< multiplier on Michell thin-ship wave-making resistance, -
  double added_resistance_motion = 1.0; ///< multiplier on the Gerritsma-Beukelman radiated-energy added resistance, -
  double added_resistance_reflection = 1.0; ///< multiplier on the short-wave reflection added resistance, -
  /// Empirical added resistance in waves, sigma_aw = R_aw / (rho g zeta^2 B^2 / L) per demihull
  /// = c (L / lambda)^m a2(Fn) / a2(0.12) with STAwave-2's speed factor a2: a calibrated
  /// correlation for the mean wave force the strip model does not resolve (0 = off; no physical
  /// default exists).
  double added_resistance_empirical = 0.0;
  double added_resistance_exponent = 2.0;   ///< m in (L / lambda)^m, -
  /// Blend between quasi-steady (0) and Wagner/Jones-lagged (1) circulatory lift, -
  double foil_unsteady = 0.0;
  /// Blend between quasi-steady stall (0) and the separation-lag dynamic stall model (1) of
  /// hydro/foil.hpp, -
  double foil_dynamic_stall = 0.0;
  /// T_f: time constant of the trailing-edge separation point in semi-chords travelled
  /// (Leishman & Beddoes 1989 give 3 for a NACA 0012), -
  double foil_stall_lag = 3.0;
  /// Scale of the leading-edge-vortex lift of dynamic stall (hydro/foil.hpp VortexLift): 0 = off
  /// (the shipped quasi-steady model), 1 = the Leishman-Beddoes-like vortex lift, -
  double foil_vortex_lift = 0.0;
  /// Scale of the velocity the bow foils' wake induces at the stern foils (hydro/tandem_wake.hpp):
  /// 0 = off (the shipped model: each foil in undisturbed waves), 1 = the free vortex wake, -
  double foil_tandem_wake = 0.0;
  double hull_added_mass = 1.0;         ///< multiplier on Lewis-form heave added mass, -
  double hull_radiation_damping = 1.0;  ///< multiplier on 2-D strip radiation damping, -
  double hull_viscous_heave = 0.5;      ///< quadratic heave drag coefficient C_D on the waterline breadth, -
  double hull_surge_added_mass = 0.05;  ///< surge added mass / displaced mass, -
  double foil_lift_slope = 1.0;         ///< multiplier on the finite-span lift curve, -
  double foil_drag = 1.0;               ///< multiplier on section drag, -
  double foil_added_mass = 0.70;        ///< 3-D reduction of 2-D flat-plate added mass (AR ~2.3), -
  double foil_span_efficiency = 0.90;   ///< Oswald/span efficiency e for induced angle and drag, -
  /// Spanwise spread of stall of the low aspect-ratio foils (hydro/foil.hpp): standard deviation
  /// of the local angle of attack along the span, rad (0 = off: the lifting-line polar stalls
  /// along the whole span at once).
  double foil_stall_spread = 0.0;
  /// Multiplier on the bow pair's hinge spring stiffness (foil1.stiffness), and on the stern
  /// pair's (foil2.stiffness) while hinge_stiffness_stern is 0, -. The paper gives no spring; the vessel file's 100 N m/rad is an estimate, so calibration may scale it (1 = as
  /// in the vessel file).
  double hinge_stiffness = 1.0;
  /// Multiplier on the stern pair's (foil2) hinge spring in place of hinge_stiffness, -; 0 (the
  /// default) = the stern pair takes hinge_stiffness too (the model up to session 20). The paper
  /// gives neither spring, and nothing makes the two pairs share one: the bow foils meet the
  /// waves' and the bow's larger relative motion. Fitted since session 21 (calibration/README.md,
  /// "Session 21"). (0 rather than 1 as "off", so files and sweeps written before it mean the
  /// same.)
  double hinge_stiffness_stern = 0.0;
  /// Direction of the foils' circulatory force (hydro/foil.hpp circulatory_force): lift
  /// perpendicular to, drag along, the flow relative to the 3/4-chord point (0: the model of
  /// sessions 1-15, and the built-in default up to session 16) or to the mid-chord (1: the
  /// energy-consistent form, whose chordwise force with Kirchhoff's term is Garrick's
  /// leading-edge suction; set by the shipped calibration since session 16 and the built-in
  /// default since session 17, so that no uncalibrated model carries the defect); in between,
  /// the direction flow is blended. The 3/4-chord direction adds a chordwise force m33 theta' Q
  /// that lets an ideal foil take energy from still water (README, "The foils' chordwise
  /// force"). The bundled coefficient files of sessions 1-15 set it to 0 explicitly; any other
  /// file written before session 16 lacks the key (it meant 0) and gets the partial-file
  /// warning naming it (it is not a later switch, parameters.hpp), -
  double foil_force_midchord = 1.0;
  /// Experimental (session 16): weight of the static separation point in that direction, so
  /// that only the attached part of the force turns to the mid-chord flow (hydro/foil.hpp
  /// circulatory_force attached_weight); 0 = off, the shipped set, -
  double foil_force_attached_only = 0.0;
  /// Forward-speed terms of strip theory (Salvesen, Tuck & Faltinsen 1970; hydro/hull_strips.hpp
  /// StripMotion::forward_speed): 0 = off (sessions 1-17), 1 = on (the built-in default and the
  /// shipped calibration since session 18; a file that omits the key gets the partial-file
  /// warning, parameters.hpp omitted_note). Each section's force is the
  /// rate of change of the momentum of an earth-fixed slab of water the hull passes through,
  /// d/dt - U d/dx, which adds U times the integral of (a33 w_r + b33 s_r) to the pitch moment
  /// (STF's B53 = -U A33, A53 = U B33 / omega_e^2) and the slab's relative velocity U tan(theta)
  /// to every strip (B35 = +U A33, A35 = -U B33 / omega_e^2), -
  double hull_forward_speed_terms = 1.0;
};

/// The multiplier the model applies to foil pair `i`'s (0 bow, 1 stern) hinge spring stiffness.
inline double hinge_stiffness_multiplier(const Coefficients& c, int i) {
  return i == 1 && c.hinge_stiffness_stern > 0.0 ? c.hinge_stiffness_stern : c.hinge_stiffness;
}

}  // namespace wavecat
