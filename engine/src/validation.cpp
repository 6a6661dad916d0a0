#include "validation.hpp"

#include <cmath>
#include <cstddef>
#include <sstream>
#include <stdexcept>

#include "decotune/engine/simulator.hpp"

namespace decotune::detail {

bool positive_finite(double v) noexcept { return std::isfinite(v) && v > 0.0; }

std::string text(double v) {
  std::ostringstream out;
  out << v;
  return out.str();
}

bool valid_sensor(const SensorSpec& s, const std::string& n, std::string* why) {
  if (!positive_finite(s.rate_hz)) return fail(why, n + ".rate_hz must be a finite number > 0");
  if (!std::isfinite(s.bias)) return fail(why, n + ".bias must be a finite number");
  const auto& z = s.noise;
  for (double v : {z.std, z.scale, z.outlier_std}) {
    if (!std::isfinite(v) || v < 0.0) {
      return fail(why, n + ".noise: std, scale and outlier_std must be finite and >= 0");
    }
  }
  if (z.kind == NoiseKind::kStudentT && !positive_finite(z.dof)) {
    return fail(why, n + ".noise.dof must be a finite number > 0");
  }
  if (!(z.outlier_probability >= 0.0 && z.outlier_probability <= 1.0)) {
    return fail(why, n + ".noise.outlier_probability must lie in [0, 1]");
  }
  if (!(s.dropout.probability >= 0.0 && s.dropout.probability <= 1.0)) {
    return fail(why, n + ".dropout.probability must lie in [0, 1]");
  }
  if (!positive_finite(s.dropout.mean_duration_s)) {
    return fail(why, n + ".dropout.mean_duration_s must be a finite number > 0");
  }
  return true;
}

bool valid_measurement_error(const MeasurementErrorSpec& e, const std::string& n,
                             std::string* why) {
  if (!std::isfinite(e.bound_m) || e.bound_m < 0.0) {
    return fail(why, n + ".bound_m must be a finite number >= 0");
  }
  if (!e.components.empty() && e.bound_m == 0.0) {
    return fail(why, n +
                         ".bound_m must be > 0 when components are given (it is L_d, the "
                         "bound |d| is clamped to; 0 would clamp every error to zero)");
  }
  for (const auto& c : e.components) {
    if (c.kind == ErrorComponent::Kind::kGaussMarkov && !positive_finite(c.tau_s)) {
      return fail(why, n + ": gauss-markov tau_s must be a finite number > 0");
    }
    if (c.kind == ErrorComponent::Kind::kJumps && (!std::isfinite(c.rate_hz) || c.rate_hz < 0.0)) {
      return fail(why, n + ": jumps rate_hz must be a finite number >= 0");
    }
  }
  return true;
}

bool valid_signals(std::initializer_list<const SignalSpec*> signals, const std::string& what,
                   std::string* why) {
  std::size_t sines = 0;
  for (const SignalSpec* sig : signals) {
    for (const auto& c : sig->components) {
      if (c.kind == SignalComponent::Kind::kRandom && (c.count < 1 || c.count > 4096)) {
        return fail(why, "random signal count must lie in [1, 4096]");
      }
      sines += c.kind == SignalComponent::Kind::kRandom ? static_cast<std::size_t>(c.count) : 1;
    }
  }
  if (sines > kMaxSignalTerms) {
    return fail(why, what + " have " + std::to_string(sines) +
                         " terms (sines count individually); at most " +
                         std::to_string(kMaxSignalTerms) + " are simulated");
  }
  return true;
}

double checked_duration(double duration_s, double events_per_s, int trace_decimation) {
  if (!positive_finite(duration_s)) {
    throw std::invalid_argument("duration_s must be a finite number > 0");
  }
  const double events = duration_s * events_per_s;
  if (!(events <= kMaxSimulationEvents)) {
    throw std::invalid_argument(
        "duration_s, plant_step_s, the sensor rates and sample_period_s ask for " + text(events) +
        " plant steps and samples; at most " + text(kMaxSimulationEvents) +
        " are simulated (shorten the run or coarsen a rate)");
  }
  if (trace_decimation < 1) throw std::invalid_argument("trace decimation must be >= 1");
  return duration_s;
}

}  // namespace decotune::detail
