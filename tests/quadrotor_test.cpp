// The quadrotor of section 5 (eqs. 20-21, Table I), its set-points and mixer, and the section 6
// trajectory. Tolerances: values here are at most ~100 in magnitude (N, m, m/s^2), so the
// rounding of a handful of operations is below 1e-13; 1e-12 is "exact" for them. Finite
// difference and continuity tolerances are derived from the step and stated where used.
#include "decotune/engine/quadrotor.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <numbers>
#include <string>
#include <vector>

#include "decotune/engine/random.hpp"
#include "decotune/engine/trajectory.hpp"

namespace decotune {
namespace {

constexpr double kExact = 1e-12;
constexpr double kPi = std::numbers::pi;

double max_abs_difference(const QuadrotorState& a, const QuadrotorState& b) {
  const double d[] = {a.x - b.x,
                      a.y - b.y,
                      a.z - b.z,
                      a.vx - b.vx,
                      a.vy - b.vy,
                      a.vz - b.vz,
                      a.psi - b.psi,
                      a.theta - b.theta,
                      a.phi - b.phi,
                      a.psi_dot - b.psi_dot,
                      a.theta_dot - b.theta_dot,
                      a.phi_dot - b.phi_dot};
  double m = 0.0;
  for (double v : d) m = std::max(m, std::fabs(v));
  return m;
}

double uniform(Rng& rng, double lo, double hi) { return lo + (hi - lo) * rng.uniform(); }

// ---------------------------------------------------------------------------------------------
// Parameters

TEST(QuadrotorParams, DefaultsAreTableI) {
  const QuadrotorParams p;
  EXPECT_EQ(p.m, 2.01);
  EXPECT_EQ(p.g, 9.81);
  EXPECT_EQ(p.l, 0.2);
  EXPECT_EQ(p.j_psi, 2.5);
  EXPECT_EQ(p.j_theta, 1.25);
  EXPECT_EQ(p.j_phi, 1.25);
  EXPECT_EQ(p.b, 2.923e-3);
  EXPECT_EQ(p.k, 5e-4);
  // 2.5 times the hover force m g / 4
  EXPECT_NEAR(p.f_max, 2.5 * Quadrotor(p).hover_force(), kExact);
  for (double drag : {p.k_x, p.k_y, p.k_z, p.k_psi, p.k_theta, p.k_phi}) EXPECT_EQ(drag, 0.0);
  std::string why;
  EXPECT_TRUE(p.is_valid(&why)) << why;
}

TEST(QuadrotorParams, RefuseWhatCannotBeSimulatedAndNameTheField) {
  std::string why;
  QuadrotorParams p;
  p.m = 0.0;
  EXPECT_FALSE(p.is_valid(&why));
  EXPECT_NE(why.find("m must be > 0"), std::string::npos) << why;
  p = {};
  p.j_theta = std::nan("");
  EXPECT_FALSE(p.is_valid(&why));
  EXPECT_NE(why.find("j_theta"), std::string::npos) << why;
  p = {};
  p.k_phi = -0.1;
  EXPECT_FALSE(p.is_valid(&why));
  EXPECT_NE(why.find("k_phi"), std::string::npos) << why;
  p = {};
  p.f_max = 0.0;
  EXPECT_FALSE(p.is_valid(&why));
  EXPECT_NE(why.find("f_max"), std::string::npos) << why;
  EXPECT_FALSE(p.is_valid(nullptr));
  EXPECT_THROW(Quadrotor{p}, std::invalid_argument);
}

// ---------------------------------------------------------------------------------------------
// Eqs. (20)-(21)

TEST(Quadrotor, HoverEquilibriumIsExact) {
  const Quadrotor q{QuadrotorParams{}};
  const double f = q.hover_force();
  const RotorForces hover{f, f, f, f};
  // Yaw does not matter at level attitude; a non-zero position neither.
  for (double psi : {0.0, 1.0, -2.5}) {
    QuadrotorState s;
    s.x = 3.0;
    s.y = -1.0;
    s.z = 3.0;
    s.psi = psi;
    const QuadrotorState d = q.derivative(s, hover, {});
    EXPECT_LT(max_abs_difference(d, QuadrotorState{}), kExact) << "psi = " << psi;
    // and RK4 keeps it there: 1000 steps accumulate at most 1000 roundings of ~1e-15 each
    QuadrotorState held = s;
    for (int i = 0; i < 1000; ++i) q.step(held, hover, {}, 1e-3);
    EXPECT_LT(max_abs_difference(held, s), kExact) << "psi = " << psi;
  }
}

TEST(Eq21, PositionMapOnHandComputedCases) {
  // Pure thrust at level attitude: straight up, whatever the yaw.
  for (double psi : {0.0, 0.7, -3.0}) {
    const PositionControl u = position_control(12.0, psi, 0.0, 0.0);
    EXPECT_NEAR(u.ux, 0.0, kExact);
    EXPECT_NEAR(u.uy, 0.0, kExact);
    EXPECT_NEAR(u.uz, 12.0, kExact);
  }
  // Pitch 30 deg at psi = 0 tilts the thrust towards +x: (F/2, 0, F sqrt(3)/2).
  PositionControl u = position_control(12.0, 0.0, kPi / 6.0, 0.0);
  EXPECT_NEAR(u.ux, 6.0, kExact);
  EXPECT_NEAR(u.uy, 0.0, kExact);
  EXPECT_NEAR(u.uz, 6.0 * std::sqrt(3.0), kExact);
  // Roll 30 deg at psi = 0 tilts it towards -y: u_y = -c_psi s_phi F.
  u = position_control(12.0, 0.0, 0.0, kPi / 6.0);
  EXPECT_NEAR(u.ux, 0.0, kExact);
  EXPECT_NEAR(u.uy, -6.0, kExact);
  EXPECT_NEAR(u.uz, 6.0 * std::sqrt(3.0), kExact);
  // The same roll at psi = 90 deg tilts it towards +x: u_x = s_psi s_phi F.
  u = position_control(12.0, kPi / 2.0, 0.0, kPi / 6.0);
  EXPECT_NEAR(u.ux, 6.0, kExact);
  EXPECT_NEAR(u.uy, 0.0, kExact);
  // |u_p| = F for any attitude
  u = position_control(7.0, 0.4, -0.9, 1.3);
  EXPECT_NEAR(std::hypot(u.ux, u.uy, u.uz), 7.0, kExact);
}

TEST(Eq21, TorqueMapOnHandComputedCases) {
  const Quadrotor q{QuadrotorParams{}};
  // Pure roll torque: u_phi = (F2 - F4) l = (4 - 2) 0.2 = 0.4 N m.
  AttitudeControl u = q.attitude_control({3.0, 4.0, 3.0, 2.0});
  EXPECT_NEAR(u.u_phi, 0.4, kExact);
  EXPECT_NEAR(u.u_theta, 0.0, kExact);
  EXPECT_NEAR(u.u_psi, 0.0, kExact);
  // Pure pitch torque: u_theta = (F3 - F1) l = (4 - 2) 0.2 = 0.4 N m.
  u = q.attitude_control({2.0, 3.0, 4.0, 3.0});
  EXPECT_NEAR(u.u_theta, 0.4, kExact);
  EXPECT_NEAR(u.u_phi, 0.0, kExact);
  EXPECT_NEAR(u.u_psi, 0.0, kExact);
  // Pure yaw torque: u_psi = (k/b)(F1 - F2 + F3 - F4) = (5e-4/2.923e-3) 4 = 0.684228532329798.
  u = q.attitude_control({4.0, 2.0, 4.0, 2.0});
  EXPECT_NEAR(u.u_psi, 0.684228532329798, kExact);
  EXPECT_NEAR(u.u_theta, 0.0, kExact);
  EXPECT_NEAR(u.u_phi, 0.0, kExact);
}

TEST(Quadrotor, DerivativeIsEq20WithDragAndDeltaInSigma) {
  QuadrotorParams p;
  p.k_x = 0.01;
  p.k_y = 0.02;
  p.k_z = 0.03;
  p.k_psi = 0.012;
  p.k_theta = 0.013;
  p.k_phi = 0.014;
  const Quadrotor with(p);
  const Quadrotor without{QuadrotorParams{}};
  QuadrotorState s;
  s.x = 1.0;
  s.y = 2.0;
  s.z = 3.0;
  s.vx = 0.7;
  s.vy = -1.1;
  s.vz = 0.4;
  s.psi = 0.3;
  s.theta = -0.2;
  s.phi = 0.15;
  s.psi_dot = 0.5;
  s.theta_dot = -0.8;
  s.phi_dot = 1.2;
  const RotorForces f{5.0, 4.0, 6.0, 5.5};
  const QuadrotorDelta delta{0.3, -0.2, 0.4, 0.05, -0.07, 0.09};

  // h_i of eq. (20) written out from eq. (21), independently of the model's code.
  const double F = 20.5;
  const double cps = std::cos(s.psi), sps = std::sin(s.psi);
  const double cth = std::cos(s.theta), sth = std::sin(s.theta);
  const double cph = std::cos(s.phi), sph = std::sin(s.phi);
  const double h1 = (cps * sth * cph + sps * sph) * F / p.m;
  const double h2 = (sps * sth * cph - cps * sph) * F / p.m;
  const double h3 = cth * cph * F / p.m - p.g;
  const double h4 = (p.k / p.b) * (5.0 - 4.0 + 6.0 - 5.5) / p.j_psi;
  const double h5 = (6.0 - 5.0) * p.l / p.j_theta;
  const double h6 = (4.0 - 5.5) * p.l / p.j_phi;
  // sigma_i of eq. (20); sigma_5 and sigma_6 carry l k_theta, l k_phi.
  const double sigma1 = (-p.k_x * s.vx + delta.x) / p.m;
  const double sigma2 = (-p.k_y * s.vy + delta.y) / p.m;
  const double sigma3 = (-p.k_z * s.vz + delta.z) / p.m;
  const double sigma4 = (-p.k_psi * s.psi_dot + delta.psi) / p.j_psi;
  const double sigma5 = (-p.l * p.k_theta * s.theta_dot + delta.theta) / p.j_theta;
  const double sigma6 = (-p.l * p.k_phi * s.phi_dot + delta.phi) / p.j_phi;

  const QuadrotorState d0 = without.derivative(s, f, {});
  const QuadrotorState d = with.derivative(s, f, delta);
  // Kinematic rows are the rates themselves, exactly.
  for (const QuadrotorState* r : {&d0, &d}) {
    EXPECT_EQ(r->x, s.vx);
    EXPECT_EQ(r->y, s.vy);
    EXPECT_EQ(r->z, s.vz);
    EXPECT_EQ(r->psi, s.psi_dot);
    EXPECT_EQ(r->theta, s.theta_dot);
    EXPECT_EQ(r->phi, s.phi_dot);
  }
  EXPECT_NEAR(d0.vx, h1, kExact);
  EXPECT_NEAR(d0.vy, h2, kExact);
  EXPECT_NEAR(d0.vz, h3, kExact);
  EXPECT_NEAR(d0.psi_dot, h4, kExact);
  EXPECT_NEAR(d0.theta_dot, h5, kExact);
  EXPECT_NEAR(d0.phi_dot, h6, kExact);
  EXPECT_NEAR(d.vx, h1 + sigma1, kExact);
  EXPECT_NEAR(d.vy, h2 + sigma2, kExact);
  EXPECT_NEAR(d.vz, h3 + sigma3, kExact);
  EXPECT_NEAR(d.psi_dot, h4 + sigma4, kExact);
  EXPECT_NEAR(d.theta_dot, h5 + sigma5, kExact);
  EXPECT_NEAR(d.phi_dot, h6 + sigma6, kExact);
  // sigma_5 is not -k_theta theta'/J_theta: the l matters (a difference of 8e-3 rad/s^2 here).
  EXPECT_GT(std::fabs(d.theta_dot - (h5 + (-p.k_theta * s.theta_dot + delta.theta) / p.j_theta)),
            1e-3);
}

TEST(Quadrotor, RotorForcesAreClampedToTheirRange) {
  const Quadrotor q{QuadrotorParams{}};
  const double fmax = q.params().f_max;
  QuadrotorState s;
  s.theta = 0.1;
  s.phi = -0.2;
  const QuadrotorState clipped = q.derivative(s, {-1.0, 2.0 * fmax, 5.0, 5.0}, {});
  const QuadrotorState in_range = q.derivative(s, {0.0, fmax, 5.0, 5.0}, {});
  EXPECT_EQ(clipped, in_range);
  EXPECT_EQ(q.clamp({-1.0, 2.0 * fmax, 5.0, fmax}), (RotorForces{0.0, fmax, 5.0, fmax}));
}

TEST(Quadrotor, Rk4ConvergesAtFourthOrder) {
  QuadrotorParams p;
  p.k_x = p.k_y = p.k_z = 0.01;
  p.k_psi = p.k_theta = p.k_phi = 0.012;
  const Quadrotor q(p);
  // A manoeuvre with every channel moving: tilted, rotating in all three angles, uneven rotors.
  QuadrotorState start;
  start.vx = 1.0;
  start.vy = -0.5;
  start.vz = 0.2;
  start.psi = 0.3;
  start.theta = 0.2;
  start.phi = -0.15;
  start.psi_dot = 0.4;
  start.theta_dot = -0.6;
  start.phi_dot = 0.8;
  const RotorForces f{6.0, 4.5, 5.5, 4.0};
  const QuadrotorDelta delta{0.3, 0.5, 0.2, 0.05, -0.04, 0.03};
  const double duration = 2.0;  // s
  const auto run = [&](int steps) {
    QuadrotorState s = start;
    const double dt = duration / steps;
    for (int i = 0; i < steps; ++i) q.step(s, f, delta, dt);
    return s;
  };
  // Reference at dt = 1e-4 s: its error is (1e-4 / 0.05)^4 = 1.6e-11 times that of the finest
  // run below, far below what the order estimate resolves.
  const QuadrotorState reference = run(20000);
  std::vector<double> errors;
  for (int steps : {10, 20, 40}) errors.push_back(max_abs_difference(run(steps), reference));
  for (std::size_t i = 0; i + 1 < errors.size(); ++i) {
    const double order = std::log2(errors[i] / errors[i + 1]);
    // Halving dt divides a fourth-order error by 16 up to the next term of the expansion, which
    // is O(dt) relative: at dt <= 0.2 s it moves the observed order by less than 0.05 (4.04 at
    // dt = 0.4 s); 0.1 leaves room for compilers' differing roundings.
    EXPECT_NEAR(order, 4.0, 0.1) << "errors " << errors[i] << " -> " << errors[i + 1];
  }
  // and the finest run is far above the reference's own error and rounding
  EXPECT_GT(errors.back(), 1e-9);
}

// The classical RK4 step written on derivative(), which evaluates every sine and cosine: step()
// turns the stages' from the step's start, and integrate() carries them from step to step.
QuadrotorState reference_rk4(const Quadrotor& q, const QuadrotorState& s, const RotorForces& f,
                             const QuadrotorDelta& delta, double dt) {
  const auto add = [](const QuadrotorState& a, double h, const QuadrotorState& d) {
    QuadrotorState r;
    r.x = a.x + h * d.x;
    r.y = a.y + h * d.y;
    r.z = a.z + h * d.z;
    r.vx = a.vx + h * d.vx;
    r.vy = a.vy + h * d.vy;
    r.vz = a.vz + h * d.vz;
    r.psi = a.psi + h * d.psi;
    r.theta = a.theta + h * d.theta;
    r.phi = a.phi + h * d.phi;
    r.psi_dot = a.psi_dot + h * d.psi_dot;
    r.theta_dot = a.theta_dot + h * d.theta_dot;
    r.phi_dot = a.phi_dot + h * d.phi_dot;
    return r;
  };
  const QuadrotorState k1 = q.derivative(s, f, delta);
  const QuadrotorState k2 = q.derivative(add(s, 0.5 * dt, k1), f, delta);
  const QuadrotorState k3 = q.derivative(add(s, 0.5 * dt, k2), f, delta);
  const QuadrotorState k4 = q.derivative(add(s, dt, k3), f, delta);
  const QuadrotorState sum = add(add(add(k1, 2.0, k2), 2.0, k3), 1.0, k4);
  return add(s, dt / 6.0, sum);
}

TEST(Quadrotor, StepAndIntegrateAreRk4ToRounding) {
  QuadrotorParams p;
  p.k_x = p.k_y = p.k_z = 0.01;
  p.k_psi = p.k_theta = p.k_phi = 0.012;
  const Quadrotor q(p);
  const RotorForces f{6.0, 4.5, 5.5, 4.0};
  const QuadrotorDelta delta{0.3, 0.5, 0.2, 0.05, -0.04, 0.03};
  // Slow rates, whose stage angles are turned, and fast ones (20 rad/s turns an angle by more
  // than 2^-7 in 1 ms), whose are evaluated.
  for (const double rate : {0.8, 20.0}) {
    QuadrotorState start;
    start.vx = 1.0;
    start.z = 3.0;
    start.psi = 0.3;
    start.theta = 0.2;
    start.phi = -0.15;
    start.psi_dot = 0.5 * rate;
    start.theta_dot = -0.75 * rate;
    start.phi_dot = rate;
    constexpr int kSteps = 70;  // over two fresh evaluations of integrate()'s sines and cosines
    constexpr double kDt = 1e-3;
    QuadrotorState reference = start, stepped = start, integrated = start;
    for (int i = 0; i < kSteps; ++i) {
      reference = reference_rk4(q, reference, f, delta, kDt);
      q.step(stepped, f, delta, kDt);
    }
    const std::vector<QuadrotorDelta> deltas(kSteps, delta);
    q.integrate(integrated, f, deltas, kDt);
    EXPECT_LT(max_abs_difference(stepped, reference), kExact) << "rate " << rate;
    EXPECT_LT(max_abs_difference(integrated, reference), kExact) << "rate " << rate;
  }
}

// ---------------------------------------------------------------------------------------------
// Mixer and set-points

TEST(Mixer, InvertsEq21ExactlyAndReportsSaturation) {
  const Quadrotor q{QuadrotorParams{}};
  const QuadrotorParams& p = q.params();
  const double k_over_b = p.k / p.b;
  Rng rng(20240604);
  int inside = 0, saturated = 0;
  for (int i = 0; i < 2000; ++i) {
    // Boxes wider than the feasible set, so both outcomes occur.
    const double thrust = uniform(rng, 0.0, 4.0 * p.f_max);
    const AttitudeControl u{uniform(rng, -1.0, 1.0) * k_over_b * p.f_max,
                            uniform(rng, -1.0, 1.0) * p.l * p.f_max,
                            uniform(rng, -1.0, 1.0) * p.l * p.f_max};
    const MixerResult r = q.mix(thrust, u);
    // The unclamped forces solve eq. (21) exactly, whether or not they are feasible.
    const RotorForces& x = r.unclamped;
    const AttitudeControl back = q.attitude_control(x);
    EXPECT_NEAR(x.f1 + x.f2 + x.f3 + x.f4, thrust, kExact);
    EXPECT_NEAR(back.u_psi, u.u_psi, kExact);
    EXPECT_NEAR(back.u_theta, u.u_theta, kExact);
    EXPECT_NEAR(back.u_phi, u.u_phi, kExact);
    EXPECT_EQ(r.forces, q.clamp(r.unclamped));
    const bool feasible =
        std::min({x.f1, x.f2, x.f3, x.f4}) >= 0.0 && std::max({x.f1, x.f2, x.f3, x.f4}) <= p.f_max;
    EXPECT_EQ(r.saturated, !feasible);
    if (feasible) {
      ++inside;
      EXPECT_EQ(r.forces, r.unclamped);
    } else {
      ++saturated;
    }
  }
  EXPECT_GT(inside, 200);
  EXPECT_GT(saturated, 200);

  // Hover thrust with a yaw torque needing F1 + F3 - F2 - F4 = 30 N: F2 = F4 = -2.7 N, clipped.
  const double hover = 4.0 * q.hover_force();
  const MixerResult r = q.mix(hover, {k_over_b * 30.0, 0.0, 0.0});
  EXPECT_TRUE(r.saturated);
  EXPECT_EQ(r.forces.f2, 0.0);
  EXPECT_EQ(r.forces.f4, 0.0);
  EXPECT_NEAR(r.unclamped.f2, 0.25 * (hover - 30.0), kExact);
  // Hover itself is not saturated and gives mg/4 each.
  const MixerResult h = q.mix(hover, {});
  EXPECT_FALSE(h.saturated);
  EXPECT_NEAR(h.forces.f1, q.hover_force(), kExact);
  EXPECT_NEAR(h.forces.f2, q.hover_force(), kExact);
  EXPECT_NEAR(h.forces.f3, q.hover_force(), kExact);
  EXPECT_NEAR(h.forces.f4, q.hover_force(), kExact);
}

TEST(Setpoint, RoundTripThroughEq21) {
  Rng rng(7);
  for (int i = 0; i < 2000; ++i) {
    const PositionControl u{uniform(rng, -30.0, 30.0), uniform(rng, -30.0, 30.0),
                            uniform(rng, 1e-3, 60.0)};
    const double psi = uniform(rng, -kPi, kPi);
    const AttitudeSetpoint sp = attitude_setpoint(u, psi);
    EXPECT_EQ(sp.psi, psi);
    EXPECT_LT(std::fabs(sp.theta), kPi / 2.0);  // u_z > 0: no flip
    const PositionControl back = position_control(sp.thrust, sp.psi, sp.theta, sp.phi);
    EXPECT_NEAR(back.ux, u.ux, kExact);
    EXPECT_NEAR(back.uy, u.uy, kExact);
    EXPECT_NEAR(back.uz, u.uz, kExact);
    EXPECT_NEAR(sp.thrust, std::sqrt(u.ux * u.ux + u.uy * u.uy + u.uz * u.uz), kExact);
    // The same phi_d as DESIGN.md's asin((s_psi u_x - c_psi u_y) / F). asin multiplies the
    // rounding of its argument (~2e-16) by 1/c_phi <= F/u_z, at most 68 when u_z >= 1.
    if (u.uz >= 1.0) {
      const double asin_form = std::asin((std::sin(psi) * u.ux - std::cos(psi) * u.uy) / sp.thrust);
      EXPECT_NEAR(sp.phi, asin_form, kExact);
    }
  }
}

TEST(Setpoint, DegenerateCasesGiveNoNaN) {
  // u_p = 0: no thrust, level.
  EXPECT_EQ(attitude_setpoint({0.0, 0.0, 0.0}, 0.4), (AttitudeSetpoint{0.0, 0.4, 0.0, 0.0}));
  // Straight down: theta_d = pi, and the round trip still holds.
  AttitudeSetpoint sp = attitude_setpoint({0.0, 0.0, -5.0}, 0.0);
  EXPECT_NEAR(sp.theta, kPi, kExact);
  EXPECT_NEAR(position_control(sp.thrust, sp.psi, sp.theta, sp.phi).uz, -5.0, kExact);
  // Horizontal and perpendicular to the heading: phi_d = +-pi/2, where asin(c / F) would see
  // an argument of 1 +- a few ulps (NaN above 1; u_p reproduced only to ~1e-6 N below it), and
  // theta_d = atan2(~0, 0). The atan2 form keeps the round trip exact.
  Rng rng(11);
  for (int i = 0; i < 1000; ++i) {
    const double psi = uniform(rng, -kPi, kPi);
    const double F = uniform(rng, 0.1, 50.0);
    const double side = rng.uniform() < 0.5 ? 1.0 : -1.0;
    const PositionControl u{side * F * std::sin(psi), -side * F * std::cos(psi), 0.0};
    sp = attitude_setpoint(u, psi);
    ASSERT_FALSE(std::isnan(sp.phi) || std::isnan(sp.theta) || std::isnan(sp.thrust));
    EXPECT_NEAR(std::fabs(sp.phi), kPi / 2.0, kExact);
    const PositionControl back = position_control(sp.thrust, sp.psi, sp.theta, sp.phi);
    EXPECT_NEAR(back.ux, u.ux, kExact);
    EXPECT_NEAR(back.uy, u.uy, kExact);
    EXPECT_NEAR(back.uz, u.uz, kExact);
  }
}

// ---------------------------------------------------------------------------------------------
// Trajectory of section 6

// Bounds of the default trajectory's derivatives, from its profiles (see trajectory.hpp):
// climb of 3 m in 6 s: |z'| <= 1.875 * 3/6 = 0.94 m/s, |z''| <= 5.78 * 3/36 = 0.48 m/s^2,
// |z'''| <= 60 * 3/216 = 0.83 m/s^3, |z''''| <= 360 * 3/1296 = 0.83 m/s^4; circle at 1 m/s,
// R = 5 m, Omega = 0.2 rad/s, spun up in 10 s: |v| <= 1 m/s, |a| <= 0.2 + 0.19 m/s^2, jerk and
// snap below 0.25. Each bound below has a margin of 2 or more over these.
constexpr double kSpeedBound = 2.0;  // m/s
constexpr double kAccelBound = 1.0;  // m/s^2
constexpr double kJerkBound = 2.0;   // m/s^3
constexpr double kSnapBound = 2.0;   // m/s^4
// Fifth and sixth derivatives: climb 720 * 3/6^5 = 0.28 m/s^5 and 0; circle below 0.1.
constexpr double kCrackleBound = 2.0;  // m/s^5
constexpr double kPopBound = 2.0;      // m/s^6

double distance(double ax, double ay, double az, double bx, double by, double bz) {
  return std::hypot(ax - bx, ay - by, az - bz);
}

TEST(Trajectory, ParamsAreCheckedAndNamed) {
  std::string why;
  EXPECT_TRUE(TakeoffCircleParams{}.is_valid(&why)) << why;
  TakeoffCircleParams p;
  p.radius = 0.0;
  EXPECT_FALSE(p.is_valid(&why));
  EXPECT_NE(why.find("radius"), std::string::npos) << why;
  p = {};
  p.spin_up_s = std::nan("");
  EXPECT_FALSE(p.is_valid(&why));
  EXPECT_NE(why.find("spin_up_s"), std::string::npos) << why;
  p = {};
  p.altitude = p.z0;
  EXPECT_FALSE(p.is_valid(&why));
  EXPECT_NE(why.find("altitude"), std::string::npos) << why;
  EXPECT_THROW(TakeoffCircleTrajectory{p}, std::invalid_argument);
}

TEST(Trajectory, StartsAtRestOnTheGroundAndClimbsTo3m) {
  const TakeoffCircleTrajectory tr;
  for (double t : {-1.0, 0.0, 1.0}) {
    EXPECT_EQ(tr.at(t), DesiredState{}) << "t = " << t;  // at the origin, at rest, psi_d = 0
    EXPECT_EQ(tr.phase(t), TrajectoryPhase::kGround);
  }
  EXPECT_EQ(tr.phase(tr.climb_start()), TrajectoryPhase::kClimb);
  EXPECT_EQ(tr.phase(tr.climb_end()), TrajectoryPhase::kHover);
  EXPECT_EQ(tr.phase(tr.spin_up_start()), TrajectoryPhase::kSpinUp);
  EXPECT_EQ(tr.phase(tr.circle_start()), TrajectoryPhase::kCircle);
  const DesiredState mid = tr.at(0.5 * (tr.climb_start() + tr.climb_end()));
  EXPECT_NEAR(mid.z, 1.5, kExact);
  EXPECT_NEAR(mid.vz, 1.875 * 3.0 / 6.0, kExact);  // peak climb rate at mid-climb
  const DesiredState top = tr.at(tr.climb_end());
  EXPECT_EQ(top.z, 3.0);
  EXPECT_EQ(top.vz, 0.0);
  EXPECT_EQ(top.az, 0.0);
  EXPECT_EQ(top.x, 0.0);
  EXPECT_EQ(top.y, 0.0);
}

TEST(Trajectory, OnTheCircleRadius5mSpeed1msAltitude3m) {
  const TakeoffCircleTrajectory tr;
  EXPECT_NEAR(tr.centre_x(), -5.0, kExact);
  EXPECT_NEAR(tr.centre_y(), 0.0, kExact);
  EXPECT_NEAR(tr.angular_speed(), 0.2, kExact);
  // The spin-up covers Omega T_s / 2 = 1 rad.
  const DesiredState on = tr.at(tr.circle_start());
  EXPECT_NEAR(on.x, -5.0 + 5.0 * std::cos(1.0), kExact);
  EXPECT_NEAR(on.y, 5.0 * std::sin(1.0), kExact);
  for (double t = tr.circle_start(); t < tr.circle_start() + 1000.0; t += 0.37) {
    const DesiredState d = tr.at(t);
    const double rx = d.x - tr.centre_x(), ry = d.y - tr.centre_y();
    EXPECT_NEAR(std::hypot(rx, ry), 5.0, kExact) << "t = " << t;
    EXPECT_NEAR(std::hypot(d.vx, d.vy), 1.0, kExact) << "t = " << t;
    EXPECT_EQ(d.z, 3.0);
    EXPECT_EQ(d.vz, 0.0);
    EXPECT_EQ(d.az, 0.0);
    // Centripetal: a = -v^2/R^2 (position - centre), magnitude 0.2 m/s^2.
    EXPECT_NEAR(d.ax, -0.04 * rx, kExact) << "t = " << t;
    EXPECT_NEAR(d.ay, -0.04 * ry, kExact) << "t = " << t;
    EXPECT_GT(rx * d.vy - ry * d.vx, 0.0);  // counter-clockwise
    EXPECT_EQ(d.psi, 0.0);
    EXPECT_EQ(d.psi_dot, 0.0);
    EXPECT_EQ(d.psi_ddot, 0.0);
  }
  TakeoffCircleParams cw;
  cw.clockwise = true;
  const DesiredState d = TakeoffCircleTrajectory(cw).at(100.0);
  EXPECT_LT((d.x + 5.0) * d.vy - d.y * d.vx, 0.0);
}

TEST(Trajectory, PositionVelocityAccelerationAreContinuousAtEveryBoundary) {
  const TakeoffCircleTrajectory tr;
  for (double tb : {tr.climb_start(), tr.climb_end(), tr.spin_up_start(), tr.circle_start()}) {
    for (double eps : {1e-3, 1e-6, 1e-9}) {
      const DesiredState a = tr.at(tb - eps), b = tr.at(tb + eps);
      // A function with derivative bounded by L moves by at most 2 eps L across [tb - eps,
      // tb + eps]; a jump would not shrink with eps. 1e-14 covers the rounding of values <= 10.
      EXPECT_LE(distance(a.x, a.y, a.z, b.x, b.y, b.z), 2.0 * eps * kSpeedBound + 1e-14)
          << "position at t = " << tb << ", eps = " << eps;
      EXPECT_LE(distance(a.vx, a.vy, a.vz, b.vx, b.vy, b.vz), 2.0 * eps * kAccelBound + 1e-14)
          << "velocity at t = " << tb << ", eps = " << eps;
      EXPECT_LE(distance(a.ax, a.ay, a.az, b.ax, b.ay, b.az), 2.0 * eps * kJerkBound + 1e-14)
          << "acceleration at t = " << tb << ", eps = " << eps;
    }
  }
}

TEST(Trajectory, DerivativesMatchCentralDifferences) {
  const TakeoffCircleTrajectory tr;
  const double h = 1e-4;  // s
  // (f(t + h) - f(t - h)) / 2h - f'(t) is at most h^2/6 sup|f'''| (f'' Lipschitz suffices)
  // plus the rounding of f, a few ulps of |f| <= 10, divided by h.
  const double rounding = 10.0 * 4.0 * 2.2e-16 / h;
  const double tol_velocity = h * h / 6.0 * kJerkBound + rounding;
  const double tol_acceleration = h * h / 6.0 * kSnapBound + rounding;
  const double tol_jerk = h * h / 6.0 * kCrackleBound + rounding;
  const double tol_snap = h * h / 6.0 * kPopBound + rounding;
  // Grid points 0.05 s off the phase boundaries (integers here): the jerk jumps at the ends of
  // the climb and the snap at the ends of both ramps, so a difference quotient is only O(h)
  // accurate within h of them.
  for (double t = 0.05; t < 80.0; t += 0.1) {
    const DesiredState m = tr.at(t - h), c = tr.at(t), p = tr.at(t + h);
    const double vx = (p.x - m.x) / (2.0 * h), vy = (p.y - m.y) / (2.0 * h),
                 vz = (p.z - m.z) / (2.0 * h);
    EXPECT_NEAR(vx, c.vx, tol_velocity) << "t = " << t;
    EXPECT_NEAR(vy, c.vy, tol_velocity) << "t = " << t;
    EXPECT_NEAR(vz, c.vz, tol_velocity) << "t = " << t;
    const double ax = (p.vx - m.vx) / (2.0 * h), ay = (p.vy - m.vy) / (2.0 * h),
                 az = (p.vz - m.vz) / (2.0 * h);
    EXPECT_NEAR(ax, c.ax, tol_acceleration) << "t = " << t;
    EXPECT_NEAR(ay, c.ay, tol_acceleration) << "t = " << t;
    EXPECT_NEAR(az, c.az, tol_acceleration) << "t = " << t;
    const double jx = (p.ax - m.ax) / (2.0 * h), jy = (p.ay - m.ay) / (2.0 * h),
                 jz = (p.az - m.az) / (2.0 * h);
    EXPECT_NEAR(jx, c.jx, tol_jerk) << "t = " << t;
    EXPECT_NEAR(jy, c.jy, tol_jerk) << "t = " << t;
    EXPECT_NEAR(jz, c.jz, tol_jerk) << "t = " << t;
    const double sx = (p.jx - m.jx) / (2.0 * h), sy = (p.jy - m.jy) / (2.0 * h),
                 sz = (p.jz - m.jz) / (2.0 * h);
    EXPECT_NEAR(sx, c.sx, tol_snap) << "t = " << t;
    EXPECT_NEAR(sy, c.sy, tol_snap) << "t = " << t;
    EXPECT_NEAR(sz, c.sz, tol_snap) << "t = " << t;
  }
}

}  // namespace
}  // namespace decotune
