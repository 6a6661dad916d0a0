// Throughput of the discrete estimators and of the simulator.
//
//   build/bin/decotune_bench_engine
//
// BM_EstimatorStep/<scheme>: one corrector step plus one observer step, the inputs cycling
// through a table of noisy measurements so the errors stay away from zero and nothing is
// constant-folded. items_per_second = corrector+observer steps per second.
//
// BM_HandWrittenLoop and BM_Simulate run the same maths: the double integrator with
// h = 0.2 sin(0.2 t + pi) and sigma = 0.15 sin t + 0.1 cos 0.5 t integrated by RK4 at 1 kHz, both
// sensors sampled at 1 kHz with Gaussian noise, the estimators (forward Euler) at 1 kHz and the
// error statistics accumulated. The first is a plain loop with everything inlined, the second
// is decotune::simulate(). items_per_second = simulated steps per second.
#include <benchmark/benchmark.h>

#include <array>
#include <cmath>
#include <numbers>

#include "decotune/engine/estimators.hpp"
#include "decotune/engine/random.hpp"
#include "decotune/engine/simulator.hpp"

namespace decotune {
namespace {

const CorrectorParams kCorrector{1.0, 30.0, 0.1, 1.0 / 1.2};
const ObserverParams kObserver{20.0, 4.0, 0.6, 1.0 / 1.1};

struct Inputs {
  std::array<double, 4096> y1, y2, h;
  Inputs() {
    Rng rng(7);
    for (std::size_t i = 0; i < y1.size(); ++i) {
      y1[i] = 5.0 * rng.normal();
      y2[i] = 0.5 * rng.normal();
      h[i] = 0.1 * rng.normal();
    }
  }
};

void BM_EstimatorStep(benchmark::State& state) {
  const auto method = static_cast<Discretisation>(state.range(0));
  state.SetLabel(std::string(to_string(method)));
  static const Inputs in;
  const SignalCorrector corrector(kCorrector);
  const UncertaintyObserver observer(kObserver);
  CorrectorState c;
  ObserverState o;
  std::size_t i = 0;
  for (auto _ : state) {
    corrector.step(c, in.y1[i], in.y2[i], 1e-3, method);
    observer.step(o, in.y2[i], in.h[i], 1e-3, method);
    i = (i + 1) & 4095;
    benchmark::DoNotOptimize(c);
    benchmark::DoNotOptimize(o);
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_EstimatorStep)
    ->Arg(static_cast<int>(Discretisation::kForwardEuler))
    ->Arg(static_cast<int>(Discretisation::kRk4))
    ->Arg(static_cast<int>(Discretisation::kSemiImplicit));

constexpr double kStep = 1e-3;
constexpr double kDuration = 10.0;
constexpr double kNoisePosition = 1.0, kNoiseVelocity = 0.05;

// Arg 1: h and sigma as in the comment above; arg 0: h = 0 and sigma = 0.1 (no sines), the
// plainest loop with the same estimators, plant integrator and noise.
bool g_sines = true;
double known_input(double t) { return g_sines ? 0.2 * std::sin(0.2 * t + std::numbers::pi) : 0.0; }
double uncertainty(double t) {
  return g_sines ? 0.15 * std::sin(t) + 0.1 * std::sin(0.5 * t + 0.5 * std::numbers::pi) : 0.1;
}

// The same computation as BM_Simulate, written as one flat loop.
void BM_HandWrittenLoop(benchmark::State& state) {
  g_sines = state.range(0) != 0;
  state.SetLabel(g_sines ? "with sines" : "no sines");
  const double rho = kCorrector.alpha_c / (2 - kCorrector.alpha_c);
  const double c1 = kCorrector.k1 * std::pow(kCorrector.eps_c, rho - 3);
  const double c2 = kCorrector.k2 / std::pow(kCorrector.eps_c, 3);
  const double d3 = kObserver.k3 / (kObserver.eps_o * kObserver.eps_o);
  const double d4 = kObserver.k4 / kObserver.eps_o;
  const double a_c = kCorrector.alpha_c, a_o = kObserver.alpha_o;
  for (auto _ : state) {
    Rng n1(1, Stream::kPositionNoise), n2(1, Stream::kVelocityNoise);
    double x1 = 0, x2 = 1, xh1 = 0, xh2 = 0, xh3 = 0, xh4 = 0;
    double s1 = 0, s2 = 0, s4 = 0, m1 = 0;
    const auto n = static_cast<long>(kDuration / kStep);
    double u0 = known_input(0) + uncertainty(0);
    for (long k = 0; k <= n; ++k) {
      const double t = static_cast<double>(k) * kStep;
      const double y1 = x1 + kNoisePosition * n1.normal();
      const double y2 = x2 + kNoiseVelocity * n2.normal();
      const double sigma = uncertainty(t);
      const double h = known_input(t);
      s1 += (xh1 - x1) * (xh1 - x1);
      s2 += (xh2 - x2) * (xh2 - x2);
      s4 += (xh4 - sigma) * (xh4 - sigma);
      m1 = std::fmax(m1, std::fabs(xh1 - x1));
      // corrector, forward Euler
      const double e1 = xh1 - y1, e2 = xh2 - y2;
      const double f2 = -c1 * std::copysign(std::pow(std::fabs(e1), rho), e1) -
                        c2 * std::copysign(std::pow(std::fabs(e2), a_c), e2);
      xh1 += kStep * xh2;
      xh2 += kStep * f2;
      // observer, forward Euler
      const double e = xh3 - y2;
      const double pa = std::pow(std::fabs(e), a_o);
      const double f3 = xh4 - d4 * std::copysign(std::sqrt(std::fabs(e) * pa), e) + h;
      xh4 += kStep * (-d3 * std::copysign(pa, e));
      xh3 += kStep * f3;
      // plant, RK4
      const double um = known_input(t + 0.5 * kStep) + uncertainty(t + 0.5 * kStep);
      const double u1 = known_input(t + kStep) + uncertainty(t + kStep);
      x1 += kStep / 6 *
            (x2 + 2 * (x2 + 0.5 * kStep * u0) + 2 * (x2 + 0.5 * kStep * um) + (x2 + kStep * um));
      x2 += kStep / 6 * (u0 + 4 * um + u1);
      u0 = u1;
    }
    benchmark::DoNotOptimize(s1 + s2 + s4 + m1 + xh3);
  }
  state.SetItemsProcessed(state.iterations() * static_cast<long>(kDuration / kStep));
}
BENCHMARK(BM_HandWrittenLoop)->Arg(1)->Arg(0)->Unit(benchmark::kMillisecond);

void BM_Simulate(benchmark::State& state) {
  DoubleIntegratorScenario s;
  s.name = "bench";
  s.duration_s = kDuration;
  s.plant_step_s = kStep;
  s.settle_after_s = 0.0;
  s.x2_initial_m_per_s = 1.0;
  using K = SignalComponent::Kind;
  const bool sines = state.range(1) != 0;
  if (sines) {
    s.known_input.components = {{.kind = K::kSine,
                                 .amplitude = 0.2,
                                 .frequency_hz = 0.2 / (2 * std::numbers::pi),
                                 .phase_rad = std::numbers::pi}};
    s.uncertainty.components = {
        {.kind = K::kSine, .amplitude = 0.15, .frequency_hz = 1 / (2 * std::numbers::pi)},
        {.kind = K::kSine,
         .amplitude = 0.1,
         .frequency_hz = 0.5 / (2 * std::numbers::pi),
         .phase_rad = 0.5 * std::numbers::pi}};
  } else {
    s.uncertainty.components = {{.kind = K::kConstant, .value = 0.1}};
  }
  s.position_sensor = {
      .rate_hz = 1 / kStep, .noise = {NoiseKind::kGaussian, kNoisePosition}, .dropout = {}};
  s.velocity_sensor = {
      .rate_hz = 1 / kStep, .noise = {NoiseKind::kGaussian, kNoiseVelocity}, .dropout = {}};
  EstimatorSet set;
  for (auto& ch : set.channels) ch = {kCorrector, kObserver};
  set.discretisation = static_cast<Discretisation>(state.range(0));
  set.sample_period_s = kStep;
  state.SetLabel(std::string(to_string(set.discretisation)) +
                 (sines ? ", with sines" : ", no sines"));
  for (auto _ : state) {
    const SimulationResult r = simulate(s, set);
    benchmark::DoNotOptimize(r.metrics.position_error.rms());
  }
  state.SetItemsProcessed(state.iterations() * static_cast<long>(kDuration / kStep));
}
BENCHMARK(BM_Simulate)
    ->Args({static_cast<int>(Discretisation::kForwardEuler), 1})
    ->Args({static_cast<int>(Discretisation::kForwardEuler), 0})
    ->Args({static_cast<int>(Discretisation::kSemiImplicit), 1})
    ->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace decotune

BENCHMARK_MAIN();
