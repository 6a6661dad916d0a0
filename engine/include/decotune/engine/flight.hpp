#pragma once
// The section 6 experiment: the quadrotor of eqs. (20)-(21) flown around its trajectory in closed
// loop, with one signal corrector (eq. 13) and one uncertainty observer (eq. 14) per channel fed
// by the flight's sensors, the position law (27) and the attitude law (29) on their estimates,
// and a GPS/radar Kalman baseline per axis on the same readings for comparison.
//
// The loop, at the flight code's period Ts (EstimatorSet::sample_period_s):
//   1. the sensors' held readings y1 (GPS position, IMU attitude) and y2 (radar velocity, gyro
//      rate) are read;
//   2. the controller computes the rotor forces from the estimates (corrector xh1, xh2 and
//      delta_hat = m xh4 or J xh4) and the desired state; the forces are held until the next step;
//   3. each observer steps with the known input its channel gets from those forces (h = u/m for
//      x, y, u_z/m - g for z, u/J for the angles, with u from the commanded thrust at the
//      estimated attitude: what the flight computer knows), each corrector with (y1, y2);
//   4. the baseline fuses the fresh readings and predicts with the same known input.
// Between control steps the plant is integrated by RK4 at plant_step_s, and every sensor samples
// at its own rate. Every random process draws from its own seeded stream.

#include <array>
#include <cstdint>
#include <functional>
#include <optional>
#include <string>

#include "decotune/engine/control.hpp"
#include "decotune/engine/kalman.hpp"
#include "decotune/engine/metrics.hpp"
#include "decotune/engine/parameters.hpp"
#include "decotune/engine/quadrotor.hpp"
#include "decotune/engine/scenario.hpp"
#include "decotune/engine/sensors.hpp"
#include "decotune/engine/signals.hpp"
#include "decotune/engine/simulator.hpp"
#include "decotune/engine/trajectory.hpp"
#include "decotune/engine/uncertain.hpp"

namespace decotune {

/// The sensors of eq. (22) and section 6. Each spec applies to every axis it covers: noise and
/// large errors are drawn independently per axis (each its own stream), while each unit (GPS,
/// radar, IMU, gyro) is one device whose axes drop out together.
struct FlightSensors {
  /// GPS position (m), y1 of x, y, z: rate, noise, bias; one receiver, so an outage (dropout)
  /// takes all three axes at once and the last valid reading is held.
  SensorSpec gps;
  /// The GPS's large error d(t) (m) per axis, clamped to +-bound_m (L_d).
  MeasurementErrorSpec gps_error;
  /// Doppler radar velocity (m/s), y2 of x, y, z.
  SensorSpec radar;
  /// Attitude from the accelerometer (roll, pitch) and magnetometer (yaw) (rad), y1 of psi,
  /// theta, phi: rate, noise, bias.
  SensorSpec imu;
  /// The IMU attitude's large error (rad) per angle (magnetic disturbance, misalignment, drift),
  /// clamped to +-bound_m (read in rad).
  MeasurementErrorSpec imu_error;
  /// How much of the vehicle's acceleration the accelerometer's tilt sees, in [0, 1]. Roll and
  /// pitch are read from the specific force f = R^T (c a + g e_3) as theta = atan2(-f_x,
  /// hypot(f_y, f_z)), phi = atan2(f_y, f_z): at c = 0 the true tilt, at c = 1 a raw
  /// accelerometer, which on a quadrotor (thrust along its body axis) reads a level vehicle
  /// whatever its tilt, the classic acceleration-induced tilt error.
  double imu_acceleration_coupling{1.0};
  /// Gyro rates (rad/s), y2 of psi, theta, phi: small noise and bias.
  SensorSpec gyro;
  friend bool operator==(const FlightSensors&, const FlightSensors&) = default;
};

/// A closed-loop quadrotor flight.
struct QuadrotorScenario {
  std::string name;
  std::string description;
  double duration_s{120.0};          ///< (s), > 0
  double plant_step_s{1e-3};         ///< RK4 step of the plant (s), > 0
  double settle_after_s{30.0};       ///< metrics cover t >= settle_after_s (s)
  double position_tolerance_m{0.1};  ///< band of |p_hat - p| for the settling time (m)
  QuadrotorParams vehicle;           ///< Table I, drag and f_max
  TakeoffCircleParams trajectory;
  /// Delta of eq. (20), order x, y, z (N), psi, theta, phi (N m).
  std::array<SignalSpec, 6> delta;
  FlightSensors sensors;
  EstimatorStart estimator_start{EstimatorStart::kZero};
  /// The Kalman baseline per position axis, on the GPS and radar readings, when set.
  std::optional<KalmanBaselineParams> baseline;
  /// The numbers given as distributions: each flight draws them from its seed (uncertain.hpp);
  /// the fields hold their nominal values. Empty: every flight flies the values above.
  std::vector<UncertainNumber> uncertain;
  friend bool operator==(const QuadrotorScenario&, const QuadrotorScenario&) = default;
};

/// Checks that the flight can be simulated; on failure writes the reason (naming the field) to
/// *why.
bool is_valid(const QuadrotorScenario& scenario, std::string* why);

/// One row of a flight trace, at a control step (before the estimators step).
struct FlightSample {
  double t;                         ///< (s)
  QuadrotorState state;             ///< the true state
  DesiredState desired;             ///< the trajectory
  std::array<double, 6> y1;         ///< held GPS position and IMU attitude (m, rad)
  std::array<double, 6> y2;         ///< held radar velocity and gyro rate (m/s, rad/s)
  std::array<double, 6> xh1;        ///< corrector position-like estimates
  std::array<double, 6> xh2;        ///< corrector rate-like estimates
  std::array<double, 6> delta_hat;  ///< m xh4 (N) or J xh4 (N m)
  std::array<double, 6> delta;      ///< the true delta_p (N) and delta_a (N m): Delta - drag
  std::array<double, 3> baseline;   ///< Kalman position (m); NaN when the baseline is off
  RotorForces forces;               ///< commanded, after the mixer's clamp (N)
};

using FlightTraceCallback = std::function<void(const FlightSample&)>;

struct FlightOptions {
  std::uint64_t seed{1};
  std::optional<double> duration_s;  ///< overrides the scenario's duration when set
  int trace_decimation{1};           ///< pass every n-th control step to `trace` (n >= 1)
  FlightTraceCallback trace;         ///< optional; streamed, never stored
  /// Whether the scenario's Kalman baseline (if it has one) flies beside the estimators. Off,
  /// for a caller that reads only the estimators' figures, its figures stay empty (no samples,
  /// NaN) and the traced baseline is NaN; nothing else changes.
  bool baseline{true};
};

/// The figures of a flight over the control steps with t >= settle_after_s.
struct FlightMetrics {
  // Per channel (x, y, z, psi, theta, phi), in the channel's units.
  std::array<ErrorStats, 6> estimate_error;     ///< xh1 - true (m, rad)
  std::array<ErrorStats, 6> rate_error;         ///< xh2 - true rate (m/s, rad/s)
  std::array<ErrorStats, 6> measurement_error;  ///< y1 - true (m, rad)
  std::array<ErrorStats, 6> uncertainty_error;  ///< delta_hat - delta (N, N m)
  std::array<ErrorStats, 3> baseline_error;     ///< Kalman position - true (m), if it runs
  // Norms over the three position axes.
  ErrorStats position_error;           ///< |p_hat - p| (m)
  ErrorStats baseline_position_error;  ///< |p_kalman - p| (m), if it runs
  ErrorStats gps_error;                ///< |y1 - p| (m)
  ErrorStats tracking_error;           ///< |p - p_d| (m)
  ErrorStats uncertainty_norm_error;   ///< |delta_hat_p - delta_p| (N)
  ErrorStats torque;                   ///< |u_a|, the attitude law's torques (N m): control effort
  std::int64_t saturated_steps{0};     ///< of those control steps, the ones the mixer clamped
  std::optional<double> position_settling_time_s;  ///< |p_hat - p| within the band to the end
};

struct FlightResult {
  SimulationStatus status{SimulationStatus::kCompleted};
  std::string message;
  /// Set when status is kDiverged: the control step, its time, the vehicle's position and
  /// attitude ("x" .. "phi") and every channel's estimates after the step ("x.xh1" .. "phi.xh4").
  std::optional<Divergence> divergence;
  double end_time_s{0.0};
  std::int64_t control_steps{0};
  FlightMetrics metrics;
};

/// Flies the scenario with `estimators` (every channel's, discretised as the set says, at its
/// sample period, which is also the control period) and the control gains.
/// Throws std::invalid_argument when the scenario or the parameters cannot be simulated; the
/// message names the field.
FlightResult simulate_flight(const QuadrotorScenario& scenario, const EstimatorSet& estimators,
                             const ControlGains& gains, const FlightOptions& options = {});

/// Plant steps plus sensor samples and control steps a flight of `duration_s` takes.
double flight_events(const QuadrotorScenario& scenario, double sample_period_s, double duration_s);

}  // namespace decotune
