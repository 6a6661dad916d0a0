#pragma once
// Streaming error statistics: a long run needs no memory for them.

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <optional>

namespace decotune {

/// RMS and maximum of |e| over the samples added.
class ErrorStats {
 public:
  void add(double e) noexcept {
    sum_sq_ += e * e;
    max_abs_ = std::max(max_abs_, std::fabs(e));
    ++count_;
  }
  /// NaN when no sample was added: no measurement is not a zero error.
  [[nodiscard]] double rms() const noexcept {
    return count_ ? std::sqrt(sum_sq_ / static_cast<double>(count_)) : std::nan("");
  }
  [[nodiscard]] double max_abs() const noexcept { return count_ ? max_abs_ : std::nan(""); }
  [[nodiscard]] std::int64_t count() const noexcept { return count_; }

 private:
  double sum_sq_{0.0};
  double max_abs_{0.0};
  std::int64_t count_{0};
};

/// Settling time: the earliest time after which |e| stays within the tolerance to the end.
class SettlingTracker {
 public:
  explicit SettlingTracker(double tolerance = 0.0) noexcept : tolerance_(tolerance) {}
  void add(double t, double e) noexcept {
    if (!(std::fabs(e) <= tolerance_)) {
      inside_since_.reset();
    } else if (!inside_since_) {
      inside_since_ = t;
    }
  }
  /// std::nullopt when the error was outside the band at the last sample.
  [[nodiscard]] std::optional<double> settling_time() const noexcept { return inside_since_; }

 private:
  double tolerance_;
  std::optional<double> inside_since_;
};

/// The figures of a run, over the estimator samples with t >= the scenario's settle_after_s
/// (settling times over the whole run).
struct Metrics {
  ErrorStats position_error;              ///< xh1 - x1 (m)
  ErrorStats velocity_error;              ///< xh2 - x2 (m/s)
  ErrorStats observer_velocity_error;     ///< xh3 - x2 (m/s)
  ErrorStats uncertainty_error;           ///< xh4 - sigma (m/s^2)
  ErrorStats measurement_error;           ///< y1 - x1, the raw position measurement error (m)
  ErrorStats velocity_measurement_error;  ///< y2 - x2 (m/s)
  ErrorStats baseline_position_error;  ///< Kalman baseline: position - x1 (m), if it runs
  ErrorStats baseline_velocity_error;  ///< Kalman baseline: velocity - x2 (m/s), if it runs
  std::optional<double> position_settling_time_s;
  std::optional<double> uncertainty_settling_time_s;
};

}  // namespace decotune
