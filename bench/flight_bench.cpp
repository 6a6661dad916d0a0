// The section 6 flight end to end: 1000 s of the built-in paper-flight scenario (plant RK4 at
// 1 kHz, GPS 5 Hz, radar 50 Hz, IMU and gyro 100 Hz, twelve estimators, the controller and the
// Kalman baseline at 100 Hz), and the pieces of one control period, to see where the time goes.
// BM_PaperFlightAsTuned is the flight the way `decotune tune --scenario paper-flight` runs it.
#include <benchmark/benchmark.h>

#include <cstdint>
#include <variant>
#include <vector>

#include "decotune/engine/control.hpp"
#include "decotune/engine/flight.hpp"
#include "decotune/presets/presets.hpp"
#include "decotune/tuning/seeds.hpp"

namespace {

using namespace decotune;

QuadrotorScenario builtin(const char* name) {
  return std::get<QuadrotorScenario>(presets::load_scenario(name));
}

// Arg: the discretisation (0 forward Euler, 1 RK4, 2 semi-implicit).
void BM_PaperFlight1000s(benchmark::State& state) {
  const QuadrotorScenario scenario = builtin("paper-flight");
  presets::Preset preset = presets::load_preset("paper");
  preset.estimators.discretisation = static_cast<Discretisation>(state.range(0));
  FlightOptions options;
  options.duration_s = 1000.0;
  std::int64_t steps = 0;
  for (auto _ : state) {
    const FlightResult r = simulate_flight(scenario, preset.estimators, preset.control, options);
    benchmark::DoNotOptimize(r.metrics.position_error.rms());
    steps += r.control_steps;
  }
  state.counters["control_steps/s"] =
      benchmark::Counter(static_cast<double>(steps), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_PaperFlight1000s)->Arg(2)->Arg(0)->Unit(benchmark::kMillisecond);

// One cost evaluation's flight as the tuner makes it (Evaluator::Impl::fly in tuning/src/tune.cpp):
// the scenario's own 120 s, no Kalman baseline (no cost reads it), and the seed, which goes
// round the 8 training seeds of the preset's base seed so that one iteration is one seed's
// flight. Of the result the tuner reads only the metrics.
// Arg 0: the paper's set, where a tuning run starts. Arg 1: the set `decotune tune --preset
// paper --scenario paper-flight --seeds 8` converges to (docs/performance.md), where it spends
// its later evaluations: alpha_c at its lower bound, whose semi-implicit solves take more
// Newton steps.
void BM_PaperFlightAsTuned(benchmark::State& state) {
  const QuadrotorScenario scenario = builtin("paper-flight");
  presets::Preset preset = presets::load_preset("paper");
  if (state.range(0) == 1) {
    for (ChannelEstimators& c : preset.estimators.channels) {
      c.corrector = {0.02256224832784195, 3.2472082709361496, 0.05, 0.8431356193445614};
      c.observer = {0.01, 1000.0, 0.8600063024575711, 0.99};
    }
  }
  const std::vector<std::uint64_t> seeds = tuning::make_seeds(
      preset.tuning.base_seed, tuning::SeedRole::kTraining, preset.tuning.training_seeds);
  std::size_t next = 0;
  for (auto _ : state) {
    FlightOptions options;
    options.seed = seeds[next];
    options.baseline = false;
    next = (next + 1) % seeds.size();
    const FlightResult r = simulate_flight(scenario, preset.estimators, preset.control, options);
    benchmark::DoNotOptimize(r.metrics.position_error.rms());
  }
  state.counters["flights/s"] =
      benchmark::Counter(static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_PaperFlightAsTuned)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond);

// The same flight with the paper-uncertainty Delta (six sines evaluated at every plant step).
void BM_PaperUncertainty1000s(benchmark::State& state) {
  const QuadrotorScenario scenario = builtin("paper-uncertainty");
  const presets::Preset preset = presets::load_preset("paper");
  FlightOptions options;
  options.duration_s = 1000.0;
  for (auto _ : state) {
    const FlightResult r = simulate_flight(scenario, preset.estimators, preset.control, options);
    benchmark::DoNotOptimize(r.metrics.position_error.rms());
  }
}
BENCHMARK(BM_PaperUncertainty1000s)->Unit(benchmark::kMillisecond);

// One plant step (RK4, four evaluations of eqs. 20-21).
void BM_QuadrotorRk4Step(benchmark::State& state) {
  const Quadrotor model{QuadrotorParams{}};
  QuadrotorState s{};
  s.z = 3.0;
  const double f = model.hover_force();
  const RotorForces forces{f, f * 1.001, f, f * 0.999};
  for (auto _ : state) {
    model.step(s, forces, {}, 1e-3);
    benchmark::DoNotOptimize(s);
  }
}
BENCHMARK(BM_QuadrotorRk4Step);

// One control step: laws (27) and (29), the set-points with their model-based derivatives, and
// the mixer.
void BM_FlightControllerStep(benchmark::State& state) {
  const FlightController controller(QuadrotorParams{}, ControlGains{});
  const TakeoffCircleTrajectory trajectory;
  const DesiredState d = trajectory.at(30.0);
  const std::array<ChannelFeedback, 6> fb{{{d.x + 0.01, d.vx, 0.1},
                                           {d.y, d.vy - 0.01, -0.1},
                                           {d.z, d.vz, 0.05},
                                           {0.0, 0.0, 0.0},
                                           {0.01, 0.001, 0.0},
                                           {-0.02, 0.0, 0.0}}};
  for (auto _ : state) {
    benchmark::DoNotOptimize(controller.step(fb, d));
  }
}
BENCHMARK(BM_FlightControllerStep);

}  // namespace

BENCHMARK_MAIN();
