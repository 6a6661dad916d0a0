#include "json_output.hpp"

#include <cmath>

namespace decotune::cli {

namespace {
nlohmann::json optional_seconds(const std::optional<double>& t) {
  return t ? nlohmann::json(*t) : nlohmann::json(nullptr);
}

}  // namespace

nlohmann::json json_number(double v) {
  return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr);
}

nlohmann::json to_json(const Metrics& m) {
  nlohmann::json doc = {
      {"position_error_rms", json_number(m.position_error.rms())},
      {"position_error_max", json_number(m.position_error.max_abs())},
      {"velocity_error_rms", json_number(m.velocity_error.rms())},
      {"velocity_error_max", json_number(m.velocity_error.max_abs())},
      {"observer_velocity_error_rms", json_number(m.observer_velocity_error.rms())},
      {"observer_velocity_error_max", json_number(m.observer_velocity_error.max_abs())},
      {"uncertainty_error_rms", json_number(m.uncertainty_error.rms())},
      {"uncertainty_error_max", json_number(m.uncertainty_error.max_abs())},
      {"measurement_error_rms", json_number(m.measurement_error.rms())},
      {"measurement_error_max", json_number(m.measurement_error.max_abs())},
      {"velocity_measurement_error_rms", json_number(m.velocity_measurement_error.rms())},
      {"velocity_measurement_error_max", json_number(m.velocity_measurement_error.max_abs())},
      {"position_settling_time_s", optional_seconds(m.position_settling_time_s)},
      {"uncertainty_settling_time_s", optional_seconds(m.uncertainty_settling_time_s)},
      {"samples", m.position_error.count()},
  };
  if (m.baseline_position_error.count() > 0) {
    doc["baseline_position_error_rms"] = json_number(m.baseline_position_error.rms());
    doc["baseline_position_error_max"] = json_number(m.baseline_position_error.max_abs());
    doc["baseline_velocity_error_rms"] = json_number(m.baseline_velocity_error.rms());
    doc["baseline_velocity_error_max"] = json_number(m.baseline_velocity_error.max_abs());
  }
  return doc;
}

nlohmann::json to_json(const FlightMetrics& m) {
  nlohmann::json channels = nlohmann::json::object();
  for (Channel c : kAllChannels) {
    const auto i = static_cast<std::size_t>(c);
    nlohmann::json ch = {
        {"estimate_error_rms", json_number(m.estimate_error[i].rms())},
        {"estimate_error_max", json_number(m.estimate_error[i].max_abs())},
        {"rate_error_rms", json_number(m.rate_error[i].rms())},
        {"measurement_error_rms", json_number(m.measurement_error[i].rms())},
        {"uncertainty_error_rms", json_number(m.uncertainty_error[i].rms())},
    };
    if (i < m.baseline_error.size())
      ch["baseline_error_rms"] = json_number(m.baseline_error[i].rms());
    channels[std::string(to_string(c))] = std::move(ch);
  }
  return {
      {"position_error_rms", json_number(m.position_error.rms())},
      {"position_error_max", json_number(m.position_error.max_abs())},
      {"uncertainty_error_rms", json_number(m.uncertainty_norm_error.rms())},
      {"uncertainty_error_max", json_number(m.uncertainty_norm_error.max_abs())},
      {"baseline_position_error_rms", json_number(m.baseline_position_error.rms())},
      {"baseline_position_error_max", json_number(m.baseline_position_error.max_abs())},
      {"gps_error_rms", json_number(m.gps_error.rms())},
      {"gps_error_max", json_number(m.gps_error.max_abs())},
      {"tracking_error_rms", json_number(m.tracking_error.rms())},
      {"tracking_error_max", json_number(m.tracking_error.max_abs())},
      {"saturated_steps", m.saturated_steps},
      {"position_settling_time_s", optional_seconds(m.position_settling_time_s)},
      {"samples", m.position_error.count()},
      {"channels", std::move(channels)},
  };
}

}  // namespace decotune::cli
