#include "decotune/engine/quadrotor.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <utility>

#include "geometry.hpp"
#include "validation.hpp"

namespace decotune {

namespace {

using detail::fail;

}  // namespace

bool QuadrotorParams::is_valid(std::string* why) const {
  const std::pair<const char*, double> all[] = {
      {"m", m},         {"g", g},     {"l", l},         {"j_psi", j_psi},     {"j_theta", j_theta},
      {"j_phi", j_phi}, {"b", b},     {"k", k},         {"f_max", f_max},     {"k_x", k_x},
      {"k_y", k_y},     {"k_z", k_z}, {"k_psi", k_psi}, {"k_theta", k_theta}, {"k_phi", k_phi}};
  for (const auto& [name, value] : all) {
    if (!std::isfinite(value)) return fail(why, std::string(name) + " must be a finite number");
  }
  const std::pair<const char*, double> positive[] = {
      {"m", m},         {"g", g},         {"l", l}, {"j_psi", j_psi},
      {"j_theta", j_theta}, {"j_phi", j_phi}, {"b", b}, {"f_max", f_max}};
  for (const auto& [name, value] : positive) {
    if (!(value > 0.0)) return fail(why, std::string(name) + " must be > 0");
  }
  const std::pair<const char*, double> non_negative[] = {
      {"k", k},         {"k_x", k_x},         {"k_y", k_y},
      {"k_z", k_z}, {"k_psi", k_psi}, {"k_theta", k_theta}, {"k_phi", k_phi}};
  for (const auto& [name, value] : non_negative) {
    if (value < 0.0) return fail(why, std::string(name) + " must be >= 0");
  }
  return true;
}

PositionControl position_control(double thrust, double psi, double theta, double phi) noexcept {
  const auto u = detail::thrust_vector(thrust, psi, theta, phi);
  return {u[0], u[1], u[2]};
}

AttitudeSetpoint attitude_setpoint(const PositionControl& u_p, double psi) noexcept {
  const auto sp = detail::setpoint(u_p.ux, u_p.uy, u_p.uz, psi);
  return {sp.thrust, psi, sp.theta, sp.phi};
}

Quadrotor::Quadrotor(const QuadrotorParams& params) : params_(params), k_over_b_(0.0) {
  std::string why;
  if (!params_.is_valid(&why)) throw std::invalid_argument("quadrotor parameters: " + why);
  k_over_b_ = params_.k / params_.b;
  inv_m_ = 1.0 / params_.m;
  inv_j_ = {1.0 / params_.j_psi, 1.0 / params_.j_theta, 1.0 / params_.j_phi};
}

RotorForces Quadrotor::clamp(const RotorForces& forces) const noexcept {
  const double hi = params_.f_max;
  return {std::clamp(forces.f1, 0.0, hi), std::clamp(forces.f2, 0.0, hi),
          std::clamp(forces.f3, 0.0, hi), std::clamp(forces.f4, 0.0, hi)};
}

AttitudeControl Quadrotor::attitude_control(const RotorForces& forces) const noexcept {
  return {k_over_b_ * (forces.f1 - forces.f2 + forces.f3 - forces.f4),
          (forces.f3 - forces.f1) * params_.l, (forces.f2 - forces.f4) * params_.l};
}

MixerResult Quadrotor::mix(double thrust, const AttitudeControl& u_a) const noexcept {
  // F_1 + F_3 and F_2 + F_4 from the thrust and the yaw torque, then each pair split by its
  // torque: F_3 - F_1 = u_theta / l, F_2 - F_4 = u_phi / l.
  const double alternating = u_a.u_psi / k_over_b_;  // F_1 - F_2 + F_3 - F_4 (N)
  const double pair13 = 0.5 * (thrust + alternating);
  const double pair24 = 0.5 * (thrust - alternating);
  const double diff31 = u_a.u_theta / params_.l;
  const double diff24 = u_a.u_phi / params_.l;
  MixerResult r;
  r.unclamped = {0.5 * (pair13 - diff31), 0.5 * (pair24 + diff24), 0.5 * (pair13 + diff31),
                 0.5 * (pair24 - diff24)};
  r.forces = clamp(r.unclamped);
  r.saturated = !(r.forces == r.unclamped);
  return r;
}

Quadrotor::Inputs Quadrotor::inputs(const RotorForces& forces) const noexcept {
  const RotorForces f = clamp(forces);
  return {f.f1 + f.f2 + f.f3 + f.f4, attitude_control(f)};
}

QuadrotorDelta Quadrotor::uncertainty(const QuadrotorState& s,
                                      const QuadrotorDelta& delta) const noexcept {
  const QuadrotorParams& p = params_;
  return {delta.x - p.k_x * s.vx,
          delta.y - p.k_y * s.vy,
          delta.z - p.k_z * s.vz,
          delta.psi - p.k_psi * s.psi_dot,
          delta.theta - p.l * p.k_theta * s.theta_dot,
          delta.phi - p.l * p.k_phi * s.phi_dot};
}

std::array<double, 6> Quadrotor::known(const Inputs& in,
                                       const detail::AttitudeTrig& r) const noexcept {
  const QuadrotorParams& p = params_;
  const std::array<double, 3> u_p = detail::thrust_vector(in.thrust, r);
  return {u_p[0] / p.m,
          u_p[1] / p.m,
          u_p[2] / p.m - p.g,
          in.torques.u_psi / p.j_psi,
          in.torques.u_theta / p.j_theta,
          in.torques.u_phi / p.j_phi};
}

std::array<double, 6> Quadrotor::known_acceleration(const RotorForces& forces, double psi,
                                                    double theta, double phi) const noexcept {
  return known(inputs(forces), detail::attitude_trig(psi, theta, phi));
}

inline QuadrotorState Quadrotor::rates(const QuadrotorState& s, const detail::AttitudeTrig& r,
                                       const Inputs& in,
                                       const QuadrotorDelta& delta) const noexcept {
  // Each acceleration as (known force + delta) times 1/m or 1/J: the plant takes four of these
  // a step, and their nine divisions cost more than the rest of the right-hand side.
  const std::array<double, 3> u_p = detail::thrust_vector(in.thrust, r);
  const QuadrotorDelta u = uncertainty(s, delta);
  QuadrotorState d;
  d.x = s.vx;
  d.y = s.vy;
  d.z = s.vz;
  d.vx = (u_p[0] + u.x) * inv_m_;
  d.vy = (u_p[1] + u.y) * inv_m_;
  d.vz = (u_p[2] + u.z) * inv_m_ - params_.g;
  d.psi = s.psi_dot;
  d.theta = s.theta_dot;
  d.phi = s.phi_dot;
  d.psi_dot = (in.torques.u_psi + u.psi) * inv_j_[0];
  d.theta_dot = (in.torques.u_theta + u.theta) * inv_j_[1];
  d.phi_dot = (in.torques.u_phi + u.phi) * inv_j_[2];
  return d;
}

QuadrotorState Quadrotor::derivative(const QuadrotorState& s, const RotorForces& forces,
                                     const QuadrotorDelta& delta) const noexcept {
  return rates(s, detail::attitude_trig(s.psi, s.theta, s.phi), inputs(forces), delta);
}

namespace {

// s + h d, field by field.
inline QuadrotorState add_scaled(const QuadrotorState& s, double h,
                                 const QuadrotorState& d) noexcept {
  return {s.x + h * d.x,
          s.y + h * d.y,
          s.z + h * d.z,
          s.vx + h * d.vx,
          s.vy + h * d.vy,
          s.vz + h * d.vz,
          s.psi + h * d.psi,
          s.theta + h * d.theta,
          s.phi + h * d.phi,
          s.psi_dot + h * d.psi_dot,
          s.theta_dot + h * d.theta_dot,
          s.phi_dot + h * d.phi_dot};
}

// s + h (k1 + 2 k2 + 2 k3 + k4), field by field.
inline QuadrotorState add_rk4(const QuadrotorState& s, double h, const QuadrotorState& k1,
                              const QuadrotorState& k2, const QuadrotorState& k3,
                              const QuadrotorState& k4) noexcept {
  const auto m = [h](double v, double a, double b, double c, double d) {
    return v + h * (a + 2.0 * b + 2.0 * c + d);
  };
  return {m(s.x, k1.x, k2.x, k3.x, k4.x),
          m(s.y, k1.y, k2.y, k3.y, k4.y),
          m(s.z, k1.z, k2.z, k3.z, k4.z),
          m(s.vx, k1.vx, k2.vx, k3.vx, k4.vx),
          m(s.vy, k1.vy, k2.vy, k3.vy, k4.vy),
          m(s.vz, k1.vz, k2.vz, k3.vz, k4.vz),
          m(s.psi, k1.psi, k2.psi, k3.psi, k4.psi),
          m(s.theta, k1.theta, k2.theta, k3.theta, k4.theta),
          m(s.phi, k1.phi, k2.phi, k3.phi, k4.phi),
          m(s.psi_dot, k1.psi_dot, k2.psi_dot, k3.psi_dot, k4.psi_dot),
          m(s.theta_dot, k1.theta_dot, k2.theta_dot, k3.theta_dot, k4.theta_dot),
          m(s.phi_dot, k1.phi_dot, k2.phi_dot, k3.phi_dot, k4.phi_dot)};
}

}  // namespace

inline void Quadrotor::rk4(QuadrotorState& s, const detail::AttitudeTrig& r, const Inputs& in,
                           const QuadrotorDelta& delta, double dt) const noexcept {
  // The stages' attitudes are within dt times the rates of the step's start, so their sines and
  // cosines are turned from the start's (detail::attitude_trig_near) rather than evaluated: the
  // twelve sincos calls a step were most of its time.
  const auto trig_at = [&](const QuadrotorState& stage) {
    return detail::attitude_trig_near(r, s.psi, s.theta, s.phi, stage.psi, stage.theta, stage.phi);
  };
  const QuadrotorState k1 = rates(s, r, in, delta);
  const QuadrotorState s2 = add_scaled(s, 0.5 * dt, k1);
  const QuadrotorState k2 = rates(s2, trig_at(s2), in, delta);
  const QuadrotorState s3 = add_scaled(s, 0.5 * dt, k2);
  const QuadrotorState k3 = rates(s3, trig_at(s3), in, delta);
  const QuadrotorState s4 = add_scaled(s, dt, k3);
  const QuadrotorState k4 = rates(s4, trig_at(s4), in, delta);
  // dt/6 (k1 + 2 k2 + 2 k3 + k4) with one multiplication a field, no division.
  s = add_rk4(s, dt / 6.0, k1, k2, k3, k4);
}

void Quadrotor::step(QuadrotorState& s, const RotorForces& forces, const QuadrotorDelta& delta,
                     double dt) const noexcept {
  rk4(s, detail::attitude_trig(s.psi, s.theta, s.phi), inputs(forces), delta, dt);
}

void Quadrotor::integrate(QuadrotorState& s, const RotorForces& forces,
                          std::span<const QuadrotorDelta> deltas, double dt) const noexcept {
  const Inputs in = inputs(forces);
  detail::AttitudeTrig r{};
  QuadrotorState from;  // the state whose angles r was for
  for (std::size_t i = 0; i < deltas.size(); ++i) {
    if (i % kFreshTrigSteps == 0) {
      r = detail::attitude_trig(s.psi, s.theta, s.phi);
    } else {
      r = detail::attitude_trig_near(r, from.psi, from.theta, from.phi, s.psi, s.theta, s.phi);
    }
    from = s;
    rk4(s, r, in, deltas[i], dt);
  }
}

}  // namespace decotune
