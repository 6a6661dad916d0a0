#include "decotune/engine/kalman.hpp"

#include <cmath>
#include <stdexcept>

#include "validation.hpp"

namespace decotune {

bool KalmanBaselineParams::is_valid(std::string* why) const {
  for (double v : {position_std, velocity_std, acceleration_std, velocity_bias_walk}) {
    if (!std::isfinite(v))
      return detail::fail(why, "the Kalman baseline's parameters must be finite");
  }
  if (!(position_std > 0.0)) return detail::fail(why, "baseline.position_std must be > 0");
  if (!(velocity_std > 0.0)) return detail::fail(why, "baseline.velocity_std must be > 0");
  if (!(acceleration_std > 0.0)) return detail::fail(why, "baseline.acceleration_std must be > 0");
  if (velocity_bias_walk < 0.0)
    return detail::fail(why, "baseline.velocity_bias_walk must be >= 0");
  return true;
}

KalmanBaseline::KalmanBaseline(const KalmanBaselineParams& params) : params_(params) {
  std::string why;
  if (!params.is_valid(&why)) throw std::invalid_argument(why);
}

KalmanState KalmanBaseline::initial(double y1, double y2) const {
  KalmanState s;
  s.x = {y1, y2, 0.0};
  s.p[0][0] = params_.position_std * params_.position_std;
  s.p[1][1] = params_.velocity_std * params_.velocity_std;
  s.p[2][2] = params_.estimate_velocity_bias ? s.p[1][1] : 0.0;
  return s;
}

void KalmanBaseline::predict(KalmanState& s, double h, double dt) const noexcept {
  auto& x = s.x;
  auto& p = s.p;
  x[0] += dt * x[1] + 0.5 * dt * dt * h;
  x[1] += dt * h;
  // P = F P F^T + Q with F = [[1, dt, 0], [0, 1, 0], [0, 0, 1]].
  const double p00 = p[0][0] + dt * (p[1][0] + p[0][1]) + dt * dt * p[1][1];
  const double p01 = p[0][1] + dt * p[1][1];
  const double p02 = p[0][2] + dt * p[1][2];
  p[0][0] = p00;
  p[0][1] = p[1][0] = p01;
  p[0][2] = p[2][0] = p02;
  // Piecewise-constant white acceleration of variance q over the step.
  const double q = params_.acceleration_std * params_.acceleration_std;
  p[0][0] += q * dt * dt * dt * dt / 4.0;
  p[0][1] += q * dt * dt * dt / 2.0;
  p[1][0] = p[0][1];
  p[1][1] += q * dt * dt;
  if (params_.estimate_velocity_bias) {
    p[2][2] += params_.velocity_bias_walk * params_.velocity_bias_walk * dt;
  }
}

void KalmanBaseline::update(KalmanState& s, const std::array<double, 3>& h, double y,
                            double r) const noexcept {
  auto& x = s.x;
  auto& p = s.p;
  std::array<double, 3> ph{};  // P H^T
  for (int i = 0; i < 3; ++i) ph[i] = p[i][0] * h[0] + p[i][1] * h[1] + p[i][2] * h[2];
  const double innovation = y - (h[0] * x[0] + h[1] * x[1] + h[2] * x[2]);
  const double sv = h[0] * ph[0] + h[1] * ph[1] + h[2] * ph[2] + r;
  std::array<double, 3> k{};
  for (int i = 0; i < 3; ++i) k[i] = ph[i] / sv;
  for (int i = 0; i < 3; ++i) x[i] += k[i] * innovation;
  // Joseph-free form P -= K S K^T, kept symmetric.
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) p[i][j] -= k[i] * sv * k[j];
}

void KalmanBaseline::update_position(KalmanState& s, double y1) const noexcept {
  update(s, {1.0, 0.0, 0.0}, y1, params_.position_std * params_.position_std);
}

void KalmanBaseline::update_velocity(KalmanState& s, double y2) const noexcept {
  update(s, {0.0, 1.0, params_.estimate_velocity_bias ? 1.0 : 0.0}, y2,
         params_.velocity_std * params_.velocity_std);
}

}  // namespace decotune
