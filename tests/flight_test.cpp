// The closed-loop section 6 flight: six correctors and six observers on the flight's sensors,
// the laws (27) and (29) on their estimates, the Kalman baseline beside them.
#include "decotune/engine/flight.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <string>
#include <vector>

namespace decotune {
namespace {

// The sensors of the built-in paper-flight scenario (presets/scenarios/paper-flight.yaml),
// written out here so the engine is tested on its own.
QuadrotorScenario paper_flight() {
  QuadrotorScenario s;
  s.name = "paper-flight";
  FlightSensors& n = s.sensors;
  n.gps.rate_hz = 5;
  n.gps.noise = {NoiseKind::kGaussian, 1.5};
  n.gps.dropout = {0.02, 2.0};
  n.gps_error.bound_m = 20;
  ErrorComponent bias;
  bias.kind = ErrorComponent::Kind::kGaussMarkov;
  bias.std = 8;
  bias.tau_s = 60;
  ErrorComponent jumps;
  jumps.kind = ErrorComponent::Kind::kJumps;
  jumps.rate_hz = 0.03;
  jumps.amplitude = 10;
  n.gps_error.components = {bias, jumps};
  n.radar.rate_hz = 50;
  n.radar.noise = {NoiseKind::kLaplace, 0.05};
  n.imu.rate_hz = 100;
  n.imu.noise = {NoiseKind::kGaussian, 0.02};
  n.imu_error.bound_m = 0.2;
  ErrorComponent tilt = bias;
  tilt.std = 0.05;
  tilt.tau_s = 30;
  n.imu_error.components = {tilt};
  n.imu_acceleration_coupling = 1.0;
  n.gyro.rate_hz = 100;
  n.gyro.noise = {NoiseKind::kGaussian, 0.002};
  s.baseline = KalmanBaselineParams{10, 0.05, 0.3, true, 1e-3};
  return s;
}

SignalComponent sine(double amplitude, double omega, double phase) {
  SignalComponent c;
  c.kind = SignalComponent::Kind::kSine;
  c.amplitude = amplitude;
  c.frequency_hz = omega / (2.0 * std::numbers::pi);
  c.phase_rad = phase;
  return c;
}

// paper-uncertainty: the section 6 drag and Delta on top of paper-flight.
QuadrotorScenario paper_uncertainty() {
  QuadrotorScenario s = paper_flight();
  s.vehicle.k_x = s.vehicle.k_y = s.vehicle.k_z = 0.01;
  s.vehicle.k_psi = s.vehicle.k_theta = s.vehicle.k_phi = 0.012;
  const double cosine = std::numbers::pi / 2;
  s.delta[0].components = {sine(0.3, 1.0, 0.0), sine(0.2, 0.5, cosine)};
  s.delta[1].components = {sine(0.2, 0.5, 0.0), sine(0.5, 1.0, cosine)};
  s.delta[2].components = {sine(0.4, 0.6, 0.0), sine(0.2, 1.0, cosine)};
  return s;
}

// Perfect sensors: no noise, no large errors, the accelerometer compensated.
QuadrotorScenario perfect_sensors(QuadrotorScenario s) {
  FlightSensors& n = s.sensors;
  for (SensorSpec* spec : {&n.gps, &n.radar, &n.imu, &n.gyro}) {
    spec->noise = {};
    spec->dropout = {};
    spec->bias = 0.0;
  }
  n.gps_error = {};
  n.imu_error = {};
  n.imu_acceleration_coupling = 0.0;
  return s;
}

FlightOptions for_seconds(double t, std::uint64_t seed = 1) {
  FlightOptions o;
  o.duration_s = t;
  o.seed = seed;
  return o;
}

TEST(Flight, ScenarioChecksNameTheField) {
  struct Case {
    void (*spoil)(QuadrotorScenario&);
    const char* field;
  };
  const Case cases[] = {
      {[](QuadrotorScenario& s) { s.duration_s = 0; }, "duration_s"},
      {[](QuadrotorScenario& s) { s.plant_step_s = std::nan(""); }, "plant_step_s"},
      {[](QuadrotorScenario& s) { s.vehicle.m = -1; }, "vehicle.m"},
      {[](QuadrotorScenario& s) { s.trajectory.radius = 0; }, "trajectory.radius"},
      {[](QuadrotorScenario& s) { s.sensors.gps.rate_hz = 0; }, "sensors.gps.rate_hz"},
      {[](QuadrotorScenario& s) { s.sensors.imu_error.bound_m = -1; }, "sensors.imu_error.bound_m"},
      {[](QuadrotorScenario& s) { s.sensors.imu_acceleration_coupling = 1.5; },
       "sensors.imu_acceleration_coupling"},
      {[](QuadrotorScenario& s) { s.baseline->position_std = 0; }, "baseline.position_std"},
  };
  for (const Case& c : cases) {
    QuadrotorScenario s = paper_flight();
    c.spoil(s);
    std::string why;
    EXPECT_FALSE(is_valid(s, &why)) << c.field;
    EXPECT_NE(why.find(c.field), std::string::npos) << why;
    EXPECT_THROW((void)simulate_flight(s, EstimatorSet{}, ControlGains{}, for_seconds(1)),
                 std::invalid_argument);
  }
  EXPECT_TRUE(is_valid(paper_flight(), nullptr));
}

// With perfect sensors the loop flies as with the true states fed back (tests/control_test.cpp:
// 5e-6 m) but for one thing: the radar's reading is held for its 20 ms period, so on average it
// is half a period old, and xh1, which integrates it, lags the vehicle by v T_r / 2 = 1 cm at
// 1 m/s (along -v; it scales with the radar period). Measured: 1.0e-2 m estimate error on the
// circle and the vehicle, tracking its estimate, 1.2e-2 m off it; bounds 2e-2 and 3e-2 m.
TEST(Flight, PerfectSensorsFlyTheCircleLikeTrueStates) {
  const FlightResult r = simulate_flight(perfect_sensors(paper_flight()), EstimatorSet{},
                                         ControlGains{}, for_seconds(60));
  ASSERT_EQ(r.status, SimulationStatus::kCompleted) << r.message;
  EXPECT_LT(r.metrics.tracking_error.rms(), 3e-2);
  EXPECT_LT(r.metrics.position_error.max_abs(), 2e-2);
  EXPECT_EQ(r.metrics.saturated_steps, 0);
}

// On the section 6 sensors the corrector's position is the radar velocity integrated (its GPS
// term is vanishingly weak, docs/theory.md section 3), so its error is a random walk: Laplace
// noise of std 0.05 m/s held for 20 ms gives 0.05 sqrt(0.02 t) = 0.055 m per axis after 60 s,
// about 0.1 m in three axes. Bound 0.3 m on the RMS, for a GPS error above 5 m RMS; the vehicle
// tracks its (estimated) position, so the tracking error is as small.
TEST(Flight, EstimatedStatesTrackTheCircleDespiteTheGpsError) {
  const FlightResult r =
      simulate_flight(paper_flight(), EstimatorSet{}, ControlGains{}, for_seconds(60));
  ASSERT_EQ(r.status, SimulationStatus::kCompleted) << r.message;
  const FlightMetrics& m = r.metrics;
  EXPECT_GT(m.gps_error.rms(), 5.0);
  EXPECT_LT(m.position_error.rms(), 0.3);
  EXPECT_LT(m.tracking_error.rms(), 0.3);
  // The Kalman baseline follows the GPS's slow error: metres, not centimetres.
  EXPECT_GT(m.baseline_position_error.rms(), 10.0 * m.position_error.rms());
  EXPECT_EQ(m.estimate_error[0].count(), 3001);  // t = 30, 30.01, ..., 60
}

// The observer tracks delta_p = Delta - k v (N) on the section 6 uncertainty run. With a
// noise-free radar its error is the quasi-linear lag and the estimators' residual: measured
// 0.041 N RMS against a delta of 0.55 N RMS (7 %); bound 15 %. With the scenario's radar noise
// (0.05 m/s) the observer passes noise too (measured 0.42 N, see docs/paper-reproduction.md).
TEST(Flight, ObserverTracksTheUncertaintyForce) {
  QuadrotorScenario s = paper_uncertainty();
  s.sensors.radar.noise = {};
  double error_sq = 0.0, delta_sq = 0.0;
  FlightOptions o = for_seconds(120);
  o.trace = [&](const FlightSample& f) {
    if (f.t < 30.0) return;
    for (std::size_t i = 0; i < 3; ++i) {
      error_sq += std::pow(f.delta_hat[i] - f.delta[i], 2);
      delta_sq += f.delta[i] * f.delta[i];
    }
  };
  const FlightResult r = simulate_flight(s, EstimatorSet{}, ControlGains{}, o);
  ASSERT_EQ(r.status, SimulationStatus::kCompleted) << r.message;
  EXPECT_LT(std::sqrt(error_sq / delta_sq), 0.15);
  EXPECT_NEAR(r.metrics.uncertainty_norm_error.rms() * r.metrics.uncertainty_norm_error.rms() *
                  static_cast<double>(r.metrics.uncertainty_norm_error.count()),
              error_sq, 1e-9 * error_sq);
}

// A GPS in a permanent outage after its first fix: every later reading is the first one held,
// while the vehicle flies 10 m away; the other sensors are unaffected.
TEST(Flight, GpsDropoutsHoldTheLastReading) {
  QuadrotorScenario s = paper_flight();
  s.sensors.gps.dropout = {1.0, 1e6};
  std::vector<FlightSample> trace;
  FlightOptions o = for_seconds(40);
  o.trace = [&](const FlightSample& f) { trace.push_back(f); };
  ASSERT_EQ(simulate_flight(s, EstimatorSet{}, ControlGains{}, o).status,
            SimulationStatus::kCompleted);
  double travelled = 0.0;
  for (const FlightSample& f : trace) {
    for (std::size_t i = 0; i < 3; ++i) EXPECT_EQ(f.y1[i], trace.front().y1[i]) << f.t;
    travelled = std::max(travelled, std::hypot(f.state.x, f.state.y));
  }
  EXPECT_GT(travelled, 9.0);
  EXPECT_NE(trace.back().y2[0], trace.front().y2[0]);
}

// Between its 5 Hz samples the GPS reading is held: it changes only at multiples of 0.2 s.
TEST(Flight, SensorsHoldTheirReadingsBetweenSamples) {
  std::vector<FlightSample> trace;
  FlightOptions o = for_seconds(10);
  o.trace = [&](const FlightSample& f) { trace.push_back(f); };
  (void)simulate_flight(paper_flight(), EstimatorSet{}, ControlGains{}, o);
  int changes = 0;
  for (std::size_t k = 1; k < trace.size(); ++k) {
    if (trace[k].y1[0] != trace[k - 1].y1[0]) {
      ++changes;
      const double samples = trace[k].t / 0.2;
      EXPECT_NEAR(samples, std::round(samples), 1e-6) << trace[k].t;
    }
  }
  EXPECT_GT(changes, 10);  // 50 samples in 10 s, less those lost to outages (26 here)
}

// The IMU's roll and pitch come from the specific force: with the acceleration compensated
// (coupling 0) and no error they are the true angles; a raw accelerometer (coupling 1) on a
// quadrotor, whose thrust is along its body axis, reads nearly level whatever the tilt.
TEST(Flight, AccelerometerTiltSeesTheAccelerationItIsCoupledTo) {
  for (const double coupling : {0.0, 1.0}) {
    QuadrotorScenario s = perfect_sensors(paper_flight());
    s.sensors.imu_acceleration_coupling = coupling;
    s.sensors.imu.rate_hz = 1000;  // a fresh reading at every control step
    double worst = 0.0, largest = 0.0;
    FlightOptions o = for_seconds(30);
    o.trace = [&](const FlightSample& f) {
      if (f.t < 1.0) return;
      worst =
          std::max({worst, std::fabs(f.y1[4] - f.state.theta), std::fabs(f.y1[5] - f.state.phi)});
      largest = std::max({largest, std::fabs(f.state.theta), std::fabs(f.state.phi)});
    };
    (void)simulate_flight(s, EstimatorSet{}, ControlGains{}, o);
    ASSERT_GT(largest, 0.01);
    if (coupling == 0.0) {
      EXPECT_LT(worst, 1e-12);
    } else {
      EXPECT_GT(worst, 0.9 * largest);
    }
  }
}

TEST(Flight, DeterministicForASeed) {
  auto run = [](std::uint64_t seed) {
    return simulate_flight(paper_flight(), EstimatorSet{}, ControlGains{}, for_seconds(40, seed))
        .metrics;
  };
  const FlightMetrics a = run(7), b = run(7), c = run(8);
  EXPECT_EQ(a.position_error.rms(), b.position_error.rms());
  EXPECT_EQ(a.baseline_position_error.rms(), b.baseline_position_error.rms());
  EXPECT_EQ(a.uncertainty_norm_error.rms(), b.uncertainty_norm_error.rms());
  EXPECT_NE(a.position_error.rms(), c.position_error.rms());
}

// The baseline only watches: without it (as the tuner flies) every other figure is the same to
// the bit, and its own are empty.
TEST(Flight, TheBaselineCanBeLeftOut) {
  FlightOptions with = for_seconds(40, 3), without = with;
  without.baseline = false;
  const FlightResult a = simulate_flight(paper_flight(), EstimatorSet{}, ControlGains{}, with);
  const FlightResult b = simulate_flight(paper_flight(), EstimatorSet{}, ControlGains{}, without);
  ASSERT_EQ(a.status, SimulationStatus::kCompleted) << a.message;
  EXPECT_EQ(b.status, a.status);
  EXPECT_EQ(b.control_steps, a.control_steps);
  const FlightMetrics &m = a.metrics, &n = b.metrics;
  for (std::size_t i = 0; i < 6; ++i) {
    EXPECT_EQ(n.estimate_error[i].rms(), m.estimate_error[i].rms()) << i;
    EXPECT_EQ(n.rate_error[i].rms(), m.rate_error[i].rms()) << i;
    EXPECT_EQ(n.uncertainty_error[i].max_abs(), m.uncertainty_error[i].max_abs()) << i;
  }
  EXPECT_EQ(n.position_error.rms(), m.position_error.rms());
  EXPECT_EQ(n.tracking_error.rms(), m.tracking_error.rms());
  EXPECT_EQ(n.torque.rms(), m.torque.rms());
  EXPECT_EQ(n.position_settling_time_s, m.position_settling_time_s);
  EXPECT_GT(m.baseline_position_error.count(), 0);
  EXPECT_EQ(n.baseline_position_error.count(), 0);
  EXPECT_TRUE(std::isnan(n.baseline_error[0].rms()));
}

// Forward Euler at the flight rate chatters (docs/theory.md section 4), and in closed loop the
// chatter of the six correctors reaches the rotors: the vehicle tumbles and the flight reports
// it lost, where the semi-implicit scheme flies the circle.
TEST(Flight, ForwardEulerAtTenMillisecondsLosesTheVehicle) {
  EstimatorSet euler;
  euler.discretisation = Discretisation::kForwardEuler;
  const FlightResult r = simulate_flight(paper_flight(), euler, ControlGains{}, for_seconds(60));
  EXPECT_EQ(r.status, SimulationStatus::kLost);
  EXPECT_NE(r.message.find("tumbled"), std::string::npos) << r.message;
  EXPECT_LT(r.end_time_s, 60.0);
}

// Estimators unstable at their Ts: the flight stops at the first control step whose estimates
// leave the range, reports that step, its time and the state (every channel's pose and
// estimates), and names the first estimate out of range.
TEST(Flight, DivergenceReportsTheStepAndTheState) {
  EstimatorSet set;
  set.discretisation = Discretisation::kForwardEuler;
  set.sample_period_s = 0.5;
  for (ChannelEstimators& ch : set.channels) {
    ch.corrector = {1.0, 30.0, 0.1, 0.8};
    ch.observer = {2000.0, 400.0, 1.0, 0.01};
  }
  std::vector<FlightSample> rows;
  FlightOptions o = for_seconds(20);
  o.trace = [&](const FlightSample& f) { rows.push_back(f); };
  const FlightResult r = simulate_flight(paper_flight(), set, ControlGains{}, o);
  ASSERT_EQ(r.status, SimulationStatus::kDiverged) << r.message;
  ASSERT_TRUE(r.divergence.has_value());
  const Divergence& d = *r.divergence;
  EXPECT_EQ(d.step, r.control_steps);
  EXPECT_EQ(static_cast<std::size_t>(d.step), rows.size());
  EXPECT_DOUBLE_EQ(d.t_s, r.end_time_s);
  EXPECT_DOUBLE_EQ(d.t_s, rows.back().t);
  for (const FlightSample& row : rows) {
    for (std::size_t i = 0; i < 6; ++i) {
      EXPECT_LT(std::fabs(row.xh1[i]), 1e12) << "at t = " << row.t;
      EXPECT_LT(std::fabs(row.xh2[i]), 1e12) << "at t = " << row.t;
    }
  }
  // Six poses, then four estimates of each of the six channels.
  ASSERT_EQ(d.state.size(), 6U + 6U * 4U);
  EXPECT_EQ(d.state[0].first, "x");
  EXPECT_EQ(d.state[5].first, "phi");
  EXPECT_EQ(d.state[6].first, "x.xh1");
  EXPECT_EQ(d.state.back().first, "phi.xh4");
  std::string first;
  for (std::size_t i = 6; i < d.state.size() && first.empty(); ++i) {
    if (!(std::fabs(d.state[i].second) < 1e12)) first = d.state[i].first;
  }
  ASSERT_FALSE(first.empty()) << r.message;
  EXPECT_NE(r.message.find("control step " + std::to_string(d.step)), std::string::npos)
      << r.message;
  EXPECT_NE(r.message.find("first out of range: " + first + " = "), std::string::npos) << r.message;
}

// A vehicle that starts 1 rad off the yaw its zero-started estimate assumes is flown in the
// wrong frame, and since the paper's corrector hardly uses the magnetometer the estimate never
// catches up: the flight is reported lost, not completed.
TEST(Flight, ATumbleIsReportedAsLost) {
  QuadrotorScenario s = paper_flight();
  s.trajectory.yaw = 1.0;
  const FlightResult r = simulate_flight(s, EstimatorSet{}, ControlGains{}, for_seconds(60));
  EXPECT_EQ(r.status, SimulationStatus::kLost) << r.metrics.tracking_error.rms();
  EXPECT_EQ(to_string(r.status), "lost");
}

}  // namespace
}  // namespace decotune
