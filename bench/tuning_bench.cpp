// Tuning on gps-large-error as the tuning issue sets the target: the paper's set, corrector and
// observer tuned as two sub-problems over 8 training seeds of 60 s (plant RK4 at 1 kHz, GPS 5 Hz,
// radar 50 Hz, estimators at the preset's 100 Hz, semi-implicit), 8 validation seeds; and the
// pieces: one evaluation (a replay of 8 seeds), and the construction (recording the 16 runs).
#include <benchmark/benchmark.h>

#include <variant>

#include "decotune/presets/presets.hpp"
#include "decotune/tuning/tune.hpp"

namespace {

using namespace decotune;
using namespace decotune::tuning;

struct Setup {
  DoubleIntegratorScenario scenario;
  Candidate start;
  DesignTolerances tolerances;
  TuningSpec spec;
};

Setup gps_large_error(int evaluations_per_part) {
  const presets::Preset p = presets::load_preset("paper");
  Setup s{std::get<DoubleIntegratorScenario>(presets::load_scenario("gps-large-error")),
          {p.estimators, p.control},
          p.tolerances,
          TuningSpec{}};
  s.spec.training_seeds = 8;
  s.spec.validation_seeds = 8;
  s.spec.max_evaluations = evaluations_per_part;
  // No convergence test: every run uses its whole budget, so the count is the same each time.
  s.spec.ftol_rel = 0.0;
  s.spec.xtol_rel = 0.0;
  return s;
}

// Args: threads, evaluations per sub-problem (the corrector's and the observer's).
void BM_TuneGpsLargeError(benchmark::State& state) {
  const Setup s = gps_large_error(static_cast<int>(state.range(1)));
  TuneOptions options;
  options.threads = static_cast<int>(state.range(0));
  int evaluations = 0;
  double final_cost = 0.0;
  for (auto _ : state) {
    const TuneResult r = tune(s.scenario, s.start, s.tolerances, s.spec, options);
    evaluations = r.evaluations;
    final_cost = r.final_cost;
    benchmark::DoNotOptimize(r.final_cost);
  }
  state.counters["evaluations"] = evaluations;
  state.counters["final_cost"] = final_cost;
}
BENCHMARK(BM_TuneGpsLargeError)
    ->ArgNames({"threads", "evaluations_per_part"})
    ->Args({1, 150})
    ->Args({2, 150})
    ->Args({1, 300})
    ->Args({2, 300})
    ->Unit(benchmark::kSecond)
    ->Iterations(1)
    ->UseRealTime();

// One evaluation of the paper's set on the 8 training seeds. Args: threads, part (0 all,
// 1 corrector, 2 observer).
void BM_EvaluateReplay(benchmark::State& state) {
  const Setup s = gps_large_error(1);
  const Evaluator ev(s.scenario, s.start, s.tolerances, s.spec, static_cast<int>(state.range(0)));
  const auto part = static_cast<Part>(state.range(1));
  for (auto _ : state) {
    const CostReport r = ev.evaluate(s.start, SeedRole::kTraining, part);
    benchmark::DoNotOptimize(r.cost);
  }
  // Estimator samples replayed: 8 seeds of 6001 samples.
  state.counters["samples/s"] = benchmark::Counter(
      static_cast<double>(state.iterations()) * 8.0 * 6001.0, benchmark::Counter::kIsRate);
}
BENCHMARK(BM_EvaluateReplay)
    ->ArgNames({"threads", "part"})
    ->Args({1, 0})
    ->Args({2, 0})
    ->Args({1, 1})
    ->Args({1, 2})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

// Building the evaluator: 16 simulate() runs of 60 s recorded. Arg: threads.
void BM_EvaluatorConstruction(benchmark::State& state) {
  const Setup s = gps_large_error(1);
  for (auto _ : state) {
    const Evaluator ev(s.scenario, s.start, s.tolerances, s.spec, static_cast<int>(state.range(0)));
    benchmark::DoNotOptimize(&ev);
  }
}
BENCHMARK(BM_EvaluatorConstruction)
    ->ArgName("threads")
    ->Arg(1)
    ->Arg(2)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

}  // namespace

BENCHMARK_MAIN();
