#include "json_output.hpp"

#include <cmath>

namespace decotune::cli {

namespace {
nlohmann::json optional_seconds(const std::optional<double>& t) {
  return t ? nlohmann::json(*t) : nlohmann::json(nullptr);
}

/// NaN (no samples) becomes null: JSON has no NaN.
nlohmann::json number(double v) {
  return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr);
}
}  // namespace

nlohmann::json to_json(const Metrics& m) {
  nlohmann::json doc = {
      {"position_error_rms", number(m.position_error.rms())},
      {"position_error_max", number(m.position_error.max_abs())},
      {"velocity_error_rms", number(m.velocity_error.rms())},
      {"velocity_error_max", number(m.velocity_error.max_abs())},
      {"observer_velocity_error_rms", number(m.observer_velocity_error.rms())},
      {"observer_velocity_error_max", number(m.observer_velocity_error.max_abs())},
      {"uncertainty_error_rms", number(m.uncertainty_error.rms())},
      {"uncertainty_error_max", number(m.uncertainty_error.max_abs())},
      {"measurement_error_rms", number(m.measurement_error.rms())},
      {"measurement_error_max", number(m.measurement_error.max_abs())},
      {"velocity_measurement_error_rms", number(m.velocity_measurement_error.rms())},
      {"velocity_measurement_error_max", number(m.velocity_measurement_error.max_abs())},
      {"position_settling_time_s", optional_seconds(m.position_settling_time_s)},
      {"uncertainty_settling_time_s", optional_seconds(m.uncertainty_settling_time_s)},
      {"samples", m.position_error.count()},
  };
  if (m.baseline_position_error.count() > 0) {
    doc["baseline_position_error_rms"] = number(m.baseline_position_error.rms());
    doc["baseline_position_error_max"] = number(m.baseline_position_error.max_abs());
    doc["baseline_velocity_error_rms"] = number(m.baseline_velocity_error.rms());
    doc["baseline_velocity_error_max"] = number(m.baseline_velocity_error.max_abs());
  }
  return doc;
}

}  // namespace decotune::cli
