#pragma once
// Scenario numbers that are not known exactly. A scenario may give any of its uncertain numbers
// (sensor biases and noise levels, large-error statistics, the initial state, uncertainty and
// Delta amplitudes, the vehicle's mass, inertia and drag) as a distribution instead of a value.
// Each Monte-Carlo run draws its own value of every such number from a generator derived from
// the run's seed and the number's field path alone, so a run's draws depend on its seed only:
// never on the thread count, the evaluation order or which other numbers are uncertain.

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace decotune {

struct DoubleIntegratorScenario;
struct QuadrotorScenario;

/// A distribution of one scenario number.
struct Distribution {
  enum class Kind {
    kUniform,     ///< uniform on [a, b], a <= b
    kNormal,      ///< mean a, standard deviation b >= 0, truncated to [min, max]
    kLogUniform,  ///< log-uniform on [a, b], 0 < a <= b
    kChoice,      ///< one of `choices`, each equally likely
  };
  Kind kind{Kind::kUniform};
  double a{0.0};
  double b{0.0};
  double min{-1e308};  ///< a normal's truncation (the others' support is [a, b] or the choices)
  double max{1e308};
  std::vector<double> choices;
  /// The value the tools that do not draw use, when the file gives one (`nominal:`, like the
  /// nominal value of a range of a parameter known within bounds); otherwise the distribution's
  /// own centre. Valid within [lowest(), highest()], for a choice one of the choices.
  std::optional<double> nominal_value;

  /// The smallest and largest values a draw can take.
  [[nodiscard]] double lowest() const noexcept;
  [[nodiscard]] double highest() const noexcept;
  /// The value the scenario holds for tools that read it without drawing (check, analyze):
  /// nominal_value when given, else a uniform's midpoint, a normal's mean (within its
  /// truncation), a log-uniform's geometric mean, a choice's first entry.
  [[nodiscard]] double nominal() const noexcept;
  /// Whether the parameters are usable (finite, bounds in order, std >= 0, log-uniform > 0,
  /// a non-empty choice, a nominal_value within the support); on failure writes the reason to
  /// *why.
  bool is_valid(std::string* why) const;

  friend bool operator==(const Distribution&, const Distribution&) = default;
};

/// "uniform", "normal", "log-uniform", "choice".
std::string_view to_string(Distribution::Kind k) noexcept;

/// One uncertain number of a scenario: its field path as the scenario file spells it
/// ("velocity_sensor.bias", "uncertainty[0].amplitude", "sensors.radar.noise.std") and its
/// distribution.
struct UncertainNumber {
  std::string path;
  Distribution distribution;
  friend bool operator==(const UncertainNumber&, const UncertainNumber&) = default;
};

/// The value run `seed` draws for the number at `path` (within [lowest(), highest()]).
double draw(const Distribution& d, std::uint64_t seed, std::string_view path) noexcept;

/// The number a field path names in the scenario, or nullptr when the path names none that
/// may be uncertain.
double* uncertain_field(DoubleIntegratorScenario& s, std::string_view path) noexcept;
double* uncertain_field(QuadrotorScenario& s, std::string_view path) noexcept;

/// The drawn values of run `seed`, in the order of the scenario's `uncertain` list.
using DrawnValues = std::vector<std::pair<std::string, double>>;
DrawnValues draw_values(const DoubleIntegratorScenario& s, std::uint64_t seed);
DrawnValues draw_values(const QuadrotorScenario& s, std::uint64_t seed);

/// The concrete scenario of run `seed`: every uncertain number replaced by its draw, the
/// `uncertain` list emptied. A scenario without distributions is returned unchanged.
DoubleIntegratorScenario drawn(const DoubleIntegratorScenario& s, std::uint64_t seed);
QuadrotorScenario drawn(const QuadrotorScenario& s, std::uint64_t seed);

/// The nominal scenario: every uncertain number at its distribution's nominal(), the
/// `uncertain` list emptied. What the tools that predict rather than draw (check, analyze)
/// describe, and so what `analyze --verify` measures them on.
DoubleIntegratorScenario nominal(const DoubleIntegratorScenario& s);
QuadrotorScenario nominal(const QuadrotorScenario& s);

/// Whether every path of `uncertain` names an uncertain field of `s` once and every
/// distribution is valid; on failure writes the reason to *why.
bool uncertain_is_valid(const DoubleIntegratorScenario& s, std::string* why);
bool uncertain_is_valid(const QuadrotorScenario& s, std::string* why);

}  // namespace decotune
