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
/// J xh4 for angles, as section 6 gives it). For the position channels the attitude
/// feed-forward can also use the first two time derivatives of delta_hat (N/s, N/s^2) where they
/// are known; 0 takes delta_hat as constant.
struct ChannelFeedback {
  double value{0.0};
  double rate{0.0};
  double delta_hat{0.0};
  double delta_rate{0.0};
  double delta_acceleration{0.0};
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

/// The cascade of section 5.3, one control step at a time: the position law gives u_p, whose
/// direction and size give the thrust and the desired roll and pitch (attitude_setpoint); the
/// attitude law then gives the torques and the mixer the rotor forces.
///
/// The attitude law needs the first two derivatives of the desired attitude, which the paper
/// does not say how to obtain. Differencing the set-points does not work on a real vehicle: the
/// set-points carry the velocity sensor's noise through u_p, and a second difference at the
/// control period multiplies it by 1/Ts^2 (about 200 rad/s^2 of commanded angular acceleration on
/// the section 6 sensors, a hundred times the rotors' authority). Leaving them out does not work
/// either: with the paper's gains (ka = kp) the attitude loop is no faster than the position
/// loop, and the small-angle cascade without feed-forward, s^4 + ka2 s^3 + ka1 s^2 +
/// ka1 kp2 s + ka1 kp1, fails Routh's test at the paper's values (ka2 ka1 - ka1 kp2 = 0).
///
/// So the derivatives come from the model, along the closed loop, as in differential-flatness
/// control. With e = p_hat - p_d:
///   u_p   = m (a_d + g e_3) - delta_hat - m (kp1 e + kp2 e'),      e'   = v_hat - v_d,
///   u_p'  = m j_d - delta_hat'  - m (kp1 e' + kp2 e''),            e''  = a_hat - a_d,
///   u_p'' = m s_d - delta_hat'' - m (kp1 e'' + kp2 e'''),          e''' = j_hat - j_d,
/// where a_hat = F R(eta_hat) e_3 / m - g e_3 + delta_hat / m is the acceleration the model
/// predicts with the thrust F = |u_p| at the estimated attitude eta_hat, j_hat its time
/// derivative with F' = u_p . u_p' / F, the estimated angular rates and delta_hat', j_d, s_d the
/// trajectory's jerk and snap, and delta_hat', delta_hat'' as the feedback gives them. The
/// set-points' derivatives then follow from u_p, u_p', u_p'' through
/// attitude_setpoint() by exact differentiation (jet.hpp). Only estimates the laws already use
/// enter: nothing is differenced, so sensor noise is not amplified. With exact estimates the
/// attitude error obeys eta'' + ka2 eta' + ka1 eta = 0, and once it has decayed the position
/// error obeys e'' + kp2 e' + kp1 e = 0: the cascade has the dynamics the two laws were designed
/// for. Near F = 0, or |phi_d| = pi/2, where the set-points are not differentiable, the
/// derivatives are taken as 0. Yaw follows the trajectory's psi_d with its exact derivatives.
class FlightController {
 public:
  FlightController(const QuadrotorParams& q, const ControlGains& g);

  struct Output {
    RotorForces forces;
    AttitudeSetpoint setpoint;    ///< F = |u_p| and the desired attitude
    AttitudeReference reference;  ///< the desired attitude and its derivatives (psi, theta, phi)
    PositionControl u_p;          ///< eq. (27)
    AttitudeControl u_a;          ///< eq. (29)
    bool saturated;               ///< whether the mixer clamped a rotor force
  };
  /// One control step. `feedback` in channel order x, y, z, psi, theta, phi. The controller
  /// keeps no state between steps.
  [[nodiscard]] Output step(const std::array<ChannelFeedback, 6>& feedback,
                            const DesiredState& desired) const;

  [[nodiscard]] const Quadrotor& model() const noexcept { return model_; }

 private:
  Quadrotor model_;
  ControlGains gains_;
};

}  // namespace decotune
