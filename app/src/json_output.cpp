#include "json_output.hpp"

namespace decotune::cli {

namespace {
nlohmann::json optional_seconds(const std::optional<double>& t) {
  return t ? nlohmann::json(*t) : nlohmann::json(nullptr);
}
}  // namespace

nlohmann::json to_json(const Metrics& m) {
  return {
      {"position_error_rms", m.position_error.rms()},
      {"position_error_max", m.position_error.max_abs()},
      {"velocity_error_rms", m.velocity_error.rms()},
      {"velocity_error_max", m.velocity_error.max_abs()},
      {"observer_velocity_error_rms", m.observer_velocity_error.rms()},
      {"uncertainty_error_rms", m.uncertainty_error.rms()},
      {"uncertainty_error_max", m.uncertainty_error.max_abs()},
      {"measurement_error_rms", m.measurement_error.rms()},
      {"measurement_error_max", m.measurement_error.max_abs()},
      {"velocity_measurement_error_rms", m.velocity_measurement_error.rms()},
      {"position_settling_time_s", optional_seconds(m.position_settling_time_s)},
      {"uncertainty_settling_time_s", optional_seconds(m.uncertainty_settling_time_s)},
      {"samples", m.position_error.count()},
  };
}

}  // namespace decotune::cli
