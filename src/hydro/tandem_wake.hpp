#pragma once
// Tandem-foil interaction: the velocity that the bow foils' trailing wake induces at the stern
// foils (a model variant, Coefficients::foil_tandem_wake; 0 = off, the shipped model).
//
// Why: the stern foils (foil pair #2) sail 3 m behind the bow foils at the same depth and span,
// through the water the bow foils have just worked. A foil whose lift oscillates sheds a vortex
// sheet; in the 2-D limit its induced velocity in the sheet is of order omega Gamma / (2 V), here
// 0.1-0.2 m/s against a relative vertical inflow of 0.3-0.5 m/s, and its phase at the stern foil
// (omega_e x 3 m / V) changes with the speed and the wavelength. Tandem flapping foils gain or
// lose 20-50 % of the hind foil's thrust with that phase (the paper's introduction cites Liu's
// RANS study of tandem foils and the "flow field disturbance between wings"); the quasi-steady
// model sees each foil in undisturbed waves.
//
// How: a free vortex wake of rectangular vortex rings (a lifting line per foil, span b), frozen
// in the water where it was shed. The bow foil's bound circulation per unit span is
// G = L' / (rho |W|) (positive counter-clockwise in the x-z plane seen with x forward to the
// right and z up, i.e. lift up for water flowing aft); every time the trailing edge has moved
// `spacing` through the water an element (x, z, G) is emitted, and consecutive elements bound a
// ring of strength G (of the newer one), closed at the foil by the bound vortex: spanwise
// vortices of strength G_j - G_{j+1} (shed, Kelvin) and trailing legs at y = +-b/2. The
// velocity at the stern foil's 3/4-chord point (mid-span) is the Biot-Savart sum of the straight
// segments, with a core of radius `core_radius` (vortex-lattice smoothing) so that a foil
// passing through the sheet sees a finite velocity.
//
// Left out, and why the variant is experimental: the wake moves neither with the orbital
// velocity of the waves (~0.07 m excursion at the foils' depth at 0.25 m / 8 m) nor by its
// self-induction. The second dominates: the sheet's own 0.1-0.2 m/s over the 3.6-9 s it takes to
// reach the stern foils would move it 0.4-1.8 m, while frozen it lies at the stern foils' depth,
// so they pass through its vortices at about the core radius and the answer depends on that
// numerical radius (session-13 review, 0.25 m / 8 m with the shipped coefficients: V_C 0.33,
// 0.33, 0.44 and 0.85 m/s for cores of 0.06, 0.12, 0.24 and 0.48 m, the wake's velocity then
// held over each step; without the wake 0.83).
// Convecting the elements by their mutual induction (O(N^2), ~100 elements) is the next step.
// Also left out: the two demihulls' foil pairs do not see each other (2.5 m apart); the stern
// foils' own wake and their upstream influence on the bow foils; in deep stall the
// "circulation" is the lift component of the normal force. The wake is frozen through a time
// step and its velocity evaluated at every RK4 stage (the simulator, sim/simulator.cpp).
#include <cstddef>
#include <deque>

namespace wavecat {

class TandemWake {
 public:
  struct Params {
    double span = 1.1;          ///< span of one foil (lifting line), m
    double spacing = 0.12;      ///< trailing-edge travel through the water between elements, m
    double core_radius = 0.12;  ///< vortex core radius, m
    /// Wake elements farther than this from the evaluation point are skipped, m: beyond the
    /// 3.2 m from the bow foils' bound vortex to the stern foils' 3/4 chord (the bound vortex
    /// itself is always included).
    double reach = 4.0;
    std::size_t max_elements = 2000;  ///< oldest dropped beyond this (a boat dithering in place)
  };

  TandemWake() = default;
  explicit TandemWake(const Params& p) : p_(p) {}

  bool empty() const { return elements_.empty(); }
  std::size_t size() const { return elements_.size(); }
  const Params& params() const { return p_; }

  /// Bow foil state at time t: trailing edge at earth (x_te, z_te), bound vortex (quarter chord)
  /// at (x_b, z_b), bound circulation G per unit span, m^2/s. Emits an element when the trailing
  /// edge has moved `spacing` from the last one (or on the first call).
  void update(double x_te, double z_te, double x_b, double z_b, double G);

  /// Velocity (u, w), m/s, earth frame, induced by the wake and the bound vortex at the earth
  /// point (x, z) on the foils' mid-span plane. Elements more than `reach` away are skipped.
  void induced(double x, double z, double& u, double& w) const;

  /// Forgets the oldest elements while they lie more than 2 x `reach` behind x (the wake the boat
  /// has sailed away from; behind = lower earth x, the boat sails toward +x).
  void prune(double x);

 private:
  struct Element { double x, z, G; };
  Params p_;
  std::deque<Element> elements_;  ///< oldest first
  double xb_ = 0, zb_ = 0, Gb_ = 0;  ///< current bound vortex
};

}  // namespace wavecat
