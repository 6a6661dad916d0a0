#pragma once
// Eq. (20)'s force map and its inverse for the set-points, written once for plain numbers and for
// jets (jet.hpp), so the controller differentiates exactly the functions the model evaluates.

#include <array>
#include <cmath>

#include "decotune/engine/jet.hpp"

namespace decotune::detail {

/// (u_x, u_y, u_z) of eq. (20): the inertial force of total thrust F at (psi, theta, phi).
template <class T>
std::array<T, 3> thrust_vector(const T& thrust, const T& psi, const T& theta, const T& phi) {
  using std::cos;
  using std::sin;
  const T c_psi = cos(psi), s_psi = sin(psi);
  const T c_theta = cos(theta), s_theta = sin(theta);
  const T c_phi = cos(phi), s_phi = sin(phi);
  return {(c_psi * s_theta * c_phi + s_psi * s_phi) * thrust,
          (s_psi * s_theta * c_phi - c_psi * s_phi) * thrust, c_theta * c_phi * thrust};
}

template <class T>
struct Setpoint {
  T thrust, theta, phi;
};

/// The thrust and the roll and pitch set-points that give u_p at yaw psi (see attitude_setpoint()
/// in quadrotor.hpp for the derivation and the degenerate cases). For jets the caller must keep
/// away from the degenerate cases, where the set-points are not differentiable.
template <class T>
Setpoint<T> setpoint(const T& ux, const T& uy, const T& uz, const T& psi) {
  using std::atan2;
  using std::cos;
  using std::hypot;
  using std::sin;
  const T thrust = hypot(ux, uy, uz);
  if (value_of(thrust) == 0.0) return {thrust, thrust, thrust};  // all zero
  const T c_psi = cos(psi), s_psi = sin(psi);
  const T along = c_psi * ux + s_psi * uy;   // s_theta c_phi F
  const T across = s_psi * ux - c_psi * uy;  // s_phi F
  return {thrust, atan2(along, uz), atan2(across, hypot(along, uz))};
}

}  // namespace decotune::detail
