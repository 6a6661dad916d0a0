#include "decotune/engine/flight.hpp"

#include <algorithm>
#include <cmath>
#include <span>
#include <sstream>
#include <stdexcept>
#include <string>
#include <utility>

#include "geometry.hpp"
#include "substeps.hpp"
#include "validation.hpp"

namespace decotune {

namespace {

using detail::fail;
using detail::positive_finite;

constexpr std::size_t kAxes = 3;
constexpr double kTumbled = 0.5 * 3.14159265358979323846;  // rad
// Plant steps handed to Quadrotor::integrate() at once (the control period's ten at 100 Hz).
constexpr std::int64_t kPlantBatch = 32;

// The channel-indexed views of a state: position-like, rate-like.
std::array<double, 6> positions(const QuadrotorState& s) {
  return {s.x, s.y, s.z, s.psi, s.theta, s.phi};
}
std::array<double, 6> rates(const QuadrotorState& s) {
  return {s.vx, s.vy, s.vz, s.psi_dot, s.theta_dot, s.phi_dot};
}

// Roll and pitch as an accelerometer reads them: from the specific force f = R^T (c a + g e_3)
// in the body frame. A level reading at rest, f = g R^T e_3 = g (-s_theta, c_theta s_phi,
// c_theta c_phi), gives back theta and phi exactly.
std::array<double, 2> accelerometer_tilt(const QuadrotorState& s, double ax, double ay, double az,
                                         double coupling, double g) {
  const auto f =
      detail::to_body({coupling * ax, coupling * ay, coupling * az + g}, s.psi, s.theta, s.phi);
  return {std::atan2(-f[0], std::hypot(f[1], f[2])), std::atan2(f[1], f[2])};
}

}  // namespace

bool is_valid(const QuadrotorScenario& s, std::string* why) {
  if (!positive_finite(s.duration_s)) return fail(why, "duration_s must be a finite number > 0");
  if (!positive_finite(s.plant_step_s)) {
    return fail(why, "plant_step_s must be a finite number > 0");
  }
  if (!std::isfinite(s.settle_after_s) || s.settle_after_s < 0.0) {
    return fail(why, "settle_after_s must be a finite number >= 0");
  }
  if (!std::isfinite(s.position_tolerance_m) || s.position_tolerance_m < 0.0) {
    return fail(why, "position_tolerance_m must be a finite number >= 0");
  }
  std::string reason;
  if (!s.vehicle.is_valid(&reason)) return fail(why, "vehicle." + reason);
  if (!s.trajectory.is_valid(&reason)) return fail(why, "trajectory." + reason);
  const FlightSensors& n = s.sensors;
  if (!detail::valid_signals(
          {&s.delta[0], &s.delta[1], &s.delta[2], &s.delta[3], &s.delta[4], &s.delta[5]},
          "delta (the six signals together)", why)) {
    return false;
  }
  if (!detail::valid_sensor(n.gps, "sensors.gps", why) ||
      !detail::valid_measurement_error(n.gps_error, "sensors.gps_error", why) ||
      !detail::valid_sensor(n.radar, "sensors.radar", why) ||
      !detail::valid_sensor(n.imu, "sensors.imu", why) ||
      !detail::valid_measurement_error(n.imu_error, "sensors.imu_error", why) ||
      !detail::valid_sensor(n.gyro, "sensors.gyro", why)) {
    return false;
  }
  if (!(n.imu_acceleration_coupling >= 0.0 && n.imu_acceleration_coupling <= 1.0)) {
    return fail(why, "sensors.imu_acceleration_coupling must lie in [0, 1]");
  }
  if (s.baseline && !s.baseline->is_valid(&reason)) return fail(why, "baseline." + reason);
  return uncertain_is_valid(s, why);
}

double flight_events(const QuadrotorScenario& s, double sample_period_s, double duration_s) {
  const FlightSensors& n = s.sensors;
  return duration_s * (1.0 / s.plant_step_s + n.gps.rate_hz + n.radar.rate_hz + n.imu.rate_hz +
                       n.gyro.rate_hz + 1.0 / sample_period_s);
}

FlightResult simulate_flight(const QuadrotorScenario& scenario, const EstimatorSet& set,
                             const ControlGains& gains, const FlightOptions& options) {
  std::string why;
  if (!is_valid(scenario, &why)) throw std::invalid_argument("scenario: " + why);
  // A flight with uncertain numbers flies its own draw of them.
  if (!scenario.uncertain.empty()) {
    return simulate_flight(drawn(scenario, options.seed), set, gains, options);
  }
  if (!positive_finite(set.sample_period_s)) {
    throw std::invalid_argument("estimators: sample_period_s must be a finite number > 0");
  }
  for (const double k : {gains.kp1, gains.kp2, gains.ka1, gains.ka2}) {
    if (!std::isfinite(k))
      throw std::invalid_argument("control: kp1, kp2, ka1 and ka2 must be finite numbers");
  }
  const double duration = detail::checked_duration(
      options.duration_s.value_or(scenario.duration_s),
      flight_events(scenario, set.sample_period_s, 1.0), options.trace_decimation);

  const QuadrotorParams& q = scenario.vehicle;
  const Quadrotor model(q);
  const FlightController controller(q, gains);
  const TakeoffCircleTrajectory trajectory(scenario.trajectory);
  const Discretisation method = set.discretisation;
  const double ts = set.sample_period_s;
  const std::array<double, 6> inertia{q.m, q.m, q.m, q.j_psi, q.j_theta, q.j_phi};

  std::vector<SignalCorrector> correctors;
  std::vector<UncertaintyObserver> observers;
  for (const Channel c : kAllChannels) {
    correctors.emplace_back(set[c].corrector, ts);
    observers.emplace_back(set[c].observer);
  }

  // Random processes: one stream per process and channel. A sensor unit's axes share one
  // dropout stream, so they drop out together (one receiver, one radar, one IMU).
  const std::uint64_t seed = options.seed;
  const FlightSensors& spec = scenario.sensors;
  std::array<Signal, 6> delta;
  for (std::size_t i = 0; i < 6; ++i) {
    delta[i] = Signal(scenario.delta[i], Rng(seed, channel_stream(Stream::kDelta, i)));
  }
  std::vector<MeasurementError> gps_error, imu_error;
  std::vector<SampledSensor> gps, radar, imu, gyro;
  for (std::size_t i = 0; i < kAxes; ++i) {
    gps_error.emplace_back(spec.gps_error, Rng(seed, channel_stream(Stream::kGpsError, i)));
    imu_error.emplace_back(spec.imu_error, Rng(seed, channel_stream(Stream::kImuError, i)));
    gps.emplace_back(spec.gps, Rng(seed, channel_stream(Stream::kGpsNoise, i)),
                     Rng(seed, Stream::kGpsDropout));
    radar.emplace_back(spec.radar, Rng(seed, channel_stream(Stream::kRadarNoise, i)),
                       Rng(seed, Stream::kRadarDropout));
    imu.emplace_back(spec.imu, Rng(seed, channel_stream(Stream::kImuNoise, i)),
                     Rng(seed, Stream::kImuDropout));
    gyro.emplace_back(spec.gyro, Rng(seed, channel_stream(Stream::kGyroNoise, i)),
                      Rng(seed, Stream::kGyroDropout));
  }

  std::optional<KalmanBaseline> baseline;
  if (scenario.baseline && options.baseline) baseline.emplace(*scenario.baseline);
  std::array<KalmanState, kAxes> kf{};
  bool fresh_gps = false, fresh_radar = false;

  FlightResult result;
  FlightMetrics& m = result.metrics;
  SettlingTracker settling(scenario.position_tolerance_m);

  QuadrotorState x{};
  x.x = scenario.trajectory.x0;
  x.y = scenario.trajectory.y0;
  x.z = scenario.trajectory.z0;
  x.psi = scenario.trajectory.yaw;
  std::array<CorrectorState, 6> c{};
  std::array<ObserverState, 6> o{};
  std::array<double, 6> y1{}, y2{};
  // Before the first control step the vehicle rests as on the ground, its weight carried: the
  // accelerometer then reads gravity, not the free fall that zero forces would give.
  const double rest = model.hover_force();
  RotorForces forces{rest, rest, rest, rest};
  QuadrotorDelta delta_now{};
  std::array<QuadrotorDelta, kPlantBatch> deltas{};  // Delta at the plant steps of one batch

  auto delta_at = [&](double t) {
    return QuadrotorDelta{delta[0](t), delta[1](t), delta[2](t),
                          delta[3](t), delta[4](t), delta[5](t)};
  };

  // Event times are integer multiples of each period (no accumulated rounding); events closer
  // than `tol` are simultaneous.
  const double p_gps = gps[0].period_s(), p_radar = radar[0].period_s();
  const double p_imu = imu[0].period_s(), p_gyro = gyro[0].period_s();
  const double h_max = scenario.plant_step_s;
  const double tol = 1e-9 * std::min({p_gps, p_radar, p_imu, p_gyro, ts, h_max});
  std::int64_t i_gps = 0, i_radar = 0, i_imu = 0, i_gyro = 0, k = 0;
  double t_gps = 0.0, t_radar = 0.0, t_imu = 0.0, t_gyro = 0.0, t_ctl = 0.0;
  double t = 0.0;

  while (true) {
    const double t_next = std::min({t_gps, t_radar, t_imu, t_gyro, t_ctl});
    if (t_next > duration + tol) break;

    // Plant: RK4 from t to t_next in equal sub-steps no longer than the plant step, with the
    // forces held and Delta taken at each sub-step's midpoint; handed to the model a batch at a
    // time, which lets it carry the attitude's sines and cosines from step to step.
    if (t_next > t + tol) {
      const auto [n, hs] = detail::substeps(t_next - t, h_max);
      for (std::int64_t i0 = 0; i0 < n; i0 += kPlantBatch) {
        const std::int64_t count = std::min<std::int64_t>(kPlantBatch, n - i0);
        for (std::int64_t i = 0; i < count; ++i) {
          const double t0 = t + static_cast<double>(i0 + i) * hs;
          deltas[static_cast<std::size_t>(i)] = delta_at(t0 + 0.5 * hs);
        }
        model.integrate(x, forces, std::span(deltas.data(), static_cast<std::size_t>(count)), hs);
      }
      t = t_next;
      // Past a right angle of roll or pitch the rotors push the vehicle down: it has tumbled and
      // no later figure means anything.
      if (!(std::fabs(x.theta) < kTumbled && std::fabs(x.phi) < kTumbled)) {
        std::ostringstream msg;
        msg.precision(6);
        msg << "lost at t = " << t << " s: the vehicle tumbled (theta = " << x.theta
            << " rad, phi = " << x.phi << " rad)";
        result.status = SimulationStatus::kLost;
        result.message = msg.str();
        result.end_time_s = t;
        result.control_steps = k;
        return result;
      }
    }

    if (t_gps <= t + tol) {
      const std::array<double, 3> p{x.x, x.y, x.z};
      for (std::size_t i = 0; i < kAxes; ++i) y1[i] = gps[i].sample(t, p[i] + gps_error[i](t));
      fresh_gps = fresh_gps || !gps[0].in_dropout();
      t_gps = static_cast<double>(++i_gps) * p_gps;
    }
    if (t_radar <= t + tol) {
      const std::array<double, 3> v{x.vx, x.vy, x.vz};
      for (std::size_t i = 0; i < kAxes; ++i) y2[i] = radar[i].sample(t, v[i]);
      fresh_radar = fresh_radar || !radar[0].in_dropout();
      t_radar = static_cast<double>(++i_radar) * p_radar;
    }
    if (t_imu <= t + tol) {
      delta_now = delta_at(t);
      const QuadrotorState rate = model.derivative(x, forces, delta_now);
      const auto tilt =
          accelerometer_tilt(x, rate.vx, rate.vy, rate.vz, spec.imu_acceleration_coupling, q.g);
      const std::array<double, 3> angle{x.psi, tilt[0], tilt[1]};
      for (std::size_t i = 0; i < kAxes; ++i) {
        y1[3 + i] = imu[i].sample(t, angle[i] + imu_error[i](t));
      }
      t_imu = static_cast<double>(++i_imu) * p_imu;
    }
    if (t_gyro <= t + tol) {
      const std::array<double, 3> w{x.psi_dot, x.theta_dot, x.phi_dot};
      for (std::size_t i = 0; i < kAxes; ++i) y2[3 + i] = gyro[i].sample(t, w[i]);
      t_gyro = static_cast<double>(++i_gyro) * p_gyro;
    }
    if (!(t_ctl <= t + tol)) continue;

    // ---- control step ----
    if (k == 0 && scenario.estimator_start == EstimatorStart::kMeasurement) {
      for (std::size_t i = 0; i < 6; ++i) {
        c[i] = {y1[i], y2[i]};
        o[i] = {y2[i], 0.0};
      }
    }
    if (baseline) {
      for (std::size_t i = 0; i < kAxes; ++i) {
        if (k == 0) {
          kf[i] = baseline->initial(y1[i], y2[i]);
        } else {
          if (fresh_gps) baseline->update_position(kf[i], y1[i]);
          if (fresh_radar) baseline->update_velocity(kf[i], y2[i]);
        }
      }
      fresh_gps = fresh_radar = false;
    }

    std::array<ChannelFeedback, 6> feedback{};
    std::array<double, 6> delta_hat{};
    for (std::size_t i = 0; i < 6; ++i) {
      delta_hat[i] = inertia[i] * o[i].x4;
      feedback[i] = {c[i].x1, c[i].x2, delta_hat[i]};
    }
    const DesiredState desired = trajectory.at(t);
    const FlightController::Output command = controller.step(feedback, desired);
    forces = command.forces;

    // The known inputs h of eq. (14): what the commanded (clamped) forces give at the estimated
    // attitude, per unit of mass or inertia.
    const std::array<double, 6> h = model.known_acceleration(forces, c[3].x1, c[4].x1, c[5].x1);

    // The true delta of eq. (20) at t: Delta minus the drag, in force (N) and torque (N m).
    delta_now = delta_at(t);
    const QuadrotorDelta u = model.uncertainty(x, delta_now);
    const std::array<double, 6> delta_true{u.x, u.y, u.z, u.psi, u.theta, u.phi};
    const auto truth = positions(x), truth_rate = rates(x);
    const double e_pos = std::hypot(c[0].x1 - truth[0], c[1].x1 - truth[1], c[2].x1 - truth[2]);
    settling.add(t, e_pos);
    if (t >= scenario.settle_after_s - tol) {
      for (std::size_t i = 0; i < 6; ++i) {
        m.estimate_error[i].add(c[i].x1 - truth[i]);
        m.rate_error[i].add(c[i].x2 - truth_rate[i]);
        m.measurement_error[i].add(y1[i] - truth[i]);
        m.uncertainty_error[i].add(delta_hat[i] - delta_true[i]);
      }
      if (command.saturated) ++m.saturated_steps;
      m.torque.add(std::hypot(command.u_a.u_psi, command.u_a.u_theta, command.u_a.u_phi));
      m.position_error.add(e_pos);
      m.gps_error.add(std::hypot(y1[0] - truth[0], y1[1] - truth[1], y1[2] - truth[2]));
      m.tracking_error.add(std::hypot(x.x - desired.x, x.y - desired.y, x.z - desired.z));
      m.uncertainty_norm_error.add(std::hypot(delta_hat[0] - delta_true[0],
                                              delta_hat[1] - delta_true[1],
                                              delta_hat[2] - delta_true[2]));
      if (baseline) {
        for (std::size_t i = 0; i < kAxes; ++i) m.baseline_error[i].add(kf[i].x[0] - truth[i]);
        m.baseline_position_error.add(
            std::hypot(kf[0].x[0] - truth[0], kf[1].x[0] - truth[1], kf[2].x[0] - truth[2]));
      }
    }
    if (options.trace && k % options.trace_decimation == 0) {
      FlightSample sample{t, x, desired, y1, y2, {}, {}, delta_hat, delta_true, {}, forces};
      for (std::size_t i = 0; i < 6; ++i) {
        sample.xh1[i] = c[i].x1;
        sample.xh2[i] = c[i].x2;
      }
      for (std::size_t i = 0; i < kAxes; ++i) {
        sample.baseline[i] = baseline ? kf[i].x[0] : std::nan("");
      }
      options.trace(sample);
    }

    if (method == Discretisation::kSemiImplicit) {
      // The twelve scalar solves advance together, which overlaps their pow calls.
      step_semi_implicit(correctors, observers, c, o, y1, y2, h, ts);
    } else {
      for (std::size_t i = 0; i < 6; ++i) {
        correctors[i].step(c[i], y1[i], y2[i], ts, method);
        observers[i].step(o[i], y2[i], h[i], ts, method);
      }
    }
    constexpr double kLimit = 1e12;  // NaN fails every comparison
    bool finite = true;
    for (std::size_t i = 0; i < 6; ++i) {
      finite = finite && std::fabs(c[i].x1) < kLimit && std::fabs(c[i].x2) < kLimit &&
               std::fabs(o[i].x3) < kLimit && std::fabs(o[i].x4) < kLimit &&
               std::fabs(truth[i]) < kLimit && std::fabs(truth_rate[i]) < kLimit;
    }
    if (baseline) {
      for (std::size_t i = 0; i < kAxes; ++i) baseline->predict(kf[i], h[i], ts);
    }
    ++k;
    if (!finite) {
      Divergence at{k, t, {}};
      const std::array<double, 6> pose = positions(x);
      for (Channel ch : kAllChannels) {
        at.state.emplace_back(to_string(ch), pose[static_cast<std::size_t>(ch)]);
      }
      std::string first;  // the first estimate out of range, in channel order
      for (Channel ch : kAllChannels) {
        const auto i = static_cast<std::size_t>(ch);
        const std::string name(to_string(ch));
        for (const auto& [estimate, v] : {std::pair{"xh1", c[i].x1}, std::pair{"xh2", c[i].x2},
                                          std::pair{"xh3", o[i].x3}, std::pair{"xh4", o[i].x4}}) {
          at.state.emplace_back(name + "." + estimate, v);
          if (first.empty() && !(std::fabs(v) < kLimit)) {
            std::ostringstream f;
            f.precision(6);
            f << name << "." << estimate << " = " << v;
            first = f.str();
          }
        }
      }
      std::ostringstream msg;
      msg.precision(6);
      msg << "diverged at t = " << t << " s (control step " << k << "): position (" << x.x << ", "
          << x.y << ", " << x.z << ") m, attitude (" << x.psi << ", " << x.theta << ", " << x.phi
          << ") rad, estimate (" << c[0].x1 << ", " << c[1].x1 << ", " << c[2].x1 << ") m";
      if (!first.empty()) msg << "; first out of range: " << first;
      result.divergence = std::move(at);
      result.status = SimulationStatus::kDiverged;
      result.message = msg.str();
      result.end_time_s = t;
      result.control_steps = k;
      return result;
    }
    t_ctl = static_cast<double>(k) * ts;
  }
  m.position_settling_time_s = settling.settling_time();
  result.end_time_s = t;
  result.control_steps = k;
  return result;
}

}  // namespace decotune
