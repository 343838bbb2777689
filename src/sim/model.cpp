#include "sim/model.hpp"

#include <Eigen/LU>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

#include "io/format.hpp"

#include "sim/dynamics.hpp"
#include "vessel/parameters.hpp"

namespace wavecat {

namespace {

/// Static equilibrium in still water: hull heave z, pitch theta and hinge angles such that all
/// accelerations vanish at zero velocity. Newton with a finite-difference Jacobian.
void solve_equilibrium(Model& m) {
  const auto& h = m.vessel.hull;
  Eigen::Vector4d x(-h.design_draft + h.vcg, 0.0, m.foils[0].neutral, m.foils[1].neutral);
  auto residual = [&](const Eigen::Vector4d& y) {
    State s = assemble_state(m, 0.0, y[0], y[1], y[2], y[3]);
    s.t = 0.0;  // wave ramp is zero at t = 0: still water
    Vec9 qdd;
    Vec4 lam;
    if (!evaluate(m, s, qdd, lam)) throw std::runtime_error("static equilibrium: singular system");
    return Eigen::Vector4d(qdd[1], qdd[2], qdd[5], qdd[8]);
  };
  for (int it = 0; it < 50; ++it) {
    const Eigen::Vector4d r = residual(x);
    if (r.cwiseAbs().maxCoeff() < 1e-11) break;
    Eigen::Matrix4d J;
    for (int j = 0; j < 4; ++j) {
      Eigen::Vector4d xp = x;
      xp[j] += 1e-7;
      J.col(j) = (residual(xp) - r) / 1e-7;
    }
    Eigen::Vector4d dx = J.fullPivLu().solve(-r);
    // Limit the step so the hull cannot jump out of the water in one iteration.
    const double lim = 0.05;
    if (dx.cwiseAbs().maxCoeff() > lim) dx *= lim / dx.cwiseAbs().maxCoeff();
    x += dx;
    if (!x.allFinite()) break;
  }
  const Eigen::Vector4d r = residual(x);
  if (!x.allFinite() || r.cwiseAbs().maxCoeff() > 1e-6) {
    // Name the likely cause with its numbers (the session-13 audit found the generic message
    // for hull.mass = 5000 kg, foil1.stiffness = 0 and foil1.displaced_volume = 1 m^3 alike).
    const double rho = m.env.rho;
    double hull_volume_to_deck = 0.0;
    for (int i = 0; i < m.strips.n; ++i)
      hull_volume_to_deck += section_area(m.section, m.strips.w[i], h.depth) * m.strips.dx[i];
    double mass = m.hull_mass, foil_volume = 0.0;
    for (const FoilBody& fb : m.foils) {
      mass += fb.mass;
      foil_volume += fb.volume;
    }
    const double afloat = rho * (hull_volume_to_deck + foil_volume);
    std::string cause;
    if (mass >= afloat) {
      cause = "the vessel does not float: its " + format_g(mass, 5) + " kg (hull.mass + the foil masses) exceed the " +
              format_g(afloat, 5) + " kg of water the hulls displace immersed to the deck (hull.depth) with the foils";
    } else {
      for (int i = 0; i < 2 && cause.empty(); ++i) {
        const FoilBody& fb = m.foils[i];
        const std::string p = "foil" + std::to_string(i + 1);
        // Net vertical force on the foil (buoyancy - weight) and its largest moment about the
        // hinge, against what the spring gives at the stops.
        const double net = (rho * fb.volume - fb.mass) * m.env.g;
        const double arm = std::max(std::abs(fb.x_pivot - fb.x_centroid), std::abs(fb.x_pivot));
        const double spring_at_stop = fb.stiffness * fb.stop_angle + fb.stop_stiffness * 0.1;
        if (!(fb.stiffness > 0.0))
          cause = p + ".stiffness = " + format_g(fb.stiffness, 4) +
                  " N m/rad: the hinge needs a spring (> 0) to give the foil a rest angle";
        else if (std::abs(net) * arm > spring_at_stop)
          cause = p + ": buoyancy - weight = " + format_g(net, 4) + " N (" + p + ".displaced_volume, " + p +
                  ".mass) turns it about its hinge harder than its spring and stops can hold (" +
                  format_g(std::abs(net) * arm, 4) + " against " + format_g(spring_at_stop, 4) + " N m)";
      }
    }
    if (cause.empty())
      cause = "the vessel does not float level, or a foil has no restoring moment about its hinge (check hull.mass, "
              "hull.lcg, the foil masses and volumes, and foil1/foil2.stiffness > 0)";
    throw std::runtime_error("static equilibrium not found: " + cause);
  }
  const double draft = -(x[0] - h.vcg);
  if (draft >= h.depth)
    throw std::runtime_error("static equilibrium: the hull is immersed beyond its deck at the CG (draft " +
                             format_g(draft, 4) + " m >= hull.depth " + format_g(h.depth, 4) +
                             " m): hull.mass too large, or hull.lcg so far from the centre of buoyancy that it trims under");
  m.rest_z = x[0];
  m.rest_theta = x[1];
  m.rest_phi = {x[2], x[3]};
}

}  // namespace

Model build_model(const Vessel& v, const Coefficients& c, const WaveSpec& wave,
                  const BuildOptions& opt) {
  check_vessel_consistency(v);
  // Aggregate initialisation: the remaining members keep their default initialisers.
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmissing-field-initializers"
  Model m{v, c, opt.env, opt.switches, RegularWave(wave)};
#pragma GCC diagnostic pop
  const auto& h = v.hull;
  const double rho = m.env.rho;

  m.hull_mass = h.mass;
  m.hull_inertia = h.mass * h.pitch_gyradius * h.pitch_gyradius;
  m.section = SectionShape{h.beam, h.design_draft, h.depth, h.section_exponent};
  m.keel_to_cg = h.vcg;
  m.design_waterline_z = h.design_draft - h.vcg;
  if (opt.n_strips < 4 || opt.n_strips > kMaxStrips)
    throw std::invalid_argument("strips = " + std::to_string(opt.n_strips) + ": must be in [4, " +
                                std::to_string(kMaxStrips) + "]");
  const double L = h.length, dxs = L / opt.n_strips;
  const double demihulls = 2.0;
  const double sigma = h.section_exponent / (h.section_exponent + 1.0);  // area coefficient
  const double Clewis = lewis_heave_coefficient(0.5 * h.beam / h.design_draft, sigma);
  m.strip_zc_offset = h.design_draft / (h.section_exponent + 1.0);
  m.strips.kb = section_centroid_height(m.section);
  m.wetted_surface = 0.0;
  m.displacement_volume = 0.0;
  StripArrays& sa = m.strips;
  sa.n = opt.n_strips;
  for (int i = 0; i < sa.n; ++i) {
    const double xb = h.lcg - L + (i + 0.5) * dxs;  // body x of the strip centre
    sa.rx[i] = xb;
    sa.rz[i] = -h.vcg;  // keel; the forces act kb above it (hydro/hull_strips.hpp)
    sa.w[i] = waterline_factor(xb - (h.lcg - 0.5 * L), L, h.waterline_exponent);
    sa.dx[i] = dxs * demihulls;
    sa.bwl0[i] = h.beam * sa.w[i];
    sa.area0[i] = section_area(m.section, sa.w[i], h.design_draft);
    // Lewis coefficient of the midship section applied to every strip (the family of sections
    // is affine: same area coefficient, beam/draft falling to zero at the ends, where the
    // added mass vanishes with the breadth squared anyway).
    const double a33 = c.hull_added_mass * Clewis * rho * M_PI * sa.bwl0[i] * sa.bwl0[i] / 8.0;
    sa.a33dx[i] = a33 * sa.dx[i];
    m.wetted_surface += section_girth(m.section, sa.w[i], h.design_draft) * sa.dx[i];
    m.displacement_volume += sa.area0[i] * sa.dx[i];
  }
  m.hull_surge_added_mass = c.hull_surge_added_mass * rho * m.displacement_volume;
  m.wave_resistance = michell_table(L, h.beam, h.design_draft, h.waterline_exponent,
                                     h.section_exponent, 0.5 * m.wetted_surface, m.env.g);
  // Bow bluntness B_f = (1/B) int sin^2(beta) dy over the entrance, both sides (Fujii-Takahashi).
  {
    const int N = 2000;
    double bf = 0.0;
    double y1 = 0.5 * h.beam * waterline_factor(0.0, L, h.waterline_exponent);
    for (int i = 0; i < N; ++i) {
      const double x0 = 0.5 * L * i / N, x1 = 0.5 * L * (i + 1) / N;
      const double y0 = y1;  // the previous segment's end (one pow per node, not two)
      y1 = 0.5 * h.beam * waterline_factor(x1, L, h.waterline_exponent);
      const double dy = std::abs(y1 - y0), dl = std::sqrt((x1 - x0) * (x1 - x0) + dy * dy);
      if (dl > 0) bf += (dy / dl) * (dy / dl) * dy;
    }
    m.bluntness = 2.0 * bf / h.beam;
    const double kT = m.wave.wavenumber() * h.design_draft;
    const double I1 = std::cyl_bessel_i(1.0, kT), K1 = std::cyl_bessel_k(1.0, kT);
    m.reflection_draft_factor = M_PI * M_PI * I1 * I1 / (M_PI * M_PI * I1 * I1 + K1 * K1);
  }

  double vertical_mass = h.mass;
  double a33_total = 0.0, c33 = 0.0;
  for (int i = 0; i < m.strips.n; ++i) {
    a33_total += m.strips.a33dx[i];
    c33 += rho * m.env.g * m.strips.bwl0[i] * m.strips.dx[i];
  }
  m.strip_heave_added_mass = a33_total;
  vertical_mass += a33_total;

  for (int i = 0; i < 2; ++i) {
    const FoilParams& fp = v.foil[i];
    FoilBody& fb = m.foils[i];
    const double cch = fp.chord, b = 0.5 * fp.chord;
    fb.mass = fp.mass;
    fb.inertia = fp.inertia;
    fb.volume = fp.displaced_volume;
    fb.chord = cch;
    fb.area = fp.span * cch * fp.count;
    fb.m33 = c.foil_added_mass * rho * M_PI * b * b * fp.span * fp.count;
    fb.m55 = c.foil_added_mass * rho * M_PI * b * b * b * b / 8.0 * fp.span * fp.count;
    fb.x_pivot = cch * (fp.cg - fp.pivot);
    fb.x_quarter = cch * (fp.cg - 0.25);
    fb.x_mid = cch * (fp.cg - 0.5);
    fb.x_threequarter = cch * (fp.cg - 0.75);
    fb.x_centroid = cch * (fp.cg - 0.42);  // NACA 00xx area centroid at 0.42 c
    fb.hinge_on_hull = Vec2(h.lcg - fp.x, m.design_waterline_z - fp.depth);
    fb.polar = FoilModelParams{};
    fb.polar.aspect_ratio = fp.span / fp.chord;
    fb.polar.span_efficiency = c.foil_span_efficiency;
    fb.polar.lift_factor = c.foil_lift_slope;
    fb.polar.drag_factor = c.foil_drag;
    fb.polar.stall_spread = c.foil_stall_spread;
    fb.polar.table = foil_coefficient_table(fb.polar);
    fb.stiffness = hinge_stiffness_multiplier(c, i) * fp.stiffness;
    fb.neutral = fp.neutral_angle;
    fb.damping = fp.damping;
    fb.stop_angle = fp.stop_angle;
    fb.stop_stiffness = fp.stop_stiffness;
    // Pitch inertia about the hinge, rigid plus added (added inertia about mid-chord shifted).
    const double d_cg = fb.x_pivot, d_mid = fb.x_pivot - fb.x_mid;
    const double I_hinge = fb.inertia + fb.mass * d_cg * d_cg + fb.m55 + fb.m33 * d_mid * d_mid;
    fb.stop_damping = std::sqrt(fb.stop_stiffness * I_hinge);  // half of critical (2 sqrt(kI))
    fb.stop_omega = std::sqrt(fb.stop_stiffness / I_hinge);
    fb.hinge_rate = std::max(fb.damping / I_hinge, std::sqrt(std::max(fb.stiffness, 0.0) / I_hinge));
    m.system.hinges[i] = Hinge{0, i + 1, fb.hinge_on_hull, Vec2(fb.x_pivot, 0.0)};
    vertical_mass += fb.mass + fb.m33;
  }
  // The water must be deeper than the foils can reach (hinge depth plus the longer part of the
  // chord, swung straight down); below the seabed the wave kinematics would be evaluated outside
  // the fluid, and a forecast at 0.5 m depth gave a plausible-looking 0.142 m/s.
  double reach = 0.0;
  std::string deepest;
  for (int i = 0; i < 2; ++i) {
    const FoilParams& fp = v.foil[i];
    const double r = fp.depth + foil_swept_radius(fp);
    if (r > reach) {
      reach = r;
      deepest = "foil" + std::to_string(i + 1);
    }
  }
  if (!(wave.depth > reach))
    throw std::invalid_argument("water depth = " + format_g(wave.depth, 6) + " m: must exceed " +
                                format_g(reach, 4) + " m, the deepest reach of " + deepest +
                                " (" + deepest + ".depth + the chord aft of its hinge)");
  m.heave_natural_omega = std::sqrt(c33 / vertical_mass);
  {
    // b33 = C rho g^2 (2 sin(omega^2 b / 2g) exp(-omega^2 T / g))^2 / omega^3 per unit length, as
    // in the strip forces (hydro/hull_strips.cpp), scanned over the encounter frequencies the
    // right-hand side can use (sim/dynamics.cpp clamps omega_e at 0.3 omega_n from below).
    const double g = m.env.g, T = m.section.draft;
    double pitch_inertia = m.hull_inertia;
    for (int i = 0; i < m.strips.n; ++i) pitch_inertia += m.strips.a33dx[i] * m.strips.rx[i] * m.strips.rx[i];
    double rate = m.heave_natural_omega;
    for (int j = 0; j <= 60; ++j) {
      const double om = (0.3 + 0.1 * j) * m.heave_natural_omega, w2 = om * om;
      const double pre = radiation_damping_prefactor(c.hull_radiation_damping, rho, g, om, T);
      double B33 = 0.0, B55 = 0.0;
      for (int i = 0; i < m.strips.n; ++i) {
        const double sn = std::sin(std::min(0.5 * M_PI, 0.5 * w2 * m.strips.bwl0[i] / g));
        const double b = pre * sn * sn * m.strips.dx[i];
        B33 += b;
        B55 += b * m.strips.rx[i] * m.strips.rx[i];
      }
      rate = std::max({rate, B33 / vertical_mass, B55 / pitch_inertia});
    }
    m.hull_rate = rate;
  }
  m.ramp_time = opt.ramp_periods * m.wave.period();
  m.wake_lead = v.foil[0].x <= v.foil[1].x ? 0 : 1;  // x: m aft of the bow
  m.added_resistance_length_factor =
      std::pow(v.hull.length / m.wave.spec().wavelength, c.added_resistance_exponent);
  // The rest state is the free-floating equilibrium: no towing carriage pulling on it.
  const double tow = m.switches.tow_speed;
  m.switches.tow_speed = std::numeric_limits<double>::quiet_NaN();
  solve_equilibrium(m);
  m.switches.tow_speed = tow;
  const Rot2 R0(m.rest_theta);
  const Vec2 r0(m.strips.rx[0], m.strips.rz[0]), r1(m.strips.rx[1], m.strips.rz[1]);
  // The surge force's du/dt is sampled at the section centroid's depth at rest (the first-order
  // area-weighted depth of the section; until session 14 at the vertical sampling depth, the
  // mean contour depth T/(n+1) above the keel: 2T/3 below the waterline instead of 3T/8, which
  // left the surge force 7 % low at lambda = 8 m).
  m.fk_sampling_z0 = m.rest_z + R0.apply(r0)[1] + m.strips.kb;
  // Each strip's immersion at rest (the centroid's, as hull_strips.cpp measures it): the zero of
  // the forward-speed terms' relative displacement. The equilibrium solve above ran in still
  // water at rest, where those terms are zero whatever h_rest holds.
  for (int i = 0; i < m.strips.n; ++i) {
    const double Rr_z = R0.apply(Vec2(m.strips.rx[i], m.strips.rz[i] + m.strips.kb))[1];
    m.strips.h_rest[i] = -(m.rest_z + Rr_z - m.strips.kb);
  }
  m.fk_sampling_dz = R0.apply(r1 - r0)[1];
  m.fk_sampling_exp[0] = std::exp(m.wave.wavenumber() * m.fk_sampling_z0);
  m.fk_sampling_exp[1] = std::exp(m.wave.wavenumber() * m.fk_sampling_dz);
  return m;
}

}  // namespace wavecat
