#pragma once
// One forecast: vessel + coefficients + sea state -> steady self-propulsion summary. This is the
// unit of work of the CLI's forecast, the sweeps, the optimiser, calibration and validation.
#include <string>
#include <vector>

#include "sim/model.hpp"
#include "sim/simulator.hpp"

namespace wavecat {

/// The start-up's steady criterion (RunOptions::steady_tolerance of the coarse phase): 1 % (2 %
/// up to session 21). The fine phase re-settles from wherever the start-up left the boat, at the
/// step that costs 2x as much per simulated second, so a start-up that ends nearer the periodic
/// state is cheaper overall: over the 1,000-case benchmark sweep 1 % takes 10,200 right-hand
/// sides a case against 10,470 with 2 % (fine phase 4,390 against 5,310) at the same agreement
/// with the forecasts at 0.0125 s (98 / 25 cases more than 0.5 / 2.5 % off against 101 / 27); 0.5 % costs more
/// than it saves in the fine phase (session 22, measured at 0.025 s: 12,810 against 12,430).
constexpr double kStartupSteadyTolerance = 0.01;

struct CaseSpec {
  Vessel vessel;
  Coefficients coef;
  WaveSpec wave;
  BuildOptions build;
  RunOptions run;
  /// Forecasts (run.stop_when_steady) first run from rest with a start-up step of 3.2 times the
  /// time step (at most 0.08 s: 0.08 s with the default 0.04 s) and the loose steady criterion
  /// kStartupSteadyTolerance, then continue from that state with the requested step and the full
  /// criterion. The start-up only has to bring the boat near its periodic state; the answer is
  /// the fine phase's. The model has more than one stable speed in some cells and the start-up
  /// decides which one a run reaches, so the start-up is checked against the run from rest at the
  /// requested step: on all 16 paper cells (tests/test_warm_start.cpp: 15 within 0.5 %, the
  /// 16th, the creeping 0.15 m / 8 m, at 0.7 %) and, against runs at 0.0125 s, on a 1,000-case
  /// design sweep (RunOptions::dt). docs/development-log.md, Speed. A start-up that diverges at a
  /// step coarser than the requested one is dropped for a run from rest at run.dt.
  /// Off: one run from rest at run.dt.
  bool warm_start = true;
};

struct ForecastResult {
  Summary summary;
  double wall_time_ms = 0;
};

/// Builds the model and runs it from rest to steady state (run.stop_when_steady decides whether
/// it stops there; see CaseSpec::warm_start). Throws std::invalid_argument (bad input),
/// SimulationDiverged, runtime_error.
ForecastResult forecast(const CaseSpec& spec);

/// A warning when a steady, self-propelled run's period means do not balance: over whole periods
/// of a periodic state the boat's momentum does not change, so the mean foil thrust T_S equals
/// the mean hull resistance R_hull (0.25 m / 8 m: 37.56 against 37.53 N). Apart by more than
/// kForceBalanceTolerance, the step has not resolved the motion (a foil slamming its stops,
/// a step of 0.1-0.2 s with fast damping: ten times the viscous heave damping with the Wagner
/// lift at --dt 0.1, 15.3 against 12.8 N where 0.01 s gives 12.7 against 12.5; session-22
/// probe), and the numbers are not to be trusted as they stand. A gap that a smaller step does
/// not close means the motion does not repeat every encounter period: over a window the
/// impulse T_S - R_hull equals the momentum change, M times the difference of the instantaneous
/// speeds at its ends, which vanishes only for a periodic motion. A foil hitting its stops
/// irregularly (0.15 m / 6 m with 0.5 m spans and a 300 N m/rad bow spring, sailing backward at
/// 0.32 m/s: 4.8 against 5.85 N at every step down to 0.005 s, 20 s block means of T_S - R_hull
/// scattering by +-2.6 N at a steady speed; with the stops at 60 deg 5.56 against 5.68) is such a
/// case (session-22 review).
/// "" when they balance, the run is towed (the carriage takes the difference), not steady, or in
/// still water. One line, naming both means and a remedy.
std::string force_balance_note(const Summary& s, bool towed);
/// Over the 1,000-case benchmark sweep at the default step, the steady cases' |T_S - R_hull| /
/// max(T_S, R_hull, 1 N) has median 0.12 %, 99th percentile 3.2 %, maximum 5.7 % (session 22).
constexpr double kForceBalanceTolerance = 0.10;

/// The result keys of `forecast --json`, in order, with their values (SI / degrees as named).
/// `steady` is 1/0 and time_to_steady_s is NaN when not steady; callers format.
std::vector<std::pair<std::string, double>> result_fields(const ForecastResult& r);

}  // namespace wavecat
