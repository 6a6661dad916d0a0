#pragma once
// Presets: the YAML files that hold a parameter set (estimators per channel, discretisation,
// sample period, control gains) and a scenario, and the code that reads, validates and writes
// them. Built-in presets and scenarios are compiled into the library and found by name; anything
// else is read from a path.
//
// The loader refuses what cannot be simulated or tuned (malformed YAML, wrong types, NaN/Inf,
// non-positive periods and durations, eps <= 0, unknown keys, a tuning spec that
// TuningSpec::is_valid refuses) with a PresetError naming the file, line, field and what was
// expected. The paper's design rules (k > 0, alpha and eps in
// (0, 1), no oscillation, ...) are left to `decotune check`.

#include <filesystem>
#include <stdexcept>
#include <string>
#include <string_view>
#include <variant>
#include <vector>

#include "decotune/engine/flight.hpp"
#include "decotune/engine/parameters.hpp"
#include "decotune/engine/scenario.hpp"
#include "decotune/tuning/problem.hpp"

namespace decotune::presets {

/// A scenario of either plant: a scenario file's `plant` says which (`double-integrator`, the
/// default, or `quadrotor`); the alternatives are in that order.
using Scenario = std::variant<DoubleIntegratorScenario, QuadrotorScenario>;

/// A preset as the tools use it.
struct Preset {
  std::string name;
  std::string description;
  EstimatorSet estimators;
  ControlGains control;
  /// What `decotune check` holds the set to beside the paper's rules.
  DesignTolerances tolerances;
  /// The preset's default scenario, resolved: a built-in (or file) scenario with the preset's
  /// overrides applied (they are of the base's plant). `decotune simulate --scenario S`
  /// replaces it.
  Scenario scenario;
  /// What `decotune tune` searches and how (the `tuning:` section); TuningSpec's defaults when
  /// the file has none.
  tuning::TuningSpec tuning;
  friend bool operator==(const Preset&, const Preset&) = default;
};

/// A file that cannot be used. what() is the whole message:
///   "<file>:<line>:<column>: <field>: expected <expectation>[, got <value>][ (did you mean 'x'?)]"
/// (line and column are 1-based and omitted when unknown).
class PresetError : public std::runtime_error {
 public:
  PresetError(std::string file, int line, int column, std::string field, std::string message);
  [[nodiscard]] const std::string& file() const noexcept { return file_; }
  [[nodiscard]] int line() const noexcept { return line_; }
  [[nodiscard]] int column() const noexcept { return column_; }
  [[nodiscard]] const std::string& field() const noexcept { return field_; }

 private:
  std::string file_;
  int line_;
  int column_;
  std::string field_;
};

/// The most Monte-Carlo seeds of either set (tuning.seeds.training, .validation) a preset may
/// ask for; more is refused on load. Every seed is held in memory and runs every evaluation:
/// two billion, which the integer field holds, would ask for 16 GB before the first run.
inline constexpr int kMaxSeedCount = 100000;

/// Loads a built-in preset by name ("paper") or a preset file by path. Throws PresetError.
Preset load_preset(std::string_view name_or_path);
/// Parses preset YAML text; `source` names it in messages and, unless it is "builtin:<name>",
/// is the path a relative `scenario.base` is resolved against (its folder). Throws PresetError.
Preset parse_preset(std::string_view yaml, std::string_view source);

/// Loads a built-in scenario by name ("step", "gps-large-error", "paper-flight",
/// "paper-uncertainty") or a scenario file by path. Throws PresetError.
Scenario load_scenario(std::string_view name_or_path);
/// Parses scenario YAML text of either plant; `source` names it in messages. Throws PresetError.
Scenario parse_scenario(std::string_view yaml, std::string_view source);

/// A scenario a tuning section's lists name, as the tuner is given it.
struct ListedScenario {
  /// The scenario's name, with the numbers the entry fixes:
  /// "gps-large-error (velocity_sensor.bias = 0.005)".
  std::string name;
  Scenario scenario;
};
/// The scenario of an entry of `tuning.scenarios`: loaded as load_scenario() does (a file entry
/// holds an absolute path once read from a preset), each number of `set` fixed at its value and
/// taken out of the scenario's uncertain numbers. Throws PresetError naming the entry's
/// scenario, the field path and what was expected.
ListedScenario load_listed_scenario(const tuning::ScenarioRef& ref);
/// The lists a tune on `tuned_on` uses: the spec's, or where it gives none (std::nullopt) the
/// defaults. Training: none, but paper-uncertainty for a flight without an uncertainty Delta
/// (its observer has something to estimate). Validation: paper-flight for an open-loop
/// scenario; for a flight, gps-large-error and, unless tuned on it, paper-flight.
std::vector<tuning::ScenarioRef> training_scenarios(const tuning::TuningSpec& spec,
                                                    const Scenario& tuned_on);
std::vector<tuning::ScenarioRef> validation_scenarios(const tuning::TuningSpec& spec,
                                                      const Scenario& tuned_on);

/// YAML text that parse_preset() turns back into the same Preset (doubles written to round-trip).
/// A component or noise model is written with the fields its type uses only: fields it does
/// not use read back as their defaults, as they are in every parsed preset.
std::string to_yaml(const Preset& preset);
/// YAML text that parse_scenario() turns back into the same scenario (every field written).
std::string to_yaml(const DoubleIntegratorScenario& scenario);
std::string to_yaml(const QuadrotorScenario& scenario);
std::string to_yaml(const Scenario& scenario);

/// The plant of a scenario as its file names it: "double-integrator" or "quadrotor".
std::string_view plant_name(const Scenario& scenario) noexcept;
/// The name of a scenario of either plant.
const std::string& scenario_name(const Scenario& scenario) noexcept;

/// Writes `text` to `path` atomically: a temporary file in the same folder, then a rename, so a
/// failure leaves no partial file. Throws std::runtime_error naming the path.
void write_file_atomic(const std::filesystem::path& path, std::string_view text);

std::vector<std::string> builtin_preset_names();
std::vector<std::string> builtin_scenario_names();

/// The candidate closest to `word` by edit distance, or "" when none is close enough to be a
/// plausible typo (distance <= max(1, |word| / 3)).
std::string did_you_mean(std::string_view word, const std::vector<std::string>& candidates);

}  // namespace decotune::presets
