#pragma once
// The assembled, immutable model: vessel + coefficients + environment + wave, with every derived
// quantity (strips, added masses, hinge geometry) precomputed once. The changing state lives in
// sim/state.hpp (cf. MuJoCo's mjModel / mjData split).
#include <array>
#include <limits>
#include <string>

#include "hydro/foil.hpp"
#include "hydro/hull.hpp"
#include "hydro/hull_strips.hpp"
#include "hydro/wave_resistance.hpp"
#include "multibody/hinged_system.hpp"
#include "vessel/vessel.hpp"
#include "waves/regular_wave.hpp"

namespace wavecat {

struct Environment {
  double rho = 1025.0;     ///< sea water density, kg/m^3
  double g = 9.81;         ///< m/s^2
  double nu = 1.19e-6;     ///< kinematic viscosity of sea water at 15 C, m^2/s (ITTC 2011)
};

/// Switches for model variants and tests.
struct ModelSwitches {
  bool foil_circulatory = true;   ///< lift, drag and moment from the polar (off: added mass only)
  bool hull_resistance = true;    ///< calm-water friction and added resistance
  /// The hull's Froude-Krylov surge force rho A0 du/dt samples the wave at each strip's
  /// instantaneous x but at its depth at rest. The force is linear (still-water area), and the
  /// mean wave forces come from the added-resistance terms, so it must carry no mean. Sampled at
  /// the heaving and pitching points instead (false), the product of the first-order vertical
  /// motion with the depth decay of du/dt gave a mean forward force of 4-6 N at 0.25 m / 8 m
  /// (towed or free, 17 % of the resistance), which no physics of the model accounts for. What
  /// is left (0.2-0.9 N measured) is the correlation of the strips' x-motion (surge, pitch) with
  /// du/dt; sampling in the rest attitude as well left -0.9 N instead of +0.4 N (towed 0.4 m/s).
  bool froude_krylov_surge_at_rest_depth = true;
  /// Towing-tank mode: when finite, a stiff surge damper (carriage) holds the hull's surge
  /// velocity at this value, m/s, so the mean thrust and resistance at a given speed can be read
  /// off (the thrust/resistance-curve method of the paper's ref. [11]). NaN: self-propelled.
  double tow_speed = std::numeric_limits<double>::quiet_NaN();
};

struct FoilBody {
  double mass = 0, inertia = 0;   ///< rigid, about the foil CG
  double m33 = 0, m55 = 0;        ///< added mass normal to the chord, kg; added inertia about mid-chord, kg m^2
  double volume = 0;              ///< displaced volume, m^3
  double chord = 0, area = 0;     ///< chord, m; planform area of the pair, m^2
  // Body-frame x of key points (origin at the foil CG, +x toward the leading edge), m.
  double x_pivot = 0, x_quarter = 0, x_mid = 0, x_threequarter = 0, x_centroid = 0;
  Vec2 hinge_on_hull = Vec2::Zero();   ///< hinge point in the hull body frame, m
  FoilModelParams polar;
  double stiffness = 0, neutral = 0, damping = 0, stop_angle = 0, stop_stiffness = 0;
  double stop_damping = 0;        ///< stop damping (half-critical with the pitch inertia about the hinge), N m s/rad
  double stop_omega = 0;          ///< natural frequency of the foil on its stop, sqrt(k_stop / I_hinge), rad/s
  /// Fastest rate of the free hinge, max(c / I_hinge, sqrt(k / I_hinge)), 1/s: the overdamped
  /// decay of a stiff damper or the spring's natural frequency (the simulator keeps rate x step
  /// <= 1, see simulator.cpp).
  double hinge_rate = 0;
};

struct Model {
  Vessel vessel;
  Coefficients coef;
  Environment env;
  ModelSwitches switches;
  RegularWave wave;

  // Hull body.
  double hull_mass = 0, hull_inertia = 0, hull_surge_added_mass = 0;
  SectionShape section;
  StripArrays strips;             ///< both demihulls' strips (hydro/hull_strips.hpp)
  double strip_heave_added_mass = 0; ///< sum of the strips' heave added mass, kg
  double strip_zc_offset = 0;     ///< flow sampling point above the keel, m (mean section depth)
  /// Earth z of the first strip's section centroid at rest and its step to the next strip, m:
  /// the depths at which the Froude-Krylov surge force samples the wave (see
  /// ModelSwitches::froude_krylov_surge_at_rest_depth).
  double fk_sampling_z0 = 0, fk_sampling_dz = 0;
  /// exp(k fk_sampling_z0) and exp(k fk_sampling_dz): that line's depth factors, fixed per model.
  double fk_sampling_exp[2] = {0, 0};
  double wetted_surface = 0;      ///< both demihulls at rest, m^2
  /// Michell table of one demihull (shared with the process-wide cache).
  std::shared_ptr<const WaveResistanceTable> wave_resistance;
  double displacement_volume = 0; ///< hulls at rest, m^3
  double bluntness = 0;           ///< Fujii-Takahashi bluntness coefficient B_f of the bow, -
  double reflection_draft_factor = 0; ///< Fujii-Takahashi alpha_d(kT) = pi^2 I1^2 / (pi^2 I1^2 + K1^2), -
  /// (L / lambda)^m of the empirical added resistance (coef.added_resistance_exponent m), -;
  /// constant for a model, so not recomputed in every right-hand side.
  double added_resistance_length_factor = 0;
  double keel_to_cg = 0;          ///< vcg, m
  double design_waterline_z = 0;  ///< still waterline in the hull body frame at rest, m

  std::array<FoilBody, 2> foils;
  /// The foil pair nearer the bow (0 or 1; pair #1 in the shipped layout): with
  /// Coefficients::foil_tandem_wake its wake acts on the other pair (hydro/tandem_wake.hpp), so
  /// a layout that puts foil1 aft of foil2 gets the wake the right way round.
  int wake_lead = 0;
  HingedSystem<3, 2> system;

  double heave_natural_omega = 0; ///< still-water heave natural frequency, rad/s
  /// The hull's fastest own rate, 1/s: its heave natural frequency, or the decay rate of its
  /// heave or pitch under the strip radiation damping (B33 / heave mass, B55 / pitch inertia) at
  /// the worst encounter frequency the damping sees (>= 0.3 heave_natural_omega), whichever is
  /// larger. The simulator splits steps for it as for a stiff hinge (shipped: ~6.5 /s, no split).
  double hull_rate = 0;
  double ramp_time = 0;           ///< wave amplitude ramp-up time, s

  /// Rest state of the hull CG (earth z, m) and pitch (rad), from static equilibrium.
  double rest_z = 0, rest_theta = 0;
  std::array<double, 2> rest_phi{0, 0};
};

struct BuildOptions {
  int n_strips = 24;             ///< strips per demihull
  double ramp_periods = 2.0;     ///< wave ramp, in wave periods
  ModelSwitches switches;
  Environment env;
};

/// Builds the model and solves the static equilibrium (rest_z, rest_theta, rest_phi). Throws
/// std::invalid_argument for inconsistent vessels (naming the parameter) and std::runtime_error if
/// no floating equilibrium exists.
Model build_model(const Vessel& v, const Coefficients& c, const WaveSpec& wave,
                  const BuildOptions& opt = {});

}  // namespace wavecat
