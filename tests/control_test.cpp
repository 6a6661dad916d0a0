// The control laws (27) and (29) and their cascade on the quadrotor, with true states: the
// loop the estimators will close later.
#include "decotune/engine/control.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace decotune {
namespace {

TEST(ControlLaws, PositionLawIsEquation27) {
  const QuadrotorParams q;
  const ControlGains g;  // kp1 = 2.5, kp2 = 4
  DesiredState d;
  d.x = 1.0;
  d.vz = 0.5;
  d.ax = 0.2;
  d.az = -0.1;
  const std::array<ChannelFeedback, 3> f{{{1.5, 0.1, 0.3}, {0.0, 0.0, 0.0}, {2.0, 0.2, -0.4}}};
  const PositionControl u = position_law(q, g, f, d);
  EXPECT_NEAR(u.ux, q.m * 0.2 - 0.3 - q.m * (2.5 * 0.5 + 4 * 0.1), 1e-12);
  EXPECT_NEAR(u.uy, 0.0, 1e-12);
  EXPECT_NEAR(u.uz, q.m * (-0.1 + q.g) + 0.4 - q.m * (2.5 * 2.0 + 4 * (0.2 - 0.5)), 1e-12);
}

TEST(ControlLaws, AttitudeLawIsEquation29) {
  const QuadrotorParams q;
  const ControlGains g;  // ka1 = 2.5, ka2 = 4
  AttitudeReference r;
  r.angle = {0.1, 0.0, -0.2};
  r.rate = {0.0, 0.3, 0.0};
  r.acceleration = {0.5, 0.0, 0.0};
  const std::array<ChannelFeedback, 3> f{{{0.0, 0.0, 0.1}, {0.05, 0.2, 0.0}, {-0.1, 0.0, 0.0}}};
  const AttitudeControl u = attitude_law(q, g, f, r);
  EXPECT_NEAR(u.u_psi, q.j_psi * 0.5 - 0.1 - q.j_psi * (2.5 * -0.1), 1e-12);
  EXPECT_NEAR(u.u_theta, -q.j_theta * (2.5 * 0.05 + 4 * (0.2 - 0.3)), 1e-12);
  EXPECT_NEAR(u.u_phi, -q.j_phi * (2.5 * 0.1), 1e-12);
}

TEST(FlightController, HoversOnMgOverFour) {
  const QuadrotorParams q;
  FlightController fc(q, {}, 0.01);
  DesiredState d;
  d.z = 3.0;
  const std::array<ChannelFeedback, 6> at_rest{{{0, 0, 0}, {0, 0, 0}, {3.0, 0, 0}, {}, {}, {}}};
  for (int k = 0; k < 3; ++k) {
    const auto out = fc.step(at_rest, d);
    for (double f : {out.forces.f1, out.forces.f2, out.forces.f3, out.forces.f4}) {
      EXPECT_NEAR(f, q.m * q.g / 4, 1e-12);
    }
    EXPECT_FALSE(out.saturated);
  }
}

struct Tracking {
  double max_error_after_25s;
  double max_error;
};

// The section 6 flight with true states fed back: plant RK4 at 1 kHz, control at 100 Hz.
// `delta_hat_is_true`: the laws get the true uncertainty forces (a perfect observer) or zero.
Tracking fly(const QuadrotorParams& q, bool with_uncertainty, bool delta_hat_is_true) {
  const Quadrotor model(q);
  const TakeoffCircleTrajectory trajectory;
  FlightController fc(q, {}, 0.01);
  QuadrotorState s{};
  RotorForces forces{};
  QuadrotorDelta delta{};
  Tracking r{0.0, 0.0};
  for (int k = 0; k <= 60000; ++k) {
    const double t = k * 1e-3;
    if (with_uncertainty) {
      // Section 6: Delta_x = 0.3 sin t + 0.2 cos 0.5t, Delta_y = 0.2 sin 0.5t + 0.5 cos t,
      // Delta_z = 0.4 sin 0.6t + 0.2 cos t (N), with the drag of q.
      delta = {0.3 * std::sin(t) + 0.2 * std::cos(0.5 * t),
               0.2 * std::sin(0.5 * t) + 0.5 * std::cos(t),
               0.4 * std::sin(0.6 * t) + 0.2 * std::cos(t),
               0.0,
               0.0,
               0.0};
    }
    if (k % 10 == 0) {
      const DesiredState d = trajectory.at(t);
      // delta_p of eq. (25): Delta - k v (and for the angles Delta - k rate, with l for theta,
      // phi).
      const double dx = delta_hat_is_true ? delta.x - q.k_x * s.vx : 0.0;
      const double dy = delta_hat_is_true ? delta.y - q.k_y * s.vy : 0.0;
      const double dz = delta_hat_is_true ? delta.z - q.k_z * s.vz : 0.0;
      const std::array<ChannelFeedback, 6> fb{{{s.x, s.vx, dx},
                                               {s.y, s.vy, dy},
                                               {s.z, s.vz, dz},
                                               {s.psi, s.psi_dot, 0.0},
                                               {s.theta, s.theta_dot, 0.0},
                                               {s.phi, s.phi_dot, 0.0}}};
      forces = fc.step(fb, d).forces;
      const double e = std::hypot(s.x - d.x, s.y - d.y, s.z - d.z);
      r.max_error = std::max(r.max_error, e);
      if (t > 25.0) r.max_error_after_25s = std::max(r.max_error_after_25s, e);
    }
    model.step(s, forces, delta, 1e-3);
  }
  return r;
}

// With true states and no uncertainty the cascade tracks the circle to the residual of the
// finite-difference attitude derivatives and the 100 Hz hold (measured 3.0e-5 m after 25 s,
// 5.4e-4 m during the transitions); the bounds are 1e-3 and 5e-3 m.
TEST(FlightController, TracksTheSection6CircleWithTrueStates) {
  const Tracking r = fly(QuadrotorParams{}, false, false);
  EXPECT_LT(r.max_error_after_25s, 1e-3);
  EXPECT_LT(r.max_error, 5e-3);
}

// With the section 6 drag and Delta, the uncertainty term of the laws is what keeps the
// tracking: fed the true delta_p the error after 25 s is 4.2e-4 m (measured), without it
// 0.108 m.
TEST(FlightController, TheUncertaintyEstimateIsWhatRejectsDelta) {
  QuadrotorParams q;
  q.k_x = q.k_y = q.k_z = 0.01;
  q.k_psi = q.k_theta = q.k_phi = 0.012;
  const Tracking with = fly(q, true, true);
  const Tracking without = fly(q, true, false);
  EXPECT_LT(with.max_error_after_25s, 2e-3);
  EXPECT_GT(without.max_error_after_25s, 10.0 * with.max_error_after_25s);
}

}  // namespace
}  // namespace decotune
