#pragma once
// Shared by the engine's is_valid() checks.
#include <initializer_list>
#include <string>
#include <utility>

#include "decotune/engine/sensors.hpp"
#include "decotune/engine/signals.hpp"

namespace decotune::detail {

/// Writes `text` to *why when why is given; returns false, so a check reads
/// `if (bad) return fail(why, "field must be ...");`.
inline bool fail(std::string* why, std::string text) {
  if (why) *why = std::move(text);
  return false;
}

bool positive_finite(double v) noexcept;
/// The shortest text that reads back as v (for messages).
std::string text(double v);

/// A sensor spec that can be sampled; messages name `name`.field.
bool valid_sensor(const SensorSpec& s, const std::string& name, std::string* why);
/// A large-error spec that can be evaluated; messages name `name`.field.
bool valid_measurement_error(const MeasurementErrorSpec& e, const std::string& name,
                             std::string* why);
/// Signals that can be evaluated, with at most kMaxSignalTerms sines among them (`what` names
/// them in the message).
bool valid_signals(std::initializer_list<const SignalSpec*> signals, const std::string& what,
                   std::string* why);

/// The duration of a run, checked, with the work it asks for (events_per_s of it, plant steps
/// plus samples) checked against kMaxSimulationEvents and the trace decimation against 1.
/// Throws std::invalid_argument naming the field.
double checked_duration(double duration_s, double events_per_s, int trace_decimation);

}  // namespace decotune::detail
