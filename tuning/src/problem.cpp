#include "decotune/tuning/problem.hpp"

#include <array>
#include <cmath>
#include <stdexcept>
#include <utility>

#include "decotune/engine/name_table.hpp"

namespace decotune::tuning {

namespace {

constexpr std::array<std::pair<Quantity, std::string_view>, 12> kQuantityNames{{
    {Quantity::kK1, "k1"},
    {Quantity::kK2, "k2"},
    {Quantity::kAlphaC, "alpha_c"},
    {Quantity::kEpsC, "eps_c"},
    {Quantity::kK3, "k3"},
    {Quantity::kK4, "k4"},
    {Quantity::kAlphaO, "alpha_o"},
    {Quantity::kEpsO, "eps_o"},
    {Quantity::kKp1, "kp1"},
    {Quantity::kKp2, "kp2"},
    {Quantity::kKa1, "ka1"},
    {Quantity::kKa2, "ka2"},
}};

constexpr std::array<std::pair<Aggregation, std::string_view>, 4> kAggregationNames{{
    {Aggregation::kMean, "mean"},
    {Aggregation::kWorst, "worst"},
    {Aggregation::kMeanPlusKStd, "mean-plus-k-std"},
    {Aggregation::kCvar, "cvar"},
}};
constexpr std::array<std::pair<ScenarioAggregation, std::string_view>, 2> kScenarioAggregationNames{
    {
        {ScenarioAggregation::kMean, "mean"},
        {ScenarioAggregation::kWorst, "worst"},
    }};

using decotune::detail::name_of;
using decotune::detail::value_of;

bool fail(std::string* why, std::string text) {
  if (why) *why = std::move(text);
  return false;
}

bool is_gain(Quantity q) noexcept {
  return q == Quantity::kK1 || q == Quantity::kK2 || q == Quantity::kK3 || q == Quantity::kK4 ||
         is_control(q);
}

bool finite_non_negative(double v) noexcept { return std::isfinite(v) && v >= 0.0; }

// The channels a parameter writes: its own, or all six when tied (control gains: none).
bool same_target(const FreeParameter& a, const FreeParameter& b) noexcept {
  if (a.quantity != b.quantity) return false;
  if (is_control(a.quantity)) return true;
  return !a.channel || !b.channel || *a.channel == *b.channel;
}

std::string where(const FreeParameter& p) {
  if (is_control(p.quantity)) return std::string(to_string(p.quantity));
  return std::string(to_string(p.quantity)) + " on " +
         (p.channel ? "channel " + std::string(to_string(*p.channel)) : "every channel (tied)");
}

// The number a quantity names, as a (const or mutable) reference into the set or the gains.
template <class Set, class Gains>
auto& field(Set& set, Gains& gains, Quantity q, Channel c) {
  auto& e = set[c];
  switch (q) {
    case Quantity::kK1:
      return e.corrector.k1;
    case Quantity::kK2:
      return e.corrector.k2;
    case Quantity::kAlphaC:
      return e.corrector.alpha_c;
    case Quantity::kEpsC:
      return e.corrector.eps_c;
    case Quantity::kK3:
      return e.observer.k3;
    case Quantity::kK4:
      return e.observer.k4;
    case Quantity::kAlphaO:
      return e.observer.alpha_o;
    case Quantity::kEpsO:
      return e.observer.eps_o;
    case Quantity::kKp1:
      return gains.kp1;
    case Quantity::kKp2:
      return gains.kp2;
    case Quantity::kKa1:
      return gains.ka1;
    case Quantity::kKa2:
      return gains.ka2;
  }
  throw std::invalid_argument("unknown quantity");
}

}  // namespace

std::string_view to_string(Quantity q) noexcept { return name_of(kQuantityNames, q); }
std::optional<Quantity> parse_quantity(std::string_view name) noexcept {
  return value_of(kQuantityNames, name);
}

bool is_corrector(Quantity q) noexcept {
  return q == Quantity::kK1 || q == Quantity::kK2 || q == Quantity::kAlphaC || q == Quantity::kEpsC;
}
bool is_observer(Quantity q) noexcept {
  return q == Quantity::kK3 || q == Quantity::kK4 || q == Quantity::kAlphaO || q == Quantity::kEpsO;
}
bool is_control(Quantity q) noexcept {
  return q == Quantity::kKp1 || q == Quantity::kKp2 || q == Quantity::kKa1 || q == Quantity::kKa2;
}

std::vector<FreeParameter> default_parameters() {
  std::vector<FreeParameter> p;
  for (Quantity q : {Quantity::kK1, Quantity::kK2, Quantity::kK3, Quantity::kK4}) {
    p.push_back({q, std::nullopt, 1e-2, 1e3, true});
  }
  for (Quantity q : {Quantity::kAlphaC, Quantity::kAlphaO}) {
    p.push_back({q, std::nullopt, 0.05, 0.95, false});
  }
  for (Quantity q : {Quantity::kEpsC, Quantity::kEpsO}) {
    p.push_back({q, std::nullopt, 0.05, 0.99, false});
  }
  return p;
}

std::string_view to_string(Aggregation a) noexcept { return name_of(kAggregationNames, a); }
std::optional<Aggregation> parse_aggregation(std::string_view name) noexcept {
  return value_of(kAggregationNames, name);
}

std::string_view to_string(ScenarioAggregation a) noexcept {
  return name_of(kScenarioAggregationNames, a);
}
std::optional<ScenarioAggregation> parse_scenario_aggregation(std::string_view name) noexcept {
  return value_of(kScenarioAggregationNames, name);
}

namespace {

bool weights_valid(const ObjectiveWeights& w, const std::string& field, std::string* why) {
  const std::pair<const char*, double> weights[] = {
      {"position_rms", w.position_rms}, {"position_max", w.position_max},
      {"velocity_rms", w.velocity_rms}, {"settling_time", w.settling_time},
      {"chatter", w.chatter},           {"uncertainty_rms", w.uncertainty_rms},
      {"tracking_rms", w.tracking_rms}, {"control_effort", w.control_effort}};
  bool any_weight = false;
  for (const auto& [name, value] : weights) {
    if (!finite_non_negative(value)) {
      return fail(why, field + "." + name + " must be a finite number >= 0");
    }
    any_weight = any_weight || value > 0.0;
  }
  if (!any_weight) return fail(why, field + ": at least one weight must be > 0");
  return true;
}

bool refs_valid(const std::vector<ScenarioRef>& refs, const std::string& field, std::string* why) {
  for (std::size_t i = 0; i < refs.size(); ++i) {
    const std::string name = field + "[" + std::to_string(i) + "]";
    if (refs[i].scenario.empty()) return fail(why, name + ".scenario must name a scenario");
    for (const auto& [path, value] : refs[i].set) {
      if (path.empty()) return fail(why, name + ".set: a field path must not be empty");
      if (!std::isfinite(value)) return fail(why, name + ".set." + path + " must be finite");
    }
  }
  return true;
}

}  // namespace

bool TuningSpec::is_valid(std::string* why) const {
  if (parameters.empty()) return fail(why, "parameters must name at least one free parameter");
  for (std::size_t i = 0; i < parameters.size(); ++i) {
    const FreeParameter& p = parameters[i];
    const std::string name = "parameters[" + std::to_string(i) + "]";
    if (!std::isfinite(p.lower)) return fail(why, name + ".lower must be a finite number");
    if (!std::isfinite(p.upper)) return fail(why, name + ".upper must be a finite number");
    if (!(p.upper > p.lower)) return fail(why, name + ".upper must be > lower");
    if (p.log_scale && !(p.lower > 0.0)) {
      return fail(why, name + ".lower must be > 0 on a log scale");
    }
    const std::string_view q = to_string(p.quantity);
    if (is_gain(p.quantity) && p.lower < 0.0) {
      return fail(why, name + ".lower must be >= 0 (" + std::string(q) + " is a gain)");
    }
    if (p.quantity == Quantity::kAlphaC || p.quantity == Quantity::kAlphaO) {
      if (p.lower < 0.0) return fail(why, name + ".lower must be >= 0 (" + std::string(q) + ")");
      if (p.upper > 1.0) return fail(why, name + ".upper must be <= 1 (" + std::string(q) + ")");
    }
    if ((p.quantity == Quantity::kEpsC || p.quantity == Quantity::kEpsO) && !(p.lower > 0.0)) {
      return fail(why, name + ".lower must be > 0 (" + std::string(q) + ")");
    }
    for (std::size_t j = 0; j < i; ++j) {
      if (same_target(parameters[j], p)) {
        return fail(why, name + " sets " + where(p) + ", which parameters[" + std::to_string(j) +
                             "] (" + where(parameters[j]) + ") sets already");
      }
    }
  }

  if (!weights_valid(objective.weights, "objective.weights", why)) return false;
  if (!weights_valid(objective.flight_weights, "objective.flight_weights", why)) return false;
  if (!finite_non_negative(objective.k)) {
    return fail(why, "objective.k must be a finite number >= 0");
  }
  if (!(objective.cvar_alpha > 0.0 && objective.cvar_alpha <= 1.0)) {
    return fail(why, "objective.cvar_alpha must lie in (0, 1]");
  }

  for (std::size_t i = 0; i < constraints.ignore.size(); ++i) {
    if (constraints.ignore[i].empty()) {
      return fail(why, "constraints.ignore[" + std::to_string(i) + "] must not be empty");
    }
  }
  const std::pair<const char*, const std::optional<double>*> limits[] = {
      {"min_corrector_damping", &constraints.min_corrector_damping},
      {"min_observer_damping", &constraints.min_observer_damping},
      {"max_corrector_bandwidth", &constraints.max_corrector_bandwidth},
      {"max_observer_bandwidth", &constraints.max_observer_bandwidth},
      {"max_chatter", &constraints.max_chatter}};
  for (const auto& [name, value] : limits) {
    if (*value && !finite_non_negative(**value)) {
      return fail(why, std::string("constraints.") + name + " must be a finite number >= 0");
    }
  }

  if (training_scenarios && !refs_valid(*training_scenarios, "scenarios.training", why)) {
    return false;
  }
  if (validation_scenarios && !refs_valid(*validation_scenarios, "scenarios.validation", why)) {
    return false;
  }
  if (training_seeds < 1) return fail(why, "training_seeds must be >= 1");
  if (validation_seeds < 0) return fail(why, "validation_seeds must be >= 0");
  if (!is_local(local_algorithm)) {
    return fail(why,
                "local_algorithm must be a local algorithm (cobyla, bobyqa, sbplx, "
                "nelder-mead), got " +
                    std::string(to_string(local_algorithm)));
  }
  if (max_evaluations < 1) return fail(why, "max_evaluations must be >= 1");
  if (!finite_non_negative(max_time_s)) {
    return fail(why, "max_time_s must be a finite number >= 0");
  }
  if (!finite_non_negative(ftol_rel)) return fail(why, "ftol_rel must be a finite number >= 0");
  if (!finite_non_negative(xtol_rel)) return fail(why, "xtol_rel must be a finite number >= 0");
  if (starts < 1) return fail(why, "starts must be >= 1");
  return true;
}

double get(const EstimatorSet& set, const ControlGains& gains, const FreeParameter& p) {
  return field(set, gains, p.quantity, p.channel.value_or(Channel::kX));
}

void set(EstimatorSet& set, ControlGains& gains, const FreeParameter& p, double value) {
  if (is_control(p.quantity) || p.channel) {
    field(set, gains, p.quantity, p.channel.value_or(Channel::kX)) = value;
    return;
  }
  for (Channel c : kAllChannels) field(set, gains, p.quantity, c) = value;
}

}  // namespace decotune::tuning
