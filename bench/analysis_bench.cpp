// One full analysis of a channel, as the workbench redoes it on every slider move:
//
//   build/bin/decotune_bench_analysis
//
// analyze_channel(): quasi-linear models, Bode of the four paths at 500 frequencies, maps of
// natural frequency and damping over 200 amplitudes x 50 alphas (both estimators), the
// discrete-time chatter band (4000 steps of the discrete corrector) and every rule. Target:
// under 20 ms.
#include <benchmark/benchmark.h>

#include "decotune/analysis/channel_analysis.hpp"

namespace decotune::analysis {
namespace {

void BM_AnalyzeChannel(benchmark::State& state) {
  const ChannelEstimators paper{{1.0, 30.0, 0.1, 1.0 / 1.2}, {20.0, 4.0, 0.6, 1.0 / 1.1}};
  const auto scheme = static_cast<Discretisation>(state.range(0));
  state.SetLabel(std::string(to_string(scheme)));
  RuleContext context;
  context.l_d = 20.0;
  context.l_p = 1.1;
  context.position_noise_std = 1.5;
  context.position_rate_hz = 5.0;
  context.velocity_noise_std = 0.05;
  context.velocity_rate_hz = 50.0;
  for (auto _ : state) {
    const ChannelAnalysis a =
        analyze_channel(paper, Channel::kX, scheme, 0.01, {}, context, 1.0, 0.1);
    benchmark::DoNotOptimize(a.rules.data());
  }
}
BENCHMARK(BM_AnalyzeChannel)
    ->Arg(static_cast<int>(Discretisation::kForwardEuler))
    ->Arg(static_cast<int>(Discretisation::kSemiImplicit))
    ->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace decotune::analysis

BENCHMARK_MAIN();
