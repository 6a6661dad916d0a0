// Quadrotor scenarios in preset and scenario files: the built-in paper-flight and
// paper-uncertainty, round trips through to_yaml, overrides of a quadrotor base in a preset, and
// the refusal of bad input (file, line, field and expectation).
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <numbers>
#include <random>
#include <string>
#include <variant>
#include <vector>

#include "decotune/engine/flight.hpp"
#include "decotune/engine/uncertain.hpp"
#include "decotune/presets/presets.hpp"

namespace decotune::presets {
namespace {

namespace fs = std::filesystem;

const fs::path kSourceDir{DECOTUNE_SOURCE_DIR};

QuadrotorScenario quadrotor(const std::string& name) {
  return std::get<QuadrotorScenario>(load_scenario(name));
}

SignalComponent sine(double amplitude, double frequency_hz, double phase_rad = 0.0) {
  return {.kind = SignalComponent::Kind::kSine,
          .amplitude = amplitude,
          .frequency_hz = frequency_hz,
          .phase_rad = phase_rad};
}

/// paper-flight as the brief for the built-in gives it, field by field.
QuadrotorScenario expected_paper_flight() {
  using EK = ErrorComponent::Kind;
  QuadrotorScenario s;
  s.name = "paper-flight";
  s.description =
      "Section 6 flight: take-off, climb to 3 m, 5 m circle at 1 m/s; GPS with 10-20 m error";
  s.duration_s = 120.0;
  s.plant_step_s = 0.001;
  s.settle_after_s = 30.0;
  s.position_tolerance_m = 0.5;
  s.estimator_start = EstimatorStart::kZero;
  s.vehicle.f_max = 12.3238125;  // 2.5 m g / 4 as the file writes it
  FlightSensors& n = s.sensors;
  n.gps = {.rate_hz = 5.0,
           .noise = {.kind = NoiseKind::kGaussian, .std = 1.5},
           .dropout = {.probability = 0.02, .mean_duration_s = 2.0}};
  n.gps_error = {.bound_m = 20.0,
                 .components = {{.kind = EK::kGaussMarkov, .std = 8.0, .tau_s = 60.0},
                                {.kind = EK::kJumps, .amplitude = 10.0, .rate_hz = 0.03}}};
  n.radar = {.rate_hz = 50.0, .bias = 0.0, .noise = {.kind = NoiseKind::kLaplace, .std = 0.05}};
  n.imu = {.rate_hz = 100.0, .noise = {.kind = NoiseKind::kGaussian, .std = 0.02}};
  n.imu_error = {.bound_m = 0.2,
                 .components = {{.kind = EK::kGaussMarkov, .std = 0.05, .tau_s = 30.0}}};
  n.imu_acceleration_coupling = 1.0;
  n.gyro = {.rate_hz = 100.0, .noise = {.kind = NoiseKind::kGaussian, .std = 0.002}};
  s.baseline = KalmanBaselineParams{.position_std = 10.0,
                                    .velocity_std = 0.05,
                                    .acceleration_std = 0.3,
                                    .estimate_velocity_bias = true,
                                    .velocity_bias_walk = 0.001};
  return s;
}

TEST(FlightPresets, PaperFlightHasTheSectionSixValues) {
  const QuadrotorScenario s = quadrotor("paper-flight");
  // Its uncertain numbers are distributions (docs/presets.md, "The shipped scenarios'
  // distributions") whose nominal values, which the fields hold, are the section 6 values.
  const std::vector<std::string> uncertain{"vehicle.m",
                                           "vehicle.k_x",
                                           "vehicle.k_y",
                                           "vehicle.k_z",
                                           "sensors.gps.noise.std",
                                           "sensors.gps_error.components[0].std",
                                           "sensors.gps_error.components[0].tau_s",
                                           "sensors.gps_error.components[1].rate_hz",
                                           "sensors.gps_error.components[1].amplitude",
                                           "sensors.radar.bias",
                                           "sensors.radar.noise.std",
                                           "sensors.imu.noise.std",
                                           "sensors.imu_error.components[0].std"};
  std::vector<std::string> paths;
  for (const UncertainNumber& u : s.uncertain) paths.push_back(u.path);
  EXPECT_EQ(paths, uncertain);
  EXPECT_EQ(nominal(s), expected_paper_flight());
  QuadrotorScenario fields = s;
  fields.uncertain.clear();
  EXPECT_EQ(fields, expected_paper_flight());
  // Table I and the default trajectory, written out in the file.
  QuadrotorParams table1;
  table1.f_max = s.vehicle.f_max;
  EXPECT_EQ(s.vehicle, table1);
  EXPECT_DOUBLE_EQ(s.vehicle.f_max, 2.5 * s.vehicle.m * s.vehicle.g / 4.0);
  EXPECT_DOUBLE_EQ(s.vehicle.f_max, QuadrotorParams{}.f_max);
  EXPECT_EQ(s.trajectory, TakeoffCircleParams{});
  EXPECT_EQ(s.trajectory.altitude, 3.0);
  EXPECT_EQ(s.trajectory.spin_up_s, 10.0);
  for (const SignalSpec& d : s.delta) EXPECT_TRUE(d.components.empty());
  std::string why;
  EXPECT_TRUE(is_valid(s, &why)) << why;
  // The compiled-in copy is the shipped file.
  EXPECT_EQ(load_scenario((kSourceDir / "presets/scenarios/paper-flight.yaml").string()),
            Scenario(s));
  EXPECT_EQ(plant_name(Scenario(s)), "quadrotor");
  EXPECT_EQ(scenario_name(Scenario(s)), "paper-flight");
}

TEST(FlightPresets, PaperUncertaintyIsPaperFlightWithDragAndDelta) {
  const QuadrotorScenario s = quadrotor("paper-uncertainty");
  QuadrotorScenario expected = expected_paper_flight();
  expected.name = "paper-uncertainty";
  expected.description = s.description;
  QuadrotorParams& v = expected.vehicle;
  v.k_x = v.k_y = v.k_z = 0.01;
  v.k_psi = v.k_theta = v.k_phi = 0.012;
  const double f1 = 0.159154943091895, f05 = 0.0795774715459477, f06 = 0.0954929658551372;
  const double cosine = 1.5707963267949;
  expected.delta[0].components = {sine(0.3, f1), sine(0.2, f05, cosine)};
  expected.delta[1].components = {sine(0.2, f05), sine(0.5, f1, cosine)};
  expected.delta[2].components = {sine(0.4, f06), sine(0.2, f1, cosine)};
  EXPECT_EQ(s, expected);
  EXPECT_FALSE(s.description.empty());

  // Delta_x = 0.3 sin t + 0.2 cos 0.5t (N) to 15 digits.
  const auto& dx = s.delta[0].components;
  ASSERT_EQ(dx.size(), 2u);
  EXPECT_NEAR(dx[0].frequency_hz, 1.0 / (2.0 * std::numbers::pi), 1e-15);
  EXPECT_NEAR(dx[1].frequency_hz, 0.5 / (2.0 * std::numbers::pi), 1e-15);
  EXPECT_NEAR(dx[1].phase_rad, std::numbers::pi / 2.0, 1e-14);
  EXPECT_NEAR(s.delta[2].components[0].frequency_hz, 0.6 / (2.0 * std::numbers::pi), 1e-15);
  for (std::size_t i = 3; i < 6; ++i) EXPECT_TRUE(s.delta[i].components.empty());
}

TEST(FlightPresets, PaperPresetKeepsTheDoubleIntegratorDefault) {
  const Preset p = load_preset("paper");
  ASSERT_TRUE(std::holds_alternative<DoubleIntegratorScenario>(p.scenario));
  EXPECT_EQ(scenario_name(p.scenario), "gps-large-error");
  EXPECT_EQ(plant_name(p.scenario), "double-integrator");
}

// ---------------------------------------------------------------------------------------------
// Round trips

/// A flight with every field away from its default and values that need all 17 digits.
QuadrotorScenario every_field_flight() {
  using EK = ErrorComponent::Kind;
  QuadrotorScenario s = quadrotor("paper-uncertainty");
  s.name = "every field: \"quoted\", # not a comment";
  s.description = "true";
  s.duration_s = 0.1 + 0.2;
  s.plant_step_s = 1e-4 / 3.0;
  s.settle_after_s = 0.0;
  s.position_tolerance_m = 1e-300;
  s.estimator_start = EstimatorStart::kMeasurement;
  s.vehicle.m = 1.0 / 3.0;
  s.vehicle.g = 1.62;  // the Moon
  s.vehicle.k = 0.0;
  s.vehicle.f_max = 7.0 / 3.0;
  s.trajectory = {.x0 = -1.5,
                  .y0 = 2.25,
                  .z0 = -0.1,
                  .altitude = 10.0 / 3.0,
                  .radius = 1e-3,
                  .speed = 0.0,
                  .start_angle = -std::numbers::pi,
                  .clockwise = true,
                  .yaw = 0.7,
                  .ground_s = 0.0,
                  .climb_s = 0.5,
                  .hover_s = 0.0,
                  .spin_up_s = 1e-9};
  s.delta[4].components = {
      {.kind = SignalComponent::Kind::kRandom, .rms = 0.01, .bandwidth_hz = 2.0, .count = 3},
      {.kind = SignalComponent::Kind::kRamp, .start_s = 1.0, .end_s = 2.0, .slope = -0.5}};
  s.sensors.gps.bias = -0.25;
  s.sensors.radar.noise = {.kind = NoiseKind::kStudentT, .scale = 0.04, .dof = 2.5};
  s.sensors.imu.noise = {.kind = NoiseKind::kOutlierMixture,
                         .std = 0.01,
                         .outlier_probability = 0.1,
                         .outlier_std = 1};
  s.sensors.imu.dropout = {.probability = 1.0, .mean_duration_s = 0.5};
  s.sensors.imu_error.components.push_back({.kind = EK::kDrift, .rate_per_s = 1e-3});
  s.sensors.imu_acceleration_coupling = 0.3;
  s.sensors.gyro.noise = {.kind = NoiseKind::kUniform, .std = 0.001};
  s.sensors.gyro.bias = 0.002;
  s.baseline.reset();
  return s;
}

TEST(FlightPresets, QuadrotorScenariosRoundTrip) {
  for (const char* name : {"paper-flight", "paper-uncertainty"}) {
    SCOPED_TRACE(name);
    const QuadrotorScenario s = quadrotor(name);
    const std::string text = to_yaml(s);
    EXPECT_EQ(text.rfind("# ", 0), 0u) << "starts with a header comment";
    EXPECT_NE(text.find("plant: quadrotor"), std::string::npos) << text;
    EXPECT_EQ(parse_scenario(text, "written.yaml"), Scenario(s));
    EXPECT_EQ(parse_scenario(to_yaml(Scenario(s)), "written.yaml"), Scenario(s));
  }
  const QuadrotorScenario s = every_field_flight();
  std::string why;
  ASSERT_TRUE(is_valid(s, &why)) << why;
  EXPECT_EQ(parse_scenario(to_yaml(s), "written.yaml"), Scenario(s)) << to_yaml(s);
}

TEST(FlightPresets, PresetWithAQuadrotorScenarioRoundTrips) {
  Preset p = load_preset("paper");
  p.scenario = every_field_flight();
  const std::string text = to_yaml(p);
  // Not a built-in name: the written base is the quadrotor default, every field under it.
  EXPECT_NE(text.find("base: paper-flight"), std::string::npos) << text;
  EXPECT_EQ(parse_preset(text, "written.yaml"), p);

  // A quadrotor scenario named like a double-integrator built-in must not get that base.
  std::get<QuadrotorScenario>(p.scenario).name = "step";
  EXPECT_NE(to_yaml(p).find("base: paper-flight"), std::string::npos);
  EXPECT_EQ(parse_preset(to_yaml(p), "written.yaml"), p);

  p.scenario = quadrotor("paper-uncertainty");
  EXPECT_NE(to_yaml(p).find("base: paper-uncertainty"), std::string::npos);
  EXPECT_EQ(parse_preset(to_yaml(p), "written.yaml"), p);
}

// ---------------------------------------------------------------------------------------------
// Overrides

constexpr const char* kMinimal =
    "name: t\n"                                                 // 1
    "estimators:\n"                                             // 2
    "  sample_period_s: 0.01\n"                                 // 3
    "  discretisation: rk4\n"                                   // 4
    "  corrector: {k1: 1, k2: 30, alpha_c: 0.1, eps_c: 0.8}\n"  // 5
    "  observer: {k3: 20, k4: 4, alpha_o: 0.6, eps_o: 0.9}\n";  // 6

TEST(FlightPresets, PresetOverridesOfAQuadrotorBaseMergeMaps) {
  const Preset p = parse_preset(std::string(kMinimal) +
                                    "scenario:\n"
                                    "  base: paper-flight\n"
                                    "  duration_s: 10\n"
                                    "  vehicle: {k_x: 0.02}\n"
                                    "  trajectory: {clockwise: true, radius: 4}\n"
                                    "  delta:\n"
                                    "    y: [{type: constant, value: 0.1}]\n"
                                    "  sensors:\n"
                                    "    gps: {noise: {std: 3}}\n"
                                    "    imu_error: {bound_m: 0.1}\n"
                                    "    imu_acceleration_coupling: 0\n"
                                    "  baseline: null\n",
                                "test.yaml");
  QuadrotorScenario expected = quadrotor("paper-flight");
  expected.duration_s = 10.0;
  expected.vehicle.k_x = 0.02;
  expected.trajectory.clockwise = true;
  expected.trajectory.radius = 4.0;
  expected.delta[1].components = {
      SignalComponent{.kind = SignalComponent::Kind::kConstant, .value = 0.1}};
  expected.sensors.gps.noise.std = 3.0;      // type, rate and dropout kept from the base
  expected.sensors.imu_error.bound_m = 0.1;  // components kept
  expected.sensors.imu_acceleration_coupling = 0.0;
  expected.baseline.reset();
  // The two numbers given as values replace the base's distributions of them.
  std::erase_if(expected.uncertain, [](const UncertainNumber& u) {
    return u.path == "vehicle.k_x" || u.path == "sensors.gps.noise.std";
  });
  EXPECT_EQ(p.scenario, Scenario(expected));
  EXPECT_EQ(parse_preset(to_yaml(p), "again.yaml"), p);

  // The plant may be named, when it is the base's.
  const Preset named = parse_preset(
      std::string(kMinimal) + "scenario: {base: paper-flight, plant: quadrotor}\n", "t.yaml");
  EXPECT_EQ(named.scenario, load_scenario("paper-flight"));
}

TEST(FlightPresets, QuadrotorScenarioFileIsABaseBesideThePreset) {
  const fs::path dir = fs::temp_directory_path() /
                       ("decotune_flight_presets_" + std::to_string(std::random_device{}()));
  fs::create_directories(dir);
  QuadrotorScenario s = quadrotor("paper-flight");
  s.name = "mine";
  s.sensors.radar.rate_hz = 20.0;
  write_file_atomic(dir / "mine.yaml", to_yaml(s));
  write_file_atomic(dir / "p.yaml",
                    std::string(kMinimal) + "scenario: {base: mine.yaml, duration_s: 40}\n");
  EXPECT_EQ(load_scenario((dir / "mine.yaml").string()), Scenario(s));
  const Preset p = load_preset((dir / "p.yaml").string());
  s.duration_s = 40.0;
  EXPECT_EQ(p.scenario, Scenario(s));
  std::error_code ignored;
  fs::remove_all(dir, ignored);
}

// ---------------------------------------------------------------------------------------------
// Bad input

struct BadInput {
  const char* name;
  bool preset;  ///< parse_preset (else parse_scenario)
  std::string text;
  std::string field;        ///< e.field()
  std::string expectation;  ///< a part of what() after the field
  int line;
};

// A quadrotor scenario file: the case's line is line 3.
const std::string kQuad = "name: q\nplant: quadrotor\n";
// A preset with a quadrotor base: the case's line is line 9.
const std::string kQuadPreset = std::string(kMinimal) + "scenario:\n  base: paper-flight\n";

std::vector<BadInput> bad_inputs() {
  return {
      {"unknown_key", false, kQuad + "vehical: {m: 1}\n", "vehical",
       "expected one of the fields of a quadrotor scenario (name, description, plant, "
       "duration_s, plant_step_s, settle_after_s, position_tolerance_m, estimator_start, "
       "vehicle, trajectory, delta, sensors, baseline), got 'vehical' (did you mean 'vehicle'?)",
       3},
      {"unknown_vehicle_key", false, kQuad + "vehicle: {j_ps: 1}\n", "vehicle.j_ps",
       "expected one of the vehicle fields (m, g, l, j_psi, j_theta, j_phi, b, k, f_max, k_x, "
       "k_y, k_z, k_psi, k_theta, k_phi), got 'j_ps' (did you mean 'j_psi'?)",
       3},
      {"unknown_trajectory_key", false, kQuad + "trajectory:\n  altitud: 3\n", "trajectory.altitud",
       "(did you mean 'altitude'?)", 4},
      {"unknown_sensor", false, kQuad + "sensors: {gpss: {rate_hz: 5}}\n", "sensors.gpss",
       "expected one of the flight sensor fields (gps, gps_error, radar, imu, imu_error, "
       "imu_acceleration_coupling, gyro), got 'gpss' (did you mean 'gps'?)",
       3},
      {"unknown_delta_channel", false, kQuad + "delta: {thta: []}\n", "delta.thta",
       "expected one of the delta channels (x, y, z, psi, theta, phi), got 'thta' (did you mean "
       "'theta'?)",
       3},
      {"wrong_type", false, kQuad + "vehicle: {m: heavy}\n", "vehicle.m",
       "expected a finite number > 0, got 'heavy'", 3},
      {"map_for_vehicle", false, kQuad + "vehicle: [1]\n", "vehicle",
       "expected a map of vehicle fields (m, g, l,", 3},
      {"map_for_delta_list", false, kQuad + "delta: {x: {type: sine}}\n", "delta.x",
       "expected a list of signal components, got a map", 3},
      {"clockwise_not_a_bool", false, kQuad + "trajectory: {clockwise: yes}\n",
       "trajectory.clockwise", "expected true or false (false, true), got 'yes'", 3},
      {"nan", false, kQuad + "trajectory: {radius: .nan}\n", "trajectory.radius",
       "expected a finite number > 0, got '.nan'", 3},
      {"nan_coupling", false, kQuad + "sensors: {imu_acceleration_coupling: .nan}\n",
       "sensors.imu_acceleration_coupling", "expected a number in [0, 1], got '.nan'", 3},
      {"negative_drag", false, kQuad + "vehicle: {k_theta: -0.01}\n", "vehicle.k_theta",
       "expected a finite number >= 0, got '-0.01'", 3},
      {"double_integrator_key", false, kQuad + "channel: x\n", "channel",
       "got 'channel', a field of a double-integrator scenario (this scenario's plant is "
       "quadrotor)",
       3},
      {"double_integrator_sensor_key", false, kQuad + "position_sensor: {rate_hz: 5}\n",
       "position_sensor", "a field of a double-integrator scenario", 3},
      {"quadrotor_key_without_plant", false, "name: d\nsensors: {gps: {rate_hz: 5}}\n", "sensors",
       "got 'sensors', a field of a quadrotor scenario (this scenario's plant is "
       "double-integrator)",
       2},
      {"unknown_plant", false, "name: q\nplant: quadcopter\n", "plant",
       "expected a plant type (double-integrator, quadrotor), got 'quadcopter' (did you mean "
       "'quadrotor'?)",
       2},
      {"negative_rate", false, kQuad + "sensors:\n  gps: {rate_hz: -5}\n", "sensors.gps.rate_hz",
       "expected a finite number > 0, got '-5'", 4},
      {"zero_gyro_rate", false, kQuad + "sensors: {gyro: {rate_hz: 0}}\n", "sensors.gyro.rate_hz",
       "expected a finite number > 0, got '0'", 3},
      {"coupling_above_one", false, kQuad + "sensors: {imu_acceleration_coupling: 1.5}\n",
       "sensors.imu_acceleration_coupling", "expected a number in [0, 1], got '1.5'", 3},
      {"coupling_below_zero", false, kQuad + "sensors: {imu_acceleration_coupling: -0.1}\n",
       "sensors.imu_acceleration_coupling", "expected a number in [0, 1], got '-0.1'", 3},
      {"error_field_not_of_the_type", false,
       kQuad + "sensors:\n  gps_error: {components: [{type: jumps, tau_s: 1}]}\n",
       "sensors.gps_error.components[0].tau_s",
       "expected one of the fields of a jumps measurement error component (type, rate_hz, "
       "amplitude)",
       4},
      {"noise_type", false, kQuad + "sensors: {imu: {noise: {type: gausian}}}\n",
       "sensors.imu.noise.type", "(did you mean 'gaussian'?)", 3},
      // The one rule the schema leaves to the engine: reported at the trajectory.
      {"altitude_below_take_off", false, kQuad + "trajectory: {z0: 5}\n", "trajectory.altitude",
       "expected a trajectory the simulator accepts, got one it refuses (altitude must be above "
       "z0 (the trajectory climbs))",
       3},
      {"preset_double_integrator_key", true, kQuadPreset + "  uncertainty: []\n",
       "scenario.uncertainty",
       "expected one of the fields of a quadrotor scenario (base, name, description, plant, ", 9},
      {"preset_unknown_key", true, kQuadPreset + "  sensor: {}\n", "scenario.sensor",
       "(did you mean 'sensors'?)", 9},
      {"preset_bad_vehicle", true, kQuadPreset + "  vehicle: {f_max: 0}\n",
       "scenario.vehicle.f_max", "expected a finite number > 0, got '0'", 9},
      {"preset_plant_other_than_the_base", true, kQuadPreset + "  plant: double-integrator\n",
       "scenario.plant",
       "expected quadrotor, the plant of the base scenario 'paper-flight', got "
       "'double-integrator'",
       9},
      {"preset_altitude", true, kQuadPreset + "  trajectory:\n    altitude: 0\n",
       "scenario.trajectory.altitude", "got one it refuses (altitude must be above z0", 10},
  };
}

TEST(FlightPresets, BadInputIsRefusedWithFieldExpectationAndLine) {
  for (const BadInput& bad : bad_inputs()) {
    SCOPED_TRACE(bad.name);
    try {
      if (bad.preset) {
        (void)parse_preset(bad.text, "test.yaml");
      } else {
        (void)parse_scenario(bad.text, "test.yaml");
      }
      ADD_FAILURE() << "accepted";
    } catch (const PresetError& e) {
      const std::string what = e.what();
      EXPECT_EQ(e.file(), "test.yaml");
      EXPECT_EQ(e.field(), bad.field) << what;
      EXPECT_EQ(e.line(), bad.line) << what;
      EXPECT_GT(e.column(), 0) << what;
      const std::string head = "test.yaml:" + std::to_string(e.line()) + ":" +
                               std::to_string(e.column()) + ": " + bad.field + ": expected ";
      EXPECT_EQ(what.rfind(head, 0), 0u) << what;
      EXPECT_NE(what.find(bad.expectation), std::string::npos) << what;
    }
  }
}

TEST(FlightPresets, MessageFormatIsExact) {
  try {
    (void)parse_scenario(kQuad + "sensors:\n  radar: {rate_hz: 50}\n  gyro: {rate_hz: -1}\n",
                         "q.yaml");
    ADD_FAILURE() << "accepted";
  } catch (const PresetError& e) {
    EXPECT_STREQ(e.what(),
                 "q.yaml:5:19: sensors.gyro.rate_hz: expected a finite number > 0, got '-1'");
  }
}

TEST(FlightPresets, MutatedFlightFilesNeverEscapeAsOtherExceptions) {
  // Deterministic byte-level mutations of paper-uncertainty: each must parse or be refused
  // with a PresetError; nothing else may escape.
  std::ifstream in(kSourceDir / "presets/scenarios/paper-uncertainty.yaml", std::ios::binary);
  const std::string original((std::istreambuf_iterator<char>(in)), {});
  ASSERT_FALSE(original.empty());
  std::mt19937 rng(54321);
  const std::string alphabet = "[]{}:,-#&*!|>'\"%@` \n\t.0123456789eE+~?abc\\";
  for (int i = 0; i < 300; ++i) {
    std::string text = original;
    const int edits = 1 + static_cast<int>(rng() % 4);
    for (int k = 0; k < edits; ++k) {
      const std::size_t at = rng() % text.size();
      switch (rng() % 3) {
        case 0:
          text[at] = alphabet[rng() % alphabet.size()];
          break;
        case 1:
          text.insert(at, 1, alphabet[rng() % alphabet.size()]);
          break;
        default:
          text.erase(at, 1 + rng() % 8);
          break;
      }
    }
    try {
      (void)parse_scenario(text, "mutated.yaml");
    } catch (const PresetError&) {
    } catch (const std::exception& e) {
      ADD_FAILURE() << "mutation " << i << " threw " << e.what();
    }
  }
}

}  // namespace
}  // namespace decotune::presets
