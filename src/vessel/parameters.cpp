#include "vessel/parameters.hpp"

#include "io/format.hpp"

#include <charconv>
#include <cmath>
#include <sstream>
#include <stdexcept>

namespace wavecat {
namespace {

constexpr double kDeg = 3.14159265358979323846 / 180.0;

std::string fmt(double x) {
  std::ostringstream o;
  o.precision(6);
  o << x;
  return o.str();
}

std::vector<ParamInfo> build_table() {
  std::vector<ParamInfo> t;
  auto add = [&](std::string name, std::string unit, double lo, double hi, std::string desc,
                 std::function<double&(Vessel&, Coefficients&)> ref, double to_si = 1.0,
                 ParamKind kind = ParamKind::Vessel) {
    t.push_back(ParamInfo{std::move(name), std::move(unit), std::move(desc), lo, hi, to_si, kind,
                          false, std::move(ref)});
  };
  // Hull (Table 1 of the paper where stated; the rest is reasoned in the vessel file).
  add("hull.length", "m", 1.0, 20.0, "demihull length", [](Vessel& v, Coefficients&) -> double& { return v.hull.length; });
  add("hull.beam", "m", 0.1, 3.0, "demihull breadth", [](Vessel& v, Coefficients&) -> double& { return v.hull.beam; });
  add("hull.depth", "m", 0.1, 3.0, "demihull height, keel to deck", [](Vessel& v, Coefficients&) -> double& { return v.hull.depth; });
  add("hull.design_draft", "m", 0.05, 2.0, "draft that defines the section shape; also below hull.depth", [](Vessel& v, Coefficients&) -> double& { return v.hull.design_draft; });
  add("hull.spacing", "m", 0.5, 10.0, "distance between demihull centrelines (no effect in the vertical-plane model)", [](Vessel& v, Coefficients&) -> double& { return v.hull.spacing; });
  add("hull.waterline_exponent", "-", 1.0, 8.0, "p in the waterline half-breadth (B/2)(1-|2x/L|^p)", [](Vessel& v, Coefficients&) -> double& { return v.hull.waterline_exponent; });
  add("hull.section_exponent", "-", 1.0, 8.0, "n in the section half-breadth (B/2)(1-(1-s/T)^n)", [](Vessel& v, Coefficients&) -> double& { return v.hull.section_exponent; });
  add("hull.mass", "kg", 50.0, 5000.0, "hull body mass without the foil pairs", [](Vessel& v, Coefficients&) -> double& { return v.hull.mass; });
  add("hull.lcg", "m", 0.5, 19.5, "centre of gravity aft of the bow; also inside the hull, 0 < lcg < hull.length", [](Vessel& v, Coefficients&) -> double& { return v.hull.lcg; });
  add("hull.vcg", "m", 0.0, 3.0, "centre of gravity above the keel", [](Vessel& v, Coefficients&) -> double& { return v.hull.vcg; });
  add("hull.pitch_gyradius", "m", 0.1, 10.0, "pitch radius of gyration about the CG", [](Vessel& v, Coefficients&) -> double& { return v.hull.pitch_gyradius; });
  for (int i = 0; i < 2; ++i) {
    const std::string p = "foil" + std::to_string(i + 1) + ".";
    const std::string which = i == 0 ? "bow foil pair #1" : "stern foil pair #2";
    add(p + "x", "m", 0.0, 20.0, which + ": shaft (hinge) position aft of the bow; also within [0, hull.length], the two pairs' swept circles apart", [i](Vessel& v, Coefficients&) -> double& { return v.foil[i].x; });
    add(p + "depth", "m", 0.2, 5.0, which + ": hinge depth below the still waterline at rest; also deep enough that the foil clears the keel over its swing", [i](Vessel& v, Coefficients&) -> double& { return v.foil[i].depth; });
    add(p + "span", "m", 0.1, 5.0, which + ": span of one foil", [i](Vessel& v, Coefficients&) -> double& { return v.foil[i].span; });
    add(p + "chord", "m", 0.05, 2.0, which + ": chord", [i](Vessel& v, Coefficients&) -> double& { return v.foil[i].chord; });
    add(p + "pivot", "-", 0.0, 0.5, which + ": hinge position aft of the leading edge, fraction of chord", [i](Vessel& v, Coefficients&) -> double& { return v.foil[i].pivot; });
    add(p + "cg", "-", 0.1, 0.9, which + ": centre of gravity aft of the leading edge, fraction of chord", [i](Vessel& v, Coefficients&) -> double& { return v.foil[i].cg; });
    add(p + "mass", "kg", 0.5, 500.0, which + ": mass of the pair", [i](Vessel& v, Coefficients&) -> double& { return v.foil[i].mass; });
    add(p + "displaced_volume", "m^3", 0.0, 1.0, which + ": water volume displaced by the pair", [i](Vessel& v, Coefficients&) -> double& { return v.foil[i].displaced_volume; });
    add(p + "inertia", "kg m^2", 0.001, 100.0, which + ": pitch inertia of the pair about its own CG", [i](Vessel& v, Coefficients&) -> double& { return v.foil[i].inertia; });
    // From 0.001 N m/rad (any spring > 0): without one the foil has no rest angle and the static
    // equilibrium fails ("needs a spring (> 0)"), which the range [0, 5000] listed as allowed
    // (probe, session 23).
    add(p + "stiffness", "N m/rad", 1e-3, 5000.0, which + (i == 0 ? ": hinge spring stiffness of the pair (the model uses it times coef.hinge_stiffness, which follows foil1 wherever foil1.x puts it)" : ": hinge spring stiffness of the pair (the model uses it times coef.hinge_stiffness_stern, or coef.hinge_stiffness when that is 0; the multiplier follows foil2 wherever foil2.x puts it)"), [i](Vessel& v, Coefficients&) -> double& { return v.foil[i].stiffness; });
    add(p + "neutral_angle", "deg", -30.0, 30.0, which + ": spring neutral angle relative to the hull (+ = nose down)", [i](Vessel& v, Coefficients&) -> double& { return v.foil[i].neutral_angle; }, kDeg);
    add(p + "damping", "N m s/rad", 0.0, 1000.0, which + ": hinge viscous damping of the pair", [i](Vessel& v, Coefficients&) -> double& { return v.foil[i].damping; });
    add(p + "stop_angle", "deg", 5.0, 80.0, which + ": |hinge angle| at which the stops engage", [i](Vessel& v, Coefficients&) -> double& { return v.foil[i].stop_angle; }, kDeg);
    add(p + "stop_stiffness", "N m/rad", 10.0, 1.0e5, which + ": stiffness of the soft stops", [i](Vessel& v, Coefficients&) -> double& { return v.foil[i].stop_stiffness; });
  }
  auto coef = [&](std::string name, double lo, double hi, std::string desc,
                  std::function<double&(Coefficients&)> f) {
    add("coef." + name, "-", lo, hi, std::move(desc),
        [f](Vessel&, Coefficients& c) -> double& { return f(c); }, 1.0, ParamKind::Coefficient);
  };
  coef("form_factor", 0.0, 2.0, "ITTC-1957 form factor k in (1+k) C_F", [](Coefficients& c) -> double& { return c.form_factor; });
  coef("wave_making", 0.0, 5.0, "multiplier on the Michell thin-ship calm-water wave-making resistance", [](Coefficients& c) -> double& { return c.wave_making; });
  coef("added_resistance_motion", 0.0, 50.0, "multiplier on the Gerritsma-Beukelman radiated-energy added resistance", [](Coefficients& c) -> double& { return c.added_resistance_motion; });
  coef("added_resistance_reflection", 0.0, 50.0, "multiplier on the short-wave reflection added resistance", [](Coefficients& c) -> double& { return c.added_resistance_reflection; });
  coef("added_resistance_empirical", 0.0, 50.0, "empirical added resistance sigma_aw = c (L/lambda)^m per demihull (0 = off)", [](Coefficients& c) -> double& { return c.added_resistance_empirical; });
  coef("added_resistance_exponent", 0.0, 8.0, "exponent m of the empirical added resistance (L/lambda)^m", [](Coefficients& c) -> double& { return c.added_resistance_exponent; });
  coef("foil_unsteady", 0.0, 1.0, "blend of quasi-steady (0) and Wagner/Jones lagged (1) foil lift", [](Coefficients& c) -> double& { return c.foil_unsteady; });
  coef("foil_dynamic_stall", 0.0, 1.0, "blend of quasi-steady (0) and separation-lag dynamic (1) stall", [](Coefficients& c) -> double& { return c.foil_dynamic_stall; });
  coef("foil_stall_lag", 1.0, 20.0, "separation-point time constant T_f of the dynamic stall model, semi-chords", [](Coefficients& c) -> double& { return c.foil_stall_lag; });
  coef("foil_vortex_lift", 0.0, 3.0, "scale of the leading-edge-vortex lift of dynamic stall (0 = off, 1 = Leishman-Beddoes-like; hydro/foil.hpp VortexLift)", [](Coefficients& c) -> double& { return c.foil_vortex_lift; });
  t.back().later_switch = true;
  coef("foil_tandem_wake", 0.0, 2.0, "scale of the bow foils' wake velocity at the stern foils (0 = off, 1 = free vortex wake; hydro/tandem_wake.hpp)", [](Coefficients& c) -> double& { return c.foil_tandem_wake; });
  t.back().later_switch = true;
  coef("hull_added_mass", 0.2, 3.0, "multiplier on Lewis-form strip heave added mass", [](Coefficients& c) -> double& { return c.hull_added_mass; });
  coef("hull_radiation_damping", 0.0, 20.0, "multiplier on 2-D strip radiation damping", [](Coefficients& c) -> double& { return c.hull_radiation_damping; });
  coef("hull_viscous_heave", 0.0, 10.0, "quadratic heave drag coefficient on the waterline breadth", [](Coefficients& c) -> double& { return c.hull_viscous_heave; });
  coef("hull_surge_added_mass", 0.0, 0.5, "surge added mass over displaced mass", [](Coefficients& c) -> double& { return c.hull_surge_added_mass; });
  coef("foil_lift_slope", 0.2, 2.0, "multiplier on the finite-span lift curve", [](Coefficients& c) -> double& { return c.foil_lift_slope; });
  coef("foil_drag", 0.2, 5.0, "multiplier on section drag", [](Coefficients& c) -> double& { return c.foil_drag; });
  coef("foil_added_mass", 0.1, 1.5, "3-D factor on 2-D flat-plate foil added mass", [](Coefficients& c) -> double& { return c.foil_added_mass; });
  coef("foil_span_efficiency", 0.3, 1.0, "span efficiency e for induced angle and induced drag", [](Coefficients& c) -> double& { return c.foil_span_efficiency; });
  add("coef.foil_stall_spread", "deg", 0.0, 15.0, "spanwise spread of foil stall: std. dev. of the local angle of attack along the span (0 = off)", [](Vessel&, Coefficients& c) -> double& { return c.foil_stall_spread; }, kDeg, ParamKind::Coefficient);
  coef("hinge_stiffness", 0.05, 20.0, "multiplier on the foil pairs' hinge spring stiffness (the stern pair's too unless coef.hinge_stiffness_stern is set; the paper gives no spring)", [](Coefficients& c) -> double& { return c.hinge_stiffness; });
  coef("hinge_stiffness_stern", 0.0, 20.0, "multiplier on the stern pair's (foil2) hinge spring stiffness in place of coef.hinge_stiffness (0 = the same as the bow pair's, the model up to session 20)", [](Coefficients& c) -> double& { return c.hinge_stiffness_stern; });
  t.back().later_switch = true;  // 0 = the model before it: older files and sweeps mean the same
  coef("foil_force_midchord", 0.0, 1.0, "direction of the foils' lift and drag: the 3/4-chord flow (0, sessions 1-15) or the mid-chord flow (1, energy-consistent: the default since session 17, and the shipped calibration's)", [](Coefficients& c) -> double& { return c.foil_force_midchord; });
  // Not a later switch since session 17: its default (1) is not the model of the files that
  // omit it (sessions 1-15 wrote none and meant 0), so a file without it is warned about.
  t.back().omitted_note = "coef.foil_force_midchord defaults to 1 (mid-chord force direction) since session 17, and a "
                          "file written before session 16 was fitted with 0: add foil_force_midchord = 0 under [coef] to run it so";
  coef("foil_force_attached_only", 0.0, 1.0, "experimental: turn only the attached part of the foil force to the mid-chord flow (weight of the static separation point; 0 = off)", [](Coefficients& c) -> double& { return c.foil_force_attached_only; });
  t.back().later_switch = true;
  coef("hull_forward_speed_terms", 0.0, 1.0, "forward-speed terms of strip theory (Salvesen-Tuck-Faltinsen: U d/dx of the sectional momentum, in pitch and the slab's relative velocity U tan theta; 0 = off, sessions 1-17; 1 = on, the default since session 18, and the shipped calibration's)", [](Coefficients& c) -> double& { return c.hull_forward_speed_terms; });
  // Not a later switch since session 18, for the reason of coef.foil_force_midchord above: files
  // written before session 18 that omit it meant 0.
  t.back().omitted_note = "coef.hull_forward_speed_terms defaults to 1 (the hull's forward-speed terms on) since session 18, "
                          "and a file written before then that omits it was fitted without them: add hull_forward_speed_terms = 0 under [coef] to run it so";
  t.back().fingerprint_skips_zero = true;  // sweeps of session 17 and before, at 0, still resume
  return t;
}

}  // namespace

const std::vector<ParamInfo>& parameter_table() {
  static const std::vector<ParamInfo> table = build_table();
  return table;
}

const ParamInfo* find_parameter(std::string_view name) {
  for (const auto& p : parameter_table())
    if (p.name == name) return &p;
  return nullptr;
}

double get_parameter(const ParamInfo& p, const Vessel& v, const Coefficients& c) {
  Vessel vv = v;
  Coefficients cc = c;
  return p.ref(vv, cc) / p.to_si;
}

void set_parameter(const ParamInfo& p, double value, Vessel& v, Coefficients& c) {
  if (!std::isfinite(value) || value < p.min || value > p.max) {
    // The value in its shortest exact form (2.0000001 printed as "2" read as inside [0, 2]), and
    // no "-" for a dimensionless range.
    char shortest[32];
    const auto end = std::to_chars(shortest, shortest + sizeof shortest, value).ptr;
    throw std::invalid_argument(p.name + " = " + std::string(shortest, end) + ": must be in [" + fmt(p.min) +
                                ", " + fmt(p.max) + "]" + (p.unit == "-" ? std::string() : " " + p.unit));
  }
  p.ref(v, c) = value * p.to_si;
}

std::optional<double> parse_number(std::string_view text) {
  while (!text.empty() && text.front() == ' ') text.remove_prefix(1);
  while (!text.empty() && text.back() == ' ') text.remove_suffix(1);
  if (text.empty()) return std::nullopt;
  double x = 0;
  const char* b = text.data();
  const char* e = b + text.size();
  if (*b == '+') {
    ++b;
    if (b == e || *b == '+' || *b == '-') return std::nullopt;  // "+-5" is not a number
  }
  auto [ptr, ec] = std::from_chars(b, e, x);
  if (ec != std::errc() || ptr != e || !std::isfinite(x)) return std::nullopt;
  return x;
}

void apply_assignment(std::string_view a, Vessel& v, Coefficients& c) {
  const auto eq = a.find('=');
  if (eq == std::string_view::npos)
    throw std::invalid_argument("--set " + std::string(a) + ": expected NAME=VALUE");
  const std::string name = assignment_name(a);
  if (name.empty()) throw std::invalid_argument("--set " + std::string(a) + ": no parameter name before '=' (NAME=VALUE)");
  const ParamInfo* p = find_parameter(name);
  if (!p)
    throw std::invalid_argument("--set " + excerpt(name) + ": unknown parameter (see `wavecat params`)");
  const auto x = parse_number(a.substr(eq + 1));
  if (!x)
    throw std::invalid_argument(name + " = '" + excerpt(a.substr(eq + 1)) +
                                "': not a number; allowed range [" + fmt(p->min) + ", " +
                                fmt(p->max) + "]" + (p->unit == "-" ? std::string(" (dimensionless)") : " " + p->unit));
  set_parameter(*p, *x, v, c);
}

void check_vessel_consistency(const Vessel& v) {
  const auto& h = v.hull;
  auto fail = [](const std::string& m) { throw std::invalid_argument(m); };
  if (h.design_draft >= h.depth)
    fail("hull.design_draft = " + fmt(h.design_draft) + ": must be below hull.depth = " + fmt(h.depth) + " m");
  if (h.lcg <= 0.0 || h.lcg >= h.length)
    fail("hull.lcg = " + fmt(h.lcg) + ": must be in (0, hull.length = " + fmt(h.length) + ") m");
  for (int i = 0; i < 2; ++i) {
    const auto& f = v.foil[i];
    const std::string p = "foil" + std::to_string(i + 1) + ".";
    if (f.x < 0.0 || f.x > h.length)
      fail(p + "x = " + fmt(f.x) + ": shaft must be within the hull length [0, " + fmt(h.length) + "] m");
    // The foil's swept circle (radius = largest distance from the hinge to an edge) must stay
    // below the keel at rest.
    const double reach = foil_swept_radius(f);
    if (f.depth - reach * std::sin(f.stop_angle) <= h.design_draft)
      fail(p + "depth = " + fmt(f.depth) + ": foil must clear the keel over its swing; need depth > " +
           fmt(h.design_draft + reach * std::sin(f.stop_angle)) + " m");
  }
  // Foils clear of each other: swept circles must not overlap.
  const double r0 = foil_swept_radius(v.foil[0]), r1 = foil_swept_radius(v.foil[1]);
  const double dx = v.foil[1].x - v.foil[0].x, dz = v.foil[1].depth - v.foil[0].depth;
  if (std::hypot(dx, dz) <= r0 + r1)
    fail("foil1.x = " + fmt(v.foil[0].x) + " m and foil2.x = " + fmt(v.foil[1].x) +
         " m: foil pairs overlap over their swing; the hinges must be more than " + fmt(r0 + r1) +
         " m apart (their swept radii)");
}

}  // namespace wavecat
