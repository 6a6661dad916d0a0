#pragma once
// JSON documents of the command line. nlohmann::json stays inside the app.

#include <nlohmann/json.hpp>

#include "decotune/engine/flight.hpp"
#include "decotune/engine/simulator.hpp"

namespace decotune::cli {

/// A number for a JSON document: NaN and infinities become null, since JSON has no numbers for
/// them.
nlohmann::json json_number(double v);

/// {"position_error_rms", "position_error_max", "velocity_error_rms", ...}: every figure of
/// Metrics, errors in the channel's units, settling times in s (null when not settled), and
/// "baseline_position_error_rms" etc. beside them when the scenario runs the Kalman baseline.
nlohmann::json to_json(const Metrics& m);

/// The figures of a flight: {"position_error_rms", "position_error_max" (|p_hat - p|, m),
/// "uncertainty_error_rms", "uncertainty_error_max" (|delta_hat_p - delta_p|, N),
/// "baseline_position_error_rms", "baseline_position_error_max" (|p_kf - p|, m; null when the
/// baseline does not run), "gps_error_rms", "gps_error_max" (|y1 - p|, m), "tracking_error_rms",
/// "tracking_error_max" (|p - p_d|, m), "saturated_steps", "position_settling_time_s" (s, null
/// when not settled), "samples" (control steps measured), "channels": {"x": {"estimate_error_rms",
/// "estimate_error_max", "rate_error_rms", "measurement_error_rms", "uncertainty_error_rms" and,
/// for x, y, z, "baseline_error_rms"}, ..., "phi": {...}}}, each channel in its own units (m, rad;
/// m/s, rad/s; N, N m). NaN (nothing measured) is null.
nlohmann::json to_json(const FlightMetrics& m);

}  // namespace decotune::cli
