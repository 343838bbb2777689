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
  /// Forecasts (run.stop_when_steady) first run from rest with 1.5 times the time step (at most
  /// 0.075 s) and a loose 2 % steady criterion, then continue from that state with the requested
  /// step and the full criterion. Same steady state as a from-rest run (tested on the paper's 16
  /// cells with the shipped coefficients), ~20 % cheaper. 1.5x, not the 2.5x used before: the
  /// calibrated model has two stable speeds in some cells (0.20 m / 8 m: 0.46 or 0.64 m/s;
  /// 0.25 m / 6 m: 0.63 or 0.89 m/s), and a 0.125 s start-up took the other branch in both.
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
