// Reading presets and scenarios: parse, check every field against the schema, resolve the
// scenario base, then run the engine's own checks.
#include <algorithm>
#include <charconv>
#include <cmath>
#include <filesystem>
#include <initializer_list>
#include <limits>
#include <optional>
#include <span>
#include <string>
#include <variant>
#include <vector>

#include "builtins.hpp"
#include "decotune/engine/simulator.hpp"
#include "decotune/engine/uncertain.hpp"
#include "decotune/presets/presets.hpp"
#include "schema.hpp"
#include "text_file.hpp"
#include "yaml_reader.hpp"

namespace decotune::presets {
namespace fs = std::filesystem;
using namespace detail;

namespace {

/// The names the engine or the tuning library gives `values` (the to_string of the enum's own
/// namespace), in the same order.
template <class E, std::size_t N>
std::array<std::string_view, N> enum_names(const std::array<E, N>& values) {
  std::array<std::string_view, N> names{};
  for (std::size_t i = 0; i < N; ++i) names[i] = to_string(values[i]);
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

// ---------------------------------------------------------------------------------------------
// Uncertain scenario numbers

/// Where the scenario being read collects its distributions: its `uncertain` list, and the
/// prefix of the document paths ("scenario." in a preset) that the scenario's own paths lack.
struct UncertainSink {
  std::vector<UncertainNumber>* list{nullptr};
  std::string prefix;
};
thread_local UncertainSink* current_sink = nullptr;

/// Collects the distributions read while it lives into `list` (nullptr: a number must be a
/// value, as outside a scenario).
class SinkScope {
 public:
  SinkScope(std::vector<UncertainNumber>* list, std::string prefix)
      : sink_{list, std::move(prefix)}, previous_(current_sink) {
    current_sink = list ? &sink_ : nullptr;
  }
  ~SinkScope() { current_sink = previous_; }
  SinkScope(const SinkScope&) = delete;
  SinkScope& operator=(const SinkScope&) = delete;

 private:
  UncertainSink sink_;
  UncertainSink* previous_;
};

std::string scenario_path(const Value& v) {
  const std::string& path = v.path();
  if (current_sink && path.starts_with(current_sink->prefix)) {
    return path.substr(current_sink->prefix.size());
  }
  return path;
}

/// Drops the distributions of `path` and of everything under it (`path.` and `path[`): a
/// value, a list or a map given anew replaces the base's.
void forget(const std::string& path) {
  if (!current_sink) return;
  std::erase_if(*current_sink->list, [&](const UncertainNumber& u) {
    return u.path == path || u.path.starts_with(path + ".") || u.path.starts_with(path + "[");
  });
}

inline constexpr std::array<std::string_view, 4> kDistributionKeys{"uniform", "normal",
                                                                   "log-uniform", "choice"};
/// The keys a distribution's map may hold: one distribution and, optionally, its nominal value.
inline constexpr std::string_view kNominalKey = "nominal";
inline constexpr std::array<std::string_view, 5> kDistributionMapKeys{
    "uniform", "normal", "log-uniform", "choice", kNominalKey};
inline constexpr std::array<std::string_view, 4> kNormalKeys{"mean", "std", "min", "max"};

std::string support_text(Range range) {
  return "within the field's range (" + std::string(range_expectation(range)) + ")";
}

/// The shortest text that reads back to `v`.
std::string number_text(double v) {
  char buffer[32];
  const auto result = std::to_chars(buffer, buffer + sizeof buffer, v);
  return std::string(buffer, result.ptr);
}

/// "[-0.005, 0.005]", "[0, inf)" or "one of the choices (0.9, 1, 1.1)": the values a draw of `d`
/// can take, for a message.
std::string support_description(const Distribution& d) {
  if (d.kind == Distribution::Kind::kChoice) {
    std::string text = "one of the choices (";
    for (std::size_t i = 0; i < d.choices.size(); ++i) {
      text += (i ? ", " : "") + number_text(d.choices[i]);
    }
    return text + ")";
  }
  constexpr double kUnbounded = 1e308;
  const double lo = d.lowest(), hi = d.highest();
  return (lo <= -kUnbounded ? "(-inf" : "[" + number_text(lo)) + ", " +
         (hi >= kUnbounded ? "inf)" : number_text(hi) + "]");
}

/// A lower or upper end of a distribution's support: refused outside the field's range.
void check_support(const Value& at, double v, Range range, std::string_view which) {
  if (!within(v, range)) at.fail(std::string(which) + " " + support_text(range));
}

/// `{uniform: [a, b]}`, `{normal: {mean, std[, min][, max]}}`, `{log-uniform: [a, b]}` or
/// `{choice: [a, ...]}`, whose every draw `range` allows, with an optional `nominal: v` within
/// its support.
Distribution read_distribution(const Value& value, Range range) {
  const std::string field_expects = std::string(range_expectation(range)) + " or a distribution (" +
                                    join(kDistributionKeys) + ")";
  const Map m(value, "keys of a distribution", kDistributionMapKeys);
  const auto is_kind = [](const Map::Entry& entry) { return entry.key != kNominalKey; };
  if (std::count_if(m.entries().begin(), m.entries().end(), is_kind) != 1) {
    value.fail(field_expects + ": a map with exactly one of them, and optionally a nominal");
  }
  const Map::Entry& e = *std::find_if(m.entries().begin(), m.entries().end(), is_kind);
  Distribution d;
  const auto pair = [&](std::string_view name, Range element_range, std::string_view expects) {
    const std::vector<Value> bounds = list(e.value, std::string(name) + " bounds");
    if (bounds.size() != 2) {
      e.value.fail("a list of two bounds [lower, upper] of the " + std::string(name) +
                   " distribution");
    }
    for (const Value& b : bounds) {
      if (!within(number(b, Range::kAny), element_range)) b.fail(expects);
    }
    d.a = number(bounds[0], Range::kAny);
    d.b = number(bounds[1], Range::kAny);
    if (d.b < d.a) {
      bounds[1].fail("an upper bound >= the lower bound (" + describe(bounds[0].node()) + ")");
    }
    check_support(bounds[0], d.a, range, "a lower bound");
    check_support(bounds[1], d.b, range, "an upper bound");
  };
  if (e.key == "uniform") {
    d.kind = Distribution::Kind::kUniform;
    pair("uniform", Range::kAny, "a finite number");
  } else if (e.key == "log-uniform") {
    d.kind = Distribution::Kind::kLogUniform;
    pair("log-uniform", Range::kPositive, "a finite number > 0 (a log-uniform bound)");
  } else if (e.key == "normal") {
    d.kind = Distribution::Kind::kNormal;
    const Map n(e.value, "normal distribution fields", kNormalKeys);
    d.a = number(n.require("mean", "a finite number (the mean)"), Range::kAny);
    d.b = number(n.require("std", "a finite number >= 0 (the standard deviation)"),
                 Range::kNonNegative);
    const RangeBounds r = range_bounds(range);
    const std::optional<Value> lo = n.find("min");
    const std::optional<Value> hi = n.find("max");
    if (lo) d.min = number(*lo, Range::kAny);
    if (hi) d.max = number(*hi, Range::kAny);
    if (lo && hi && d.max < d.min) hi->fail("a max >= min (" + describe(lo->node()) + ")");
    if (!lo && std::isfinite(r.lowest)) {
      n.missing("min", "a truncation min " + support_text(range) +
                           " (a normal reaches every value: give min and max)");
    }
    if (!hi && std::isfinite(r.highest)) {
      n.missing("max", "a truncation max " + support_text(range) +
                           " (a normal reaches every value: give min and max)");
    }
    if (lo) check_support(*lo, d.min, range, "a truncation min");
    if (hi) check_support(*hi, d.max, range, "a truncation max");
  } else {
    d.kind = Distribution::Kind::kChoice;
    const std::vector<Value> values = list(e.value, "choices");
    if (values.empty()) e.value.fail("a non-empty list of values to choose from", "an empty list");
    for (const Value& c : values) d.choices.push_back(number(c, range));
  }
  // The value the tools that do not draw use: one a draw can take.
  if (const std::optional<Value> n = m.find(kNominalKey)) {
    const double v = number(*n, Range::kAny);
    const bool within_support =
        d.kind == Distribution::Kind::kChoice
            ? std::find(d.choices.begin(), d.choices.end(), v) != d.choices.end()
            : v >= d.lowest() && v <= d.highest();
    if (!within_support) {
      n->fail(d.kind == Distribution::Kind::kChoice
                  ? "a nominal value that is " + support_description(d)
                  : "a nominal value within the distribution's support " + support_description(d));
    }
    d.nominal_value = v;
  }
  std::string why;
  if (!d.is_valid(&why)) e.value.fail("a distribution the simulator accepts", why);
  return d;
}

/// A scenario number: a value, or, inside a scenario, a distribution whose draws `range`
/// allows (collected in the scenario's `uncertain` list; the field gets its nominal value).
double scenario_number(const Value& value, Range range) {
  if (!current_sink) return number(value, range);
  const std::string path = scenario_path(value);
  forget(path);
  if (!value.node().IsMap()) return number(value, range);
  const Distribution d = read_distribution(value, range);
  current_sink->list->push_back({path, d});
  return d.nominal();
}

template <class T, class Fields>
void read_fields(const Map& m, const Fields& fields, T& target) {
  for (const auto& f : fields) {
    if (auto v = m.find(f.key)) target.*f.member = scenario_number(*v, f.range);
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
// Tuning

/// The names of a free parameter's `channel`: `all` (tied), then the six channels.
std::array<std::string_view, kAllChannels.size() + 1> free_parameter_channels() {
  std::array<std::string_view, kAllChannels.size() + 1> names{kTiedChannel};
  const auto channels = enum_names(kAllChannels);
  std::copy(channels.begin(), channels.end(), names.begin() + 1);
  return names;
}

/// "k1 on all", "k3 on z", "kp1" (a control gain has no channel).
std::string parameter_text(const tuning::FreeParameter& p) {
  std::string text(tuning::to_string(p.quantity));
  if (tuning::is_control(p.quantity)) return text;
  return text + " on " + std::string(p.channel ? to_string(*p.channel) : kTiedChannel);
}

/// Whether two free parameters set a quantity of the same channel (a tied one sets all six).
bool overlap(const tuning::FreeParameter& a, const tuning::FreeParameter& b) {
  if (a.quantity != b.quantity) return false;
  if (tuning::is_control(a.quantity) || !a.channel || !b.channel) return true;
  return *a.channel == *b.channel;
}

tuning::FreeParameter read_free_parameter(const Value& value) {
  const Map m(value, "free parameter fields", kFreeParameterKeys);
  tuning::FreeParameter p;
  const std::string quantities = "a tunable quantity (" + names_of(kQuantities) + ")";
  p.quantity = read_enum(m.require("name", quantities), "a tunable quantity", kQuantities);
  const std::string name(tuning::to_string(p.quantity));
  if (auto v = m.find("channel")) {
    const std::size_t i = choice(*v, "a channel", free_parameter_channels());
    if (i > 0 && tuning::is_control(p.quantity)) {
      v->fail(std::string(kTiedChannel) + " (" + name +
              " is a control gain, one value for the whole vehicle)");
    }
    if (i > 0) p.channel = kAllChannels[i - 1];
  }
  p.log_scale = default_log_scale(p.quantity);
  const std::optional<Value> scale = m.find("scale");
  if (scale) p.log_scale = choice(*scale, "a scale", kScaleNames) == 1;
  const Value lower = m.require("lower", "a finite number (the lower bound)");
  const Value upper = m.require("upper", "a finite number (the upper bound)");
  p.lower = number(lower, Range::kAny);
  p.upper = number(upper, Range::kAny);
  if (p.log_scale && !(p.lower > 0.0)) {
    lower.fail(scale
                   ? std::string("a number > 0 (the scale is log)")
                   : "a number > 0 (" + name + " is searched on a log scale unless scale: linear)");
  }
  if (!(p.upper > p.lower)) {
    upper.fail("a number > lower (" + printable(lower.node().Scalar()) + ")");
  }
  return p;
}

/// `parameters`: replaces the default list whole.
std::vector<tuning::FreeParameter> read_free_parameters(const Value& value) {
  const std::vector<Value> entries = list(value, "free parameters");
  if (entries.empty()) {
    value.fail("a list of free parameters, at least one",
               value.is_null() ? "no value" : "an empty list");
  }
  std::vector<tuning::FreeParameter> out;
  for (std::size_t i = 0; i < entries.size(); ++i) {
    const tuning::FreeParameter p = read_free_parameter(entries[i]);
    for (std::size_t j = 0; j < out.size(); ++j) {
      if (!overlap(out[j], p)) continue;
      entries[i].fail(
          "each quantity at most once per channel (a tied one, channel all, is on "
          "every channel)",
          parameter_text(p) + " after " + parameter_text(out[j]) + " (parameters[" +
              std::to_string(j) + "], line " + std::to_string(entries[j].where().line) + ")");
    }
    out.push_back(p);
  }
  return out;
}

void apply_objective(const Value& value, tuning::Objective& o) {
  const Map m(value, "objective fields", kObjectiveKeys);
  if (auto v = m.find("weights")) {
    const Map weights(*v, "objective weights", kWeightKeys);
    read_fields(weights, kWeightFields, o.weights);
  }
  if (auto v = m.find("flight_weights")) {
    const Map weights(*v, "objective weights", kWeightKeys);
    read_fields(weights, kWeightFields, o.flight_weights);
  }
  if (auto v = m.find("aggregation")) {
    o.aggregation = read_enum(*v, "an aggregation", kAggregations);
  }
  if (auto v = m.find("k")) o.k = number(*v, Range::kNonNegative);
  if (auto v = m.find("cvar_alpha")) o.cvar_alpha = number(*v, Range::kPositiveUnit);
}

void apply_constraints(const Value& value, tuning::Constraints& c) {
  const Map m(value, "constraint fields", kConstraintKeys);
  if (auto v = m.find(kWarningsKey)) c.warnings = boolean(*v);
  if (auto v = m.find(kIgnoreKey)) {
    c.ignore.clear();
    for (const Value& x : list(*v, "rule id prefixes")) {
      if (!x.node().IsScalar()) x.fail("a rule id prefix (corrector.filtering, observer.)");
      std::string prefix = text(x);
      // An empty prefix would leave out every rule.
      if (prefix.empty()) x.fail("a rule id prefix (corrector.filtering, observer.)");
      c.ignore.push_back(std::move(prefix));
    }
  }
  for (const OptionalLimit& f : kLimitFields) {
    if (auto v = m.find(f.key)) {
      if (v->is_null()) {
        c.*f.member = std::nullopt;
      } else {
        c.*f.member = number(*v, f.range);
      }
    }
  }
}

/// The path in the `tuning` section of the field TuningSpec::is_valid names at the start of
/// `why` ("parameters[2].upper must be ...", "training_seeds must be >= 1"), or "" when the
/// start of `why` is no field of the section.
std::string tuning_field(const std::string& why) {
  const std::string head = why.substr(0, why.find_first_of(" :,;("));
  std::vector<std::string> parts;
  for (std::size_t from = 0; from <= head.size();) {
    const std::size_t dot = std::min(head.find('.', from), head.size());
    parts.push_back(head.substr(from, dot - from));
    from = dot + 1;
  }
  const auto replace_front = [&parts](std::string_view with) {
    parts.erase(parts.begin());
    std::vector<std::string> front;
    for (std::size_t from = 0; from < with.size();) {
      const std::size_t dot = std::min(with.find('.', from), with.size());
      front.emplace_back(with.substr(from, dot - from));
      from = dot + 1;
    }
    parts.insert(parts.begin(), front.begin(), front.end());
  };
  const auto alias = [](std::span<const FieldAlias> aliases,
                        std::string_view name) -> const FieldAlias* {
    for (const FieldAlias& a : aliases) {
      if (a.spec == name) return &a;
    }
    return nullptr;
  };
  while (!parts.empty()) {
    const FieldAlias* a = alias(kSpecStructAliases, parts.front());
    if (a == nullptr) break;
    replace_front(a->yaml);
  }
  if (parts.empty()) return {};
  if (const FieldAlias* a = alias(kSpecFieldAliases, parts.front())) replace_front(a->yaml);
  const std::string top = parts.front().substr(0, parts.front().find('['));
  if (std::find(kTuningKeys.begin(), kTuningKeys.end(), top) == kTuningKeys.end()) return {};
  if (top == "parameters" && parts.size() > 1) {
    if (const FieldAlias* a = alias(kFreeParameterAliases, parts[1])) parts[1] = a->yaml;
  }
  std::string path;
  for (const std::string& p : parts) path += (path.empty() ? "" : ".") + p;
  return path;
}

/// The deepest value of the section at `section` along `path` ("parameters[2].upper"): the
/// field itself when the file gives it, else the nearest enclosing map or list that it does.
Value locate(const Value& section, const std::string& path) {
  Value at = section;
  std::size_t from = 0;
  while (from < path.size()) {
    const std::size_t end = std::min(path.find_first_of(".[", from), path.size());
    const std::string key = path.substr(from, end - from);
    from = end;
    if (!key.empty()) {
      if (!at.node().IsMap()) return at;
      bool found = false;
      for (auto it = at.node().begin(); it != at.node().end(); ++it) {
        if (it->first.IsScalar() && it->first.Scalar() == key) {
          at = at.child(key, it->first, it->second);
          found = true;
          break;
        }
      }
      if (!found) return at;
    }
    while (from < path.size() && path[from] == '[') {
      const std::size_t close = path.find(']', from);
      if (close == std::string::npos) return at;
      std::size_t index = 0;
      const std::string digits = path.substr(from + 1, close - from - 1);
      const auto [ptr, ec] = std::from_chars(digits.data(), digits.data() + digits.size(), index);
      if (ec != std::errc() || ptr != digits.data() + digits.size()) return at;
      if (!at.node().IsSequence() || index >= at.node().size()) return at;
      at = at.element(index, at.node()[index]);
      from = close + 1;
    }
    if (from < path.size() && path[from] == '.') ++from;
  }
  return at;
}

/// TuningSpec::is_valid, reported at the field it names. The reader above refuses most of what
/// it refuses with its own messages; what is left (bounds of alpha and eps, a global
/// local_algorithm, ...) is reported with the library's reason.
void check_tuning(const Value& section, const tuning::TuningSpec& spec) {
  std::string why;
  if (spec.is_valid(&why)) return;
  const std::string path = tuning_field(why);
  const Value at = path.empty() ? section : locate(section, path);
  throw PresetError(at.source(), at.where().line, at.where().column,
                    path.empty() ? section.path() : section.path() + "." + path,
                    "expected a tuning spec the tuner accepts, got one it refuses (" + why + ")");
}

Scenario resolve_base(const Value& at, const std::string& base, const fs::path& folder);

/// Fixes the number at `path` of `s` at `value`, taking it out of the uncertain numbers: ""
/// when done, else what the entry should have been.
template <class S>
std::string fix_number(S& s, const std::string& path, double value) {
  double* field = uncertain_field(s, path);
  if (field == nullptr) {
    return "the field path of a number the scenario may hold as a distribution "
           "(velocity_sensor.bias, vehicle.m, ...)";
  }
  const auto it = std::find_if(s.uncertain.begin(), s.uncertain.end(),
                               [&](const UncertainNumber& u) { return u.path == path; });
  if (it != s.uncertain.end()) {
    const Distribution& d = it->distribution;
    if (value < d.lowest() || value > d.highest()) {
      return "a value its distribution can draw, " + support_description(d);
    }
    s.uncertain.erase(it);
  }
  *field = value;
  std::string why;
  if (!is_valid(s, &why)) return "a value the scenario accepts (" + why + ")";
  return {};
}

/// `set`'s numbers fixed in `s`: for each entry that cannot be, its index and expectation.
std::optional<std::pair<std::size_t, std::string>> fix_numbers(
    Scenario& s, const std::vector<std::pair<std::string, double>>& set) {
  for (std::size_t i = 0; i < set.size(); ++i) {
    const std::string problem =
        std::visit([&](auto& x) { return fix_number(x, set[i].first, set[i].second); }, s);
    if (!problem.empty()) return std::make_pair(i, problem);
  }
  return std::nullopt;
}

/// An entry of `scenarios.training` or `scenarios.validation`: a scenario's name or file, or
/// `{scenario: NAME, set: {field.path: value, ...}}`. The scenario is loaded here, so that a
/// missing file or a path it has no such number at is refused on load; a file is kept by its
/// absolute path, found again wherever the preset is written.
tuning::ScenarioRef read_scenario_ref(const Value& value, const fs::path& folder) {
  constexpr std::string_view kName = "a scenario (a built-in name or a file)";
  tuning::ScenarioRef ref;
  std::optional<Map> m;
  Value name = value;
  if (!value.node().IsScalar()) {
    if (!value.node().IsMap()) {
      value.fail(std::string(kName) + " or {scenario: NAME, set: {field.path: value}}");
    }
    m.emplace(value, "scenario entry fields", kScenarioRefKeys);
    name = m->require("scenario", kName);
    if (!name.node().IsScalar()) name.fail(std::string(kName));
  }
  ref.scenario = text(name);
  Scenario scenario = resolve_base(name, ref.scenario, folder);
  if (!builtin_text(kScenarioKind, ref.scenario)) {
    fs::path path(ref.scenario);
    if (path.is_relative() && !folder.empty()) path = folder / path;
    ref.scenario = fs::absolute(path).lexically_normal().string();
  }
  if (const std::optional<Value> set = m ? m->find("set") : std::nullopt) {
    const Map fields(*set, "numbers to fix (field paths of the scenario)");
    std::vector<Value> at;
    for (const Map::Entry& e : fields.entries()) {
      ref.set.emplace_back(e.key, number(e.value, Range::kAny));
      at.push_back(e.value);
    }
    if (const auto bad = fix_numbers(scenario, ref.set)) at[bad->first].fail(bad->second);
  }
  return ref;
}

/// `null` (the default list) or a list of scenario entries.
std::optional<std::vector<tuning::ScenarioRef>> read_scenario_refs(const Value& value,
                                                                   const fs::path& folder) {
  if (value.is_null()) return std::nullopt;
  std::vector<tuning::ScenarioRef> out;
  for (const Value& v : list(value, "scenarios")) out.push_back(read_scenario_ref(v, folder));
  return out;
}

void apply_scenario_lists(const Value& value, const fs::path& folder, tuning::TuningSpec& spec) {
  const Map m(value, "scenario list fields", kScenarioListKeys);
  if (auto v = m.find("aggregation")) {
    spec.scenario_aggregation =
        read_enum(*v, "an aggregation over scenarios", kScenarioAggregations);
  }
  if (auto v = m.find("training")) spec.training_scenarios = read_scenario_refs(*v, folder);
  if (auto v = m.find("validation")) spec.validation_scenarios = read_scenario_refs(*v, folder);
}

tuning::TuningSpec read_tuning(const Value& value, const fs::path& folder) {
  const Map m(value, "tuning fields", kTuningKeys);
  tuning::TuningSpec spec;
  if (auto v = m.find("parameters")) spec.parameters = read_free_parameters(*v);
  if (auto v = m.find("objective")) apply_objective(*v, spec.objective);
  if (auto v = m.find("constraints")) apply_constraints(*v, spec.constraints);
  if (auto v = m.find("seeds")) {
    const Map seeds(*v, "seed fields", kSeedKeys);
    for (const IntegerField& f : kSeedCountFields) {
      if (auto x = seeds.find(f.key)) {
        spec.*f.member = integer(*x, f.least, kMaxSeedCount);
      }
    }
    if (auto x = seeds.find(kBaseSeedKey)) spec.base_seed = unsigned_integer(*x);
  }
  if (auto v = m.find("scenarios")) apply_scenario_lists(*v, folder, spec);
  if (auto v = m.find("decoupled")) spec.decoupled = boolean(*v);
  if (auto v = m.find("optimizer")) {
    const Map o(*v, "optimizer fields", kOptimizerKeys);
    if (auto x = o.find(kAlgorithmKey)) {
      spec.algorithm = read_enum(*x, "an algorithm", kAlgorithms);
    }
    if (auto x = o.find(kLocalAlgorithmKey)) {
      spec.local_algorithm = read_enum(*x, "an algorithm", kAlgorithms);
    }
    for (const OptimizerField& f : kOptimizerFields) {
      const std::optional<Value> x = o.find(f.key);
      if (!x) continue;
      if (f.integer != nullptr) {
        spec.*f.integer = integer(*x, f.least, std::numeric_limits<int>::max());
      } else {
        spec.*f.number = number(*x, f.range);
      }
    }
  }
  check_tuning(value, spec);
  return spec;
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
  forget(scenario_path(value));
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
  if (current_sink) {  // a field the kind does not use has no distribution either
    const std::string prefix = scenario_path(value) + ".";
    std::erase_if(*current_sink->list, [&](const UncertainNumber& u) {
      if (!u.path.starts_with(prefix)) return false;
      const std::string_view key = std::string_view(u.path).substr(prefix.size());
      return std::none_of(fields.begin(), fields.end(),
                          [&](const NoiseField& f) { return f.key == key; });
    });
  }
}

void apply_sensor(const Value& value, SensorSpec& sensor) {
  const Map m(value, "sensor fields", kSensorKeys);
  if (auto v = m.find("rate_hz")) sensor.rate_hz = number(*v, Range::kPositive);
  if (auto v = m.find("bias")) sensor.bias = scenario_number(*v, Range::kAny);
  if (auto v = m.find("noise")) apply_noise(*v, sensor.noise);
  if (auto v = m.find("dropout")) {
    const Map d(*v, "dropout fields", kDropoutKeys);
    if (auto p = d.find("probability")) {
      sensor.dropout.probability = scenario_number(*p, Range::kUnit);
    }
    if (auto p = d.find("mean_duration_s")) {
      sensor.dropout.mean_duration_s = scenario_number(*p, Range::kPositive);
    }
  }
}

void apply_measurement_error(const Value& value, MeasurementErrorSpec& error) {
  const Map e(value, "measurement error fields", kMeasurementErrorKeys);
  if (auto b = e.find("bound_m")) error.bound_m = scenario_number(*b, Range::kNonNegative);
  if (auto c = e.find("components")) {
    forget(scenario_path(*c));
    std::vector<ErrorComponent> components;
    for (const Value& x : list(*c, "measurement error components")) {
      components.push_back(read_error_component(x));
    }
    error.components = std::move(components);
  }
}

void apply_baseline(const Value& value, std::optional<KalmanBaselineParams>& baseline) {
  if (value.is_null()) {
    baseline.reset();  // `baseline: null` switches a base scenario's baseline off
    return;
  }
  const Map b(value, "Kalman baseline fields", kBaselineKeys);
  KalmanBaselineParams k = baseline.value_or(KalmanBaselineParams{});
  if (auto x = b.find("position_std")) k.position_std = number(*x, Range::kPositive);
  if (auto x = b.find("velocity_std")) k.velocity_std = number(*x, Range::kPositive);
  if (auto x = b.find("acceleration_std")) k.acceleration_std = number(*x, Range::kPositive);
  if (auto x = b.find("estimate_velocity_bias")) {
    k.estimate_velocity_bias = choice(*x, "true or false", kYesNo) == 1;
  }
  if (auto x = b.find("velocity_bias_walk")) {
    k.velocity_bias_walk = number(*x, Range::kNonNegative);
  }
  baseline = k;
}

/// The fields both plants have (`plant` aside, which the caller reads), applied onto `s`.
template <class S>
void apply_common(const Map& m, S& s) {
  if (auto v = m.find("name")) s.name = text(*v);
  if (auto v = m.find("description")) s.description = text(*v);
  struct Scalar {
    std::string_view key;
    double S::*member;
    Range range;
  };
  const Scalar scalars[] = {
      {"duration_s", &S::duration_s, Range::kPositive},
      {"plant_step_s", &S::plant_step_s, Range::kPositive},
      {"settle_after_s", &S::settle_after_s, Range::kNonNegative},
      {"position_tolerance_m", &S::position_tolerance_m, Range::kNonNegative}};
  for (const Scalar& f : scalars) {
    if (auto v = m.find(f.key)) s.*f.member = number(*v, f.range);
  }
  if (auto v = m.find("estimator_start")) {
    s.estimator_start = read_enum(*v, "an estimator start", kEstimatorStarts);
  }
  if (auto v = m.find("baseline")) apply_baseline(*v, s.baseline);
}

/// Applies the scenario fields of `m` (whose keys and plant the caller has checked) onto `s`:
/// scalars are replaced, lists replaced whole, maps merged field by field.
void apply_scenario(const Map& m, DoubleIntegratorScenario& s) {
  apply_common(m, s);
  if (auto v = m.find("channel")) s.channel = read_enum(*v, "a channel", kAllChannels);
  if (auto v = m.find("uncertainty_tolerance")) {
    s.uncertainty_tolerance = number(*v, Range::kNonNegative);
  }
  if (auto v = m.find("initial_state")) {
    const Map init(*v, "initial state fields", kInitialStateKeys);
    if (auto x = init.find("x1_m")) s.x1_initial_m = scenario_number(*x, Range::kAny);
    if (auto x = init.find("x2_m_per_s")) {
      s.x2_initial_m_per_s = scenario_number(*x, Range::kAny);
    }
  }
  if (auto v = m.find("known_input")) s.known_input.components = read_signal(*v);
  if (auto v = m.find("uncertainty")) s.uncertainty.components = read_signal(*v);
  if (auto v = m.find("measurement_error")) apply_measurement_error(*v, s.measurement_error);
  if (auto v = m.find("position_sensor")) apply_sensor(*v, s.position_sensor);
  if (auto v = m.find("velocity_sensor")) apply_sensor(*v, s.velocity_sensor);
}

/// The same for a quadrotor flight; `delta` merges channel by channel (each channel's list is
/// replaced whole), `vehicle`, `trajectory` and `sensors` field by field.
void apply_scenario(const Map& m, QuadrotorScenario& s) {
  apply_common(m, s);
  if (auto v = m.find("vehicle")) {
    const Map vehicle(*v, "vehicle fields", kVehicleKeys);
    read_fields(vehicle, kVehicleFields, s.vehicle);
  }
  if (auto v = m.find("trajectory")) {
    const Map trajectory(*v, "trajectory fields", kTrajectoryKeys);
    const SinkScope values_only(nullptr, "");  // the desired trajectory is known exactly
    read_fields(trajectory, kTrajectoryFields, s.trajectory);
    if (auto x = trajectory.find(kClockwiseKey)) {
      s.trajectory.clockwise = choice(*x, "true or false", kYesNo) == 1;
    }
  }
  if (auto v = m.find("delta")) {
    const Map delta(*v, "delta channels", enum_names(kAllChannels));
    for (const Map::Entry& e : delta.entries()) {
      const Channel c = *parse_channel(e.key);  // the key was checked above
      s.delta[static_cast<std::size_t>(c)].components = read_signal(e.value);
    }
  }
  if (auto v = m.find("sensors")) {
    const Map sensors(*v, "flight sensor fields", kFlightSensorKeys);
    FlightSensors& f = s.sensors;
    if (auto x = sensors.find("gps")) apply_sensor(*x, f.gps);
    if (auto x = sensors.find("gps_error")) apply_measurement_error(*x, f.gps_error);
    if (auto x = sensors.find("radar")) apply_sensor(*x, f.radar);
    if (auto x = sensors.find("imu")) apply_sensor(*x, f.imu);
    if (auto x = sensors.find("imu_error")) apply_measurement_error(*x, f.imu_error);
    if (auto x = sensors.find("imu_acceleration_coupling")) {
      f.imu_acceleration_coupling = scenario_number(*x, Range::kUnit);
    }
    if (auto x = sensors.find("gyro")) apply_sensor(*x, f.gyro);
  }
}

/// The keys of a scenario of the plant with index `plant` (in kPlantNames).
std::span<const std::string_view> scenario_keys(std::size_t plant) noexcept {
  if (plant == 1) return kQuadrotorScenarioKeys;
  return kScenarioKeys;
}

/// The plant `m` names in `plant` (its index in kPlantNames); double-integrator when it names
/// none, as every file did before there was a second plant.
std::size_t read_plant(const Map& m) {
  if (auto v = m.find("plant")) return choice(*v, "a plant type", kPlantNames);
  return 0;
}

/// Refuses every key of `m` that a scenario of `plant` does not have (`base` is allowed when
/// `with_base`): a key of the other plant with a message saying whose it is, any other key with
/// a suggestion.
void check_scenario_keys(const Map& m, std::size_t plant, bool with_base) {
  std::vector<std::string_view> allowed;
  if (with_base) allowed.push_back(kBaseKey);
  const auto own = scenario_keys(plant);
  allowed.insert(allowed.end(), own.begin(), own.end());
  const std::string what = "the fields of a " + std::string(kPlantNames[plant]) + " scenario";
  const std::size_t other = 1 - plant;
  const auto theirs = scenario_keys(other);
  for (const Map::Entry& e : m.entries()) {
    if (std::find(allowed.begin(), allowed.end(), e.key) != allowed.end()) continue;
    if (std::find(theirs.begin(), theirs.end(), e.key) == theirs.end()) continue;
    Value(&m.self().source(), e.value.node(), e.value.path(), e.key_where)
        .fail("one of " + what + " (" + join(allowed) + ")",
              "'" + e.key + "', a field of a " + std::string(kPlantNames[other]) +
                  " scenario (this scenario's plant is " + std::string(kPlantNames[plant]) + ")");
  }
  m.check_keys(allowed, what);
}

/// Refuses a scenario the engine's check refuses with `why`, at `at`. The engine's messages
/// start with the field ("duration_s must be ...", "sensors.gps.rate_hz must be ..."); the
/// field is reported under `prefix` when its first part is one of `keys`, else `prefix` alone.
[[noreturn]] void refuse(const Value& at, std::string_view prefix,
                         std::span<const std::string_view> keys, const std::string& why,
                         std::string_view what) {
  std::string field(prefix);
  const std::string head = why.substr(0, why.find_first_of(" :"));
  const std::string top = head.substr(0, head.find('.'));
  if (std::find(keys.begin(), keys.end(), top) != keys.end()) {
    field = field.empty() ? head : field + "." + head;
  }
  throw PresetError(at.source(), at.where().line, at.where().column, field,
                    "expected " + std::string(what) + " the simulator accepts, got " +
                        (what.starts_with("a ") ? "one" : "ones") + " it refuses (" + why + ")");
}

/// The engine's own check of a scenario, reported at the scenario's map `m`. The schema checks
/// above refuse everything it refuses, so this is a guard against the two drifting apart: its
/// message names the field as the engine does.
void check_engine(const Map& m, std::string_view prefix, const DoubleIntegratorScenario& s) {
  std::string why;
  if (!is_valid(s, &why)) refuse(m.self(), prefix, kScenarioKeys, why, "a scenario");
}

void check_engine(const Map& m, std::string_view prefix, const QuadrotorScenario& s) {
  const std::string scope = prefix.empty() ? std::string() : std::string(prefix) + ".";
  std::string why;
  // The parts first, each reported at its own map when this one has it: altitude > z0 is the
  // one rule the schema leaves to the engine.
  const auto part = [&](std::string_view key, bool valid, std::span<const std::string_view> keys,
                        std::string_view what) {
    if (valid) return;
    const std::optional<Value> at = m.find(key);
    refuse(at ? *at : m.self(), scope + std::string(key), keys, why, what);
  };
  part("vehicle", s.vehicle.is_valid(&why), kVehicleKeys, "vehicle parameters");
  part("trajectory", s.trajectory.is_valid(&why), kTrajectoryKeys, "a trajectory");
  if (!is_valid(s, &why)) refuse(m.self(), prefix, kQuadrotorScenarioKeys, why, "a scenario");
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
Scenario resolve_base(const Value& at, const std::string& base, const fs::path& folder) {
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
  if (auto v = top.find("tuning")) p.tuning = read_tuning(*v, folder_of(source));

  const std::optional<Value> block = top.find("scenario");
  std::string base(kDefaultScenario);
  std::optional<Map> overrides;
  std::optional<Value> base_value;
  if (block) {
    overrides.emplace(*block, "scenario fields (base, then any field of the base's plant)");
    base_value = overrides->find(kBaseKey);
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
    // The overrides are of the base's plant: a preset cannot turn one plant into the other.
    const std::size_t plant = p.scenario.index();
    if (auto v = overrides->find("plant"); v && read_plant(*overrides) != plant) {
      v->fail(std::string(kPlantNames[plant]) + ", the plant of the base scenario '" + base + "'");
    }
    check_scenario_keys(*overrides, plant, true);
    std::visit(
        [&](auto& s) {
          {
            const SinkScope sink(&s.uncertain, "scenario.");
            apply_scenario(*overrides, s);
          }
          check_engine(*overrides, "scenario", s);
        },
        p.scenario);
  }
  return p;
}

Scenario read_scenario(const std::string& source, std::string_view yaml) {
  const YAML::Node document = parse_document(yaml, source);
  const Value root = root_value(&source, document);
  const std::string fields = "scenario fields (for plant " + std::string(kPlantDoubleIntegrator) +
                             ": " + join(kScenarioKeys) + "; for plant " +
                             std::string(kPlantQuadrotor) + ": " + join(kQuadrotorScenarioKeys) +
                             ")";
  if (root.is_null()) empty_document(root, fields);
  const Map top(root, fields);
  const std::size_t plant = read_plant(top);
  check_scenario_keys(top, plant, false);
  if (plant == 1) {
    QuadrotorScenario s;
    {
      const SinkScope sink(&s.uncertain, "");
      apply_scenario(top, s);
    }
    check_engine(top, "", s);
    return s;
  }
  DoubleIntegratorScenario s;
  {
    const SinkScope sink(&s.uncertain, "");
    apply_scenario(top, s);
  }
  check_engine(top, "", s);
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

Scenario parse_scenario(std::string_view yaml, std::string_view source) {
  const std::string name(source);
  return guarded(name, [&] { return read_scenario(name, yaml); });
}

Preset load_preset(std::string_view name_or_path) {
  return load_named(
      kPresetKind, name_or_path, builtin_preset_names(),
      [](std::string_view text, std::string_view source) { return parse_preset(text, source); });
}

Scenario load_scenario(std::string_view name_or_path) {
  return load_named(
      kScenarioKind, name_or_path, builtin_scenario_names(),
      [](std::string_view text, std::string_view source) { return parse_scenario(text, source); });
}

ListedScenario load_listed_scenario(const tuning::ScenarioRef& ref) {
  ListedScenario out;
  out.scenario = load_scenario(ref.scenario);
  out.name = scenario_name(out.scenario);
  if (const auto bad = fix_numbers(out.scenario, ref.set)) {
    throw PresetError(
        ref.scenario, 0, 0, "set." + ref.set[bad->first].first,
        "expected " + bad->second + ", got " + number_text(ref.set[bad->first].second));
  }
  if (!ref.set.empty()) {
    std::string fixed;
    for (const auto& [path, value] : ref.set) {
      fixed += (fixed.empty() ? "" : ", ") + path + " = " + number_text(value);
    }
    out.name += " (" + fixed + ")";
  }
  return out;
}

namespace {

bool has_uncertainty(const Scenario& s) {
  const auto* flight = std::get_if<QuadrotorScenario>(&s);
  if (flight == nullptr) return true;  // the open loop's sigma is the scenario's whole point
  return std::any_of(flight->delta.begin(), flight->delta.end(),
                     [](const SignalSpec& d) { return !d.components.empty(); });
}

std::vector<tuning::ScenarioRef> refs(std::initializer_list<const char*> names) {
  std::vector<tuning::ScenarioRef> out;
  for (const char* n : names) out.push_back({n, {}});
  return out;
}

}  // namespace

std::vector<tuning::ScenarioRef> training_scenarios(const tuning::TuningSpec& spec,
                                                    const Scenario& tuned_on) {
  if (spec.training_scenarios) return *spec.training_scenarios;
  return has_uncertainty(tuned_on) ? refs({}) : refs({"paper-uncertainty"});
}

std::vector<tuning::ScenarioRef> validation_scenarios(const tuning::TuningSpec& spec,
                                                      const Scenario& tuned_on) {
  if (spec.validation_scenarios) return *spec.validation_scenarios;
  if (std::holds_alternative<DoubleIntegratorScenario>(tuned_on)) return refs({"paper-flight"});
  if (scenario_name(tuned_on) == "paper-flight") return refs({"gps-large-error"});
  return refs({"gps-large-error", "paper-flight"});
}

}  // namespace decotune::presets
