// Reading presets and scenarios: parse, check every field against the schema, resolve the
// scenario base, then run the engine's own checks.
#include <cmath>
#include <filesystem>
#include <string>
#include <vector>

#include "builtins.hpp"
#include "decotune/engine/simulator.hpp"
#include "decotune/presets/presets.hpp"
#include "schema.hpp"
#include "text_file.hpp"
#include "yaml_reader.hpp"

namespace decotune::presets {
namespace fs = std::filesystem;
using namespace detail;

namespace {

/// The names the engine gives `values` (its to_string), in the same order.
template <class E, std::size_t N>
std::array<std::string_view, N> enum_names(const std::array<E, N>& values) {
  std::array<std::string_view, N> names{};
  for (std::size_t i = 0; i < N; ++i) names[i] = decotune::to_string(values[i]);
  return names;
}

template <class E, std::size_t N>
E read_enum(const Value& v, std::string_view what, const std::array<E, N>& values) {
  return values[choice(v, what, enum_names(values))];
}

template <class E, std::size_t N>
std::string names_of(const std::array<E, N>& values) {
  return join(enum_names(values));
}

/// The keys of a typed map: "type" and then the number fields of its kind.
template <class Field>
std::vector<std::string_view> typed_keys(std::span<const Field> fields,
                                         std::string_view extra = {}) {
  std::vector<std::string_view> keys{"type"};
  for (const Field& f : fields) keys.push_back(f.key);
  if (!extra.empty()) keys.push_back(extra);
  return keys;
}

template <class T, class Field>
void read_fields(const Map& m, std::span<const Field> fields, T& target) {
  for (const Field& f : fields) {
    if (auto v = m.find(f.key)) target.*f.member = number(*v, f.range);
  }
}

// ---------------------------------------------------------------------------------------------
// Estimators

/// Reads a corrector or observer block onto `params`. `complete`: every value must be given
/// (the default block); otherwise the block overrides field by field (a channel's block).
template <class Params>
Params read_estimator(const Value& value, Params params, const EstimatorSchema<Params>& schema,
                      bool complete) {
  const Map m(value, schema.what, schema.keys);
  const auto& keys = schema.keys;
  const std::pair<double Params::*, Range> gains[] = {{schema.k_a, Range::kNonNegative},
                                                      {schema.k_b, Range::kNonNegative},
                                                      {schema.alpha, Range::kUnit}};
  for (std::size_t i = 0; i < 3; ++i) {
    if (auto v = m.find(keys[i])) {
      params.*gains[i].first = number(*v, gains[i].second);
    } else if (complete) {
      m.missing(keys[i],
                gains[i].second == Range::kUnit ? "a number in [0, 1]" : "a finite number >= 0");
    }
  }
  const std::optional<Value> eps = m.find(keys[3]);
  const std::optional<Value> inv_eps = m.find(keys[4]);
  const std::string either = std::string(keys[3]) + " or " + std::string(keys[4]);
  if (eps && inv_eps) {
    // Report at whichever comes second.
    const Value& second = eps->where().line > inv_eps->where().line ? *eps : *inv_eps;
    second.fail("either " + either, "both");
  }
  if (eps) {
    params.*schema.eps = number(*eps, Range::kPositive);
  } else if (inv_eps) {
    const double inverse = number(*inv_eps, Range::kPositive);
    const double e = 1.0 / inverse;
    if (!std::isfinite(e)) inv_eps->fail("a finite number > 0 whose reciprocal is finite");
    params.*schema.eps = e;
  } else if (complete) {
    m.missing(keys[3], either + " (a finite number > 0)");
  }
  return params;
}

EstimatorSet read_estimators(const Value& value) {
  const Map m(value, "estimator settings", kEstimatorKeys);
  EstimatorSet set;
  if (auto v = m.find("sample_period_s")) set.sample_period_s = number(*v, Range::kPositive);
  if (auto v = m.find("discretisation")) {
    set.discretisation = read_enum(*v, "a discretisation", kDiscretisations);
  }
  const CorrectorParams corrector = read_estimator(
      m.require("corrector", "a map of corrector parameters (k1, k2, alpha_c, eps_c or inv_eps_c)"),
      CorrectorParams{}, kCorrectorSchema, true);
  const ObserverParams observer = read_estimator(
      m.require("observer", "a map of observer parameters (k3, k4, alpha_o, eps_o or inv_eps_o)"),
      ObserverParams{}, kObserverSchema, true);
  set.channels.fill(ChannelEstimators{corrector, observer});

  if (auto v = m.find("channels")) {
    const Map channels(*v, "channels", enum_names(kAllChannels));
    for (const Map::Entry& e : channels.entries()) {
      ChannelEstimators& ch = set[*parse_channel(e.key)];  // the key was checked above
      const Map block(e.value, "channel overrides", kChannelOverrideKeys);
      if (auto c = block.find("corrector")) {
        ch.corrector = read_estimator(*c, ch.corrector, kCorrectorSchema, false);
      }
      if (auto o = block.find("observer")) {
        ch.observer = read_estimator(*o, ch.observer, kObserverSchema, false);
      }
    }
  }
  return set;
}

ControlGains read_control(const Value& value) {
  const Map m(value, "control gains", kControlKeys);
  ControlGains g;
  double ControlGains::*const members[] = {&ControlGains::kp1, &ControlGains::kp2,
                                           &ControlGains::ka1, &ControlGains::ka2};
  for (std::size_t i = 0; i < kControlKeys.size(); ++i) {
    if (auto v = m.find(kControlKeys[i])) g.*members[i] = number(*v, Range::kNonNegative);
  }
  return g;
}

DesignTolerances read_tolerances(const Value& value) {
  const Map m(value, "design tolerances", kToleranceKeys);
  DesignTolerances t;
  for (std::size_t i = 0; i < kToleranceKeys.size(); ++i) {
    if (auto v = m.find(kToleranceKeys[i])) t.*kToleranceMembers[i] = number(*v, Range::kPositive);
  }
  return t;
}

// ---------------------------------------------------------------------------------------------
// Scenarios

SignalComponent read_signal_component(const Value& value) {
  const Map m(value, "signal component fields");
  SignalComponent c;
  c.kind = read_enum(m.require("type", "a signal component type (" + names_of(kSignalKinds) + ")"),
                     "a signal component type", kSignalKinds);
  const auto fields = signal_fields(c.kind);
  const bool random = c.kind == SignalComponent::Kind::kRandom;
  const auto keys = typed_keys(fields, random ? kCountKey : std::string_view{});
  m.check_keys(keys, "the fields of a " + std::string(to_string(c.kind)) + " signal component");
  read_fields(m, fields, c);
  if (random) {
    if (auto v = m.find(kCountKey)) c.count = integer(*v, kMinCount, kMaxCount);
  }
  return c;
}

std::vector<SignalComponent> read_signal(const Value& value) {
  std::vector<SignalComponent> out;
  for (const Value& v : list(value, "signal components")) out.push_back(read_signal_component(v));
  return out;
}

ErrorComponent read_error_component(const Value& value) {
  const Map m(value, "measurement error component fields");
  ErrorComponent c;
  c.kind = read_enum(
      m.require("type", "a measurement error component type (" + names_of(kErrorKinds) + ")"),
      "a measurement error component type", kErrorKinds);
  const auto fields = error_fields(c.kind);
  m.check_keys(typed_keys(fields), "the fields of a " + std::string(to_string(c.kind)) +
                                       " measurement error component");
  read_fields(m, fields, c);
  return c;
}

/// Merges a noise map onto `noise`: `type` (if given) replaces the kind, then the given fields
/// replace theirs; fields the resulting kind does not use go back to their defaults, so two
/// models that behave alike compare equal.
void apply_noise(const Value& value, NoiseModel& noise) {
  const Map m(value, "noise fields");
  if (auto t = m.find("type")) noise.kind = read_enum(*t, "a noise type", kNoiseKinds);
  const auto fields = noise_fields(noise.kind);
  m.check_keys(typed_keys(fields),
               "the fields of noise type " + std::string(to_string(noise.kind)));
  NoiseModel merged;
  merged.kind = noise.kind;
  for (const NoiseField& f : fields) merged.*f.member = noise.*f.member;
  read_fields(m, fields, merged);
  noise = merged;
}

void apply_sensor(const Value& value, SensorSpec& sensor) {
  const Map m(value, "sensor fields", kSensorKeys);
  if (auto v = m.find("rate_hz")) sensor.rate_hz = number(*v, Range::kPositive);
  if (auto v = m.find("bias")) sensor.bias = number(*v, Range::kAny);
  if (auto v = m.find("noise")) apply_noise(*v, sensor.noise);
  if (auto v = m.find("dropout")) {
    const Map d(*v, "dropout fields", kDropoutKeys);
    if (auto p = d.find("probability")) sensor.dropout.probability = number(*p, Range::kUnit);
    if (auto p = d.find("mean_duration_s")) {
      sensor.dropout.mean_duration_s = number(*p, Range::kPositive);
    }
  }
}

/// Applies the scenario fields of `m` (whose keys the caller has checked) onto `s`: scalars are
/// replaced, lists replaced whole, maps merged field by field.
void apply_scenario(const Map& m, DoubleIntegratorScenario& s) {
  if (auto v = m.find("name")) s.name = text(*v);
  if (auto v = m.find("description")) s.description = text(*v);
  if (auto v = m.find("plant")) choice(*v, "a plant type", kPlantNames);
  if (auto v = m.find("channel")) s.channel = read_enum(*v, "a channel", kAllChannels);
  struct Scalar {
    std::string_view key;
    double DoubleIntegratorScenario::*member;
    Range range;
  };
  constexpr Scalar scalars[] = {
      {"duration_s", &DoubleIntegratorScenario::duration_s, Range::kPositive},
      {"plant_step_s", &DoubleIntegratorScenario::plant_step_s, Range::kPositive},
      {"settle_after_s", &DoubleIntegratorScenario::settle_after_s, Range::kNonNegative},
      {"position_tolerance_m", &DoubleIntegratorScenario::position_tolerance_m,
       Range::kNonNegative},
      {"uncertainty_tolerance", &DoubleIntegratorScenario::uncertainty_tolerance,
       Range::kNonNegative}};
  for (const Scalar& f : scalars) {
    if (auto v = m.find(f.key)) s.*f.member = number(*v, f.range);
  }
  if (auto v = m.find("initial_state")) {
    const Map init(*v, "initial state fields", kInitialStateKeys);
    if (auto x = init.find("x1_m")) s.x1_initial_m = number(*x, Range::kAny);
    if (auto x = init.find("x2_m_per_s")) s.x2_initial_m_per_s = number(*x, Range::kAny);
  }
  if (auto v = m.find("estimator_start")) {
    s.estimator_start = read_enum(*v, "an estimator start", kEstimatorStarts);
  }
  if (auto v = m.find("known_input")) s.known_input.components = read_signal(*v);
  if (auto v = m.find("uncertainty")) s.uncertainty.components = read_signal(*v);
  if (auto v = m.find("measurement_error")) {
    const Map e(*v, "measurement error fields", kMeasurementErrorKeys);
    if (auto b = e.find("bound_m")) s.measurement_error.bound_m = number(*b, Range::kNonNegative);
    if (auto c = e.find("components")) {
      std::vector<ErrorComponent> components;
      for (const Value& x : list(*c, "measurement error components")) {
        components.push_back(read_error_component(x));
      }
      s.measurement_error.components = std::move(components);
    }
  }
  if (auto v = m.find("position_sensor")) apply_sensor(*v, s.position_sensor);
  if (auto v = m.find("velocity_sensor")) apply_sensor(*v, s.velocity_sensor);
  if (auto v = m.find("baseline"); v && v->is_null()) {
    s.baseline.reset();  // `baseline: null` switches a base scenario's baseline off
  } else if (v) {
    const Map b(*v, "Kalman baseline fields", kBaselineKeys);
    KalmanBaselineParams k = s.baseline.value_or(KalmanBaselineParams{});
    if (auto x = b.find("position_std")) k.position_std = number(*x, Range::kPositive);
    if (auto x = b.find("velocity_std")) k.velocity_std = number(*x, Range::kPositive);
    if (auto x = b.find("acceleration_std")) k.acceleration_std = number(*x, Range::kPositive);
    if (auto x = b.find("estimate_velocity_bias")) {
      k.estimate_velocity_bias = choice(*x, "true or false", kYesNo) == 1;
    }
    if (auto x = b.find("velocity_bias_walk")) {
      k.velocity_bias_walk = number(*x, Range::kNonNegative);
    }
    s.baseline = k;
  }
}

/// The engine's own check of a scenario, reported at `at` (the scenario's map). The schema
/// checks above refuse everything it refuses, so this is a guard against the two drifting
/// apart: its message names the field as the engine does.
void check_engine(const Value& at, std::string_view prefix, const DoubleIntegratorScenario& s) {
  std::string why;
  if (is_valid(s, &why)) return;
  // The engine's messages start with the field ("duration_s must be ...").
  std::string field(prefix);
  const std::string head = why.substr(0, why.find_first_of(" :"));
  const std::string top = head.substr(0, head.find('.'));
  for (std::string_view k : kScenarioKeys) {
    if (k == top) field = field.empty() ? head : field + "." + head;
  }
  throw PresetError(at.source(), at.where().line, at.where().column, field,
                    "expected a scenario the simulator accepts, got one it refuses (" + why + ")");
}

template <class Params>
void check_engine(const Value& at, const std::string& field, const Params& p) {
  std::string why;
  if (p.is_valid(&why)) return;
  throw PresetError(at.source(), at.where().line, at.where().column, field,
                    "expected parameters the estimator accepts, got ones it refuses (" + why + ")");
}

std::string builtin_or_file(std::string_view kind, const std::vector<std::string>& names) {
  std::string list;
  for (const std::string& n : names) list += (list.empty() ? "" : ", ") + n;
  return "a built-in " + std::string(kind) + " name (" + list + ") or a readable YAML file";
}

/// The folder relative paths in `source` are resolved against ("" for built-ins: the current
/// directory).
fs::path folder_of(std::string_view source) {
  if (source.starts_with(kBuiltinPrefix)) return {};
  return fs::path(source).parent_path();
}

/// The scenario a preset's `base` names; problems finding it are reported at `at`.
DoubleIntegratorScenario resolve_base(const Value& at, const std::string& base,
                                      const fs::path& folder) {
  if (auto text = builtin_text(kScenarioKind, base)) {
    return parse_scenario(*text, std::string(kBuiltinPrefix) + base);
  }
  fs::path path(base);
  if (path.is_relative() && !folder.empty()) path = folder / path;
  const TextFile file =
      base.empty() ? TextFile{std::nullopt, "an empty name"} : read_text_file(path);
  const std::vector<std::string> names = builtin_scenario_names();
  if (!file.text) {
    at.fail(builtin_or_file(kScenarioKind, names), describe(at.node()) + ", " + file.problem,
            did_you_mean(base, names));
  }
  return parse_scenario(*file.text, path.string());
}

[[noreturn]] void empty_document(const Value& root, std::string_view what) {
  root.fail("a map of " + std::string(what), "an empty document");
}

// yaml-cpp may throw from any node access; no yaml-cpp exception leaves the library.
template <class F>
auto guarded(const std::string& source, F&& read) {
  try {
    return read();
  } catch (const YAML::Exception& e) {
    const Where w{e.mark.line >= 0 ? e.mark.line + 1 : 0,
                  e.mark.column >= 0 ? e.mark.column + 1 : 0};
    throw PresetError(source, w.line, w.column, "",
                      "expected YAML the reader can use, got an error: " + printable(e.msg));
  }
}

Preset read_preset(const std::string& source, std::string_view yaml) {
  const YAML::Node document = parse_document(yaml, source);
  const Value root = root_value(&source, document);
  if (root.is_null()) empty_document(root, "preset fields (" + join(kPresetKeys) + ")");
  const Map top(root, "preset fields", kPresetKeys);

  Preset p;
  if (auto v = top.find("name")) p.name = text(*v);
  if (auto v = top.find("description")) p.description = text(*v);
  const Value estimators =
      top.require("estimators", "a map of estimator settings (" + join(kEstimatorKeys) + ")");
  p.estimators = read_estimators(estimators);
  for (Channel c : kAllChannels) {
    const std::string at = "estimators.channels." + std::string(to_string(c));
    check_engine(estimators, at + ".corrector", p.estimators[c].corrector);
    check_engine(estimators, at + ".observer", p.estimators[c].observer);
  }
  if (auto v = top.find("control")) p.control = read_control(*v);
  if (auto v = top.find("tolerances")) p.tolerances = read_tolerances(*v);

  const std::optional<Value> block = top.find("scenario");
  std::string base(kDefaultScenario);
  std::optional<Map> overrides;
  std::optional<Value> base_value;
  if (block) {
    overrides.emplace(*block, "scenario fields", kScenarioOverrideKeys);
    base_value = overrides->find("base");
    if (base_value) {
      if (!base_value->node().IsScalar()) {
        base_value->fail(builtin_or_file(kScenarioKind, builtin_scenario_names()));
      }
      base = text(*base_value);
    }
  }
  const Value& at = base_value ? *base_value : block ? *block : root;
  p.scenario = resolve_base(at, base, folder_of(source));
  if (overrides) {
    apply_scenario(*overrides, p.scenario);
    check_engine(*block, "scenario", p.scenario);
  }
  return p;
}

DoubleIntegratorScenario read_scenario(const std::string& source, std::string_view yaml) {
  const YAML::Node document = parse_document(yaml, source);
  const Value root = root_value(&source, document);
  if (root.is_null()) empty_document(root, "scenario fields (" + join(kScenarioKeys) + ")");
  const Map top(root, "scenario fields", kScenarioKeys);
  DoubleIntegratorScenario s;
  apply_scenario(top, s);
  check_engine(root, "", s);
  return s;
}

/// A built-in of `kind` by name, else the file at `name_or_path`, parsed by `parse`.
template <class Parse>
auto load_named(std::string_view kind, std::string_view name_or_path,
                const std::vector<std::string>& names, Parse parse) {
  const std::string name(name_or_path);
  if (auto text = builtin_text(kind, name)) {
    return parse(*text, std::string(kBuiltinPrefix) + name);
  }
  const TextFile file = read_text_file(name);
  if (!file.text) {
    const std::string suggestion = did_you_mean(name, names);
    throw PresetError(name, 0, 0, "",
                      "expected " + builtin_or_file(kind, names) + ", got " + file.problem +
                          (suggestion.empty() ? "" : " (did you mean '" + suggestion + "'?)"));
  }
  return parse(*file.text, name);
}

}  // namespace

Preset parse_preset(std::string_view yaml, std::string_view source) {
  const std::string name(source);
  return guarded(name, [&] { return read_preset(name, yaml); });
}

DoubleIntegratorScenario parse_scenario(std::string_view yaml, std::string_view source) {
  const std::string name(source);
  return guarded(name, [&] { return read_scenario(name, yaml); });
}

Preset load_preset(std::string_view name_or_path) {
  return load_named(
      kPresetKind, name_or_path, builtin_preset_names(),
      [](std::string_view text, std::string_view source) { return parse_preset(text, source); });
}

DoubleIntegratorScenario load_scenario(std::string_view name_or_path) {
  return load_named(
      kScenarioKind, name_or_path, builtin_scenario_names(),
      [](std::string_view text, std::string_view source) { return parse_scenario(text, source); });
}

}  // namespace decotune::presets
