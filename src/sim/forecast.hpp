#pragma once
// One forecast: vessel + coefficients + sea state -> steady self-propulsion summary. This is the
// unit of work of the CLI's forecast, the sweeps, the optimiser, calibration and validation.
#include <string>
#include <vector>

#include "sim/model.hpp"
#include "sim/simulator.hpp"

namespace wavecat {

struct CaseSpec {
  Vessel vessel;
  Coefficients coef;
  WaveSpec wave;
  BuildOptions build;
  RunOptions run;
  /// Forecasts (run.stop_when_steady) first run from rest with 1.6 times the time step (at most
  /// 0.08 s) and a loose 2 % steady criterion, then continue from that state with the requested
  /// step and the full criterion: ~20 % cheaper than one run from rest at the requested step.
  /// The model has more than one stable speed in some cells and which one a start-up reaches
  /// depends on its step, so the factor is chosen by test, not by accuracy: with the shipped
  /// coefficients 1.6x lands on the same state as the run from rest in all 16 paper cells
  /// (tests/test_warm_start.cpp), while 1.25x, 1.4x and 1.5x each take another state in one cell
  /// (0.15 m / 8 m: 0.242 instead of 0.231 m/s at 1.5x) and 2.5x did in two (earlier fit).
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

/// The result keys of `forecast --json`, in order, with their values (SI / degrees as named).
/// `steady` is 1/0 and time_to_steady_s is NaN when not steady; callers format.
std::vector<std::pair<std::string, double>> result_fields(const ForecastResult& r);

}  // namespace wavecat
