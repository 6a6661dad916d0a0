// The Kalman-filter baseline: the filter itself on exact and biased measurements, and beside
// the corrector on the gps-large-error scenario (the paper's "EKF errors about 5 m").
#include "decotune/engine/kalman.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <variant>

#include "decotune/engine/simulator.hpp"
#include "decotune/engine/uncertain.hpp"
#include "decotune/presets/presets.hpp"

namespace decotune {
namespace {

// Constant acceleration, exact readings every step: the filter follows to rounding, and its
// covariance stays symmetric with a positive diagonal.
TEST(KalmanBaseline, FollowsExactMeasurementsAndKeepsACovariance) {
  const KalmanBaseline kf({.position_std = 0.5,
                           .velocity_std = 0.01,
                           .acceleration_std = 0.1,
                           .estimate_velocity_bias = false});
  const double a = 0.3, dt = 0.01;
  KalmanState s = kf.initial(0.0, 1.0);
  for (int k = 1; k <= 2000; ++k) {
    kf.predict(s, a, dt);
    const double t = k * dt;
    kf.update_position(s, t + 0.5 * a * t * t);
    kf.update_velocity(s, 1.0 + a * t);
    for (int i = 0; i < 3; ++i) {
      EXPECT_GE(s.p[i][i], 0.0);
      for (int j = 0; j < 3; ++j) EXPECT_NEAR(s.p[i][j], s.p[j][i], 1e-15);
    }
  }
  const double t = 20.0;
  EXPECT_NEAR(s.x[0], t + 0.5 * a * t * t, 1e-9);
  EXPECT_NEAR(s.x[1], 1.0 + a * t, 1e-9);
}

// A velocity sensor with a 5 cm/s bias and a clean position sensor: the bias state finds it.
TEST(KalmanBaseline, EstimatesTheVelocityBias) {
  const KalmanBaseline kf({.position_std = 0.1,
                           .velocity_std = 0.01,
                           .acceleration_std = 0.05,
                           .estimate_velocity_bias = true,
                           .velocity_bias_walk = 1e-4});
  const double dt = 0.02, bias = 0.05;
  KalmanState s = kf.initial(0.0, 2.0 + bias);
  for (int k = 1; k <= 5000; ++k) {
    kf.predict(s, 0.0, dt);
    kf.update_position(s, 2.0 * k * dt);
    kf.update_velocity(s, 2.0 + bias);
  }
  EXPECT_NEAR(s.x[2], bias, 1e-3);
  EXPECT_NEAR(s.x[1], 2.0, 1e-3);
}

TEST(KalmanBaseline, RefusesParametersItCannotRun) {
  std::string why;
  EXPECT_FALSE((KalmanBaselineParams{.position_std = 0.0}).is_valid(&why));
  EXPECT_NE(why.find("position_std"), std::string::npos);
  EXPECT_THROW(KalmanBaseline({.velocity_std = std::nan("")}), std::invalid_argument);
}

// Beside the corrector on gps-large-error at its nominal values (section 6's GPS error
// statistics, not a seed's draw of them): the filter, which must treat the 10-20 m GPS error
// as noise, stays metres off (seed 1: 4.5 m RMS; the paper reports about 5 m for its EKF),
// while the corrector stays within 0.4 m.
TEST(KalmanBaseline, OnTheGpsScenarioItFollowsTheGpsErrorWhereTheCorrectorDoesNot) {
  const presets::Preset paper = presets::load_preset("paper");
  const auto s =
      nominal(std::get<DoubleIntegratorScenario>(presets::load_scenario("gps-large-error")));
  ASSERT_TRUE(s.baseline.has_value());
  const Metrics m = simulate(s, paper.estimators, {.seed = 1}).metrics;
  EXPECT_GT(m.baseline_position_error.rms(), 2.0);
  EXPECT_LT(m.baseline_position_error.rms(), m.measurement_error.rms());
  EXPECT_GT(m.baseline_position_error.rms(), 10.0 * m.position_error.rms());
  EXPECT_LT(m.position_error.max_abs(), 0.4);
}

TEST(KalmanBaseline, PresetsCarryItAndCanSwitchItOff) {
  const presets::Preset off = presets::parse_preset(
      "name: t\n"
      "estimators:\n"
      "  corrector: {k1: 1, k2: 30, alpha_c: 0.1, eps_c: 0.8}\n"
      "  observer: {k3: 20, k4: 4, alpha_o: 0.6, eps_o: 0.9}\n"
      "scenario: {base: gps-large-error, baseline: null}\n",
      "t.yaml");
  EXPECT_FALSE(std::get<DoubleIntegratorScenario>(off.scenario).baseline.has_value());
  EXPECT_EQ(presets::parse_preset(presets::to_yaml(off), "again.yaml"), off);
  const presets::Preset on = presets::load_preset("paper");
  const auto& on_scenario = std::get<DoubleIntegratorScenario>(on.scenario);
  ASSERT_TRUE(on_scenario.baseline.has_value());
  EXPECT_EQ(on_scenario.baseline->position_std, 10.0);
  EXPECT_EQ(presets::parse_preset(presets::to_yaml(on), "again.yaml"), on);
  EXPECT_THROW(presets::parse_scenario("name: x\nbaseline: {position_std: -1}\n", "b.yaml"),
               presets::PresetError);
}

}  // namespace
}  // namespace decotune
