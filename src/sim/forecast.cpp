#include "sim/forecast.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <string>
#include <limits>
#include <optional>

namespace wavecat {

ForecastResult forecast(const CaseSpec& spec) {
  const auto t0 = std::chrono::steady_clock::now();
  const Model m = build_model(spec.vessel, spec.coef, spec.wave, spec.build);
  ForecastResult r;
  // run.duration bounds the whole forecast, start-up included: the start-up may use all but the
  // last ten wave periods, which the fine phase keeps (it used to get ten periods on top of the
  // duration, so `--duration 5` simulated 27.7 s). A duration too short for the start-up to find
  // a steady state anyway (the ramp and three 4-period blocks) runs from rest at run.dt.
  const double reserve = 10.0 * m.wave.period();
  const double coarse_duration = spec.run.duration - reserve;
  if (spec.warm_start && spec.run.stop_when_steady && m.wave.spec().height > 0.0 &&
      !std::isfinite(m.switches.tow_speed) && coarse_duration >= m.ramp_time + 12.0 * m.wave.period()) {
    RunOptions coarse = spec.run;
    coarse.duration = coarse_duration;
    coarse.dt = std::min(3.2 * spec.run.dt, 0.08);
    coarse.steady_tolerance = kStartupSteadyTolerance;
    coarse.average_periods = 1;
    coarse.observer = nullptr;
    State mid;
    TandemWake wake;  // the bow foils' wake, when that variant is on, carried into the fine phase
    // The start-up is a shortcut, not part of the answer: when its coarser step diverges (a light
    // wide hull, hull.mass = 50 kg with hull.beam = 2 m, diverged at every --dt from 0.025 to
    // 0.08 s at the same time, since they all start up at 0.08 s, while 0.025 s runs from rest;
    // session-22 probe), the forecast runs from rest at the requested step instead, so a smaller
    // --dt is the remedy the divergence message suggests it is.
    // (Only when the start-up step is the coarser one: from --dt 0.025 s up it is 3.2x, from 0.08 s
    // it is no coarser, and a retry would fail the same way. The counts of steps and right-hand
    // sides are those of the runs that made the answer; a dropped start-up's are not added.)
    std::optional<Summary> a;  // empty: the start-up diverged and is dropped
    try {
      a = run(m, rest_state(m), coarse, &mid, &wake);
    } catch (const SimulationDiverged&) {
      if (!(coarse.dt > spec.run.dt)) throw;
    }
    if (a) {
      RunOptions fine = spec.run;
      fine.duration = spec.run.duration - a->simulated_time;  // >= reserve
      r.summary = run(m, mid, fine, nullptr, &wake);
      r.summary.steps += a->steps;
      r.summary.rhs_evaluations += a->rhs_evaluations;
      r.summary.simulated_time += a->simulated_time;
      r.summary.constraint_residual_max = std::max(r.summary.constraint_residual_max, a->constraint_residual_max);
    } else {
      r.summary = run(m, rest_state(m), spec.run);
    }
  } else {
    r.summary = run(m, rest_state(m), spec.run);
  }
  r.wall_time_ms =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  return r;
}

std::string force_balance_note(const Summary& s, bool towed) {
  if (towed || !s.steady || !std::isfinite(s.wave_period)) return "";
  const double T = s.thrust_total_mean, R = s.hull_resistance_mean;
  const double rel = std::abs(T - R) / std::max({std::abs(T), std::abs(R), 1.0});
  if (!(rel > kForceBalanceTolerance)) return "";
  // (Sized for the longest numbers: the message was cut short in a 320-byte buffer; review.)
  char b[640];
  std::snprintf(b, sizeof b,
                "the period means do not balance: thrust T_S %.2f N against hull resistance R_hull %.2f N "
                "(%.1f %% apart; they agree within a few per cent when the motion repeats every "
                "encounter period): the time step may not resolve the motion, or the motion is "
                "irregular (a foil hitting its stops); check with a smaller --dt",
                T, R, 100.0 * rel);
  return b;
}

std::vector<std::pair<std::string, double>> result_fields(const ForecastResult& r) {
  const Summary& s = r.summary;
  constexpr double deg = 180.0 / M_PI;
  return {
      {"velocity_mean_mps", s.velocity_mean},
      {"thrust_total_mean_N", s.thrust_total_mean},
      {"thrust_foil1_mean_N", s.thrust_mean[0]},
      {"thrust_foil2_mean_N", s.thrust_mean[1]},
      {"hull_resistance_mean_N", s.hull_resistance_mean},
      {"hull_friction_mean_N", s.hull_friction_mean},
      {"hull_wave_making_mean_N", s.hull_wave_making_mean},
      {"hull_added_resistance_waves_mean_N", s.hull_added_waves_mean},
      {"hull_froude_krylov_surge_mean_N", s.hull_froude_krylov_mean},
      {"heave_amplitude_m", s.heave_amplitude},
      {"pitch_amplitude_deg", s.pitch_amplitude * deg},
      {"foil1_angle_min_deg", s.foil_angle_min[0] * deg},
      {"foil1_angle_max_deg", s.foil_angle_max[0] * deg},
      {"foil2_angle_min_deg", s.foil_angle_min[1] * deg},
      {"foil2_angle_max_deg", s.foil_angle_max[1] * deg},
      {"wave_period_s", s.wave_period},
      {"encounter_period_s", s.encounter_period},
      {"steady", s.steady ? 1.0 : 0.0},
      {"time_to_steady_s", s.steady ? s.time_to_steady : std::numeric_limits<double>::quiet_NaN()},
      {"constraint_residual_max_m", s.constraint_residual_max},
      {"simulated_time_s", s.simulated_time},
      {"steps", static_cast<double>(s.steps)},
      {"rhs_evaluations", static_cast<double>(s.rhs_evaluations)},
      {"wall_time_ms", r.wall_time_ms},
  };
}

}  // namespace wavecat
