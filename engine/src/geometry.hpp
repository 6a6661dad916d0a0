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

/// The sines and cosines of an attitude, for the plant, whose four RK4 stages need them at
/// angles a small step apart.
struct AttitudeTrig {
  double c_psi, s_psi, c_theta, s_theta, c_phi, s_phi;
};

inline AttitudeTrig attitude_trig(double psi, double theta, double phi) noexcept {
  return {std::cos(psi),   std::sin(psi), std::cos(theta),
          std::sin(theta), std::cos(phi), std::sin(phi)};
}

/// thrust_vector() from the sines and cosines: the same expression, so the same number.
inline std::array<double, 3> thrust_vector(double thrust, const AttitudeTrig& r) noexcept {
  return {(r.c_psi * r.s_theta * r.c_phi + r.s_psi * r.s_phi) * thrust,
          (r.s_psi * r.s_theta * r.c_phi - r.c_psi * r.s_phi) * thrust,
          r.c_theta * r.c_phi * thrust};
}

/// Steps up to this (rad) are turned by angle_step(): 2^-7, so that the first terms its series
/// leave out, d^9 / 9! and d^8 / 8!, are below 4e-22, far under the rounding of the angles. A
/// plant step of 1 ms turns an angle by this at 7.8 rad/s.
inline constexpr double kSmallAngleStep = 1.0 / 128.0;

/// cos and sin of a + d from c = cos a and s = sin a, for |d| <= kSmallAngleStep: the angle
/// addition formulas, with sin d and cos d - 1 from their Taylor series (exact to rounding at
/// that size), arranged as c + (small) and s + (small) so that the result keeps the accuracy of
/// c and s. The three sincos calls of a plant stage cost more than the rest of it; this is a
/// dozen multiplications.
inline void angle_step(double& c, double& s, double d) noexcept {
  const double d2 = d * d;
  const double sin_d = d + d * d2 * (-1.0 / 6.0 + d2 * (1.0 / 120.0 + d2 * (-1.0 / 5040.0)));
  const double cos_d_1 = d2 * (-0.5 + d2 * (1.0 / 24.0 + d2 * (-1.0 / 720.0)));
  const double c0 = c;
  c += c0 * cos_d_1 - s * sin_d;
  s += s * cos_d_1 + c0 * sin_d;
}

/// The sines and cosines at (psi, theta, phi) from those at (psi0, theta0, phi0) = `at0`: each
/// angle turned by angle_step() from there when it moved by at most kSmallAngleStep, else
/// evaluated anew.
inline AttitudeTrig attitude_trig_near(const AttitudeTrig& at0, double psi0, double theta0,
                                       double phi0, double psi, double theta, double phi) noexcept {
  AttitudeTrig r = at0;
  const auto turn = [](double& c, double& s, double from, double to) {
    const double d = to - from;
    if (std::fabs(d) <= kSmallAngleStep) {
      angle_step(c, s, d);
    } else {
      c = std::cos(to);
      s = std::sin(to);
    }
  };
  turn(r.c_psi, r.s_psi, psi0, psi);
  turn(r.c_theta, r.s_theta, theta0, theta);
  turn(r.c_phi, r.s_phi, phi0, phi);
  return r;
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
