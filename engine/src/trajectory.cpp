#include "decotune/engine/trajectory.hpp"

#include <cmath>
#include <stdexcept>
#include <utility>

#include "validation.hpp"

namespace decotune {

namespace {

using detail::fail;

// The quintic s(tau) = 10 tau^3 - 15 tau^4 + 6 tau^5 on [0, 1], its integral from 0 and its first
// four derivatives in tau.
struct Quintic {
  double integral;  // tau^4 (5/2 - 3 tau + tau^2); 1/2 at tau = 1
  double value;     // tau^3 (10 - 15 tau + 6 tau^2)
  double d1;        // 30 tau^2 (1 - tau)^2
  double d2;        // 60 tau (1 - tau) (1 - 2 tau)
  double d3;        // 60 (1 - 6 tau + 6 tau^2)
  double d4;        // 360 (2 tau - 1)
};

Quintic quintic(double tau) noexcept {
  const double t2 = tau * tau;
  const double u = 1.0 - tau;
  return {t2 * t2 * (2.5 - 3.0 * tau + t2),
          t2 * tau * (10.0 - 15.0 * tau + 6.0 * t2),
          30.0 * t2 * u * u,
          60.0 * tau * u * (1.0 - 2.0 * tau),
          60.0 * (1.0 - 6.0 * tau + 6.0 * t2),
          360.0 * (2.0 * tau - 1.0)};
}

}  // namespace

bool TakeoffCircleParams::is_valid(std::string* why) const {
  const std::pair<const char*, double> all[] = {{"x0", x0},
                                                {"y0", y0},
                                                {"z0", z0},
                                                {"altitude", altitude},
                                                {"radius", radius},
                                                {"speed", speed},
                                                {"start_angle", start_angle},
                                                {"yaw", yaw},
                                                {"ground_s", ground_s},
                                                {"climb_s", climb_s},
                                                {"hover_s", hover_s},
                                                {"spin_up_s", spin_up_s}};
  for (const auto& [name, value] : all) {
    if (!std::isfinite(value)) return fail(why, std::string(name) + " must be a finite number");
  }
  const std::pair<const char*, double> positive[] = {
      {"radius", radius}, {"climb_s", climb_s}, {"spin_up_s", spin_up_s}};
  for (const auto& [name, value] : positive) {
    if (!(value > 0.0)) return fail(why, std::string(name) + " must be > 0");
  }
  const std::pair<const char*, double> non_negative[] = {
      {"speed", speed}, {"ground_s", ground_s}, {"hover_s", hover_s}};
  for (const auto& [name, value] : non_negative) {
    if (value < 0.0) return fail(why, std::string(name) + " must be >= 0");
  }
  if (!(altitude > z0)) return fail(why, "altitude must be above z0 (the trajectory climbs)");
  return true;
}

TakeoffCircleTrajectory::TakeoffCircleTrajectory(const TakeoffCircleParams& params)
    : params_(params),
      climb_start_(0.0),
      climb_end_(0.0),
      spin_up_start_(0.0),
      circle_start_(0.0),
      centre_x_(0.0),
      centre_y_(0.0),
      omega_(0.0) {
  std::string why;
  if (!params_.is_valid(&why)) throw std::invalid_argument("trajectory parameters: " + why);
  climb_start_ = params_.ground_s;
  climb_end_ = climb_start_ + params_.climb_s;
  spin_up_start_ = climb_end_ + params_.hover_s;
  circle_start_ = spin_up_start_ + params_.spin_up_s;
  centre_x_ = params_.x0 - params_.radius * std::cos(params_.start_angle);
  centre_y_ = params_.y0 - params_.radius * std::sin(params_.start_angle);
  omega_ = params_.speed / params_.radius;
}

TrajectoryPhase TakeoffCircleTrajectory::phase(double t) const noexcept {
  if (t < climb_start_) return TrajectoryPhase::kGround;
  if (t < climb_end_) return TrajectoryPhase::kClimb;
  if (t < spin_up_start_) return TrajectoryPhase::kHover;
  if (t < circle_start_) return TrajectoryPhase::kSpinUp;
  return TrajectoryPhase::kCircle;
}

DesiredState TakeoffCircleTrajectory::at(double t) const noexcept {
  const TakeoffCircleParams& p = params_;
  DesiredState d;
  d.psi = p.yaw;
  d.x = p.x0;
  d.y = p.y0;
  const TrajectoryPhase ph = phase(t);

  // Altitude: z0 on the ground, the quintic during the climb, `altitude` afterwards.
  switch (ph) {
    case TrajectoryPhase::kGround:
      d.z = p.z0;
      return d;
    case TrajectoryPhase::kClimb: {
      const double rise = p.altitude - p.z0;
      const Quintic q = quintic((t - climb_start_) / p.climb_s);
      d.z = p.z0 + rise * q.value;
      d.vz = rise * q.d1 / p.climb_s;
      const double tc2 = p.climb_s * p.climb_s;
      d.az = rise * q.d2 / tc2;
      d.jz = rise * q.d3 / (tc2 * p.climb_s);
      d.sz = rise * q.d4 / (tc2 * tc2);
      return d;
    }
    case TrajectoryPhase::kHover:
      d.z = p.altitude;
      return d;
    case TrajectoryPhase::kSpinUp:
    case TrajectoryPhase::kCircle:
      d.z = p.altitude;
      break;
  }

  // On the circle: the angle a(t) from a0 and its first four derivatives a1..a4.
  const double dir = p.clockwise ? -1.0 : 1.0;
  double angle = 0.0, a1 = 0.0, a2 = 0.0, a3 = 0.0, a4 = 0.0;  // rad, rad/s, ..., rad/s^4
  if (ph == TrajectoryPhase::kSpinUp) {
    const double ts = p.spin_up_s;
    const Quintic q = quintic((t - spin_up_start_) / ts);
    angle = omega_ * ts * q.integral;
    a1 = omega_ * q.value;
    a2 = omega_ * q.d1 / ts;
    a3 = omega_ * q.d2 / (ts * ts);
    a4 = omega_ * q.d3 / (ts * ts * ts);
  } else {
    angle = omega_ * (0.5 * p.spin_up_s + (t - circle_start_));
    a1 = omega_;
  }
  angle = p.start_angle + dir * angle;
  a1 *= dir;
  a2 *= dir;
  a3 *= dir;
  a4 *= dir;
  // With P = r e^(i a) the position in the complex plane (x + i y about the centre):
  //   P'    = r (i a1) e^(ia)
  //   P''   = r (i a2 - a1^2) e^(ia)
  //   P'''  = r (i (a3 - a1^3) - 3 a1 a2) e^(ia)
  //   P'''' = r (i (a4 - 6 a1^2 a2) + a1^4 - 4 a1 a3 - 3 a2^2) e^(ia)
  const double c = std::cos(angle), s = std::sin(angle);
  const double r = p.radius;
  // (re + i im) e^(ia) = (re c - im s) + i (re s + im c)
  auto rotate = [&](double re, double im, double& out_x, double& out_y) {
    out_x = r * (re * c - im * s);
    out_y = r * (re * s + im * c);
  };
  rotate(1.0, 0.0, d.x, d.y);
  d.x += centre_x_;
  d.y += centre_y_;
  rotate(0.0, a1, d.vx, d.vy);
  rotate(-a1 * a1, a2, d.ax, d.ay);
  rotate(-3.0 * a1 * a2, a3 - a1 * a1 * a1, d.jx, d.jy);
  rotate(a1 * a1 * a1 * a1 - 4.0 * a1 * a3 - 3.0 * a2 * a2, a4 - 6.0 * a1 * a1 * a2, d.sx, d.sy);
  return d;
}

}  // namespace decotune
