// The control laws (27) and (29) and their cascade on the quadrotor, with true states: the
// loop the estimators will close later.
#include "decotune/engine/control.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "decotune/engine/jet.hpp"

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
  const FlightController fc(q, {});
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
// What the laws know of the uncertainty: nothing (delta_hat = 0), its value (a perfect observer
// whose derivatives are not used), or its value and first two derivatives.
enum class Knows { kNothing, kValue, kValueAndDerivatives };

// The section 6 flight with true states fed back: plant RK4 at 1 kHz, control at 100 Hz.
Tracking fly(const QuadrotorParams& q, bool with_uncertainty, Knows knows = Knows::kNothing) {
  const Quadrotor model(q);
  const TakeoffCircleTrajectory trajectory;
  const FlightController fc(q, {});
  QuadrotorState s{};
  RotorForces forces{};
  QuadrotorDelta delta{};
  Tracking r{0.0, 0.0};
  for (int k = 0; k <= 60000; ++k) {
    const double t = k * 1e-3;
    // Section 6: Delta_x = 0.3 sin t + 0.2 cos 0.5t, Delta_y = 0.2 sin 0.5t + 0.5 cos t,
    // Delta_z = 0.4 sin 0.6t + 0.2 cos t (N), with the drag of q; and their two derivatives.
    std::array<double, 3> rate{}, accel{};
    if (with_uncertainty) {
      delta = {0.3 * std::sin(t) + 0.2 * std::cos(0.5 * t),
               0.2 * std::sin(0.5 * t) + 0.5 * std::cos(t),
               0.4 * std::sin(0.6 * t) + 0.2 * std::cos(t),
               0.0,
               0.0,
               0.0};
      rate = {0.3 * std::cos(t) - 0.1 * std::sin(0.5 * t), 0.1 * std::cos(0.5 * t) - 0.5 * std::sin(t),
              0.24 * std::cos(0.6 * t) - 0.2 * std::sin(t)};
      accel = {-0.3 * std::sin(t) - 0.05 * std::cos(0.5 * t),
               -0.05 * std::sin(0.5 * t) - 0.5 * std::cos(t),
               -0.144 * std::sin(0.6 * t) - 0.2 * std::cos(t)};
    }
    if (k % 10 == 0) {
      const DesiredState d = trajectory.at(t);
      // delta_p of eq. (25): Delta - k v; a perfect observer knows it and its derivatives (the
      // drag's derivative -k a is left out: k = 0.01 makes it a 1e-3 N/s correction).
      const bool known = knows != Knows::kNothing;
      const bool rates = knows == Knows::kValueAndDerivatives;
      const std::array<ChannelFeedback, 6> fb{
          {{s.x, s.vx, known ? delta.x - q.k_x * s.vx : 0.0, rates ? rate[0] : 0.0,
            rates ? accel[0] : 0.0},
           {s.y, s.vy, known ? delta.y - q.k_y * s.vy : 0.0, rates ? rate[1] : 0.0,
            rates ? accel[1] : 0.0},
           {s.z, s.vz, known ? delta.z - q.k_z * s.vz : 0.0, rates ? rate[2] : 0.0,
            rates ? accel[2] : 0.0},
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
// 100 Hz zero-order hold of the rotor forces (measured 5.1e-6 m after 25 s, 5.4e-4 m during the
// climb, where the snap jumps); the bounds are 1e-4 and 5e-3 m. (Finite differences of the
// set-points instead of the model-based derivatives gave 3.0e-5 m.)
TEST(FlightController, TracksTheSection6CircleWithTrueStates) {
  const Tracking r = fly(QuadrotorParams{}, false);
  EXPECT_LT(r.max_error_after_25s, 1e-4);
  EXPECT_LT(r.max_error, 5e-3);
}

// With the section 6 drag and Delta, the uncertainty term of the laws is what keeps the
// tracking. Fed the true delta_p and its first two derivatives, the largest error after 25 s is
// 1.5e-3 m (measured: what is left is the third derivative of Delta, missing from the
// feed-forward, and the hold); fed delta_p alone, 0.151 m (the paper's slow attitude loop,
// poles at -0.78 and -3.2 rad/s, hardly realises the tilt that compensates a Delta varying at
// 1 rad/s unless its derivatives are fed forward); without delta_p, 0.53 m.
TEST(FlightController, TheUncertaintyEstimateIsWhatRejectsDelta) {
  QuadrotorParams q;
  q.k_x = q.k_y = q.k_z = 0.01;
  q.k_psi = q.k_theta = q.k_phi = 0.012;
  const Tracking with = fly(q, true, Knows::kValueAndDerivatives);
  const Tracking value_only = fly(q, true, Knows::kValue);
  const Tracking without = fly(q, true, Knows::kNothing);
  EXPECT_LT(with.max_error_after_25s, 5e-3);
  EXPECT_GT(value_only.max_error_after_25s, 0.1);
  EXPECT_LT(value_only.max_error_after_25s, 0.2);
  EXPECT_GT(without.max_error_after_25s, 3.0 * value_only.max_error_after_25s);
}

}  // namespace
}  // namespace decotune

namespace decotune {
namespace {

// Jets against closed forms: f(t) with f(0), f'(0), f''(0) known.
TEST(Jet2, ArithmeticAndFunctionsGiveExactDerivatives) {
  const Jet2 t{0.7, 1.0, 0.0};  // the time itself at t = 0.7
  const double x = 0.7;
  auto expect = [](const Jet2& j, double v, double d1, double d2) {
    EXPECT_NEAR(j.v, v, 1e-14 * (1 + std::fabs(v)));
    EXPECT_NEAR(j.d1, d1, 1e-13 * (1 + std::fabs(d1)));
    EXPECT_NEAR(j.d2, d2, 1e-13 * (1 + std::fabs(d2)));
  };
  expect(t * t * t, x * x * x, 3 * x * x, 6 * x);
  expect(Jet2::constant(1.0) / t, 1 / x, -1 / (x * x), 2 / (x * x * x));
  expect(sqrt(t), std::sqrt(x), 0.5 / std::sqrt(x), -0.25 / (x * std::sqrt(x)));
  expect(sin(3.0 * t), std::sin(3 * x), 3 * std::cos(3 * x), -9 * std::sin(3 * x));
  expect(cos(t * t), std::cos(x * x), -2 * x * std::sin(x * x),
         -2 * std::sin(x * x) - 4 * x * x * std::cos(x * x));
  // atan2(sin t, cos t) = t and hypot(3t, 4t) = 5t.
  expect(atan2(sin(t), cos(t)), x, 1.0, 0.0);
  expect(hypot(3.0 * t, 4.0 * t), 5 * x, 5.0, 0.0);
  expect(hypot(t, 2.0 * t, 2.0 * t), 3 * x, 3.0, 0.0);
  expect(-t + t * 2.0 - t, 0.0, 0.0, 0.0);
  // A zero component does not spoil the three-argument form (a level hover's u_p = (0, 0, F)):
  // |(0.1 t, 0, 2)| at t = 0 has derivative 0 and second derivative 0.01 / 2.
  const Jet2 zero_at_0{0.0, 0.1, 0.0};
  expect(hypot(zero_at_0, Jet2::constant(0.0), Jet2::constant(2.0)), 2.0, 0.0, 0.005);
}

// The controller's model-based derivatives of the set-points are their time derivatives along
// the flight: with true states, no uncertainty and control at the plant rate (1 kHz, so the
// hold between steps is short), the central differences of theta_d and phi_d recorded over the
// flight match the reported rates and accelerations. A central difference is accurate to
// h^2/6 sup|f'''|, about 1e-8 here (set-point rates up to 0.01 rad/s, accelerations 0.006
// rad/s^2, third derivatives below 0.05), away from the phase boundaries where the snap jumps;
// measured mismatch 1.1e-9 rad/s and 2.2e-9 rad/s^2, bound 1e-7.
TEST(FlightController, SetpointDerivativesAreTheirTimeDerivativesAlongTheFlight) {
  const QuadrotorParams q;
  const Quadrotor model(q);
  const TakeoffCircleTrajectory trajectory;
  const FlightController fc(q, {});
  const double h = 1e-3;
  QuadrotorState s{};
  std::vector<FlightController::Output> out;
  for (int k = 0; k <= 40000; ++k) {
    const DesiredState d = trajectory.at(k * h);
    const std::array<ChannelFeedback, 6> fb{{{s.x, s.vx, 0.0},
                                             {s.y, s.vy, 0.0},
                                             {s.z, s.vz, 0.0},
                                             {s.psi, s.psi_dot, 0.0},
                                             {s.theta, s.theta_dot, 0.0},
                                             {s.phi, s.phi_dot, 0.0}}};
    out.push_back(fc.step(fb, d));
    model.step(s, out.back().forces, {}, h);
  }
  double worst_rate = 0.0, worst_accel = 0.0, largest_rate = 0.0, largest_accel = 0.0;
  for (std::size_t k = 1; k + 1 < out.size(); ++k) {
    const double t = static_cast<double>(k) * h;
    if (std::fabs(t - std::round(t)) < 0.05) continue;  // phase boundaries are whole seconds
    for (std::size_t i = 1; i < 3; ++i) {
      const double rate = (out[k + 1].reference.angle[i] - out[k - 1].reference.angle[i]) / (2 * h);
      const double accel =
          (out[k + 1].reference.rate[i] - out[k - 1].reference.rate[i]) / (2 * h);
      worst_rate = std::max(worst_rate, std::fabs(rate - out[k].reference.rate[i]));
      worst_accel = std::max(worst_accel, std::fabs(accel - out[k].reference.acceleration[i]));
      largest_rate = std::max(largest_rate, std::fabs(out[k].reference.rate[i]));
      largest_accel = std::max(largest_accel, std::fabs(out[k].reference.acceleration[i]));
    }
  }
  EXPECT_GT(largest_rate, 5e-3);  // the check has something to check
  EXPECT_GT(largest_accel, 2e-3);
  EXPECT_LT(worst_rate, 1e-7);
  EXPECT_LT(worst_accel, 1e-7);
}

}  // namespace
}  // namespace decotune
