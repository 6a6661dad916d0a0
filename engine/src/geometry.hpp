#pragma once
// Eq. (21)'s force map and its inverse for the set-points, written once for plain numbers and for
// jets (jet.hpp), so the controller differentiates exactly the functions the model evaluates.

#include <array>
#include <cmath>

#include "decotune/engine/jet.hpp"

namespace decotune::detail {

/// (u_x, u_y, u_z) of eq. (21): the inertial force of total thrust F at (psi, theta, phi).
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

/// R^T v: an inertial vector in the body frame, R = Rz(psi) Ry(theta) Rx(phi) being the rotation
/// whose third column is thrust_vector's direction.
inline std::array<double, 3> to_body(const std::array<double, 3>& v, double psi, double theta,
                                     double phi) {
  const double c_psi = std::cos(psi), s_psi = std::sin(psi);
  const double c_theta = std::cos(theta), s_theta = std::sin(theta);
  const double c_phi = std::cos(phi), s_phi = std::sin(phi);
  // Rz^T, then Ry^T, then Rx^T.
  const double wx = c_psi * v[0] + s_psi * v[1], wy = -s_psi * v[0] + c_psi * v[1], wz = v[2];
  const double ux = c_theta * wx - s_theta * wz, uz = s_theta * wx + c_theta * wz;
  return {ux, c_phi * wy + s_phi * uz, -s_phi * wy + c_phi * uz};
}

}  // namespace decotune::detail
