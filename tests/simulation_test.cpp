// The multi-rate simulator on the uncertain double integrator of eq. (11): the corrector's
// rejection of a large bounded measurement error, the observer's tracking of sigma, sampled
// sensors and dropouts, and determinism for a seed.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <numbers>
#include <string>
#include <utility>
#include <vector>

#include "decotune/engine/simulator.hpp"

namespace decotune {
namespace {

using SK = SignalComponent::Kind;
using EK = ErrorComponent::Kind;

constexpr double kPi = std::numbers::pi;

// A vehicle on the x-projection of the paper's circle (x1 = 5 sin 0.2t), with the section 6
// uncertainty, GPS with a large bounded error and radar velocity.
DoubleIntegratorScenario circle_axis(double bound_m) {
  DoubleIntegratorScenario s;
  s.name = "test-circle";
  s.duration_s = 60.0;
  s.plant_step_s = 1e-3;
  s.settle_after_s = 5.0;
  s.x2_initial_m_per_s = 1.0;
  s.known_input.components = {
      {.kind = SK::kSine, .amplitude = 0.2, .frequency_hz = 0.2 / (2 * kPi), .phase_rad = kPi}};
  s.uncertainty.components = {
      {.kind = SK::kSine, .amplitude = 0.15, .frequency_hz = 1 / (2 * kPi)},
      {.kind = SK::kSine, .amplitude = 0.1, .frequency_hz = 0.5 / (2 * kPi), .phase_rad = kPi / 2}};
  s.measurement_error.bound_m = bound_m;
  if (bound_m > 0.0) {
    s.measurement_error.components = {
        {.kind = EK::kGaussMarkov, .std = 0.5 * bound_m, .tau_s = 30.0},
        {.kind = EK::kJumps, .amplitude = 0.5 * bound_m, .rate_hz = 0.05}};
  }
  s.position_sensor = {.rate_hz = 5.0,
                       .noise = {NoiseKind::kGaussian, 1.0},
                       .dropout = {.probability = 0.05, .mean_duration_s = 2.0}};
  s.velocity_sensor = {.rate_hz = 50.0, .noise = {NoiseKind::kLaplace, 0.02}};
  return s;
}

EstimatorSet paper_estimators(Discretisation d, double ts) {
  EstimatorSet set;
  for (auto& c : set.channels) c = {{1.0, 30.0, 0.1, 1 / 1.2}, {20.0, 4.0, 0.6, 1 / 1.1}};
  set.discretisation = d;
  set.sample_period_s = ts;
  return set;
}

// Remark 3.2: the large error d in y1 is rejected. With L_d = 20 m and accurate velocity, the
// position estimate stays within 1% of L_d over a minute while the raw GPS error is of the
// order of L_d: for every discretisation at Ts = 1 ms, and for the semi-implicit one at 10 ms.
TEST(Simulation, CorrectorKeepsPositionErrorFarBelowTheMeasurementErrorBound) {
  const DoubleIntegratorScenario s = circle_axis(20.0);
  const std::pair<Discretisation, double> cases[] = {{Discretisation::kForwardEuler, 1e-3},
                                                     {Discretisation::kRk4, 1e-3},
                                                     {Discretisation::kSemiImplicit, 1e-3},
                                                     {Discretisation::kSemiImplicit, 1e-2}};
  for (const auto& [d, ts] : cases) {
    const SimulationResult r = simulate(s, paper_estimators(d, ts), {.seed = 3});
    ASSERT_EQ(r.status, SimulationStatus::kCompleted) << r.message;
    const Metrics& m = r.metrics;
    EXPECT_GT(m.measurement_error.rms(), 3.0) << "the scenario should have a large GPS error";
    EXPECT_LE(m.measurement_error.max_abs(), 20.0 + 6 * 1.0) << "d is clamped to L_d";
    EXPECT_LT(m.position_error.max_abs(), 0.01 * 20.0) << to_string(d) << " at Ts = " << ts;
  }
}

// At the paper's flight-code rate (Ts = 10 ms) forward Euler chatters in xh2 (about 0.2 m/s,
// where the alpha_c = 0.1 term's local gain exceeds 2/Ts) and the chatter, rectified by the
// changing measurements, drifts into xh1: its position error is over ten times the
// semi-implicit scheme's (measured: 1.03 m against 0.037 m for seed 3).
TEST(Simulation, ForwardEulerChatterAtTenMillisecondsCostsPositionAccuracy) {
  const DoubleIntegratorScenario s = circle_axis(20.0);
  auto max_error = [&](Discretisation d) {
    return simulate(s, paper_estimators(d, 0.01), {.seed = 3}).metrics.position_error.max_abs();
  };
  EXPECT_GT(max_error(Discretisation::kForwardEuler),
            10.0 * max_error(Discretisation::kSemiImplicit));
}

// The observer tracks sigma: after the transient its RMS error is a small fraction of the
// uncertainty's RMS (0.13 m/s^2 here), with noise-free velocity at 1 kHz.
TEST(Simulation, ObserverTracksTheUncertainty) {
  DoubleIntegratorScenario s = circle_axis(0.0);
  s.velocity_sensor = {.rate_hz = 1000.0};
  s.position_sensor = {.rate_hz = 1000.0};
  const SimulationResult r =
      simulate(s, paper_estimators(Discretisation::kSemiImplicit, 1e-3), {.seed = 1});
  ASSERT_EQ(r.status, SimulationStatus::kCompleted);
  const double sigma_rms = std::sqrt((0.15 * 0.15 + 0.1 * 0.1) / 2);
  EXPECT_LT(r.metrics.uncertainty_error.rms(), 0.05 * sigma_rms);
  EXPECT_LT(r.metrics.observer_velocity_error.rms(), 1e-3);
  ASSERT_TRUE(r.metrics.uncertainty_settling_time_s.has_value());
}

// Same seed: bit-identical trace; another seed: a different one.
TEST(Simulation, SameSeedIsBitIdenticalAndSeedsDiffer) {
  const DoubleIntegratorScenario s = circle_axis(20.0);
  auto run = [&](std::uint64_t seed) {
    std::vector<double> trace;
    SimulationOptions o{.seed = seed, .duration_s = 10.0, .trace_decimation = 7};
    o.trace = [&](const TraceSample& t) {
      for (double v : {t.y1, t.y2, t.xh1, t.xh2, t.xh3, t.xh4, t.sigma, t.d}) trace.push_back(v);
    };
    const SimulationResult r =
        simulate(s, paper_estimators(Discretisation::kSemiImplicit, 0.01), o);
    trace.push_back(r.metrics.position_error.rms());
    return trace;
  };
  const auto a = run(42), b = run(42), c = run(43);
  ASSERT_EQ(a.size(), b.size());
  EXPECT_EQ(0, std::memcmp(a.data(), b.data(), a.size() * sizeof(double)));
  EXPECT_NE(a, c);
}

// Each sensor samples at its own rate and holds its reading between samples; the estimators
// run at Ts. The trace comes at the estimator rate, with decimation.
TEST(Simulation, SensorsHoldTheirReadingsBetweenSamples) {
  DoubleIntegratorScenario s = circle_axis(20.0);
  s.position_sensor.dropout = {};
  std::vector<TraceSample> rows;
  SimulationOptions o{.seed = 5, .duration_s = 4.0};
  o.trace = [&](const TraceSample& t) { rows.push_back(t); };
  const SimulationResult r = simulate(s, paper_estimators(Discretisation::kForwardEuler, 0.01), o);
  ASSERT_EQ(r.estimator_steps, 401);
  ASSERT_EQ(rows.size(), 401u);
  int gps_changes = 0, radar_changes = 0;
  for (std::size_t i = 1; i < rows.size(); ++i) {
    const bool gps_sample = i % 20 == 0;   // 5 Hz at Ts = 10 ms
    const bool radar_sample = i % 2 == 0;  // 50 Hz
    if (rows[i].y1 != rows[i - 1].y1) {
      EXPECT_TRUE(gps_sample) << "y1 changed between GPS samples at t = " << rows[i].t;
      ++gps_changes;
    }
    if (rows[i].y2 != rows[i - 1].y2) {
      EXPECT_TRUE(radar_sample) << "y2 changed between radar samples at t = " << rows[i].t;
      ++radar_changes;
    }
    EXPECT_NEAR(rows[i].t, 0.01 * static_cast<double>(i), 1e-12);
  }
  EXPECT_EQ(gps_changes, 20);
  EXPECT_EQ(radar_changes, 200);
}

// During a GPS outage the last valid reading is held (section 6).
TEST(Simulation, GpsDropoutsHoldTheLastValidReading) {
  DoubleIntegratorScenario s = circle_axis(0.0);
  s.position_sensor = {.rate_hz = 10.0, .dropout = {.probability = 0.2, .mean_duration_s = 1.0}};
  std::vector<TraceSample> rows;
  SimulationOptions o{.seed = 9, .duration_s = 30.0, .trace_decimation = 10};  // 10 Hz rows
  o.trace = [&](const TraceSample& t) { rows.push_back(t); };
  simulate(s, paper_estimators(Discretisation::kForwardEuler, 0.01), o);
  // Noise-free GPS reads x1 exactly when it samples, so a held reading is one that no longer
  // equals the truth.
  int held = 0;
  for (std::size_t i = 1; i < rows.size(); ++i) {
    if (rows[i].y1 != rows[i].x1) {
      ++held;
      EXPECT_EQ(rows[i].y1, rows[i - 1].y1) << "a reading not held at t = " << rows[i].t;
    }
  }
  // P(outage starts) = 0.2 per sample, mean length 1 s = 10 samples: most of the time in outage.
  EXPECT_GT(held, static_cast<int>(rows.size()) / 3);
  EXPECT_LT(held, static_cast<int>(rows.size()));
}

// The plant integrator is RK4: with h + sigma linear in t, x1 is a cubic that RK4 reproduces.
TEST(Simulation, PlantIntegratorIsExactWhenPositionIsCubic) {
  DoubleIntegratorScenario s;
  s.duration_s = 2.0;
  s.plant_step_s = 0.1;
  s.x1_initial_m = 1.0;
  s.x2_initial_m_per_s = -0.5;
  s.uncertainty.components = {{.kind = SK::kRamp, .slope = 0.6},
                              {.kind = SK::kConstant, .value = 0.2}};
  s.position_sensor = {.rate_hz = 10.0};
  s.velocity_sensor = {.rate_hz = 10.0};
  std::vector<TraceSample> rows;
  SimulationOptions o;
  o.trace = [&](const TraceSample& t) { rows.push_back(t); };
  simulate(s, paper_estimators(Discretisation::kForwardEuler, 0.1), o);
  for (const auto& r : rows) {
    const double t = r.t;
    EXPECT_NEAR(r.x1, 1.0 - 0.5 * t + 0.1 * t * t + 0.1 * t * t * t, 1e-12);
    EXPECT_NEAR(r.x2, -0.5 + 0.2 * t + 0.3 * t * t, 1e-12);
  }
}

// Forward Euler at Ts = 0.5 s, far beyond the stiff observer's stability limit, on sensors
// sampled at that rate: a run that diverges within a few steps.
std::pair<DoubleIntegratorScenario, EstimatorSet> diverging_run() {
  DoubleIntegratorScenario s = circle_axis(20.0);
  EstimatorSet set = paper_estimators(Discretisation::kForwardEuler, 0.5);
  set.channels[0].observer = {2000.0, 400.0, 1.0, 0.01};
  s.position_sensor.rate_hz = 2.0;
  s.velocity_sensor.rate_hz = 2.0;
  return {s, set};
}

TEST(Simulation, ReportsDivergenceWithTimeAndState) {
  const auto [s, set] = diverging_run();
  const SimulationResult r = simulate(s, set, {.seed = 1});
  ASSERT_EQ(r.status, SimulationStatus::kDiverged);
  EXPECT_NE(r.message.find("diverged at t = "), std::string::npos) << r.message;
  EXPECT_NE(r.message.find("xh4 = "), std::string::npos) << r.message;
}

// The run stops at the first step whose result is out of range: every state traced before a
// step (the result of the steps before it) is in range, the diverged step is the last traced,
// and the state reported is that step's result, at least one value of it out of range.
TEST(Simulation, DivergenceIsTheFirstStepOutOfRange) {
  const auto [s, set] = diverging_run();
  std::vector<TraceSample> rows;
  SimulationOptions o{.seed = 1};
  o.trace = [&](const TraceSample& t) { rows.push_back(t); };
  const SimulationResult r = simulate(s, set, o);
  ASSERT_EQ(r.status, SimulationStatus::kDiverged);
  ASSERT_TRUE(r.divergence.has_value());
  const Divergence& d = *r.divergence;
  EXPECT_EQ(d.step, r.estimator_steps);
  EXPECT_EQ(static_cast<std::size_t>(d.step), rows.size());
  EXPECT_DOUBLE_EQ(d.t_s, r.end_time_s);
  EXPECT_DOUBLE_EQ(d.t_s, rows.back().t);
  EXPECT_NEAR(d.t_s, 0.5 * static_cast<double>(d.step - 1), 1e-9);
  for (const TraceSample& row : rows) {
    for (double v : {row.xh1, row.xh2, row.xh3, row.xh4, row.x1, row.x2}) {
      EXPECT_LT(std::fabs(v), 1e12) << "at t = " << row.t;
    }
  }
  std::vector<std::string> names;
  bool out_of_range = false;
  for (const auto& [name, value] : d.state) {
    names.push_back(name);
    out_of_range = out_of_range || !(std::fabs(value) < 1e12);
  }
  EXPECT_EQ(names, (std::vector<std::string>{"xh1", "xh2", "xh3", "xh4", "x1", "x2"}));
  EXPECT_TRUE(out_of_range);
  EXPECT_NE(r.message.find("estimator step " + std::to_string(d.step)), std::string::npos)
      << r.message;
  // A run that completes has no divergence.
  EXPECT_FALSE(simulate(circle_axis(20.0), paper_estimators(Discretisation::kSemiImplicit, 0.01),
                        {.seed = 1})
                   .divergence.has_value());
}

// The corrector uses the position measurement: with a biased velocity sensor (5 cm/s) and
// clean GPS, a corrector with k1 = 0 drifts with the bias (3 m in a minute) while one with
// k1 > 0 holds its position error to a fraction of that.
TEST(Simulation, CorrectorUsesThePositionMeasurementAgainstVelocityBias) {
  DoubleIntegratorScenario s = circle_axis(0.0);
  s.position_sensor = {.rate_hz = 10.0, .noise = {NoiseKind::kGaussian, 0.1}};
  s.velocity_sensor = {.rate_hz = 50.0, .bias = 0.05, .noise = {NoiseKind::kGaussian, 0.01}};
  EstimatorSet set = paper_estimators(Discretisation::kSemiImplicit, 0.01);
  set.channels[0].corrector = {1.0, 3.0, 0.5, 0.8};
  const double with_gps = simulate(s, set, {.seed = 2}).metrics.position_error.max_abs();
  set.channels[0].corrector.k1 = 0.0;
  const double without = simulate(s, set, {.seed = 2}).metrics.position_error.max_abs();
  EXPECT_GT(without, 2.5);  // 0.05 m/s for 60 s
  EXPECT_LT(with_gps, 0.2 * without);
}

TEST(Simulation, RefusesWhatCannotBeSimulated) {
  DoubleIntegratorScenario s = circle_axis(20.0);
  const EstimatorSet set = paper_estimators(Discretisation::kForwardEuler, 0.01);
  s.plant_step_s = 0.0;
  EXPECT_THROW(simulate(s, set), std::invalid_argument);
  s = circle_axis(20.0);
  s.velocity_sensor.rate_hz = -1.0;
  try {
    simulate(s, set);
    FAIL() << "expected std::invalid_argument";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("velocity_sensor.rate_hz"), std::string::npos);
  }
  EstimatorSet bad = set;
  bad.sample_period_s = std::nan("");
  EXPECT_THROW(simulate(circle_axis(20.0), bad), std::invalid_argument);
  // Work that would take days is refused, not started.
  EXPECT_THROW(simulate(circle_axis(20.0), set, {.duration_s = 1e9}), std::invalid_argument);
  s = circle_axis(20.0);
  s.uncertainty.components.push_back({.kind = SignalComponent::Kind::kRandom, .count = 4096});
  for (int i = 0; i < 4; ++i) s.uncertainty.components.push_back(s.uncertainty.components.back());
  std::string why;
  EXPECT_FALSE(is_valid(s, &why));
  EXPECT_NE(why.find("terms"), std::string::npos) << why;
  // Error components without their bound would be clamped to nothing.
  s = circle_axis(20.0);
  s.measurement_error.bound_m = 0.0;
  EXPECT_FALSE(is_valid(s, &why));
  EXPECT_NE(why.find("measurement_error.bound_m"), std::string::npos) << why;
}

}  // namespace
}  // namespace decotune
