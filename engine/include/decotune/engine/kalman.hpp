#pragma once
// The Kalman-filter baseline the paper compares against: GPS/radar fusion on one axis, a linear
// Kalman filter on position, velocity and (optionally) the velocity sensor's bias, driven by the
// known input h like the observer. It runs on the same held measurements as the corrector, so
// the comparison is like for like. The filter treats the large GPS error d as white noise, which
// is what a GPS/radar EKF does and why it cannot reject d: the paper's "EKF errors about 5 m".

#include <array>
#include <string>

namespace decotune {

/// Noise parameters of the baseline (units of a position channel: m, m/s, m/s^2).
struct KalmanBaselineParams {
  double position_std{5.0};      ///< assumed std of y1 - x1 (m), GPS noise and large error together
  double velocity_std{0.05};     ///< assumed std of y2 - x2 - bias (m/s)
  double acceleration_std{0.3};  ///< unknown acceleration sigma, as white noise (m/s^2)
  bool estimate_velocity_bias{true};
  double velocity_bias_walk{1e-3};  ///< bias random walk (m/s per sqrt(s))

  /// Every value finite, the standard deviations > 0 (the walk >= 0).
  [[nodiscard]] bool is_valid(std::string* why = nullptr) const;
  friend bool operator==(const KalmanBaselineParams&, const KalmanBaselineParams&) = default;
};

/// The filter's estimate: x = (position, velocity, velocity bias) and its covariance.
struct KalmanState {
  std::array<double, 3> x{};                 ///< (m, m/s, m/s)
  std::array<std::array<double, 3>, 3> p{};  ///< covariance
};

class KalmanBaseline {
 public:
  /// Precondition: params.is_valid(); throws std::invalid_argument otherwise.
  explicit KalmanBaseline(const KalmanBaselineParams& params);

  /// A start at (y1, y2, 0) with the measurement variances (the bias variance
  /// velocity_std^2 when it is estimated, else 0).
  [[nodiscard]] KalmanState initial(double y1, double y2) const;

  /// Propagates over dt (s) with the known acceleration h (m/s^2) held: p += v dt + h dt^2/2,
  /// v += h dt, with piecewise-constant white acceleration of std acceleration_std.
  void predict(KalmanState& s, double h, double dt) const noexcept;
  /// Fuses a new position reading y1 (m): H = (1, 0, 0).
  void update_position(KalmanState& s, double y1) const noexcept;
  /// Fuses a new velocity reading y2 (m/s): H = (0, 1, 1) (the reading carries the bias).
  void update_velocity(KalmanState& s, double y2) const noexcept;

  [[nodiscard]] const KalmanBaselineParams& params() const noexcept { return params_; }

 private:
  void update(KalmanState& s, const std::array<double, 3>& h, double y, double r) const noexcept;
  KalmanBaselineParams params_;
};

}  // namespace decotune
