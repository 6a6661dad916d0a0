#include "decotune/engine/control.hpp"

#include <stdexcept>

namespace decotune {

PositionControl position_law(const QuadrotorParams& q, const ControlGains& g,
                             const std::array<ChannelFeedback, 3>& f, const DesiredState& d) {
  const double desired[3] = {d.x, d.y, d.z};
  const double desired_rate[3] = {d.vx, d.vy, d.vz};
  const double xi[3] = {-q.m * d.ax, -q.m * d.ay, -q.m * d.az - q.m * q.g};
  double u[3];
  for (int i = 0; i < 3; ++i) {
    const double e = f[static_cast<std::size_t>(i)].value - desired[i];
    const double e_rate = f[static_cast<std::size_t>(i)].rate - desired_rate[i];
    u[i] = -xi[i] - f[static_cast<std::size_t>(i)].delta_hat - q.m * (g.kp1 * e + g.kp2 * e_rate);
  }
  return {u[0], u[1], u[2]};
}

AttitudeControl attitude_law(const QuadrotorParams& q, const ControlGains& g,
                             const std::array<ChannelFeedback, 3>& f, const AttitudeReference& r) {
  const double inertia[3] = {q.j_psi, q.j_theta, q.j_phi};
  double u[3];
  for (std::size_t i = 0; i < 3; ++i) {
    const double e = f[i].value - r.angle[i];
    const double e_rate = f[i].rate - r.rate[i];
    u[i] =
        inertia[i] * r.acceleration[i] - f[i].delta_hat - inertia[i] * (g.ka1 * e + g.ka2 * e_rate);
  }
  return {u[0], u[1], u[2]};
}

FlightController::FlightController(const QuadrotorParams& q, const ControlGains& g, double ts)
    : model_(q), gains_(g), ts_(ts) {
  if (!(ts > 0.0)) throw std::invalid_argument("control period must be > 0");
}

FlightController::Output FlightController::step(const std::array<ChannelFeedback, 6>& fb,
                                                const DesiredState& desired) {
  const QuadrotorParams& q = model_.params();
  const PositionControl u_p = position_law(q, gains_, {fb[0], fb[1], fb[2]}, desired);
  const AttitudeSetpoint sp = attitude_setpoint(u_p, desired.psi);
  AttitudeReference ref;
  ref.angle = {sp.psi, sp.theta, sp.phi};
  for (std::size_t i = 0; i < 3; ++i) {
    if (steps_ >= 1) ref.rate[i] = (ref.angle[i] - previous_[i]) / ts_;
    if (steps_ >= 2) {
      ref.acceleration[i] = (ref.angle[i] - 2.0 * previous_[i] + before_previous_[i]) / (ts_ * ts_);
    }
  }
  // Yaw is commanded directly by the trajectory, with its exact derivatives.
  ref.rate[0] = desired.psi_dot;
  ref.acceleration[0] = desired.psi_ddot;
  before_previous_ = previous_;
  previous_ = ref.angle;
  ++steps_;
  const AttitudeControl u_a = attitude_law(q, gains_, {fb[3], fb[4], fb[5]}, ref);
  const MixerResult mixed = model_.mix(sp.thrust, u_a);
  return {mixed.forces, sp, mixed.saturated};
}

}  // namespace decotune
