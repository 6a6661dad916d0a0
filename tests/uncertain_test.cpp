// Scenario numbers given as distributions: parsing, the draws per seed, their ranges, the
// independence of the thread count, and scenarios without distributions left as they were.
#include "decotune/engine/uncertain.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <set>
#include <string>
#include <variant>

#include "decotune/engine/simulator.hpp"
#include "decotune/presets/presets.hpp"
#include "decotune/tuning/tune.hpp"

namespace decotune {
namespace {

const char* const kUncertainStep =
    "name: u\n"
    "duration_s: 3\n"
    "settle_after_s: 1\n"
    "initial_state: {x1_m: {normal: {mean: 0, std: 0.1}}, x2_m_per_s: {choice: [-1, 0, 1]}}\n"
    "uncertainty: [{type: sine, amplitude: {uniform: [0.1, 0.3]}, frequency_hz: 0.2}]\n"
    "measurement_error: {bound_m: 5, components: [{type: gauss-markov, std: {log-uniform: [0.5, "
    "2]}, tau_s: 10}]}\n"
    "position_sensor: {noise: {type: gaussian, std: {normal: {mean: 0.01, std: 0.01, min: 0, "
    "max: 0.05}}}}\n"
    "velocity_sensor: {bias: {uniform: [-0.005, 0.005]}, noise: {type: laplace, std: 0.05}}\n";

DoubleIntegratorScenario uncertain_step() {
  return std::get<DoubleIntegratorScenario>(presets::parse_scenario(kUncertainStep, "u.yaml"));
}

TEST(Uncertain, ParsesEveryDistribution) {
  const DoubleIntegratorScenario s = uncertain_step();
  ASSERT_EQ(s.uncertain.size(), 6U);
  EXPECT_EQ(s.uncertain[0].path, "initial_state.x1_m");
  EXPECT_EQ(s.uncertain[0].distribution.kind, Distribution::Kind::kNormal);
  EXPECT_EQ(s.uncertain[1].path, "initial_state.x2_m_per_s");
  EXPECT_EQ(s.uncertain[1].distribution.kind, Distribution::Kind::kChoice);
  EXPECT_EQ(s.uncertain[2].path, "uncertainty[0].amplitude");
  EXPECT_EQ(s.uncertain[3].path, "measurement_error.components[0].std");
  EXPECT_EQ(s.uncertain[3].distribution.kind, Distribution::Kind::kLogUniform);
  EXPECT_EQ(s.uncertain[4].path, "position_sensor.noise.std");
  EXPECT_EQ(s.uncertain[4].distribution.min, 0.0);
  EXPECT_EQ(s.uncertain[4].distribution.max, 0.05);
  EXPECT_EQ(s.uncertain[5].path, "velocity_sensor.bias");
  // The fields hold the nominal values.
  EXPECT_EQ(s.x1_initial_m, 0.0);
  EXPECT_EQ(s.x2_initial_m_per_s, -1.0);
  EXPECT_DOUBLE_EQ(s.uncertainty.components[0].amplitude, 0.2);
  EXPECT_DOUBLE_EQ(s.measurement_error.components[0].std, 1.0);
  EXPECT_EQ(s.velocity_sensor.bias, 0.0);
}

TEST(Uncertain, WrittenAndReadBack) {
  const DoubleIntegratorScenario s = uncertain_step();
  const auto back =
      std::get<DoubleIntegratorScenario>(presets::parse_scenario(presets::to_yaml(s), "back.yaml"));
  EXPECT_EQ(back, s);
}

// The same scenario with a nominal value given for four of its distributions.
const char* const kNominalStep =
    "name: u\n"
    "duration_s: 3\n"
    "settle_after_s: 1\n"
    "initial_state: {x1_m: {normal: {mean: 0, std: 0.1}, nominal: 0.05}, x2_m_per_s: {choice: "
    "[-1, 0, 1], nominal: 1}}\n"
    "uncertainty: [{type: sine, amplitude: {uniform: [0.1, 0.3]}, frequency_hz: 0.2}]\n"
    "measurement_error: {bound_m: 5, components: [{type: gauss-markov, std: {log-uniform: [0.5, "
    "2], nominal: 2}, tau_s: 10}]}\n"
    "position_sensor: {noise: {type: gaussian, std: {normal: {mean: 0.01, std: 0.01, min: 0, "
    "max: 0.05}}}}\n"
    "velocity_sensor: {bias: {uniform: [-0.005, 0.005], nominal: 0.005}, noise: {type: laplace, "
    "std: 0.05}}\n";

DoubleIntegratorScenario nominal_step() {
  return std::get<DoubleIntegratorScenario>(presets::parse_scenario(kNominalStep, "n.yaml"));
}

TEST(Uncertain, AGivenNominalIsTheFieldsValue) {
  const DoubleIntegratorScenario s = nominal_step();
  ASSERT_EQ(s.uncertain.size(), 6U);
  EXPECT_EQ(s.uncertain[0].distribution.nominal_value, 0.05);
  EXPECT_EQ(s.uncertain[1].distribution.nominal_value, 1.0);
  EXPECT_FALSE(s.uncertain[2].distribution.nominal_value);
  EXPECT_EQ(s.uncertain[3].distribution.nominal_value, 2.0);
  EXPECT_FALSE(s.uncertain[4].distribution.nominal_value);
  EXPECT_EQ(s.uncertain[5].distribution.nominal_value, 0.005);
  // Given: the nominal, even at the support's end; not given: the distribution's centre.
  EXPECT_EQ(s.x1_initial_m, 0.05);
  EXPECT_EQ(s.x2_initial_m_per_s, 1.0);
  EXPECT_DOUBLE_EQ(s.uncertainty.components[0].amplitude, 0.2);
  EXPECT_EQ(s.measurement_error.components[0].std, 2.0);
  EXPECT_EQ(s.position_sensor.noise.std, 0.01);
  EXPECT_EQ(s.velocity_sensor.bias, 0.005);
  // The draws are those of the same distributions without a nominal value.
  EXPECT_EQ(draw_values(s, 4), draw_values(uncertain_step(), 4));
}

TEST(Uncertain, NominalValuesAreWrittenAndReadBack) {
  const DoubleIntegratorScenario s = nominal_step();
  const std::string text = presets::to_yaml(s);
  EXPECT_NE(text.find("{uniform: [-0.005, 0.005], nominal: 0.005}"), std::string::npos) << text;
  EXPECT_NE(text.find("{choice: [-1, 0, 1], nominal: 1}"), std::string::npos) << text;
  const auto back = std::get<DoubleIntegratorScenario>(presets::parse_scenario(text, "back.yaml"));
  EXPECT_EQ(back, s);
  // Without a nominal value none is written.
  EXPECT_EQ(presets::to_yaml(uncertain_step()).find("nominal"), std::string::npos);
}

TEST(Uncertain, ANominalValueMustBeOneADrawCanTake) {
  Distribution d{.kind = Distribution::Kind::kUniform, .a = -1.0, .b = 1.0};
  std::string why;
  for (const double v : {-1.0, 0.3, 1.0}) {
    d.nominal_value = v;
    EXPECT_TRUE(d.is_valid(&why)) << v << ": " << why;
    EXPECT_EQ(d.nominal(), v);
  }
  d.nominal_value = 1.5;
  EXPECT_FALSE(d.is_valid(&why));
  EXPECT_EQ(why, "the nominal value must lie within the distribution's support");
  d.nominal_value = std::nan("");
  EXPECT_FALSE(d.is_valid(&why));
  EXPECT_EQ(why, "the nominal value must be finite");
  // A normal's support is its truncation; a choice's, its values.
  const Distribution normal{.kind = Distribution::Kind::kNormal,
                            .a = 0.0,
                            .b = 1.0,
                            .min = -2.0,
                            .max = 2.0,
                            .nominal_value = 2.5};
  EXPECT_FALSE(normal.is_valid(&why));
  Distribution choice{.kind = Distribution::Kind::kChoice, .choices = {0.9, 1.0, 1.1}};
  choice.nominal_value = 1.05;
  EXPECT_FALSE(choice.is_valid(&why));
  EXPECT_EQ(why, "the nominal value must be one of the choices");
  choice.nominal_value = 1.1;
  EXPECT_TRUE(choice.is_valid(&why)) << why;
  EXPECT_EQ(choice.nominal(), 1.1);
}

TEST(Uncertain, TheNominalScenarioHoldsEveryNominalValue) {
  DoubleIntegratorScenario s = nominal_step();
  // A field changed after loading: the nominal scenario takes its distribution's nominal.
  s.velocity_sensor.bias = 0.7;
  s.measurement_error.components[0].std = 0.6;
  const DoubleIntegratorScenario n = nominal(s);
  EXPECT_TRUE(n.uncertain.empty());
  EXPECT_EQ(n.x1_initial_m, 0.05);
  EXPECT_EQ(n.x2_initial_m_per_s, 1.0);
  EXPECT_DOUBLE_EQ(n.uncertainty.components[0].amplitude, 0.2);  // a uniform's midpoint
  EXPECT_EQ(n.measurement_error.components[0].std, 2.0);
  EXPECT_EQ(n.position_sensor.noise.std, 0.01);  // a normal's mean
  EXPECT_EQ(n.velocity_sensor.bias, 0.005);
  // Nothing else moves, and a run of it is the same at every seed's draw: none is drawn.
  DoubleIntegratorScenario expected = nominal_step();
  expected.uncertain.clear();
  EXPECT_EQ(n, expected);
  EXPECT_EQ(drawn(n, 3), n);
  // Without distributions, the scenario itself.
  const auto step = std::get<DoubleIntegratorScenario>(presets::load_scenario("step"));
  EXPECT_EQ(nominal(step), step);
}

TEST(Uncertain, TheNominalFlightHoldsEveryNominalValue) {
  auto s = std::get<QuadrotorScenario>(presets::load_scenario("paper-uncertainty"));
  QuadrotorScenario fixed = s;
  s.uncertain.push_back(
      {"vehicle.m",
       {.kind = Distribution::Kind::kUniform, .a = 1.9, .b = 2.1, .nominal_value = 2.01}});
  s.uncertain.push_back(
      {"sensors.radar.bias", {.kind = Distribution::Kind::kUniform, .a = -0.005, .b = 0.005}});
  s.vehicle.m = 1.95;
  s.sensors.radar.bias = 0.004;
  const QuadrotorScenario n = nominal(s);
  EXPECT_TRUE(n.uncertain.empty());
  EXPECT_EQ(n.vehicle.m, 2.01);
  EXPECT_EQ(n.sensors.radar.bias, 0.0);
  fixed.uncertain.clear();
  EXPECT_EQ(n, fixed);
}

TEST(Uncertain, APresetValueReplacesTheBaseDistribution) {
  const std::string base = std::string(kUncertainStep);
  (void)base;
  DoubleIntegratorScenario s = uncertain_step();
  presets::Preset p = presets::load_preset("paper");
  p.scenario = s;
  std::string text = presets::to_yaml(p);
  const std::string bias = "bias: {uniform: [-0.005, 0.005]}";
  const std::size_t at = text.find(bias);
  ASSERT_NE(at, std::string::npos) << text;
  text.replace(at, bias.size(), "bias: 0.002");
  const presets::Preset q = presets::parse_preset(text, "p.yaml");
  const auto& t = std::get<DoubleIntegratorScenario>(q.scenario);
  EXPECT_EQ(t.velocity_sensor.bias, 0.002);
  EXPECT_EQ(t.uncertain.size(), 5U);
  for (const UncertainNumber& u : t.uncertain) EXPECT_NE(u.path, "velocity_sensor.bias");
}

TEST(Uncertain, DrawsAreReproduciblePerSeedAndDifferAcrossSeeds) {
  const DoubleIntegratorScenario s = uncertain_step();
  EXPECT_EQ(draw_values(s, 7), draw_values(s, 7));
  EXPECT_EQ(drawn(s, 7), drawn(s, 7));
  std::set<double> biases;
  for (std::uint64_t seed = 1; seed <= 16; ++seed)
    biases.insert(drawn(s, seed).velocity_sensor.bias);
  EXPECT_EQ(biases.size(), 16U);
  // A field's draw depends on its seed and path only, not on the other uncertain numbers.
  DoubleIntegratorScenario fewer = s;
  fewer.uncertain.erase(fewer.uncertain.begin());
  EXPECT_EQ(drawn(fewer, 3).velocity_sensor.bias, drawn(s, 3).velocity_sensor.bias);
  EXPECT_TRUE(drawn(s, 3).uncertain.empty());
}

TEST(Uncertain, DrawsStayInTheSupport) {
  const DoubleIntegratorScenario s = uncertain_step();
  for (std::uint64_t seed = 0; seed < 20000; ++seed) {
    for (const auto& u : s.uncertain) {
      const double v = draw(u.distribution, seed, u.path);
      ASSERT_TRUE(std::isfinite(v));
      ASSERT_GE(v, u.distribution.lowest()) << u.path;
      ASSERT_LE(v, u.distribution.highest()) << u.path;
    }
    const DoubleIntegratorScenario d = drawn(s, seed);
    ASSERT_GE(d.position_sensor.noise.std, 0.0);
    ASSERT_GT(d.measurement_error.components[0].std, 0.0);
  }
}

TEST(Uncertain, ARunSimulatesItsSeedsDraw) {
  const DoubleIntegratorScenario s = uncertain_step();
  const EstimatorSet set = presets::load_preset("paper").estimators;
  for (std::uint64_t seed : {1U, 2U}) {
    SimulationOptions o;
    o.seed = seed;
    const SimulationResult a = simulate(s, set, o);
    const SimulationResult b = simulate(drawn(s, seed), set, o);
    EXPECT_EQ(a.metrics.position_error.rms(), b.metrics.position_error.rms());
    EXPECT_EQ(a.metrics.uncertainty_error.rms(), b.metrics.uncertainty_error.rms());
  }
}

TEST(Uncertain, AScenarioWithoutDistributionsIsUnchanged) {
  const auto step = std::get<DoubleIntegratorScenario>(presets::load_scenario("step"));
  EXPECT_TRUE(step.uncertain.empty());
  EXPECT_EQ(drawn(step, 5), step);
  EXPECT_TRUE(draw_values(step, 5).empty());
  const auto flight = std::get<QuadrotorScenario>(presets::load_scenario("paper-uncertainty"));
  EXPECT_TRUE(flight.uncertain.empty());
  EXPECT_EQ(drawn(flight, 5), flight);
}

TEST(Uncertain, TheSameDrawsWithOneAndTwoThreads) {
  const presets::Preset p = presets::load_preset("paper");
  tuning::TuningSpec spec;
  spec.training_seeds = 3;
  spec.validation_seeds = 2;
  const tuning::Candidate c{p.estimators, p.control};
  const tuning::Evaluator one(uncertain_step(), c, DesignTolerances{}, spec, 1);
  const tuning::Evaluator two(uncertain_step(), c, DesignTolerances{}, spec, 2);
  for (const tuning::SeedRole role : {tuning::SeedRole::kTraining, tuning::SeedRole::kValidation}) {
    const tuning::CostReport a = one.evaluate(c, role, tuning::Part::kAll);
    const tuning::CostReport b = two.evaluate(c, role, tuning::Part::kAll);
    EXPECT_EQ(a.seed_costs, b.seed_costs);
  }
}

// The shipped gps-large-error and paper-flight give their uncertain numbers as distributions
// whose nominal values are the fixed values the two scenarios had before them (the numbers
// below), so check and analyze read what they read then; each seed draws within the ranges.
TEST(Uncertain, TheShippedScenariosNominalValuesAreTheirFixedNumbers) {
  const auto gps = std::get<DoubleIntegratorScenario>(presets::load_scenario("gps-large-error"));
  EXPECT_EQ(gps.uncertain.size(), 12U);
  DoubleIntegratorScenario fixed = gps;
  fixed.uncertain.clear();
  fixed.x1_initial_m = 0.0;
  fixed.x2_initial_m_per_s = 1.0;
  fixed.uncertainty.components[0].amplitude = 0.149253731343284;
  fixed.uncertainty.components[1].amplitude = 0.0995024875621891;
  fixed.uncertainty.components[2].rms = 0.05;
  fixed.measurement_error.components[0].std = 8.0;
  fixed.measurement_error.components[0].tau_s = 60.0;
  fixed.measurement_error.components[1].rate_hz = 0.03;
  fixed.measurement_error.components[1].amplitude = 10.0;
  fixed.position_sensor.noise.std = 1.5;
  fixed.velocity_sensor.bias = 0.005;
  fixed.velocity_sensor.noise.std = 0.05;
  EXPECT_EQ(nominal(gps), fixed);
  DoubleIntegratorScenario loaded = gps;
  loaded.uncertain.clear();
  EXPECT_EQ(loaded, fixed);  // the fields as loaded hold the nominal values

  const auto flight = std::get<QuadrotorScenario>(presets::load_scenario("paper-flight"));
  EXPECT_EQ(flight.uncertain.size(), 13U);
  QuadrotorScenario fixed_flight = flight;
  fixed_flight.uncertain.clear();
  fixed_flight.vehicle.m = 2.01;
  fixed_flight.vehicle.k_x = fixed_flight.vehicle.k_y = fixed_flight.vehicle.k_z = 0.0;
  fixed_flight.sensors.gps.noise.std = 1.5;
  fixed_flight.sensors.gps_error.components[0].std = 8.0;
  fixed_flight.sensors.gps_error.components[0].tau_s = 60.0;
  fixed_flight.sensors.gps_error.components[1].rate_hz = 0.03;
  fixed_flight.sensors.gps_error.components[1].amplitude = 10.0;
  fixed_flight.sensors.radar.bias = 0.0;
  fixed_flight.sensors.radar.noise.std = 0.05;
  fixed_flight.sensors.imu.noise.std = 0.02;
  fixed_flight.sensors.imu_error.components[0].std = 0.05;
  EXPECT_EQ(nominal(flight), fixed_flight);
  QuadrotorScenario loaded_flight = flight;
  loaded_flight.uncertain.clear();
  EXPECT_EQ(loaded_flight, fixed_flight);

  // The seeds draw: the radar bias in +-0.005 m/s, a different one on every seed.
  std::set<double> biases;
  for (std::uint64_t seed = 1; seed <= 8; ++seed) {
    const double b = drawn(gps, seed).velocity_sensor.bias;
    EXPECT_GE(b, -0.005);
    EXPECT_LE(b, 0.005);
    biases.insert(b);
  }
  EXPECT_EQ(biases.size(), 8U);
}

}  // namespace
}  // namespace decotune
