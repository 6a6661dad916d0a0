#pragma once
// The control laws of section 5.3: the position law (27) and the attitude law (29), on
// estimated (or true) states and estimated uncertainties, and the cascade between them.

#include <array>

#include "decotune/engine/parameters.hpp"
#include "decotune/engine/quadrotor.hpp"
#include "decotune/engine/trajectory.hpp"

namespace decotune {

/// What the laws see of a channel: its position-like and rate-like estimates (m, m/s or rad,
/// rad/s) and the estimate of its uncertainty force delta_hat (N or N m: m xh4 for positions,
/// J xh4 for angles, as section 6 gives it).
struct ChannelFeedback {
  double value{0.0};
  double rate{0.0};
  double delta_hat{0.0};
};

/// Eq. (27): u_p = -Xi_p - delta_hat_p - m (kp1 e_p + kp2 e_p'), Xi_p = -m (x_d'', y_d'', z_d'' +
/// g), for the channels x, y, z (N).
PositionControl position_law(const QuadrotorParams& q, const ControlGains& g,
                             const std::array<ChannelFeedback, 3>& xyz, const DesiredState& d);

/// The desired attitude and its first two derivatives (rad, rad/s, rad/s^2), order psi, theta, phi.
struct AttitudeReference {
  std::array<double, 3> angle{}, rate{}, acceleration{};
};

/// Eq. (29): u_a = -Xi_a - delta_hat_a - J (ka1 e_a + ka2 e_a'), Xi_a = -J (angle_d''), for
/// psi, theta, phi (N m).
AttitudeControl attitude_law(const QuadrotorParams& q, const ControlGains& g,
                             const std::array<ChannelFeedback, 3>& attitude,
                             const AttitudeReference& reference);

/// The cascade at the control period Ts: the position law gives u_p, whose direction and size
/// give the thrust and the desired roll and pitch (attitude_setpoint); the paper gives no way
/// to obtain the desired attitude's derivatives, so they are taken by finite differences of
/// the set-points over the control period (backward, first and second order), which is what a
/// flight computer can compute from what it has; the attitude law then gives the torques and
/// the mixer the rotor forces.
class FlightController {
 public:
  FlightController(const QuadrotorParams& q, const ControlGains& g, double ts);

  struct Output {
    RotorForces forces;
    AttitudeSetpoint setpoint;
    bool saturated;
  };
  /// One control step. `feedback` in channel order x, y, z, psi, theta, phi.
  Output step(const std::array<ChannelFeedback, 6>& feedback, const DesiredState& desired);

 private:
  Quadrotor model_;
  ControlGains gains_;
  double ts_;
  int steps_{0};
  std::array<double, 3> previous_{}, before_previous_{};  // earlier desired (psi, theta, phi)
};

}  // namespace decotune
