#include "sim/simulator.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <limits>
#include <stdexcept>
#include <string>
#include <vector>

#include "sim/dynamics.hpp"

namespace wavecat {

State rest_state(const Model& m) {
  return assemble_state(m, 0.0, m.rest_z, m.rest_theta, m.rest_phi[0], m.rest_phi[1]);
}

namespace {

std::string g10(double x) {
  char b[32];
  std::snprintf(b, sizeof b, "%.10g", x);
  return std::string(b);
}

/// The refusal of a run too short for one whole encounter period after the wave ramp (ramp and
/// wave period T in s): run() ends with it, require_duration_holds_a_period says it up front.
std::invalid_argument too_short_for_a_period(double duration, double ramp, double T) {
  return std::invalid_argument("duration = " + g10(duration) +
                               " s: too short for one whole encounter period after start-up (needs more than ~" +
                               g10(std::ceil(ramp + 2.0 * T)) + " s: the " + g10(std::round(ramp * 100.0) / 100.0) +
                               " s wave ramp, then whole periods of ~" + g10(std::round(T * 100.0) / 100.0) + " s)");
}

}  // namespace

void require_duration_holds_a_period(const RegularWave& wave, double duration, double ramp_periods) {
  if (!(wave.spec().height > 0.0)) return;
  const double T = wave.period(), ramp = ramp_periods * T;
  if (duration < ramp + T) throw too_short_for_a_period(duration, ramp, T);
}

namespace {

constexpr int kSteadyBlockPeriods = 4;
/// A run to the end (stop_when_steady false) stays steady through failing checks whose block
/// changes are within this many tolerances (1 % at the default 0.2 %).
constexpr double kStretchBreak = 5.0;
/// Longest substep while a foil is in (or within kStopMargin of) its stop, s: the shorter of
/// 0.025 s and kStopOmegaStep / (the stop's natural frequency), at most kMaxStopSubsteps per
/// step. Without it, steep short waves (H/lambda = 0.08 at lambda = 5 m) threw the default foil
/// (2000 N m/rad stop, ~14 rad/s) through its stop at the then 0.125 s start-up step, and at
/// 0.05 s gave a speed 23 % low (0.062 against 0.080 m/s at 0.0125 s, shipped calibration);
/// 0.025 s resolves the contact, and omega h <= 1 keeps RK4 (stable to omega h = 2.8) accurate
/// on stiffer stops.
constexpr double kStopSubstep = 0.025;
constexpr double kStopOmegaStep = 1.0;
constexpr int kMaxStopSubsteps = 64;
constexpr double kStopMargin = 0.05;  ///< rad (2.9 deg)

/// The quantities averaged over whole periods, in Sample::v and Window::iv.
enum Quantity { kU, kT1, kT2, kR, kFriction, kWaveMaking, kAddedWaves, kFroudeKrylov, kQuantities };

struct Sample {
  double t;
  std::array<double, kQuantities> v;  ///< surge speed, thrusts, R_hull and its parts (Outputs)
};

Sample sample_of(const State& s, const Outputs& o) {
  return {s.t,
          {s.qd[0], o.thrust[0], o.thrust[1], o.hull_resistance, o.hull_friction,
           o.hull_wave_making, o.hull_added_waves, o.hull_froude_krylov_x}};
}

/// Integrals over one encounter period (or still-water window).
struct Window {
  double t0 = 0, t1 = 0;
  std::array<double, kQuantities> iv{};  ///< integrals of Sample::v over the window
  double zmin = 1e300, zmax = -1e300, thmin = 1e300, thmax = -1e300;
  double phimin[2] = {1e300, 1e300}, phimax[2] = {-1e300, -1e300};
  void add(const Sample& a, const Sample& b, double wa, double wb) {
    // trapezoid over [a, b] restricted to the fraction [wa, wb] of the interval
    const double ta = a.t + wa * (b.t - a.t), tb = a.t + wb * (b.t - a.t);
    auto lerp = [&](double x0, double x1, double s) { return x0 + s * (x1 - x0); };
    const double h = tb - ta;
    for (int k = 0; k < kQuantities; ++k)
      iv[k] += 0.5 * h * (lerp(a.v[k], b.v[k], wa) + lerp(a.v[k], b.v[k], wb));
  }
  double length() const { return t1 - t0; }
};

struct RK4Work {
  State s2, s3, s4;
  Vec9 a1, a2, a3, a4;
  VecAero r1, r2, r3, r4;  // rates of the foil flow states
  Vec4 lam;
};

}  // namespace

Summary run(const Model& m, const State& initial, const RunOptions& opt, State* final_state,
            TandemWake* wake) {
  if (!(opt.dt >= kMinTimeStep) || !std::isfinite(opt.dt) || opt.dt > kMaxTimeStep)
    throw std::invalid_argument("dt = " + g10(opt.dt) + ": must be in [" + g10(kMinTimeStep) + ", " +
                                g10(kMaxTimeStep) + "] s");
  if (!(opt.duration > 0.0) || !std::isfinite(opt.duration) || opt.duration > 1e5)
    throw std::invalid_argument("duration = " + g10(opt.duration) +
                                ": must be in (0, 100000] s");
  if (opt.duration / opt.dt > kMaxSteps)
    throw std::invalid_argument("duration / dt = " + g10(opt.duration / opt.dt) +
                                " steps: at most " + g10(kMaxSteps) + " per run");
  Summary sum;
  sum.wave_period = m.wave.period();
  const bool waves = m.wave.spec().height > 0.0;
  const double k = m.wave.wavenumber(), om = m.wave.omega(), dir = m.wave.direction();
  // Encounter phase psi(t) = omega t - dir k x_cg(t): grows by 2 pi per encounter period.
  // In still water the "period" is the heave natural period.
  auto phase = [&](const State& s) {
    return waves ? om * s.t - dir * k * s.q[0] : m.heave_natural_omega * s.t;
  };
  const double two_pi = 2.0 * M_PI;
  const double dt = opt.dt;
  const bool towed = std::isfinite(m.switches.tow_speed);  // speed imposed (towing-tank mode)

  Vec9 inv_mass;
  inv_mass << 1.0 / m.hull_mass, 1.0 / m.hull_mass, 1.0 / m.hull_inertia, 1.0 / m.foils[0].mass,
      1.0 / m.foils[0].mass, 1.0 / m.foils[0].inertia, 1.0 / m.foils[1].mass,
      1.0 / m.foils[1].mass, 1.0 / m.foils[1].inertia;

  State s = initial;
  RK4Work w;
  Outputs out;
  Vec4 lam;
  // The bow foils' wake at the stern foils (hydro/tandem_wake.hpp), when that variant is on: the
  // wake is frozen through a step (elements recorded from the bow foils' state after it), and
  // its velocity is evaluated at every stage's stern-foil position (held over the step, it moved
  // 0.25 m / 6 m at 0.0125 s from 0.381 to 0.491 m/s; session-13 review).
  TandemWake::Params wake_params;
  const int lead = m.wake_lead, trail = 1 - lead;  // the pair nearer the bow sheds the wake
  wake_params.span = m.vessel.foil[lead].span;
  wake_params.spacing = 0.25 * m.foils[lead].chord;
  wake_params.core_radius = 0.25 * m.foils[lead].chord;
  TandemWake local_wake(wake_params);
  if (wake && wake->empty()) *wake = TandemWake(wake_params);
  TandemWake* const wk = m.coef.foil_tandem_wake > 0.0 ? (wake ? wake : &local_wake) : nullptr;
  auto set_wake_velocity = [&](State& st) {
    if (!wk) return;
    const FoilBody& fb = m.foils[trail];
    const int o = 3 * (trail + 1);
    const double th = st.q[o + 2];
    wk->induced(st.q[o] + std::cos(th) * fb.x_threequarter, st.q[o + 1] - std::sin(th) * fb.x_threequarter,
                st.wake_u, st.wake_w);
  };
  auto record_wake = [&](const Outputs& o) {
    if (!wk) return;
    wk->prune(s.q[3 * (trail + 1)]);
    wk->update(o.trailing_edge[lead][0], o.trailing_edge[lead][1], o.quarter_chord[lead][0],
                 o.quarter_chord[lead][1], o.circulation[lead]);
  };

  auto rhs = [&](const State& st, Vec9& qdd, VecAero& aero_rate, Outputs* o) {
    ++sum.rhs_evaluations;
    bool ok;
    if (wk) {
      State sw = st;
      set_wake_velocity(sw);
      ok = evaluate(m, sw, qdd, lam, o, &aero_rate);
    } else {
      ok = evaluate(m, st, qdd, lam, o, &aero_rate);
    }
    if (!ok || !qdd.allFinite()) throw SimulationDiverged(st.t, "singular or non-finite equations of motion");
  };

  sum.constraint_residual_max = m.system.residual(s.q).cwiseAbs().maxCoeff();
  rhs(s, w.a1, w.r1, &out);
  record_wake(out);
  Sample prev = sample_of(s, out);
  double psi_prev = phase(s);
  // Period boundaries every 2 pi of encounter phase from the run's own start, so the first
  // period is whole whatever phase the run starts at. From rest (psi = 0) they are the multiples
  // of 2 pi, as before; the forecast's fine phase starts where the start-up stopped, up to one
  // start-up step past one of those, and with boundaries at the multiples of 2 pi its first
  // "period" was short by that much (0.046 s of 1.89 s at 0.25 m / 8 m) and inside the averaging
  // window whenever the fine phase was steady at its first check: the mean encounter period came
  // out 0.2 % short, 1.2 % in the speed it implies, and the means were not over whole periods
  // (session-23 probe).
  double next_boundary = psi_prev + two_pi;
  // Time and encounter phase of the last period boundary (or of the end of the wave ramp while
  // none has come): the mean encounter frequency since then tells a boat the waves no longer
  // pass (WaveLocked below).
  double t_ref = std::numeric_limits<double>::quiet_NaN(), psi_ref = t_ref;
  double longest = 0.0;  // the longest completed encounter period, s
  std::vector<Window> periods;
  Window cur;
  cur.t0 = s.t;
  auto track_extrema = [&](Window& wd, const State& st, const Outputs& o) {
    wd.zmin = std::min(wd.zmin, st.q[1]);
    wd.zmax = std::max(wd.zmax, st.q[1]);
    wd.thmin = std::min(wd.thmin, st.q[2]);
    wd.thmax = std::max(wd.thmax, st.q[2]);
    for (int i = 0; i < 2; ++i) {
      wd.phimin[i] = std::min(wd.phimin[i], o.phi[i]);
      wd.phimax[i] = std::max(wd.phimax[i], o.phi[i]);
    }
  };
  track_extrema(cur, s, out);
  if (opt.observer) opt.observer(s, out);

  int steady_index = -1;  // index of the first period of the averaging window
  // Runs to the end (stop_when_steady false): when the latest stretch of passing steady checks
  // was first seen (< 0: none now); a check that sees a drift ends it.
  int checked_n = -1;
  double stretch_time = -1.0;
  // The averaging window covers at least the three detection blocks.
  const int window_periods = std::max(opt.average_periods, 3 * kSteadyBlockPeriods);
  double stop_contact_since[2] = {-1, -1};
  const double ramp_end = m.ramp_time;
  const long max_steps = static_cast<long>(std::ceil(opt.duration / dt - 1e-9));
  // Heave is measured from the static equilibrium, not from `initial`: the forecast's fine phase
  // starts wherever the start-up left the hull, up to H/2 off, and an 8 m swell (heave amplitude
  // 4 m) then "diverged" at 7 m from that start (session-23 probe).
  const double z0 = m.rest_z;
  const double heave_limit = 3.0 + (waves ? 0.5 * m.wave.spec().height : 0.0);  // m

  const double stop_substep =
      std::min({kStopSubstep, kStopOmegaStep / std::max(m.foils[0].stop_omega, 1e-9),
                kStopOmegaStep / std::max(m.foils[1].stop_omega, 1e-9)});
  // The free hinge's own rate (a stiff damper decays at c / I_hinge) keeps every step split so
  // that rate x substep <= kStopOmegaStep as well: with foil2.damping = 900 N m s/rad the run
  // from rest at 0.05 s diverged within 0.3 s (RK4's stability limit on the real axis is 2.8),
  // at 0.01 s it sailed at 0.77 m/s. With the shipped hinges (rate ~2 /s) this is one substep.
  const double hinge_rate = std::max(m.foils[0].hinge_rate, m.foils[1].hinge_rate);
  // A towed run's carriage (rate kCarriageRate, 30 /s) splits steps longer than 2 / rate (0.067 s)
  // as well: at --dt 0.1 the unsplit run drifted unstable and reported a carriage speed 17 % off
  // the set 0.6 m/s with a negative hull resistance, at 0.2 s it diverged (session 22). Its
  // threshold is stability (RK4's 2.79 on the real axis), not the hinge's accuracy bound, so the
  // default 0.04 s step (rate x step = 1.2) stays one step.
  // Substeps that keep rate x substep within `bound` (the same rounding for every rate below).
  auto splits_for = [&](double rate, double bound) { return static_cast<int>(std::ceil(dt * rate / bound - 1e-9)); };
  const int nsub_carriage = towed ? splits_for(kCarriageRate, kCarriageRateStep) : 1;
  // The hull's own fastest rate (Model::hull_rate: heave natural frequency, radiation-damping
  // decay) splits steps by the hinge's accuracy bound: a light hull with heavy radiation damping
  // (hull.mass 50 kg, coef.hull_radiation_damping 20: 74 /s) diverged at the 0.08 s start-up,
  // and at --dt 0.2 the damping x20 alone (23 /s) ran on a wrong state (0.91 against 0.41 m/s at
  // 0.01 s; session-22 probe). The shipped hull's 6.1 /s splits no step up to 0.16 s.
  const int nsub_hull = splits_for(m.hull_rate, kStopOmegaStep);
  const int nsub_free =
      std::clamp(std::max({splits_for(hinge_rate, kStopOmegaStep), nsub_carriage, nsub_hull}), 1, kMaxStopSubsteps);
  const int nsub_stop = std::max(
      nsub_free, std::min(kMaxStopSubsteps, static_cast<int>(std::ceil(dt / stop_substep - 1e-9))));
  // One RK4 step of length h from s (w.a1, w.r1 hold the derivative at s).
  auto rk4 = [&](State& st, double h) {
    w.s2 = st; w.s2.t = st.t + 0.5 * h;
    w.s2.q += 0.5 * h * st.qd; w.s2.qd += 0.5 * h * w.a1; w.s2.aero += 0.5 * h * w.r1;
    rhs(w.s2, w.a2, w.r2, nullptr);
    w.s3 = st; w.s3.t = st.t + 0.5 * h;
    w.s3.q += 0.5 * h * w.s2.qd; w.s3.qd += 0.5 * h * w.a2; w.s3.aero += 0.5 * h * w.r2;
    rhs(w.s3, w.a3, w.r3, nullptr);
    w.s4 = st; w.s4.t = st.t + h;
    w.s4.q += h * w.s3.qd; w.s4.qd += h * w.a3; w.s4.aero += h * w.r3;
    rhs(w.s4, w.a4, w.r4, nullptr);
    st.q += (h / 6.0) * (st.qd + 2.0 * w.s2.qd + 2.0 * w.s3.qd + w.s4.qd);
    st.qd += (h / 6.0) * (w.a1 + 2.0 * w.a2 + 2.0 * w.a3 + w.a4);
    st.aero += (h / 6.0) * (w.r1 + 2.0 * w.r2 + 2.0 * w.r3 + w.r4);
  };
  // Is a hinge angle within `margin` of its stop (or beyond it)?
  auto near_a_stop = [&](const State& st, double margin) {
    for (int i = 0; i < 2; ++i) {
      const double phi = st.q[3 * (i + 1) + 2] - st.q[2];
      if (std::abs(phi) > m.foils[i].stop_angle - margin) return true;
    }
    return false;
  };

  // Waves that stopped passing the boat (the reasoning is at the check after the loop): from the
  // encounter phase gained since the last period boundary (t_ref, psi_ref), the mean encounter
  // frequency we; no period for 2x the longest one (and two wave periods) with |we| <= 2 % of
  // omega is surf-riding, with we < -2 % of omega overtaking.
  enum class Lock { kNone, kRiding, kOvertaking };
  auto lock_now = [&]() {
    if (!waves || !std::isfinite(t_ref) || !(s.t > t_ref)) return Lock::kNone;
    const double since = s.t - t_ref;
    if (!(since > 2.0 * longest && since > 2.0 * sum.wave_period)) return Lock::kNone;
    const double we = (phase(s) - psi_ref) / since;
    return std::abs(we) <= 0.02 * om ? Lock::kRiding : we < -0.02 * om ? Lock::kOvertaking : Lock::kNone;
  };

  // The states and outputs at the inner substep boundaries of the current step (the derivative
  // there is computed anyway): the period means and extrema integrate over them, so a stop
  // contact resolved in substeps is also resolved in the means. Sampled once a step, the mean
  // thrust of a boat slamming a stop was 15 % above its hull resistance at the default step
  // (0.20 m / 7 m, bow foil at 1.1 m: 11.67 against 10.13 N; 10.14 against 10.15 at 0.01 s) and
  // 50 % at --dt 0.1 (0.25 m / 4 m; session-22 probe).
  std::array<State, kMaxStopSubsteps> sub_state;
  std::array<Outputs, kMaxStopSubsteps> sub_out;
  int n_sub = 0;

  // Period bookkeeping of one sample (a substep boundary or a step's end): splits the interval
  // since the previous sample at encounter-period boundaries and integrates the means.
  auto book = [&](const State& st, const Outputs& o) {
    const Sample cs = sample_of(st, o);
    const double psi = phase(st);
    double frac0 = 0.0;
    while (psi >= next_boundary && psi > psi_prev) {
      const double f = (next_boundary - psi_prev) / (psi - psi_prev);
      cur.add(prev, cs, frac0, f);
      cur.t1 = prev.t + f * (cs.t - prev.t);
      periods.push_back(cur);
      longest = std::max(longest, cur.length());
      cur = Window{};
      cur.t0 = periods.back().t1;
      frac0 = f;
      t_ref = cur.t0;
      psi_ref = next_boundary;
      next_boundary += two_pi;
    }
    if (std::isnan(t_ref) && st.t >= std::max(initial.t, ramp_end)) {
      t_ref = st.t;
      psi_ref = psi;
    }
    cur.add(prev, cs, frac0, 1.0);
    track_extrema(cur, st, o);
    prev = cs;
    psi_prev = psi;
  };

  for (long step = 0; step < max_steps; ++step) {
    // ---- RK4 (a1 already holds the derivative at s). Near a hinge stop the step is split into
    // substeps of at most kStopSubstep: the stop's contact stiffness (~10 rad/s against the
    // foil's pitch inertia about the hinge, more when it slams) needs them, the free flight does
    // not. A step that starts clear of the stops but ends in contact is redone in substeps, so
    // the result does not depend on how the contact fell between steps more than the step allows.
    const State s_start = s;
    const Vec9 a_start = w.a1;
    const VecAero r_start = w.r1;
    double res = 0.0;
    auto advance = [&](int nsub) {
      const double h = dt / nsub;
      n_sub = 0;
      for (int k = 0; k < nsub; ++k) {
        if (k > 0) {
          rhs(s, w.a1, w.r1, &sub_out[n_sub]);
          sub_state[n_sub++] = s;
        }
        rk4(s, h);
        s.t = (k + 1 == nsub) ? initial.t + (step + 1) * dt  // no accumulated round-off in time
                              : s_start.t + (k + 1) * h;
        res = std::max(res, m.system.project(s.q, s.qd, inv_mass));
      }
    };
    const bool near_stop = near_a_stop(s, kStopMargin);
    advance(near_stop ? nsub_stop : nsub_free);
    if (!near_stop && nsub_stop > nsub_free && s.q.allFinite() && near_a_stop(s, 0.0)) {
      s = s_start;
      w.a1 = a_start;
      w.r1 = r_start;
      res = 0.0;
      advance(nsub_stop);
      ++sum.stop_substepped_steps;
    } else if (near_stop && nsub_stop > 1) {
      ++sum.stop_substepped_steps;
    }
    sum.constraint_residual_max = std::max(sum.constraint_residual_max, res);
    ++sum.steps;

    // ---- divergence checks
    if (!s.q.allFinite() || !s.qd.allFinite())
      throw SimulationDiverged(s.t, "non-finite state (NaN)");
    if (res > 1e-9) throw SimulationDiverged(s.t, "hinge constraint residual " + std::to_string(res) + " m > 1e-9 m");
    if (std::abs(s.q[2]) > 0.7)
      throw SimulationDiverged(s.t, "hull pitch " + std::to_string(s.q[2] * 180 / M_PI) + " deg beyond the 40 deg capsize limit");
    // A hull riding a long swell heaves with it (+-H/2): the limit is 3 m beyond that (a fixed
    // 3 m called a 6 m / 200 m swell, H/lambda = 0.03, a divergence; session-13 audit).
    if (std::abs(s.q[1] - z0) > heave_limit)
      throw SimulationDiverged(s.t, "hull heave beyond " + g10(heave_limit) + " m from rest");

    rhs(s, w.a1, w.r1, &out);  // derivative for the next step, and the outputs at this state
    record_wake(out);
    for (int i = 0; i < 2; ++i) {
      if (std::abs(out.phi[i]) > m.foils[i].stop_angle + 0.5)
        throw SimulationDiverged(s.t, "foil" + std::to_string(i + 1) + " hinge angle " +
                                          std::to_string(out.phi[i] * 180 / M_PI) + " deg: through its stop");
      if (std::abs(out.phi[i]) > m.foils[i].stop_angle) {
        if (stop_contact_since[i] < 0) stop_contact_since[i] = s.t;
        const double T_e = waves ? two_pi / std::max(out.encounter_omega, 1e-3) : sum.wave_period;
        if (s.t - stop_contact_since[i] > 10.0 * T_e && s.t > ramp_end)
          throw SimulationDiverged(s.t, "foil" + std::to_string(i + 1) + " resting on its stop since t = " +
                                            std::to_string(stop_contact_since[i]) + " s");
      } else {
        stop_contact_since[i] = -1;
      }
    }
    if (opt.observer) opt.observer(s, out);

    // ---- period bookkeeping over the step's substep boundaries and its end (book, above)
    for (int k = 0; k < n_sub; ++k) book(sub_state[k], sub_out[k]);
    book(s, out);

    // ---- steady-state detection on completed periods after the wave ramp. The speed is
    // compared over blocks of four encounter periods: the foils' response has period-2 and
    // period-4 subharmonics (2-period block means alternate by up to 4 % at lambda = 12 m), which
    // a 4-period block averages out. Steady when the last three block means agree within the
    // tolerance and their geometric (Aitken) extrapolation says the remaining drift is below it
    // too; the averaging window then starts at the first of those three blocks.
    const int n = static_cast<int>(periods.size());
    constexpr int B = kSteadyBlockPeriods;
    const bool check = opt.stop_when_steady ? steady_index < 0 : n != checked_n;
    if (check && n >= 3 * B && periods[n - 3 * B].t0 >= ramp_end) {
      checked_n = n;
      // Self-propelled: the speed must settle; towed (speed imposed): the total thrust.
      auto block = [&](int first) {
        double iq = 0.0, len = 0.0;
        for (int j = first; j < first + B; ++j) {
          iq += towed ? periods[j].iv[kT1] + periods[j].iv[kT2] : periods[j].iv[kU];
          len += periods[j].length();
        }
        return iq / len;
      };
      const double v0 = block(n - 3 * B), v1 = block(n - 2 * B), v2 = block(n - B);
      const double scale = std::max(std::abs(v2), towed ? 1.0 : 0.05);  // m/s or N
      const double d1 = v1 - v0, d2 = v2 - v1;
      double remaining = std::abs(d2);
      if (d1 != 0.0 && d2 / d1 > 0.0 && d2 / d1 < 1.0) {
        const double r = d2 / d1;
        remaining = std::abs(d2 * r / (1.0 - r));
      }
      const double tol = opt.steady_tolerance * scale;
      const bool pass = std::abs(d1) <= tol && std::abs(d2) <= tol && remaining <= tol;
      if (opt.stop_when_steady) {
        if (pass) {
          steady_index = n - 3 * B;
          sum.steady = true;
          sum.time_to_steady = periods[n - 1].t1;
        }
      } else if (!pass && (std::abs(d1) > kStretchBreak * tol || std::abs(d2) > kStretchBreak * tol)) {
        // A drift, not the wander of a steady boat: a 4-period block mean of a steady cell
        // wanders by up to ~0.3 %, just over the tolerance, now and then (a 1200 s run at
        // 0.20 m / 6 m, steady at 0.5085 m/s from ~140 s, was "steady after 1195 s" when any
        // failing check ended the stretch); a boat leaving a plateau changes its block means by
        // 2-3 % per block.
        stretch_time = -1.0;
      } else if (pass && stretch_time < 0.0) {
        stretch_time = periods[n - 1].t1;
      }
    }
    if (opt.stop_when_steady && steady_index >= 0 &&
        static_cast<int>(periods.size()) - steady_index >= window_periods)
      break;
    // A forecast of a free boat stops once it has been surf-riding or overtaking the waves for ten
    // wave periods: it would only run on to the end of the duration and fail there (0.45 m / 4 m
    // following: 9,000 steps of a 360 s run to say what was clear ~25 s after the capture). The
    // ten periods keep a boat passing through the celerity, or slowed there by its start-up,
    // from being called locked. `simulate` (a run to the end) keeps the whole time history asked
    // for, and a towed run (speed imposed, so no capture to wait for) keeps the end-of-run check:
    // towed at 98 % of the celerity its encounter periods last ~200 s, which the "too short"
    // refusal below names. The check after the loop names the lock.
    if (opt.stop_when_steady && !towed && s.t - t_ref > 10.0 * sum.wave_period && lock_now() != Lock::kNone)
      break;
  }
  sum.simulated_time = s.t - initial.t;
  if (final_state) *final_state = s;

  // ---- averages over whole periods
  int first, last;  // [first, last)
  const int n = static_cast<int>(periods.size());
  // Waves that stopped passing the boat: averaging the last completed periods would report a
  // state long gone (a boat captured by a following wave after its start-up), and with none
  // completed the error below would blame the duration. From the encounter phase gained since
  // the last period boundary (t_ref, psi_ref), the mean encounter frequency w_e and the mean
  // speed along the waves v = (omega - w_e) / k. Locked: no period for 2x the longest one (and
  // two wave periods), with |w_e| <= 2 % of omega (v within 2 % of the celerity: surf-riding)
  // or w_e < -2 % of omega (overtaking: the phase runs backward, which the period bookkeeping
  // does not follow); or no period for ten wave periods and 3x the longest one at all. A boat slipping slowly through long
  // encounter periods still gets its average.
  if (waves && std::isfinite(t_ref) && s.t > t_ref) {
    const double since = s.t - t_ref;
    const double we = (phase(s) - psi_ref) / since;
    const double c = om / k, v = (om - we) / k;  // both along the waves' direction of travel
    const Lock lock = lock_now();
    const bool riding = lock == Lock::kRiding, overtaking = lock == Lock::kOvertaking;
    if (riding || overtaking || (since > 10.0 * sum.wave_period && since > 3.0 * longest)) {
      char b[480];
      if (overtaking)
        std::snprintf(b, sizeof b,
                      "the boat overtakes the waves: over the last %.1f s it %s at %.3f m/s along them, "
                      "faster than their celerity %.3f m/s, so its encounter phase runs backward; "
                      "encounter-period averages are not supported there",
                      since, towed ? "was towed" : "moved", v, c);
      else
        std::snprintf(b, sizeof b,
                      "the waves stopped passing the boat: no encounter period completed in the last "
                      "%.1f s of the run; it %s with them at %.3f m/s against their celerity %.3f m/s "
                      "(%s), so there is no encounter period to average over, and the model's wave "
                      "forces are formulated for waves passing the hull",
                      since, towed ? "is towed" : "moves", v, c,
                      riding ? (towed ? "at the celerity" : "surf-riding") : "nearly locked to them");
      throw WaveLocked(b);
    }
  }
  if (!opt.stop_when_steady) {
    // A run to the end reports its end: steady_index stays unset, so the means below are over
    // its last window_periods whole periods after the ramp, and it is steady when no check has
    // seen a drift since stretch_time. (Up to session 19 it averaged from the first passing check
    // to the end and called the run steady from then on: a 1200 s run at 0.20 m / 6 m, on a
    // 0.53 m/s plateau from 159 s and at 0.600 m/s from ~500 s, reported 0.582 m/s "steady after
    // 164 s".)
    sum.steady = stretch_time >= 0.0;
    sum.time_to_steady = sum.steady ? stretch_time : -1.0;
  }
  if (steady_index >= 0 && n > steady_index) {
    first = steady_index;
    last = std::min(n, steady_index + window_periods);
  } else {
    // Not steady, a run to the end, or steady detected too late for a window: average the last periods, none of
    // them inside the wave ramp (a 3 s run used to report the mean of a ramp period; a run too
    // short for one whole period after the ramp is refused below).
    last = n;
    int after_ramp = 0;
    while (after_ramp < n && periods[after_ramp].t0 < ramp_end) ++after_ramp;
    first = std::max(after_ramp, n - window_periods);
    if (steady_index >= 0) first = std::min(first, steady_index - 1);
  }
  if (last - first < 1) {
    // Encounter periods much longer than the wave's (a boat moving nearly with the waves, e.g.
    // towed close to their celerity in following seas): the message names the measured one, not
    // the wave period it would otherwise quote ("needs more than ~10 s" of a 360 s run; review).
    // (The open interval since the last boundary, or since the ramp, counts as a lower bound:
    // with no period completed at all the encounter period is at least that long.)
    const double at_least = std::max(longest, std::isfinite(t_ref) ? s.t - t_ref : 0.0);
    if (waves && at_least > 2.0 * m.wave.period()) {
      char b[320];
      std::snprintf(b, sizeof b,
                    "duration = %.10g s: too short for one whole encounter period after start-up: the boat moves "
                    "nearly with the waves, so its encounter periods last %s%.0f s (the wave period is %.2f s); a longer "
                    "--duration, or another speed or heading",
                    opt.duration, periods.empty() ? "more than " : "~", at_least, m.wave.period());
      throw std::invalid_argument(b);
    }
    if (!waves) {
      // Still water has no wave ramp and no wave period: its averaging periods are heave
      // natural periods after the same start-up time (the message quoted a wave ramp and a wave
      // period of ~2.26 s that do not exist at H = 0; session-23 probe).
      const double Tn = two_pi / m.heave_natural_omega;
      throw std::invalid_argument(
          "duration = " + g10(opt.duration) + " s: too short for one whole averaging period in still water (needs more than ~" +
          g10(std::ceil(m.ramp_time + 2.0 * Tn)) + " s: a " + g10(std::round(m.ramp_time * 100.0) / 100.0) +
          " s start-up, then whole heave periods of ~" + g10(std::round(Tn * 100.0) / 100.0) + " s)");
    }
    throw too_short_for_a_period(opt.duration, m.ramp_time, m.wave.period());
  }
  Window tot;
  tot.t0 = periods[first].t0;
  tot.t1 = periods[last - 1].t1;
  for (int j = first; j < last; ++j) {
    const Window& p = periods[j];
    for (int k = 0; k < kQuantities; ++k) tot.iv[k] += p.iv[k];
    tot.zmin = std::min(tot.zmin, p.zmin); tot.zmax = std::max(tot.zmax, p.zmax);
    tot.thmin = std::min(tot.thmin, p.thmin); tot.thmax = std::max(tot.thmax, p.thmax);
    for (int i = 0; i < 2; ++i) {
      tot.phimin[i] = std::min(tot.phimin[i], p.phimin[i]);
      tot.phimax[i] = std::max(tot.phimax[i], p.phimax[i]);
    }
  }
  const double T = tot.length();
  sum.periods_averaged = last - first;
  sum.velocity_mean = tot.iv[kU] / T;
  sum.thrust_mean[0] = tot.iv[kT1] / T;
  sum.thrust_mean[1] = tot.iv[kT2] / T;
  sum.thrust_total_mean = sum.thrust_mean[0] + sum.thrust_mean[1];
  sum.hull_resistance_mean = tot.iv[kR] / T;
  sum.hull_friction_mean = tot.iv[kFriction] / T;
  sum.hull_wave_making_mean = tot.iv[kWaveMaking] / T;
  sum.hull_added_waves_mean = tot.iv[kAddedWaves] / T;
  sum.hull_froude_krylov_mean = tot.iv[kFroudeKrylov] / T;
  sum.heave_amplitude = 0.5 * (tot.zmax - tot.zmin);
  sum.pitch_amplitude = 0.5 * (tot.thmax - tot.thmin);
  for (int i = 0; i < 2; ++i) {
    sum.foil_angle_min[i] = tot.phimin[i];
    sum.foil_angle_max[i] = tot.phimax[i];
  }
  sum.encounter_period = T / sum.periods_averaged;
  if (!waves) {
    // Still water has no wave and no encounter period (the averaging blocks above were heave
    // natural periods): reported as NaN, which --json and sweep rows write as null / empty.
    sum.wave_period = std::numeric_limits<double>::quiet_NaN();
    sum.encounter_period = std::numeric_limits<double>::quiet_NaN();
  }
  return sum;
}

}  // namespace wavecat
