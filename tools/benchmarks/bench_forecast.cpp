// Speed benchmarks (Google Benchmark): one forecast to steady state with the bundled vessel and
// defaults (also on the scalar fallback of the AVX2 kernels), one 80 s simulate from rest, one
// right-hand-side evaluation, and the 1,000-case design sweep of issue #4 on 2 threads (~4 s per
// run; tools/bench --benchmark_filter=Sweep runs it alone). Run with tools/bench.
#include <benchmark/benchmark.h>

#include "core/simd.hpp"
#include "design/balance.hpp"
#include "design/sweep.hpp"
#include "sim/dynamics.hpp"
#include "sim/forecast.hpp"
#include "vessel/vessel_io.hpp"

namespace {

wavecat::CaseSpec default_case() {
  wavecat::CaseSpec cs;
  wavecat::load_parameter_file(wavecat::default_vessel_path(), false, cs.vessel, cs.coef);
  // The shipped calibration, as `wavecat forecast` uses it.
  wavecat::load_parameter_file(wavecat::default_coefficients_path(), true, cs.vessel, cs.coef);
  cs.wave.height = 0.25;
  cs.wave.wavelength = 8.0;
  return cs;
}

void BM_Forecast(benchmark::State& state) {
  const wavecat::CaseSpec cs = default_case();
  wavecat::ForecastResult r;
  for (auto _ : state) {
    r = wavecat::forecast(cs);
    benchmark::DoNotOptimize(r.summary.velocity_mean);
  }
  state.counters["steps"] = static_cast<double>(r.summary.steps);
  state.counters["rhs_evals"] = static_cast<double>(r.summary.rhs_evaluations);
  state.counters["sim_time_s"] = r.summary.simulated_time;
}
BENCHMARK(BM_Forecast)->Unit(benchmark::kMillisecond)->Repetitions(5)->ReportAggregatesOnly(true);

// The same forecast on the scalar fallback (CPUs without AVX2; core/simd.hpp): same numbers.
void BM_ForecastScalarFallback(benchmark::State& state) {
  const wavecat::CaseSpec cs = default_case();
  wavecat::simd::enable_avx2(false);
  wavecat::ForecastResult r;
  for (auto _ : state) {
    r = wavecat::forecast(cs);
    benchmark::DoNotOptimize(r.summary.velocity_mean);
  }
  wavecat::simd::enable_avx2(true);
  state.counters["rhs_evals"] = static_cast<double>(r.summary.rhs_evaluations);
}
BENCHMARK(BM_ForecastScalarFallback)->Unit(benchmark::kMillisecond)->Repetitions(5)->ReportAggregatesOnly(true);

void BM_Simulate80s(benchmark::State& state) {
  wavecat::CaseSpec cs = default_case();
  cs.run.duration = 80.0;
  cs.run.stop_when_steady = false;
  wavecat::ForecastResult r;
  for (auto _ : state) {
    r = wavecat::forecast(cs);
    benchmark::DoNotOptimize(r.summary.velocity_mean);
  }
  state.counters["steps"] = static_cast<double>(r.summary.steps);
  state.counters["rhs_evals"] = static_cast<double>(r.summary.rhs_evaluations);
}
BENCHMARK(BM_Simulate80s)->Unit(benchmark::kMillisecond)->Repetitions(5)->ReportAggregatesOnly(true);

void BM_RightHandSide(benchmark::State& state) {
  const wavecat::CaseSpec cs = default_case();
  const wavecat::Model m = wavecat::build_model(cs.vessel, cs.coef, cs.wave, cs.build);
  wavecat::State s = wavecat::rest_state(m);
  s.t = 10.0;  // after the wave ramp
  for (int b = 0; b < 3; ++b) s.qd[3 * b] = 0.7;
  wavecat::Vec9 qdd;
  wavecat::Vec4 lam;
  for (auto _ : state) {
    wavecat::evaluate(m, s, qdd, lam);
    benchmark::DoNotOptimize(qdd);
  }
}
BENCHMARK(BM_RightHandSide)->Unit(benchmark::kMicrosecond);

// The sweep the README quotes: 10 bow-foil positions x 10 wave heights (0.05-0.5 m) x 10
// wavelengths (4-13 m), full forecasts to steady state, 2 worker threads (this machine's cores).
// Real (wall) time is what a user waits for; counters give the diverged cases.
// `wavecat balance` at its default list: 25 towed runs (0-1.2 m/s) at H = 0.25 m, lambda = 8 m.
void BM_Balance25Speeds2Threads(benchmark::State& state) {
  const wavecat::CaseSpec cs = default_case();
  std::vector<double> speeds;
  for (int i = 0; i <= 24; ++i) speeds.push_back(0.05 * i);
  for (auto _ : state) benchmark::DoNotOptimize(wavecat::towed_balance(cs, speeds, 2));
}
BENCHMARK(BM_Balance25Speeds2Threads)->Unit(benchmark::kMillisecond)->Repetitions(5)->UseRealTime()->ReportAggregatesOnly(true);

void BM_Sweep1000Cases2Threads(benchmark::State& state) {
  wavecat::SweepSpec spec;
  spec.base = default_case();
  spec.parameters.push_back(wavecat::parse_vary("foil1.x=0.3:1.2:0.1"));
  spec.wave_heights = wavecat::parse_value_list("0.05:0.5:0.05", "--wave-height");
  spec.wavelengths = wavecat::parse_value_list("4:13:1", "--wavelength");
  const std::vector<wavecat::SweepCase> cases = wavecat::expand_cases(spec);
  long ok = 0, diverged = 0;
  for (auto _ : state) {
    ok = diverged = 0;
    wavecat::SweepRunOptions opt;
    opt.threads = 2;
    opt.on_row = [&](const wavecat::SweepCase&, const wavecat::CaseOutcome& o) {
      (o.status == wavecat::CaseStatus::Ok ? ok : diverged) += 1;
    };
    wavecat::run_sweep(spec, cases, opt);
  }
  state.counters["cases"] = static_cast<double>(cases.size());
  state.counters["ok"] = static_cast<double>(ok);
  state.counters["not_ok"] = static_cast<double>(diverged);
}
BENCHMARK(BM_Sweep1000Cases2Threads)
    ->Unit(benchmark::kSecond)
    ->Iterations(1)
    ->Repetitions(3)
    ->UseRealTime()
    ->ReportAggregatesOnly(true);

}  // namespace

BENCHMARK_MAIN();
