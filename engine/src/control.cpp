#include "decotune/engine/control.hpp"

#include <cmath>

#include "decotune/engine/jet.hpp"
#include "geometry.hpp"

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

FlightController::FlightController(const QuadrotorParams& q, const ControlGains& g)
    : model_(q), gains_(g) {}

FlightController::Output FlightController::step(const std::array<ChannelFeedback, 6>& fb,
                                                const DesiredState& d) const {
  const QuadrotorParams& q = model_.params();
  const ControlGains& g = gains_;
  const PositionControl u_p = position_law(q, g, {fb[0], fb[1], fb[2]}, d);
  const std::array<double, 3> u0{u_p.ux, u_p.uy, u_p.uz};
  const double thrust = std::hypot(u_p.ux, u_p.uy, u_p.uz);

  // The closed loop's derivatives of u_p, from the model (see the class comment).
  const std::array<double, 3> v_d{d.vx, d.vy, d.vz}, a_d{d.ax, d.ay, d.az};
  const std::array<double, 3> j_d{d.jx, d.jy, d.jz}, s_d{d.sx, d.sy, d.sz};
  const Jet2 psi{fb[3].value, fb[3].rate, 0.0}, theta{fb[4].value, fb[4].rate, 0.0},
      phi{fb[5].value, fb[5].rate, 0.0};
  std::array<double, 3> u1{}, e2{};
  const auto force = detail::thrust_vector(thrust, psi.v, theta.v, phi.v);
  for (std::size_t i = 0; i < 3; ++i) {
    const double gravity = i == 2 ? q.g : 0.0;
    const double e1 = fb[i].rate - v_d[i];
    e2[i] = force[i] / q.m - gravity + fb[i].delta_hat / q.m - a_d[i];
    u1[i] = q.m * j_d[i] - fb[i].delta_rate - q.m * (g.kp1 * e1 + g.kp2 * e2[i]);
  }
  const double thrust_rate =
      thrust > 0.0 ? (u0[0] * u1[0] + u0[1] * u1[1] + u0[2] * u1[2]) / thrust : 0.0;
  // d/dt (F R(eta) e_3) with F' from u_p' and the estimated angular rates.
  const auto force_rate = detail::thrust_vector(Jet2{thrust, thrust_rate, 0.0}, psi, theta, phi);
  std::array<Jet2, 3> u{};
  for (std::size_t i = 0; i < 3; ++i) {
    const double e3 = (force_rate[i].d1 + fb[i].delta_rate) / q.m - j_d[i];
    u[i] = {u0[i], u1[i],
            q.m * s_d[i] - fb[i].delta_acceleration - q.m * (g.kp1 * e2[i] + g.kp2 * e3)};
  }
  const auto sp = detail::setpoint(u[0], u[1], u[2], Jet2{d.psi, d.psi_dot, d.psi_ddot});

  AttitudeReference ref;
  ref.angle = {d.psi, sp.theta.v, sp.phi.v};
  ref.rate[0] = d.psi_dot;
  ref.acceleration[0] = d.psi_ddot;
  // The set-points are differentiable where F > 0 and cos(phi_d) > 0; within a small margin of
  // either the derivatives stay 0.
  constexpr double kMargin = 1e-6;
  if (thrust > kMargin * q.m * q.g && std::cos(sp.phi.v) > kMargin) {
    ref.rate[1] = sp.theta.d1;
    ref.rate[2] = sp.phi.d1;
    ref.acceleration[1] = sp.theta.d2;
    ref.acceleration[2] = sp.phi.d2;
  }
  const AttitudeControl u_a = attitude_law(q, g, {fb[3], fb[4], fb[5]}, ref);
  const MixerResult mixed = model_.mix(thrust, u_a);
  return {mixed.forces, {thrust, d.psi, sp.theta.v, sp.phi.v}, ref, u_p, u_a, mixed.saturated};
}

}  // namespace decotune
