#pragma once
// Time integration from rest to steady self-propulsion: fixed-step RK4 on the constrained
// equations of motion, Newton projection onto the hinge constraints after every step, steady-state
// detection over whole encounter periods, and the period-averaged results.
#include <functional>
#include <stdexcept>
#include <string>

#include "hydro/tandem_wake.hpp"
#include "sim/model.hpp"
#include "sim/state.hpp"

namespace wavecat {

/// A run that cannot go on: names the time and the cause.
class SimulationDiverged : public std::runtime_error {
 public:
  SimulationDiverged(double t, const std::string& cause)
      : std::runtime_error("simulation diverged at t = " + std::to_string(t) + " s: " + cause),
        time(t) {}
  double time;
};

/// A run in which the waves stop passing the boat: it rides with them at their celerity
/// (surf-riding in following seas) or overtakes them, so the encounter phase stops advancing and
/// no encounter period completes to average over. Not a divergence; outside what the model
/// describes (its wave forces are formulated for waves passing the hull).
class WaveLocked : public std::runtime_error {
 public:
  explicit WaveLocked(const std::string& what) : std::runtime_error(what) {}
};

/// Allowed time steps, s: below 1 ms RK4 gains nothing here (0.02 s is within 0.002 m/s of
/// 0.005 s) and a run becomes a hang (240 s at 1e-9 s is 2.4e11 steps), above 0.2 s it is unstable.
constexpr double kMinTimeStep = 1e-3, kMaxTimeStep = 0.2;
/// Most steps one run may take (duration / dt): ~1 min of computing, and a `simulate` CSV of a few
/// GB; a longer request is refused instead of running for hours.
constexpr double kMaxSteps = 2e7;

struct RunOptions {
  /// Fixed time step, s. 0.04 s (~40-70 steps per encounter period; 0.025 s in sessions 10-21,
  /// 0.05 s before): the forecast's V_C on the paper's 16 cells is within 0.5 % of the one at
  /// half the step, the convergence budget of the simulator issue, in all 16 (worst 0.32 %,
  /// 0.20 m / 6 m; tests/test_dynamics.cpp ForecastConvergence); against the forecast at
  /// 0.0125 s 15 are within 0.24 % and the creeping 0.15 m / 8 m is 0.63 % low. Over the
  /// 1,000-case benchmark sweep, against the forecasts at 0.0125 s (relative to max(|V|, 0.05
  /// m/s)), it leaves 98 cases more than 0.5 % and 25 more than 2.5 % off (0.025 s: 85 and 28;
  /// 35 and 14 against 25 and 13 of the 280 inside the calibrated sea states), most of them boats
  /// creeping or drifting backward at ~0.05 m/s, for 22 % fewer right-hand sides (session 22).
  /// 0.05 s: 126 and 36 (45 and 17).
  /// The step decides which periodic state a run settles on when it is too coarse: with the
  /// session-10 model 0.05 s missed the budget in 6 of the 16 cells (0.15 m / 8 m by 5.1 %).
  /// docs/development-log.md, Speed.
  double dt = 0.04;
  /// Longest simulated time, s. 360 s (240 s up to session 10): some boats creep for 200-300 s
  /// before they settle; at 240 s 16 of the 280 in-range cases of the 1,000-case benchmark sweep
  /// (H 0.15-0.30 m, lambda 6-12 m) ended "not steady", at 360 s none (docs/development-log.md, Speed).
  double duration = 360.0;
  /// forecast: stop once the averaging window after steady is done (the means are over that
  /// window). false: run for the whole duration; the means are over the last average_periods
  /// whole periods (at least 12) and `steady` says whether the steady checks have held without a
  /// break up to the end (time_to_steady: since when; a break is a check whose block change
  /// exceeds 5 tolerances, so the wander of a steady boat does not end it).
  bool stop_when_steady = true;
  /// Whole encounter periods averaged, starting with the three 4-period blocks that showed the
  /// speed steady (so at least 12). The response has period-2 and -4 subharmonics and a slow
  /// wander of up to ~1 % in some cells; 12 periods keep the window-to-window scatter near 0.3 %.
  int average_periods = 12;
  /// Relative change of the four-period mean speed between successive blocks (and of its Aitken
  /// extrapolation) below which the run is steady. 0.2 % (0.3 % up to session 10). A boat that
  /// creeps slowly changes its block means by less than the tolerance while still far from its
  /// final speed, so the tolerance bounds the answer's error only loosely. Measured against the
  /// mean over 600 s runs on the 280 in-range cases of the 1,000-case benchmark sweep: with
  /// 0.3 % (and 240 s) 109 forecasts were more than 0.5 % off, 40 more than 1 % and 10 more than
  /// 2.5 %, all of them low; with 0.2 % and 360 s 55, 15 and 1, for 17 % more right-hand sides
  /// (0.15 %: 37, 10, 1 for 27 %; 0.1 %: 19, 6, 0 for 42 %). docs/development-log.md, Speed.
  double steady_tolerance = 2e-3;
  /// Called after every step with the state and the outputs at that state (time history).
  std::function<void(const State&, const Outputs&)> observer;
};

struct Summary {
  double velocity_mean = 0;          ///< V_C, m/s
  double thrust_mean[2] = {0, 0};    ///< T1, T2, N
  double thrust_total_mean = 0;      ///< T_S = T1 + T2, N
  double hull_resistance_mean = 0;   ///< R_hull, N
  /// Its parts (sim/state.hpp Outputs), N: friction, wave making and added resistance in waves
  /// (+ aft), and the Froude-Krylov surge force (+ forward; small, 0.9 N of 48 N at 0.25 m / 8 m,
  /// the correlation of the strips' x-motion with du/dt).
  double hull_friction_mean = 0, hull_wave_making_mean = 0, hull_added_waves_mean = 0,
         hull_froude_krylov_mean = 0;
  double heave_amplitude = 0;        ///< half the heave range over the window, m
  double pitch_amplitude = 0;        ///< half the pitch range over the window, rad
  double foil_angle_min[2] = {0, 0}, foil_angle_max[2] = {0, 0};  ///< hinge angles, rad
  double wave_period = 0;            ///< s; NaN in still water
  double encounter_period = 0;       ///< mean over the window, s; NaN in still water
  bool steady = false;
  double time_to_steady = -1;        ///< s; < 0 when not steady
  double constraint_residual_max = 0;///< m, after projection, over the run
  double simulated_time = 0;         ///< s
  long steps = 0;
  long rhs_evaluations = 0;
  long stop_substepped_steps = 0;    ///< steps split into substeps at a hinge stop
  int periods_averaged = 0;
};

/// Runs from `initial` (normally rest_state(model)) for up to opt.duration seconds after
/// initial.t. Throws SimulationDiverged, WaveLocked (no encounter period for the last ten wave
/// periods and three times the longest completed one). `final_state` (optional) receives the last state.
/// `wake` (optional) carries the bow foils' wake (Coefficients::foil_tandem_wake > 0) from one
/// run into the next (the forecast's warm start); without it a run starts with no wake.
Summary run(const Model& m, const State& initial, const RunOptions& opt, State* final_state = nullptr,
            TandemWake* wake = nullptr);

/// Throws std::invalid_argument "duration = D s: too short ..." when a run of `duration` seconds
/// cannot hold one whole wave period after the wave ramp (ramp_periods wave periods) for any
/// boat: a property of the wave and the run options, not of the design, so sweep and optimise
/// refuse it before their first case instead of failing every one. (A duration that passes can
/// still be short for a slow boat's longer encounter period; run() then says so.) Still water
/// has no ramp: never throws.
void require_duration_holds_a_period(const RegularWave& wave, double duration, double ramp_periods);

/// The vessel at rest in its static equilibrium, at x = 0, t = 0.
State rest_state(const Model& m);

}  // namespace wavecat
