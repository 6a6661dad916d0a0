#pragma once
// A sampled sensor: it reads its true value plus error and noise at its own rate, holds the
// reading between samples (zero-order hold), and during an outage holds the last valid reading
// (the paper's GPS: "the most recent valid readings from GPS are taken").

#include "decotune/engine/noise.hpp"
#include "decotune/engine/random.hpp"

namespace decotune {

/// Outages: at each sample that is not in an outage, one starts with probability
/// `probability`; its length is exponential with mean `mean_duration_s`.
struct DropoutSpec {
  double probability{0.0};      ///< per sample, in [0, 1]
  double mean_duration_s{1.0};  ///< (s), > 0
  friend bool operator==(const DropoutSpec&, const DropoutSpec&) = default;
};

struct SensorSpec {
  double rate_hz{100.0};  ///< sample rate (Hz), > 0
  double bias{0.0};       ///< constant offset added to every reading (units of the reading)
  NoiseModel noise;
  DropoutSpec dropout;
  friend bool operator==(const SensorSpec&, const SensorSpec&) = default;
};

/// The runtime of one sensor. sample() is called at the sensor's sample times, in order.
class SampledSensor {
 public:
  SampledSensor(const SensorSpec& spec, Rng noise_rng, Rng dropout_rng) noexcept
      : spec_(spec), noise_rng_(noise_rng), dropout_rng_(dropout_rng) {}

  /// Takes the sample at time t of `true_value` (already including any large error d). The
  /// first sample is always valid. Returns the reading now held.
  double sample(double t, double true_value) noexcept {
    if (has_reading_ && in_outage(t)) return reading_;
    reading_ = true_value + spec_.bias + decotune::sample(spec_.noise, noise_rng_);
    has_reading_ = true;
    return reading_;
  }

  [[nodiscard]] double reading() const noexcept { return reading_; }
  [[nodiscard]] double period_s() const noexcept { return 1.0 / spec_.rate_hz; }
  /// Whether the last sample() fell in an outage.
  [[nodiscard]] bool in_dropout() const noexcept { return dropped_; }

 private:
  bool in_outage(double t) noexcept {
    if (t < outage_end_s_) return dropped_ = true;
    dropped_ = false;
    if (spec_.dropout.probability > 0.0 && dropout_rng_.uniform() < spec_.dropout.probability) {
      outage_end_s_ = t + dropout_rng_.exponential(spec_.dropout.mean_duration_s);
      dropped_ = true;
    }
    return dropped_;
  }

  SensorSpec spec_;
  Rng noise_rng_;
  Rng dropout_rng_;
  double reading_{0.0};
  double outage_end_s_{-1.0};
  bool has_reading_{false};
  bool dropped_{false};
};

}  // namespace decotune
