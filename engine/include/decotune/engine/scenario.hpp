#pragma once
// A scenario: what is simulated (plant, signals, sensors, duration) independently of the
// estimator parameters that are being designed.

#include <optional>
#include <string>
#include <vector>

#include "decotune/engine/kalman.hpp"
#include "decotune/engine/parameters.hpp"
#include "decotune/engine/sensors.hpp"
#include "decotune/engine/signals.hpp"
#include "decotune/engine/uncertain.hpp"

namespace decotune {

/// How the estimators are initialised at t = 0.
enum class EstimatorStart {
  kZero,         ///< all estimates 0, as a zero-initialised firmware state
  kMeasurement,  ///< xh1 = y1, xh2 = xh3 = y2, xh4 = 0 from the first readings
};
std::string_view to_string(EstimatorStart s) noexcept;
std::optional<EstimatorStart> parse_estimator_start(std::string_view name) noexcept;

/// The uncertain double integrator of eq. (11) in open loop:
///   x1' = x2, x2' = h(t) + sigma(t), y1 = x1 + d(t) + n1(t), y2 = x2 + n2(t).
struct DoubleIntegratorScenario {
  std::string name;
  std::string description;
  Channel channel{Channel::kX};       ///< whose estimator parameters run on this plant
  double duration_s{60.0};            ///< (s), > 0
  double plant_step_s{1e-3};          ///< RK4 step of the plant (s), > 0
  double settle_after_s{10.0};        ///< metrics cover t >= settle_after_s (s)
  double position_tolerance_m{0.1};   ///< band of |xh1 - x1| for the settling time (m)
  double uncertainty_tolerance{0.1};  ///< band of |xh4 - sigma| for its settling time (m/s^2)
  double x1_initial_m{0.0};
  double x2_initial_m_per_s{0.0};
  EstimatorStart estimator_start{EstimatorStart::kZero};
  SignalSpec known_input;                  ///< h(t) (m/s^2)
  SignalSpec uncertainty;                  ///< sigma(t) (m/s^2)
  MeasurementErrorSpec measurement_error;  ///< d(t) (m)
  SensorSpec position_sensor;              ///< gives y1 (m)
  SensorSpec velocity_sensor;              ///< gives y2 (m/s)
  /// The Kalman-filter baseline, run beside the estimators on the same readings when set.
  std::optional<KalmanBaselineParams> baseline;
  /// The numbers given as distributions: each run draws them from its seed (uncertain.hpp);
  /// the fields hold their nominal values. Empty: every run simulates the values above.
  std::vector<UncertainNumber> uncertain;

  friend bool operator==(const DoubleIntegratorScenario&,
                         const DoubleIntegratorScenario&) = default;
};

}  // namespace decotune
