#include "decotune/engine/uncertain.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstddef>

#include "decotune/engine/flight.hpp"
#include "decotune/engine/random.hpp"
#include "decotune/engine/scenario.hpp"

namespace decotune {
namespace {

/// FNV-1a of the path: the stream a field draws from is a function of its path alone.
constexpr std::uint64_t path_hash(std::string_view path) noexcept {
  std::uint64_t h = 0xcbf29ce484222325ULL;
  for (const char c : path) {
    h ^= static_cast<unsigned char>(c);
    h *= 0x100000001b3ULL;
  }
  return h;
}

/// The first segment of `path` ("sensors" of "sensors.radar.bias", "uncertainty[0]" of
/// "uncertainty[0].amplitude"), removed from `path`.
std::string_view head(std::string_view& path) noexcept {
  const std::size_t dot = path.find('.');
  const std::string_view first = path.substr(0, dot);
  path = dot == std::string_view::npos ? std::string_view{} : path.substr(dot + 1);
  return first;
}

/// Splits "name[3]" into "name" and 3; nullopt index when there is no subscript, or -1 when
/// the subscript is malformed.
std::string_view subscript(std::string_view segment, long& index) noexcept {
  index = -2;
  const std::size_t open = segment.find('[');
  if (open == std::string_view::npos || segment.back() != ']') return segment;
  const std::string_view digits = segment.substr(open + 1, segment.size() - open - 2);
  std::size_t value = 0;
  const auto [end, ec] = std::from_chars(digits.data(), digits.data() + digits.size(), value);
  index = (ec == std::errc() && end == digits.data() + digits.size() && !digits.empty())
              ? static_cast<long>(value)
              : -1;
  return segment.substr(0, open);
}

double* signal_field(SignalSpec& s, long index, std::string_view key) noexcept {
  if (index < 0 || static_cast<std::size_t>(index) >= s.components.size()) return nullptr;
  SignalComponent& c = s.components[static_cast<std::size_t>(index)];
  const std::pair<std::string_view, double SignalComponent::*> fields[] = {
      {"value", &SignalComponent::value},
      {"amplitude", &SignalComponent::amplitude},
      {"frequency_hz", &SignalComponent::frequency_hz},
      {"phase_rad", &SignalComponent::phase_rad},
      {"time_s", &SignalComponent::time_s},
      {"slope", &SignalComponent::slope},
      {"start_s", &SignalComponent::start_s},
      {"end_s", &SignalComponent::end_s},
      {"rms", &SignalComponent::rms},
      {"bandwidth_hz", &SignalComponent::bandwidth_hz}};
  for (const auto& [name, member] : fields) {
    if (name == key) return &(c.*member);
  }
  return nullptr;
}

double* error_field(MeasurementErrorSpec& e, std::string_view path) noexcept {
  const std::string_view first = head(path);
  long index = 0;
  const std::string_view name = subscript(first, index);
  if (name == "bound_m" && index == -2 && path.empty()) return &e.bound_m;
  if (name != "components" || index < 0) return nullptr;
  if (static_cast<std::size_t>(index) >= e.components.size()) return nullptr;
  ErrorComponent& c = e.components[static_cast<std::size_t>(index)];
  const std::pair<std::string_view, double ErrorComponent::*> fields[] = {
      {"value", &ErrorComponent::value},         {"time_s", &ErrorComponent::time_s},
      {"amplitude", &ErrorComponent::amplitude}, {"frequency_hz", &ErrorComponent::frequency_hz},
      {"phase_rad", &ErrorComponent::phase_rad}, {"rate_per_s", &ErrorComponent::rate_per_s},
      {"rate_hz", &ErrorComponent::rate_hz},     {"std", &ErrorComponent::std},
      {"tau_s", &ErrorComponent::tau_s}};
  for (const auto& [key, member] : fields) {
    if (key == path) return &(c.*member);
  }
  return nullptr;
}

double* sensor_field(SensorSpec& s, std::string_view path) noexcept {
  if (path == "bias") return &s.bias;
  if (path == "noise.std") return &s.noise.std;
  if (path == "noise.scale") return &s.noise.scale;
  if (path == "noise.dof") return &s.noise.dof;
  if (path == "noise.outlier_probability") return &s.noise.outlier_probability;
  if (path == "noise.outlier_std") return &s.noise.outlier_std;
  if (path == "dropout.probability") return &s.dropout.probability;
  if (path == "dropout.mean_duration_s") return &s.dropout.mean_duration_s;
  return nullptr;
}

/// "uncertainty[0].amplitude" and the like: a signal list's component field.
double* list_field(SignalSpec& s, std::string_view first, std::string_view rest,
                   std::string_view name) noexcept {
  long index = 0;
  if (subscript(first, index) != name || index < 0) return nullptr;
  return signal_field(s, index, rest);
}

template <class S>
DrawnValues draw_all(const S& s, std::uint64_t seed) {
  DrawnValues values;
  values.reserve(s.uncertain.size());
  for (const UncertainNumber& u : s.uncertain) {
    values.emplace_back(u.path, draw(u.distribution, seed, u.path));
  }
  return values;
}

template <class S>
S drawn_copy(const S& s, std::uint64_t seed) {
  S out = s;
  out.uncertain.clear();
  for (const UncertainNumber& u : s.uncertain) {
    if (double* field = uncertain_field(out, u.path)) *field = draw(u.distribution, seed, u.path);
  }
  return out;
}

// The fields are set from the distributions, not kept as loaded, since a caller may have changed
// a field after loading; the list is emptied so that no simulation of the copy draws.
template <class S>
S nominal_copy(const S& s) {
  S out = s;
  out.uncertain.clear();
  for (const UncertainNumber& u : s.uncertain) {
    if (double* field = uncertain_field(out, u.path)) *field = u.distribution.nominal();
  }
  return out;
}

template <class S>
bool check_all(const S& s, std::string* why) {
  S copy = s;
  for (std::size_t i = 0; i < s.uncertain.size(); ++i) {
    const UncertainNumber& u = s.uncertain[i];
    std::string reason;
    if (uncertain_field(copy, u.path) == nullptr) {
      if (why) *why = u.path + ": not a number of this scenario that may be uncertain";
      return false;
    }
    if (!u.distribution.is_valid(&reason)) {
      if (why) *why = u.path + ": " + reason;
      return false;
    }
    for (std::size_t j = 0; j < i; ++j) {
      if (s.uncertain[j].path == u.path) {
        if (why) *why = u.path + ": given two distributions";
        return false;
      }
    }
  }
  return true;
}

}  // namespace

std::string_view to_string(Distribution::Kind k) noexcept {
  switch (k) {
    case Distribution::Kind::kUniform:
      return "uniform";
    case Distribution::Kind::kNormal:
      return "normal";
    case Distribution::Kind::kLogUniform:
      return "log-uniform";
    case Distribution::Kind::kChoice:
      return "choice";
  }
  return "uniform";
}

double Distribution::lowest() const noexcept {
  switch (kind) {
    case Kind::kNormal:
      return min;
    case Kind::kChoice:
      return choices.empty() ? 0.0 : *std::min_element(choices.begin(), choices.end());
    case Kind::kUniform:
    case Kind::kLogUniform:
      break;
  }
  return a;
}

double Distribution::highest() const noexcept {
  switch (kind) {
    case Kind::kNormal:
      return max;
    case Kind::kChoice:
      return choices.empty() ? 0.0 : *std::max_element(choices.begin(), choices.end());
    case Kind::kUniform:
    case Kind::kLogUniform:
      break;
  }
  return b;
}

double Distribution::nominal() const noexcept {
  if (nominal_value) return *nominal_value;
  switch (kind) {
    case Kind::kUniform:
      return a + 0.5 * (b - a);
    case Kind::kNormal:
      return std::clamp(a, min, max);
    case Kind::kLogUniform:
      return std::clamp(std::sqrt(a) * std::sqrt(b), a, b);
    case Kind::kChoice:
      return choices.empty() ? 0.0 : choices.front();
  }
  return a;
}

bool Distribution::is_valid(std::string* why) const {
  const auto fail = [why](const char* reason) {
    if (why) *why = reason;
    return false;
  };
  // A given nominal value: finite and a value a draw can take.
  const auto nominal_ok = [&] {
    if (!nominal_value) return true;
    const double v = *nominal_value;
    if (!std::isfinite(v)) return fail("the nominal value must be finite");
    if (kind == Kind::kChoice) {
      if (std::find(choices.begin(), choices.end(), v) != choices.end()) return true;
      return fail("the nominal value must be one of the choices");
    }
    if (v < lowest() || v > highest()) {
      return fail("the nominal value must lie within the distribution's support");
    }
    return true;
  };
  switch (kind) {
    case Kind::kUniform:
      if (!std::isfinite(a) || !std::isfinite(b)) return fail("uniform bounds must be finite");
      if (a > b) return fail("uniform bounds must be in order (lower <= upper)");
      return nominal_ok();
    case Kind::kNormal:
      if (!std::isfinite(a) || !std::isfinite(b)) return fail("normal mean and std must be finite");
      if (b < 0.0) return fail("normal std must be >= 0");
      if (std::isnan(min) || std::isnan(max) || min > max) {
        return fail("normal truncation must be in order (min <= max)");
      }
      return nominal_ok();
    case Kind::kLogUniform:
      if (!std::isfinite(a) || !std::isfinite(b)) return fail("log-uniform bounds must be finite");
      if (a <= 0.0) return fail("log-uniform bounds must be > 0");
      if (a > b) return fail("log-uniform bounds must be in order (lower <= upper)");
      return nominal_ok();
    case Kind::kChoice:
      if (choices.empty()) return fail("a choice needs at least one value");
      for (const double c : choices) {
        if (!std::isfinite(c)) return fail("choice values must be finite");
      }
      return nominal_ok();
  }
  return fail("unknown distribution");
}

double draw(const Distribution& d, std::uint64_t seed, std::string_view path) noexcept {
  Rng rng(splitmix64(seed) ^ splitmix64(path_hash(path) ^ 0x6a09e667f3bcc909ULL));
  switch (d.kind) {
    case Distribution::Kind::kUniform:
      return std::clamp(d.a + (d.b - d.a) * rng.uniform(), d.a, d.b);
    case Distribution::Kind::kNormal: {
      // Truncation by rejection; a window so far in a tail that 10000 tries miss it gets the
      // mean clamped into the window.
      for (int i = 0; i < 10000; ++i) {
        const double x = d.a + d.b * rng.normal();
        if (x >= d.min && x <= d.max) return x;
      }
      return std::clamp(d.a, d.min, d.max);
    }
    case Distribution::Kind::kLogUniform: {
      const double la = std::log(d.a);
      const double lb = std::log(d.b);
      return std::clamp(std::exp(la + (lb - la) * rng.uniform()), d.a, d.b);
    }
    case Distribution::Kind::kChoice: {
      if (d.choices.empty()) return 0.0;
      const std::uint64_t n = d.choices.size();
      return d.choices[static_cast<std::size_t>(rng.next() % n)];
    }
  }
  return d.a;
}

double* uncertain_field(DoubleIntegratorScenario& s, std::string_view path) noexcept {
  const std::string_view first = head(path);
  if (first == "initial_state") {
    if (path == "x1_m") return &s.x1_initial_m;
    if (path == "x2_m_per_s") return &s.x2_initial_m_per_s;
    return nullptr;
  }
  if (first == "position_sensor") return sensor_field(s.position_sensor, path);
  if (first == "velocity_sensor") return sensor_field(s.velocity_sensor, path);
  if (first == "measurement_error") return error_field(s.measurement_error, path);
  if (first.starts_with("uncertainty["))
    return list_field(s.uncertainty, first, path, "uncertainty");
  if (first.starts_with("known_input["))
    return list_field(s.known_input, first, path, "known_input");
  return nullptr;
}

double* uncertain_field(QuadrotorScenario& s, std::string_view path) noexcept {
  const std::string_view first = head(path);
  if (first == "vehicle") {
    QuadrotorParams& v = s.vehicle;
    const std::pair<std::string_view, double QuadrotorParams::*> fields[] = {
        {"m", &QuadrotorParams::m},
        {"g", &QuadrotorParams::g},
        {"l", &QuadrotorParams::l},
        {"j_psi", &QuadrotorParams::j_psi},
        {"j_theta", &QuadrotorParams::j_theta},
        {"j_phi", &QuadrotorParams::j_phi},
        {"b", &QuadrotorParams::b},
        {"k", &QuadrotorParams::k},
        {"f_max", &QuadrotorParams::f_max},
        {"k_x", &QuadrotorParams::k_x},
        {"k_y", &QuadrotorParams::k_y},
        {"k_z", &QuadrotorParams::k_z},
        {"k_psi", &QuadrotorParams::k_psi},
        {"k_theta", &QuadrotorParams::k_theta},
        {"k_phi", &QuadrotorParams::k_phi}};
    for (const auto& [key, member] : fields) {
      if (key == path) return &(v.*member);
    }
    return nullptr;
  }
  if (first == "delta") {
    const std::string_view segment = head(path);
    long index = 0;
    const std::string_view name = subscript(segment, index);
    const std::string_view channels[] = {"x", "y", "z", "psi", "theta", "phi"};
    for (std::size_t c = 0; c < 6; ++c) {
      if (channels[c] == name && index >= 0) return signal_field(s.delta[c], index, path);
    }
    return nullptr;
  }
  if (first == "sensors") {
    FlightSensors& f = s.sensors;
    const std::string_view unit = head(path);
    if (unit == "gps") return sensor_field(f.gps, path);
    if (unit == "radar") return sensor_field(f.radar, path);
    if (unit == "imu") return sensor_field(f.imu, path);
    if (unit == "gyro") return sensor_field(f.gyro, path);
    if (unit == "gps_error") return error_field(f.gps_error, path);
    if (unit == "imu_error") return error_field(f.imu_error, path);
    if (unit == "imu_acceleration_coupling" && path.empty()) return &f.imu_acceleration_coupling;
    return nullptr;
  }
  return nullptr;
}

DrawnValues draw_values(const DoubleIntegratorScenario& s, std::uint64_t seed) {
  return draw_all(s, seed);
}
DrawnValues draw_values(const QuadrotorScenario& s, std::uint64_t seed) {
  return draw_all(s, seed);
}
DoubleIntegratorScenario drawn(const DoubleIntegratorScenario& s, std::uint64_t seed) {
  return drawn_copy(s, seed);
}
QuadrotorScenario drawn(const QuadrotorScenario& s, std::uint64_t seed) {
  return drawn_copy(s, seed);
}
DoubleIntegratorScenario nominal(const DoubleIntegratorScenario& s) { return nominal_copy(s); }
QuadrotorScenario nominal(const QuadrotorScenario& s) { return nominal_copy(s); }
bool uncertain_is_valid(const DoubleIntegratorScenario& s, std::string* why) {
  return check_all(s, why);
}
bool uncertain_is_valid(const QuadrotorScenario& s, std::string* why) { return check_all(s, why); }

}  // namespace decotune
