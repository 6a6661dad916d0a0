// One full analysis of a channel, as the workbench redoes it on every slider move:
//
//   build/bin/decotune_bench_analysis
//
// analyze_channel(): quasi-linear models, Bode of the four paths at 500 frequencies, maps of
// natural frequency and damping over 200 amplitudes x 50 alphas (both estimators), the
// discrete-time chatter band (4000 steps of the discrete corrector) and every rule, with the
// noise pass-through at the scenario's operating point. Target: under 20 ms.
//
// verify_channel(): analyze --verify for one channel (gps-large-error on 8 seeds with and
// without each sensor's noise, the sine tests, the observer's -90 degree crossing and the
// chatter bands). Target: under 2 s.
#include <benchmark/benchmark.h>

#include <variant>

#include "decotune/analysis/channel_analysis.hpp"
#include "decotune/analysis/pass_through.hpp"
#include "decotune/analysis/verification.hpp"
#include "decotune/presets/presets.hpp"

namespace decotune::analysis {
namespace {

const ChannelEstimators kPaper{{1.0, 30.0, 0.1, 1.0 / 1.2}, {20.0, 4.0, 0.6, 1.0 / 1.1}};

DoubleIntegratorScenario gps_large_error() {
  return std::get<DoubleIntegratorScenario>(presets::load_scenario("gps-large-error"));
}

// Arguments: the discretisation and Ts in ms.
void BM_AnalyzeChannel(benchmark::State& state) {
  const auto scheme = static_cast<Discretisation>(state.range(0));
  const double ts = 1e-3 * static_cast<double>(state.range(1));
  state.SetLabel(std::string(to_string(scheme)) + ", Ts " + std::to_string(state.range(1)) +
                 " ms");
  const RuleContext context = rule_context(gps_large_error());
  for (auto _ : state) {
    const ChannelAnalysis a = analyze_channel(kPaper, Channel::kX, scheme, ts, {}, context, 1.0, 0.1);
    benchmark::DoNotOptimize(a.rules.data());
  }
}
BENCHMARK(BM_AnalyzeChannel)
    ->Args({static_cast<int>(Discretisation::kForwardEuler), 10})
    ->Args({static_cast<int>(Discretisation::kRk4), 10})
    ->Args({static_cast<int>(Discretisation::kSemiImplicit), 10})
    ->Args({static_cast<int>(Discretisation::kSemiImplicit), 1})
    ->Unit(benchmark::kMillisecond);

// The quasi-linear part's costliest pieces: the corrector's balance on the maps' 200 amplitudes x
// 50 alphas, and the noise pass-through at the scenario's operating point.
void BM_CorrectorBalanceMaps(benchmark::State& state) {
  const AnalysisGrid grid;
  const std::vector<double> amplitudes =
      log_grid(grid.amplitude_min, grid.amplitude_max, grid.map_amplitudes);
  for (auto _ : state) {
    for (int i = 0; i < grid.map_alphas; ++i) {
      CorrectorParams p = kPaper.corrector;
      p.alpha_c = (i + 0.5) / grid.map_alphas;
      for (double a : amplitudes) benchmark::DoNotOptimize(corrector_at_amplitude(p, a).a1);
    }
  }
}
BENCHMARK(BM_CorrectorBalanceMaps)->Unit(benchmark::kMillisecond);

void BM_CorrectorPassThrough(benchmark::State& state) {
  const double ts = 1e-3 * static_cast<double>(state.range(0));
  state.SetLabel("semi-implicit, Ts " + std::to_string(state.range(0)) + " ms");
  const RuleContext context = rule_context(gps_large_error());
  for (auto _ : state) {
    benchmark::DoNotOptimize(
        corrector_pass_through(kPaper.corrector, Discretisation::kSemiImplicit, ts, context, 1.0)
            .position_noise.value);
  }
}
BENCHMARK(BM_CorrectorPassThrough)->Arg(10)->Arg(1)->Unit(benchmark::kMillisecond);

void BM_VerifyChannel(benchmark::State& state) {
  const auto scheme = static_cast<Discretisation>(state.range(0));
  const double ts = 1e-3 * static_cast<double>(state.range(1));
  state.SetLabel(std::string(to_string(scheme)) + ", Ts " + std::to_string(state.range(1)) +
                 " ms");
  const DoubleIntegratorScenario scenario = gps_large_error();
  for (auto _ : state) {
    const Verification v = verify_channel(kPaper, Channel::kX, scheme, ts, {}, scenario);
    benchmark::DoNotOptimize(v.quantities.data());
  }
}
BENCHMARK(BM_VerifyChannel)
    ->Args({static_cast<int>(Discretisation::kSemiImplicit), 10})
    ->Args({static_cast<int>(Discretisation::kSemiImplicit), 1})
    ->Args({static_cast<int>(Discretisation::kRk4), 1})
    ->Args({static_cast<int>(Discretisation::kForwardEuler), 1})
    ->Unit(benchmark::kMillisecond)
    ->Iterations(2);

}  // namespace
}  // namespace decotune::analysis

BENCHMARK_MAIN();
