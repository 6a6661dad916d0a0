#pragma once
// JSON documents of the command line. nlohmann::json stays inside the app.

#include <nlohmann/json.hpp>

#include "decotune/engine/simulator.hpp"

namespace decotune::cli {

/// {"position_error_rms", "position_error_max", "velocity_error_rms", ...}: every figure of
/// Metrics, errors in the channel's units, settling times in s (null when not settled), and
/// "baseline_position_error_rms" etc. beside them when the scenario runs the Kalman baseline.
nlohmann::json to_json(const Metrics& m);

}  // namespace decotune::cli
