#include "sim/dynamics.hpp"

#include <algorithm>
#include <cmath>

namespace wavecat {

double wave_ramp(const Model& m, double t) {
  if (m.wave.spec().height <= 0.0) return 0.0;
  if (t >= m.ramp_time) return 1.0;
  if (t <= 0.0) return 0.0;
  return 0.5 * (1.0 - std::cos(M_PI * t / m.ramp_time));
}

State assemble_state(const Model& m, double x, double z, double theta, double phi1, double phi2) {
  State s;
  s.q.segment<3>(0) = Vec3(x, z, theta);
  const double phi[2] = {phi1, phi2};
  const Rot2 Rh(theta);
  for (int i = 0; i < 2; ++i) {
    const FoilBody& fb = m.foils[i];
    const double th = theta + phi[i];
    const Vec2 hinge = Vec2(x, z) + Rh.apply(fb.hinge_on_hull);
    const Vec2 cg = hinge - Rot2(th).apply(Vec2(fb.x_pivot, 0.0));
    s.q.segment<3>(3 * (i + 1)) = Vec3(cg[0], cg[1], th);
  }
  return s;
}

namespace {

inline FlowPoint scale_flow(FlowPoint f, double ramp) {
  if (ramp == 1.0) return f;
  f.u *= ramp; f.w *= ramp; f.ut *= ramp; f.wt *= ramp;
  f.ux *= ramp; f.uz *= ramp; f.wx *= ramp; f.wz *= ramp; f.p_dyn *= ramp;
  return f;
}


}  // namespace

bool evaluate(const Model& m, const State& s, Vec9& qdd, Vec4& lambda, Outputs* out,
              VecAero* aero_rate) {
  if (aero_rate) aero_rate->setZero();
  const double t = s.t;
  const double rho = m.env.rho, g = m.env.g;
  const double ramp = wave_ramp(m, t);
  const bool waves = ramp > 0.0;
  const Coefficients& cf = m.coef;

  std::array<Mat3, 3> M;
  Vec9 f = Vec9::Zero();

  // ------------------------------------------------------------------ hull (strip theory)
  const Vec3 qh = s.q.segment<3>(0), vh = s.qd.segment<3>(0);
  const Rot2 Rh(qh[2]);
  std::array<Rot2, 3> body_rot{Rh, Rh, Rh};  // hull, foil 1, foil 2 (foils set below)
  M[0].setZero();
  M[0].diagonal() << m.hull_mass + m.hull_surge_added_mass, m.hull_mass, m.hull_inertia;
  Vec3 fh(0.0, -m.hull_mass * g, 0.0);
  const double u = vh[0];
  const double omega_e =
      waves ? std::max(std::abs(m.wave.encounter_omega(u)), 0.3 * m.heave_natural_omega)
            : m.heave_natural_omega;
  // 2-D radiation damping: b33 = rho g^2 A^2 / omega^3, A = 2 sin(omega^2 b/2g) exp(-omega^2 T/g).
  const double w2 = omega_e * omega_e;
  const double damp_pre = radiation_damping_prefactor(cf.hull_radiation_damping, rho, g, omega_e, m.section.draft);
  double hull_fk_x = 0.0;   // Froude-Krylov x-force on the hull (strip sum)
  double hull_rf = 0.0, hull_rw = 0.0, hull_raw = 0.0;  // friction, wave making, added (+ aft)
  double gb_integral = 0.0; // sum of b33 dx w_r^2 (Gerritsma-Beukelman)
  double a_zt = 0.0, a_tt = 0.0;  // strip added mass in the hull's (z, theta) block
  // Wave flow at every strip's sampling point (one sweep along the straight keel line), then
  // the strip forces for all strips at once (hydro/hull_strips.hpp), summed in strip order.
  StripFlow flow;
  const int ns = m.strips.n;
  if (waves) {
    const Vec2 p0 = Vec2(qh[0], qh[1]) + Rh.apply(Vec2(m.strips.rx[0], m.strips.rz[0]));
    const Vec2 step = Rh.apply(Vec2(m.strips.rx[1] - m.strips.rx[0], m.strips.rz[1] - m.strips.rz[0]));
    const double za0 = p0[1] + m.strip_zc_offset;
    // The Froude-Krylov surge force samples du/dt at each strip's instantaneous x and its
    // centroid's depth at rest (ModelSwitches::froude_krylov_surge_at_rest_depth), or, switched
    // off, at the moving centroid (the keel line kb up).
    if (m.switches.froude_krylov_surge_at_rest_depth)
      m.wave.strip_sweep(p0[0], step[0], za0, step[1], m.fk_sampling_z0, m.fk_sampling_dz, ns, t,
                         ramp, flow.p_dyn, flow.w, flow.wt, flow.wx, flow.wz, flow.ut_rest,
                         m.fk_sampling_exp);
    else
      m.wave.strip_sweep(p0[0], step[0], za0, step[1], p0[1] + m.strips.kb, step[1], ns, t, ramp,
                         flow.p_dyn, flow.w, flow.wt, flow.wx, flow.wz, flow.ut_rest);
  } else {
    const int n4 = (ns + 3) / 4 * 4;  // with the kernel's padding lanes
    for (double* a : {flow.p_dyn, flow.w, flow.wt, flow.wx, flow.wz, flow.ut_rest})
      std::fill_n(a, n4, 0.0);
  }
  StripMotion sm;
  sm.z = qh[1];
  sm.u = vh[0];
  sm.w = vh[1];
  sm.theta_dot = vh[2];
  sm.cos_theta = Rh.c;
  sm.sin_theta = Rh.s;
  sm.rho = rho;
  sm.g = g;
  sm.omega_sq = w2;
  sm.damping_prefactor = damp_pre;
  sm.viscous_heave = cf.hull_viscous_heave;
  sm.surge_wave_density = rho * (1.0 + cf.hull_surge_added_mass);
  sm.forward_speed = cf.hull_forward_speed_terms * u;  // 0: off (hydro/hull_strips.hpp)
  sm.tan_theta = sm.forward_speed != 0.0 ? Rh.s / Rh.c : 0.0;  // only the switch reads it
  StripForces sf;
  strip_forces(m.section, m.strips, flow, sm, sf);
  double fhx = fh[0], fhz = fh[1], fht = fh[2];
  for (int i = 0; i < ns; ++i) {
    const double a33 = m.strips.a33dx[i], dz = sf.dz_dtheta[i];
    hull_fk_x += sf.fx[i];
    fhx += sf.fx[i];
    fhz += sf.fz[i];
    fht += sf.moment[i];
    gb_integral += sf.b33_wr2[i];
    // Mass matrix: a33 J J^T with J = (0, 1, dz/dtheta) (the z-z sum is a model constant).
    a_zt += a33 * dz;
    a_tt += a33 * dz * dz;
  }
  fh = Vec3(fhx, fhz, fht);
  M[0](1, 1) += m.strip_heave_added_mass;
  M[0](1, 2) += a_zt;
  M[0](2, 1) += a_zt;
  M[0](2, 2) += a_tt;
  // Hydrodynamic x-force on the hull without the surge added mass: Froude-Krylov plus resistance.
  double hull_fx = hull_fk_x;
  if (m.switches.hull_resistance) {
    const double L = m.vessel.hull.length;
    const double Re = std::abs(u) * L / m.env.nu;
    const double Rf =
        0.5 * rho * m.wetted_surface * ittc57_cf(Re) * (1.0 + cf.form_factor) * u * std::abs(u);
    // Calm-water wave making of both demihulls (Michell; no interference between them).
    const double Rw = cf.wave_making * 2.0 * m.wave_resistance->resistance(u, rho);
    double Raw = 0.0;
    if (waves) {
      const double k = m.wave.wavenumber();
      Raw += cf.added_resistance_motion * k / omega_e * gb_integral;
      // Short-wave reflection (Fujii & Takahashi 1975): 1/2 rho g zeta^2 B B_f alpha_d (1 + alpha_U)
      const double za = 0.5 * m.wave.spec().height * ramp;
      const double alpha_d = m.reflection_draft_factor;
      // Speed factors of the drift force, written for a bow meeting the waves. In following
      // seas the boat moves WITH them and meets them more slowly (Faltinsen's short-wave
      // asymptote flips the sign of its speed term), so there the Froude number is signed,
      // -u / sqrt(g L), and the factors fall (floored at 0) as the boat speeds up; with |u|, as
      // before, the drift force pushed a following-sea boat forward harder the faster it went,
      // onto surf-riding. Head seas keep |u|, also for the moments a boat drifts back: the
      // shipped fit was made so, and the signed form there moved it (start-up transients) to a
      // set with one of the 16 paper cells unsteady; a refit is left for later (README).
      const bool following = m.wave.direction() > 0.0;
      const double Fn = (following ? -u : std::abs(u)) / std::sqrt(g * L);
      const double CU = std::max(10.0, 68.0 - 310.0 * m.bluntness);
      Raw += cf.added_resistance_reflection * 0.5 * rho * g * za * za *
             (2.0 * m.vessel.hull.beam) * m.bluntness * alpha_d * std::max(0.0, 1.0 + CU * Fn);
      if (cf.added_resistance_empirical > 0.0) {
        // Empirical correlation with the speed factor a2(Fn) of STAwave-2 (ITTC Recommended
        // Procedure 7.5-02-07-02.2, 2014): a2 = 0.0072 + 0.1676 Fn below Fn = 0.12, else
        // Fn^1.5 exp(-3.5 Fn); normalised to 1 at Fn = 0.12, so the drift force at rest is 27 %
        // of that under way and a boat starting from rest is not pushed backward by it.
        const double B = m.vessel.hull.beam;
        const double a2 = Fn < 0.12 ? std::max(0.0, 0.0072 + 0.1676 * Fn)
                                    : Fn * std::sqrt(Fn) * std::exp(-3.5 * Fn);
        const double a2_ref = 0.0072 + 0.1676 * 0.12;
        const double sigma =
            cf.added_resistance_empirical * (a2 / a2_ref) * m.added_resistance_length_factor;
        // Capped at the short-wave limit: no mean wave force exceeds that of total reflection
        // at a wall as wide as both bows, 1/2 rho g zeta^2 (2 B), times the forward-speed factor
        // of the short-wave asymptote, 1 + 2 omega U / g (Faltinsen et al. 1980), U the speed
        // INTO the waves, signed (a boat drifting back in head seas, or running with following
        // ones, gets a lower cap; the |u| of Fn above is the fit's convention, the cap is not
        // fitted). The correlation is fitted at
        // lambda / L = 1.5-3, where it stays below the cap (every paper cell: the shipped
        // figures are unchanged), and grows as (L / lambda)^m beyond; without the cap, waves of
        // 0.5-1 m pushed the boat back with 10-50 times the reflection limit (review, session 21).
        const double U = following ? -u : u;
        const double cap = 0.5 * rho * g * za * za * (2.0 * B) *
                           std::max(0.0, 1.0 + 2.0 * m.wave.omega() * U / g);
        Raw += std::min(2.0 * sigma * rho * g * za * za * B * B / L, cap);
      }
    }
    // Added resistance is a mean drift force along the wave's direction of travel.
    const double Fx = -Rf - Rw + m.wave.direction() * Raw;
    hull_rf = Rf;
    hull_rw = Rw;
    hull_raw = -m.wave.direction() * Raw;
    fh[0] += Fx;
    hull_fx += Fx;
  }

  // ------------------------------------------------------------------ foil pairs
  double foil_fx[2] = {0, 0};
  Vec3 foil_jn[2];
  double alpha_out[2] = {0, 0};
  // Written in scalars like the hull strips (Eigen 2-vector temporaries stalled on
  // store-forwarding). Body-frame points of a foil lie on its chord line, r = (x, 0), so with
  // c = cos theta, s = sin theta: R r = (c x, -s x), dp/dtheta = R' r = (-s x, -c x); the chord
  // direction is (c, -s) and the normal (s, c) (multibody/planar.hpp).
  for (int i = 0; i < 2; ++i) {
    const FoilBody& fb = m.foils[i];
    const int o = 3 * (i + 1);
    const double qx = s.q[o], qz = s.q[o + 1], th = s.q[o + 2];
    const double vx = s.qd[o], vz = s.qd[o + 1], thd = s.qd[o + 2];
    const Rot2 Rf(th);
    body_rot[i + 1] = Rf;
    const double c = Rf.c, sn = Rf.s;
    const double ecx = c, ecz = -sn, nx = sn, nz = c;  // chord and normal, earth frame
    // A chord point x: position, velocity, dp/dtheta.
    struct ChordPoint { double px, pz, vx, vz, dpx, dpz; };
    auto chord_point = [&](double x) {
      const double dpx = -sn * x, dpz = -c * x;
      return ChordPoint{qx + c * x, qz - sn * x, vx + thd * dpx, vz + thd * dpz, dpx, dpz};
    };
    double ffx = 0.0, ffz = -fb.mass * g, fft = 0.0;
    // Buoyancy at the section centroid.
    {
      const double B = rho * g * fb.volume;
      ffz += B;
      fft += (-c * fb.x_centroid) * B;
    }

    // Non-circulatory (added-mass) forces: Kirchhoff's equations in the relative flow, with the
    // added-mass tensor diag(0, m33) and m55 about the mid-chord. The q''-terms go to the mass
    // matrix; what is left are the fluid-acceleration and the velocity-product (Kirchhoff) terms.
    const ChordPoint pm = chord_point(fb.x_mid), p3 = chord_point(fb.x_threequarter);
    // Flow at the mid-chord (added mass) and the 3/4 chord (circulation): one line evaluation.
    FlowPoint fm, f3;
    if (waves) {
      m.wave.sweep_line(pm.px, pm.pz, p3.px - pm.px, p3.pz - pm.pz, 2, t,
                        [&](int k, const FlowPoint& fl) { (k == 0 ? fm : f3) = scale_flow(fl, ramp); });
    }
    const double vrx = pm.vx - fm.u, vrz = pm.vz - fm.w;
    const double vs = ecx * vrx + ecz * vrz, vn = nx * vrx + nz * vrz;
    // Material derivative of the flow velocity along the mid-chord's path.
    const double Dux = fm.ut + pm.vx * fm.ux + pm.vz * fm.uz;
    const double Duz = fm.wt + pm.vx * fm.wx + pm.vz * fm.wz;
    const double Fs = -fb.m33 * thd * vn;
    const double Fn = fb.m33 * ((nx * Dux + nz * Duz) - thd * vs);
    // Froude-Krylov on the foil's own volume: minus the integral of the undisturbed pressure
    // gradient, rho V times the FLUID's acceleration (linear waves: du/dt at the point), which
    // does not depend on how the foil moves. (Until session 14 it took the added-mass term's
    // derivative along the foil's path, about U/c ~ 23 % off at 0.83 m/s; physics audit.)
    // It is the dynamic part of the same undisturbed-pressure integral as the buoyancy, so it
    // acts where the buoyancy does, at the section centroid (until session 15 at the mid-chord:
    // ~0.3 N m about the hinge), while the added-mass forces act at the mid-chord.
    const double rV = rho * fb.volume;
    const double Fax = Fs * ecx + Fn * nx, Faz = Fs * ecz + Fn * nz;
    const double Fkx = rV * fm.ut, Fkz = rV * fm.wt;
    const double Fncx = Fax + Fkx;
    ffx += Fncx;
    ffz += Faz + Fkz;
    fft += pm.dpx * Fax + pm.dpz * Faz + (-sn * fb.x_centroid) * Fkx + (-c * fb.x_centroid) * Fkz;
    foil_fx[i] += Fncx;
    // Added mass m33 along the normal at the mid-chord: m33 jn jn^T with jn = (n, n . dp/dtheta).
    const double jn[3] = {nx, nz, nx * pm.dpx + nz * pm.dpz};
    foil_jn[i] = Vec3(jn[0], jn[1], jn[2]);
    Mat3& Mf = M[i + 1];
    for (int r = 0; r < 3; ++r)
      for (int k = 0; k < 3; ++k) Mf(r, k) = fb.m33 * jn[r] * jn[k];
    Mf(0, 0) += fb.mass;
    Mf(1, 1) += fb.mass;
    Mf(2, 2) += fb.inertia + fb.m55;

    if (m.switches.foil_circulatory) {
      // Quasi-steady circulatory force: incidence at the 3/4-chord point (Pistolesi), force at
      // c/4, lift perpendicular to (and drag along) the flow relative to the 3/4 chord
      // (coef.foil_force_midchord = 0, the model of sessions 1-15) or, with 1 (the built-in
      // default since session 17 and the shipped calibration), to the mid-chord, where the
      // Kutta-Joukowski force of the bound circulation belongs: with the 3/4-chord direction,
      // lift and Kirchhoff's chordwise term -m33 theta' v_n count part of the leading-edge
      // suction twice (hydro/foil.hpp circulatory_force with D).
      // The polar's moment already contains the potential-flow (Munk) moment of the steady
      // flow, so Kirchhoff's Munk term is not added here (it would be counted twice).
      double Wx = f3.u - p3.vx, Wz = f3.w - p3.vz;  // water relative to the foil
      const double sd = cf.foil_force_midchord;     // force-direction flow: W, or at the mid-chord
      double Dx = Wx + sd * (-vrx - Wx), Dz = Wz + sd * (-vrz - Wz);
      // The stern foils also meet the bow foils' wake (hydro/tandem_wake.hpp; variant).
      if (i != m.wake_lead && cf.foil_tandem_wake > 0.0) {
        Wx += cf.foil_tandem_wake * s.wake_u;
        Wz += cf.foil_tandem_wake * s.wake_w;
        Dx += cf.foil_tandem_wake * s.wake_u;
        Dz += cf.foil_tandem_wake * s.wake_w;
      }
      const FoilForce F = circulatory_force(Wx, Wz, Dx, Dz, ecx, ecz, fb.area, fb.chord, rho, fb.polar,
                                            cf.foil_force_attached_only);
      alpha_out[i] = F.alpha;
      double Fcx = F.fx, Fcz = F.fz;
      double dcl_sum = 0.0;  // lift increments of the unsteady models, applied together below
      const double beta = cf.foil_unsteady;
      if (beta > 0.0) {
        // Wagner/Jones lag of the circulation; U floored so the lag stays finite at rest.
        using WJ = WagnerJones;
        const double w = 2.0 * std::max(F.speed, 0.05) / fb.chord;
        const double x1 = s.aero[2 * i], x2 = s.aero[2 * i + 1];
        const double dcl = beta * (WJ::lagged_cl(F.cl, x1, x2, w) - F.cl);
        dcl_sum += dcl;
        if (aero_rate) {
          (*aero_rate)[2 * i] = WJ::rate1(F.cl, x1, w);
          (*aero_rate)[2 * i + 1] = WJ::rate2(F.cl, x2, w);
        }
      }
      const double ds = cf.foil_dynamic_stall;
      if (ds > 0.0) {
        // Dynamic stall: lagged angle of attack and separation point (hydro/foil.hpp
        // SeparationLag); the static separation point is read at the lagged angle.
        const double fsep = s.aero[4 + i], alpha_p = s.aero[6 + i];
        const double fs_lag = fb.polar.table ? (*fb.polar.table)(alpha_p).separation : F.separation;
        const double dl = ds * SeparationLag::lift_increment(F.cl_attached, fsep, F.separation, F.alpha);
        dcl_sum += dl;
        if (aero_rate) {
          (*aero_rate)[4 + i] = SeparationLag::rate(fsep, fs_lag, F.speed, fb.chord, cf.foil_stall_lag);
          (*aero_rate)[6 + i] = SeparationLag::angle_rate(alpha_p, F.alpha, F.speed, fb.chord);
        }
      }
      const double vl = cf.foil_vortex_lift;
      if (vl > 0.0) {
        // Leading-edge-vortex lift (hydro/foil.hpp VortexLift) from the lift deficit of the
        // separation state: the dynamic stall model's lagged f when on, else the static one.
        const double fsep = ds > 0.0 ? s.aero[4 + i] : F.separation;
        const double d = VortexLift::deficit(F.cl_attached, fsep, F.alpha);
        const double y = s.aero[8 + i];
        const double dv = vl * VortexLift::lift(d, y, F.alpha);
        dcl_sum += dv;
        if (aero_rate) (*aero_rate)[8 + i] = VortexLift::rate(d, y, F.speed, fb.chord);
      }
      // With its induced drag: that of the total lift (hydro/foil.hpp FoilForce).
      if (dcl_sum != 0.0) F.add_lift_increment(dcl_sum, Fcx, Fcz);
      if (out && cf.foil_tandem_wake > 0.0) {
        // Bound circulation per unit span, G = L' / (rho |W|), signed with the lift's side of the
        // inflow: (e_L . (W_z, -W_x) / |W|) (cl + dcl) q S / (rho |W| span) (hydro/tandem_wake.hpp).
        const double W2 = Wx * Wx + Wz * Wz;
        const double span = fb.area / fb.chord;
        const double side = F.lx * Wz - F.lz * Wx;  // = +-q S |W| (times cos(D, W) with D != W)
        out->circulation[i] = W2 > 1e-12 ? (F.cl + dcl_sum) * side / (rho * W2 * span) : 0.0;
        const double xte = fb.x_quarter - 0.75 * fb.chord;
        out->trailing_edge[i][0] = qx + c * xte;
        out->trailing_edge[i][1] = qz - sn * xte;
        out->quarter_chord[i][0] = qx + c * fb.x_quarter;
        out->quarter_chord[i][1] = qz - sn * fb.x_quarter;
      }
      // At the quarter chord: dp/dtheta = (-s x_q, -c x_q).
      ffx += Fcx;
      ffz += Fcz;
      fft += (-sn * fb.x_quarter) * Fcx + (-c * fb.x_quarter) * Fcz;
      fft += F.moment;
      // Non-circulatory pitch damping of Theodorsen's theory, -pi rho b^3 U/2 alpha-dot about the
      // mid-chord (= -m33 U c/4 theta-dot). The 3/4-chord inflow puts +m33 U c/4 theta-dot into the
      // circulatory moment; without this term the quasi-steady model is an energy source (a free
      // boat in still water, started at 1 m/s, accelerated itself to 2 m/s by foil flutter).
      // With it, circulatory + non-circulatory forces equal Theodorsen's with C(k) = 1.
      fft += -fb.m33 * vs * 0.25 * fb.chord * thd;
      foil_fx[i] += Fcx;
    } else {
      fft += fb.m33 * vs * vn;  // Munk moment of the pure potential (no-lift) flow
    }

    // Hinge spring, damper and soft stops (generalized forces on the relative angle).
    const double phi = th - qh[2], phid = thd - vh[2];
    double tau = -fb.stiffness * (phi - fb.neutral) - fb.damping * phid;
    const double over = std::abs(phi) - fb.stop_angle;
    if (over > 0.0) {
      const double sg = phi > 0 ? 1.0 : -1.0;
      tau -= sg * fb.stop_stiffness * over + fb.stop_damping * std::min(1.0, over / 0.02) * phid;
    }
    fft += tau;
    fh[2] -= tau;
    f[o] = ffx;
    f[o + 1] = ffz;
    f[o + 2] = fft;
    if (out) out->phi[i] = phi;
  }
  // Towing carriage: F = -K (u - U_tow), rate K/M = kCarriageRate (dynamics.hpp).
  double tow_force = 0.0;
  if (std::isfinite(m.switches.tow_speed)) {
    const double K = kCarriageRate * (m.hull_mass + m.hull_surge_added_mass);
    tow_force = -K * (u - m.switches.tow_speed);
    fh[0] += tow_force;
  }
  f.segment<3>(0) = fh;

  if (!m.system.solve(s.q, s.qd, M, f, qdd, lambda, &body_rot)) return false;

  if (out) {
    for (int i = 0; i < 2; ++i) {
      const Vec3 qdd_f = qdd.segment<3>(3 * (i + 1));
      // Include the added-mass reaction -m33 n (jn . q'') in the reported foil force.
      out->thrust[i] = foil_fx[i] - m.foils[i].m33 * foil_jn[i][0] * foil_jn[i].dot(qdd_f);
      out->hinge_force[i][0] = lambda[2 * i];
      out->hinge_force[i][1] = lambda[2 * i + 1];
      out->alpha[i] = alpha_out[i];
    }
    out->hull_surge_added_mass = m.hull_surge_added_mass * qdd[0];
    out->hull_resistance = -(hull_fx - out->hull_surge_added_mass);
    out->hull_froude_krylov_x = hull_fk_x;
    out->hull_friction = hull_rf;
    out->hull_wave_making = hull_rw;
    out->hull_added_waves = hull_raw;
    out->eta_cg = waves ? ramp * m.wave.elevation(qh[0], t) : 0.0;
    out->encounter_omega = omega_e;
  }
  return true;
}

}  // namespace wavecat
