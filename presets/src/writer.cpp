// Writing presets and scenarios as YAML that reads back to the same structs.
#include <yaml-cpp/yaml.h>

#include <charconv>
#include <cmath>
#include <cstdint>
#include <optional>
#include <stdexcept>
#include <string>
#include <variant>
#include <vector>

#include "builtins.hpp"
#include "decotune/presets/presets.hpp"
#include "schema.hpp"

namespace decotune::presets {
using namespace detail;

namespace {

/// The shortest text that reads back to exactly `v` (std::to_chars), or the YAML spellings of
/// infinity and NaN (which the reader refuses, as it should: such a preset cannot run).
std::string number_text(double v) {
  if (std::isnan(v)) return ".nan";
  if (std::isinf(v)) return v > 0.0 ? ".inf" : "-.inf";
  char buffer[32];
  const auto result = std::to_chars(buffer, buffer + sizeof buffer, v);
  return std::string(buffer, result.ptr);
}

class Writer {
 public:
  Writer() { out_.SetIndent(2); }

  void comment(std::string_view text) { out_ << YAML::Comment(std::string(text)); }
  void key(std::string_view k) { out_ << YAML::Key << std::string(k) << YAML::Value; }
  /// `key: value  # note`
  void number(std::string_view k, double v, std::string_view note = {}) {
    key(k);
    if (const Distribution* d = distribution_at(k)) {
      write_distribution(*d);
    } else {
      out_ << number_text(v);
    }
    if (!note.empty()) comment(note);
  }
  /// From here on, a number whose path below the current map is in `uncertain` is written as
  /// its distribution.
  void uncertain(const std::vector<UncertainNumber>* uncertain) {
    uncertain_ = uncertain;
    uncertain_depth_ = path_.size();
  }
  void integer(std::string_view k, int v, std::string_view note = {}) {
    key(k);
    out_ << v;
    if (!note.empty()) comment(note);
  }
  void unsigned_integer(std::string_view k, std::uint64_t v, std::string_view note = {}) {
    key(k);
    out_ << std::to_string(v);  // digits only: read back as an integer
    if (!note.empty()) comment(note);
  }
  void boolean(std::string_view k, bool v, std::string_view note = {}) {
    key(k);
    out_ << (v ? "true" : "false");
    if (!note.empty()) comment(note);
  }
  void null(std::string_view k, std::string_view note = {}) {
    key(k);
    out_ << YAML::Null;
    if (!note.empty()) comment(note);
  }

  void string(std::string_view k, const std::string& v, std::string_view note = {}) {
    key(k);
    out_ << v;  // the emitter quotes what would not read back as the same string
    if (!note.empty()) comment(note);
  }
  /// `key:  # note` followed by the map the caller writes.
  void begin_map(std::string_view k, std::string_view note = {}, bool flow = false) {
    path_.emplace_back(k);
    index_.push_back(-1);
    out_ << YAML::Key << std::string(k);
    if (!note.empty()) comment(note);
    out_ << YAML::Value;
    if (flow) out_ << YAML::Flow;
    out_ << YAML::BeginMap;
  }
  void begin_list(std::string_view k, std::string_view note, bool flow) {
    path_.emplace_back(k);
    index_.push_back(-1);
    out_ << YAML::Key << std::string(k);
    if (!note.empty()) comment(note);
    out_ << YAML::Value;
    if (flow) out_ << YAML::Flow;
    out_ << YAML::BeginSeq;
  }
  void element(const std::string& v) { out_ << v; }
  /// A map element of the list being written.
  void begin_flow_map() {
    const long i = index_.empty() ? 0 : ++index_.back();
    path_.push_back("[" + std::to_string(i) + "]");
    index_.push_back(-1);
    out_ << YAML::Flow << YAML::BeginMap;
  }
  void begin_document_map() {
    path_.emplace_back();
    index_.push_back(-1);
    out_ << YAML::BeginMap;
  }
  void end_map() {
    pop();
    out_ << YAML::EndMap;
  }
  void end_list() {
    pop();
    out_ << YAML::EndSeq;
  }

  /// The path of `k` in the current map below the depth uncertain() was called at.
  [[nodiscard]] const Distribution* distribution_at(std::string_view k) const {
    if (uncertain_ == nullptr || uncertain_->empty()) return nullptr;
    std::string path;
    for (std::size_t i = uncertain_depth_; i < path_.size(); ++i) {
      if (path_[i].empty()) continue;
      if (!path.empty() && path_[i].front() != '[') path += '.';
      path += path_[i];
    }
    if (!path.empty()) path += '.';
    path += k;
    for (const UncertainNumber& u : *uncertain_) {
      if (u.path == path) return &u.distribution;
    }
    return nullptr;
  }
  /// `{uniform: [a, b]}`, `{normal: {mean: m, std: s, min: lo, max: hi}}`,
  /// `{log-uniform: [a, b]}`, `{choice: [a, b, ...]}`, each followed by `nominal: v` when the
  /// distribution has one.
  void write_distribution(const Distribution& d) {
    out_ << YAML::Flow << YAML::BeginMap << YAML::Key << std::string(to_string(d.kind))
         << YAML::Value;
    switch (d.kind) {
      case Distribution::Kind::kNormal:
        out_ << YAML::Flow << YAML::BeginMap;
        out_ << YAML::Key << "mean" << YAML::Value << number_text(d.a);
        out_ << YAML::Key << "std" << YAML::Value << number_text(d.b);
        if (d.min > -kUnbounded) out_ << YAML::Key << "min" << YAML::Value << number_text(d.min);
        if (d.max < kUnbounded) out_ << YAML::Key << "max" << YAML::Value << number_text(d.max);
        out_ << YAML::EndMap;
        break;
      case Distribution::Kind::kChoice:
        out_ << YAML::Flow << YAML::BeginSeq;
        for (const double c : d.choices) out_ << number_text(c);
        out_ << YAML::EndSeq;
        break;
      case Distribution::Kind::kUniform:
      case Distribution::Kind::kLogUniform:
        out_ << YAML::Flow << YAML::BeginSeq << number_text(d.a) << number_text(d.b)
             << YAML::EndSeq;
        break;
    }
    if (d.nominal_value) {
      out_ << YAML::Key << "nominal" << YAML::Value << number_text(*d.nominal_value);
    }
    out_ << YAML::EndMap;
  }

  std::string finish() {
    if (!out_.good()) throw std::logic_error("presets::to_yaml: " + out_.GetLastError());
    std::string text = out_.c_str();
    text += '\n';
    return text;
  }

 private:
  void pop() {
    if (!path_.empty()) path_.pop_back();
    if (!index_.empty()) index_.pop_back();
  }
  static constexpr double kUnbounded = 1e308;

  YAML::Emitter out_;
  std::vector<std::string> path_;  ///< the keys and list indices of the maps being written
  std::vector<long> index_;        ///< per open map or list: the last element index written
  const std::vector<UncertainNumber>* uncertain_{nullptr};
  std::size_t uncertain_depth_{0};
};

template <class Params>
void write_estimator(Writer& w, std::string_view key, std::string_view note, const Params& p,
                     const EstimatorSchema<Params>& schema) {
  w.begin_map(key, note);
  w.number(schema.keys[0], p.*schema.k_a);
  w.number(schema.keys[1], p.*schema.k_b);
  w.number(schema.keys[2], p.*schema.alpha, "fractional exponent (dimensionless)");
  w.number(schema.keys[3], p.*schema.eps, "time-scale parameter (dimensionless)");
  w.end_map();
}

/// The fields of `p` that differ from `base`, as a flow map under `key`; nothing when none do.
template <class Params>
void write_override(Writer& w, std::string_view key, const Params& base, const Params& p,
                    const EstimatorSchema<Params>& schema) {
  if (p == base) return;
  const std::pair<std::string_view, double Params::*> fields[] = {{schema.keys[0], schema.k_a},
                                                                  {schema.keys[1], schema.k_b},
                                                                  {schema.keys[2], schema.alpha},
                                                                  {schema.keys[3], schema.eps}};
  w.begin_map(key, {}, true);
  for (const auto& [name, member] : fields) {
    if (!(p.*member == base.*member)) w.number(name, p.*member);
  }
  w.end_map();
}

void write_estimators(Writer& w, const EstimatorSet& set) {
  w.begin_map("estimators");
  w.number("sample_period_s", set.sample_period_s, "Ts, the estimators' sample period (s)");
  w.string("discretisation", std::string(to_string(set.discretisation)),
           "forward-euler | rk4 | semi-implicit");
  const ChannelEstimators& defaults = set[Channel::kX];
  write_estimator(w, "corrector", "signal corrector, eq. (13), on every channel but those below",
                  defaults.corrector, kCorrectorSchema);
  write_estimator(w, "observer", "uncertainty observer, eq. (14), likewise", defaults.observer,
                  kObserverSchema);
  bool any = false;
  for (Channel c : kAllChannels) any = any || !(set[c] == defaults);
  constexpr std::string_view note = "per-channel values that differ from the ones above";
  w.begin_map("channels", any ? note : std::string_view{}, !any);
  for (Channel c : kAllChannels) {
    if (set[c] == defaults) continue;
    w.begin_map(to_string(c));
    write_override(w, "corrector", defaults.corrector, set[c].corrector, kCorrectorSchema);
    write_override(w, "observer", defaults.observer, set[c].observer, kObserverSchema);
    w.end_map();
  }
  w.end_map();
  if (!any) w.comment(note);
  w.end_map();
}

void write_control(Writer& w, const ControlGains& g) {
  w.begin_map("control", "gains of the position law (27) and the attitude law (29)");
  w.number("kp1", g.kp1, "position error gain (1/s^2)");
  w.number("kp2", g.kp2, "velocity error gain (1/s)");
  w.number("ka1", g.ka1, "attitude error gain (1/s^2)");
  w.number("ka2", g.ka2, "attitude rate error gain (1/s)");
  w.end_map();
}

void write_tolerances(Writer& w, const DesignTolerances& t) {
  static constexpr const char* kComments[] = {
      "amplitude of xh1 - y1 the corrector is judged at (m or rad)",
      "amplitude of xh3 - y2 the observer is judged at (m/s or rad/s)",
      "largest sensing-error effect delta_c of eq. (62)",
      "largest RMS of position noise passed to xh1 (m or rad)",
      "largest RMS of velocity noise passed to xh4 (m/s^2 or rad/s^2)",
      "largest predicted chatter band of the corrector's velocity error at Ts (m/s)"};
  w.begin_map("tolerances", "what decotune check holds the set to, beside the paper's rules");
  for (std::size_t i = 0; i < kToleranceKeys.size(); ++i) {
    w.number(kToleranceKeys[i], t.*kToleranceMembers[i], kComments[i]);
  }
  w.end_map();
}

template <class T, std::size_t N>
void write_noted(Writer& w, const std::array<NotedField<T>, N>& fields, const T& value) {
  for (const NotedField<T>& f : fields) w.number(f.key, value.*f.member, f.note);
}

/// A list of `tuning.scenarios`: null for the default, else each entry as its name or
/// `{scenario: NAME, set: {path: value}}`.
void write_scenario_refs(Writer& w, std::string_view key,
                         const std::optional<std::vector<tuning::ScenarioRef>>& refs,
                         std::string_view default_note) {
  if (!refs) {
    w.null(key, default_note);
    return;
  }
  w.begin_list(key, {}, refs->empty());
  for (const tuning::ScenarioRef& r : *refs) {
    if (r.set.empty()) {
      w.element(r.scenario);
      continue;
    }
    w.begin_flow_map();
    w.string("scenario", r.scenario);
    w.begin_map("set", {}, true);
    for (const auto& [path, value] : r.set) w.number(path, value);
    w.end_map();
    w.end_map();
  }
  w.end_list();
}

/// The whole `tuning:` section, every field written (the parameters too), so that a tuned
/// preset says what it was tuned for.
void write_tuning(Writer& w, const tuning::TuningSpec& spec) {
  w.begin_map("tuning", "what decotune tune searches and how");
  w.begin_list("parameters",
               "channel: all (tied) | x | y | z | psi | theta | phi; scale: log | linear; "
               "bounds in the quantity's unit",
               spec.parameters.empty());
  for (const tuning::FreeParameter& p : spec.parameters) {
    w.begin_flow_map();
    w.string("name", std::string(tuning::to_string(p.quantity)));
    // A control gain's channel is ignored: written as the tied one it reads back as.
    const bool tied = !p.channel || tuning::is_control(p.quantity);
    w.string("channel", std::string(tied ? kTiedChannel : to_string(*p.channel)));
    w.number("lower", p.lower);
    w.number("upper", p.upper);
    w.string("scale", std::string(kScaleNames[p.log_scale ? 1 : 0]));
    w.end_map();
  }
  w.end_list();

  const tuning::Objective& o = spec.objective;
  w.begin_map("objective", "a run's cost, sum of weight * metric, aggregated over the seeds");
  w.begin_map("weights", "the weight of each metric, per unit of the metric; 0 leaves it out");
  write_noted(w, kWeightFields, o.weights);
  w.end_map();
  w.begin_map("flight_weights", "the same, for a closed-loop flight");
  write_noted(w, kWeightFields, o.flight_weights);
  w.end_map();
  w.string("aggregation", std::string(tuning::to_string(o.aggregation)),
           "mean | worst | mean-plus-k-std | cvar");
  w.number("k", o.k, "for mean-plus-k-std: mean + k std (dimensionless)");
  w.number("cvar_alpha", o.cvar_alpha,
           "for cvar: the mean of the worst ceil(cvar_alpha n) costs, in (0, 1]");
  w.end_map();

  const tuning::Constraints& c = spec.constraints;
  w.begin_map("constraints", "besides the bounds; the error rules of decotune check always hold");
  w.boolean(kWarningsKey, c.warnings, "hold the warning rules of decotune check too");
  w.begin_list(kIgnoreKey, {}, true);
  for (const std::string& prefix : c.ignore) w.element(prefix);
  w.end_list();
  w.comment("rule id prefixes left out, e.g. corrector.filtering");
  for (const OptionalLimit& f : kLimitFields) {
    if (const std::optional<double>& limit = c.*f.member) {
      w.number(f.key, *limit, f.note);
    } else {
      w.null(f.key, std::string(f.note) + "; null: none");
    }
  }
  w.end_map();

  w.begin_map("seeds", "Monte-Carlo seeds of the scenario's noise and errors");
  for (const IntegerField& f : kSeedCountFields) w.integer(f.key, spec.*f.member, f.note);
  w.unsigned_integer(kBaseSeedKey, spec.base_seed,
                     "both sets are derived from it, disjoint from each other");
  w.end_map();
  w.begin_map("scenarios",
              "what the cost is taken over besides the scenario tuned on, and "
              "what the result is checked on");
  w.string("aggregation", std::string(tuning::to_string(spec.scenario_aggregation)),
           "the training scenarios' costs: mean | worst (minimax)");
  write_scenario_refs(w, "training", spec.training_scenarios,
                      "null: none, or paper-uncertainty for a flight without Delta");
  write_scenario_refs(w, "validation", spec.validation_scenarios,
                      "null: paper-flight, or for a flight the other scenarios of the paper");
  w.end_map();
  w.boolean("decoupled", spec.decoupled,
            "open loop: tune the corrector and the observer as two sub-problems");

  w.begin_map("optimizer", "NLopt");
  std::string algorithms;
  for (tuning::Algorithm a : kAlgorithms) {
    algorithms += (algorithms.empty() ? "" : " | ") + std::string(tuning::to_string(a));
  }
  w.string(kAlgorithmKey, std::string(tuning::to_string(spec.algorithm)), algorithms);
  w.string(kLocalAlgorithmKey, std::string(tuning::to_string(spec.local_algorithm)),
           "the local search of mlsl and auglag: cobyla | bobyqa | sbplx | nelder-mead");
  for (const OptimizerField& f : kOptimizerFields) {
    if (f.integer != nullptr) {
      w.integer(f.key, spec.*f.integer, f.note);
    } else {
      w.number(f.key, spec.*f.number, f.note);
    }
  }
  w.end_map();
  w.end_map();
}

template <class Field, class T>
void write_fields(Writer& w, std::span<const Field> fields, const T& value) {
  for (const Field& f : fields) w.number(f.key, value.*f.member);
}

void write_signal(Writer& w, std::string_view key, std::string_view note, const SignalSpec& s) {
  w.begin_list(key, note, s.components.empty());
  for (const SignalComponent& c : s.components) {
    w.begin_flow_map();
    w.string("type", std::string(to_string(c.kind)));
    write_fields(w, signal_fields(c.kind), c);
    if (c.kind == SignalComponent::Kind::kRandom) w.integer(kCountKey, c.count);
    w.end_map();
  }
  w.end_list();
}

void write_sensor(Writer& w, std::string_view key, std::string_view note, std::string_view unit,
                  const SensorSpec& s) {
  w.begin_map(key, note);
  w.number("rate_hz", s.rate_hz, "(Hz)");
  w.number("bias", s.bias, unit);
  w.begin_map("noise", {}, true);
  w.string("type", std::string(to_string(s.noise.kind)));
  write_fields(w, noise_fields(s.noise.kind), s.noise);
  w.end_map();
  w.begin_map("dropout", {}, true);
  w.number("probability", s.dropout.probability);
  w.number("mean_duration_s", s.dropout.mean_duration_s);
  w.end_map();
  w.end_map();
}

void write_measurement_error(Writer& w, std::string_view key, std::string_view note,
                             std::string_view bound_note, const MeasurementErrorSpec& e) {
  w.begin_map(key, note);
  w.number("bound_m", e.bound_m, bound_note);
  w.begin_list("components", {}, e.components.empty());
  for (const ErrorComponent& c : e.components) {
    w.begin_flow_map();
    w.string("type", std::string(to_string(c.kind)));
    write_fields(w, error_fields(c.kind), c);
    w.end_map();
  }
  w.end_list();
  w.end_map();
}

void write_baseline(Writer& w, const std::optional<KalmanBaselineParams>& baseline) {
  if (!baseline) {
    w.null("baseline", "no Kalman baseline");
    return;
  }
  const KalmanBaselineParams& b = *baseline;
  w.begin_map("baseline", "Kalman-filter GPS/radar fusion run beside the estimators");
  w.number("position_std", b.position_std, "assumed std of y1 - x1 (m)");
  w.number("velocity_std", b.velocity_std, "assumed std of the velocity reading (m/s)");
  w.number("acceleration_std", b.acceleration_std, "unknown acceleration as white noise (m/s^2)");
  w.string("estimate_velocity_bias", b.estimate_velocity_bias ? "true" : "false");
  w.number("velocity_bias_walk", b.velocity_bias_walk, "(m/s per sqrt(s))");
  w.end_map();
}

/// Every field of a double-integrator scenario, in the order of the shipped files.
void write_scenario_fields(Writer& w, const DoubleIntegratorScenario& s) {
  w.uncertain(&s.uncertain);
  w.string("name", s.name);
  w.string("description", s.description);
  w.string("plant", std::string(kPlantDoubleIntegrator));
  w.string("channel", std::string(to_string(s.channel)), "whose estimator parameters run here");
  w.number("duration_s", s.duration_s, "(s)");
  w.number("plant_step_s", s.plant_step_s, "RK4 step of the plant (s)");
  w.number("settle_after_s", s.settle_after_s, "metrics cover t >= this (s)");
  w.number("position_tolerance_m", s.position_tolerance_m,
           "band of |xh1 - x1| for the settling time (m)");
  w.number("uncertainty_tolerance", s.uncertainty_tolerance,
           "band of |xh4 - sigma| for the settling time (m/s^2)");
  w.begin_map("initial_state");
  w.number("x1_m", s.x1_initial_m, "(m)");
  w.number("x2_m_per_s", s.x2_initial_m_per_s, "(m/s)");
  w.end_map();
  w.string("estimator_start", std::string(to_string(s.estimator_start)), "zero | measurement");
  write_signal(w, "known_input", "h(t) (m/s^2)", s.known_input);
  write_signal(w, "uncertainty", "sigma(t) (m/s^2)", s.uncertainty);
  write_measurement_error(w, "measurement_error", "d(t) (m), clamped to +-bound_m (L_d)", "(m)",
                          s.measurement_error);
  write_sensor(w, "position_sensor", "y1 = x1 + bias + d + n1 (m)", "(m)", s.position_sensor);
  write_sensor(w, "velocity_sensor", "y2 = x2 + bias + n2 (m/s)", "(m/s)", s.velocity_sensor);
  write_baseline(w, s.baseline);
}

/// Every field of a quadrotor scenario, in the order of the shipped files.
void write_scenario_fields(Writer& w, const QuadrotorScenario& s) {
  w.uncertain(&s.uncertain);
  w.string("name", s.name);
  w.string("description", s.description);
  w.string("plant", std::string(kPlantQuadrotor));
  w.number("duration_s", s.duration_s, "(s)");
  w.number("plant_step_s", s.plant_step_s, "RK4 step of the plant (s)");
  w.number("settle_after_s", s.settle_after_s, "metrics cover t >= this (s)");
  w.number("position_tolerance_m", s.position_tolerance_m,
           "band of |p_hat - p| for the settling time (m)");
  w.string("estimator_start", std::string(to_string(s.estimator_start)), "zero | measurement");
  w.begin_map("vehicle", "the quadrotor of eqs. (20)-(21): Table I, rotor limit and drag");
  write_noted(w, kVehicleFields, s.vehicle);
  w.end_map();
  w.begin_map("trajectory", "take-off, climb to altitude, circle");
  write_noted(w, kTrajectoryFields, s.trajectory);
  w.string(kClockwiseKey, s.trajectory.clockwise ? "true" : "false", "seen from above");
  w.end_map();
  w.begin_map("delta", "Delta of eq. (20): x, y, z (N); psi, theta, phi (N m)");
  for (Channel c : kAllChannels) {
    write_signal(w, to_string(c), {}, s.delta[static_cast<std::size_t>(c)]);
  }
  w.end_map();
  const FlightSensors& f = s.sensors;
  w.begin_map("sensors", "each applies to every axis it covers, an independent draw per axis");
  write_sensor(w, "gps", "GPS position, y1 of x, y, z (m)", "(m)", f.gps);
  write_measurement_error(w, "gps_error", "the GPS's large error d(t) per axis (m)",
                          "(m): d is clamped to +-bound_m", f.gps_error);
  write_sensor(w, "radar", "Doppler radar velocity, y2 of x, y, z (m/s)", "(m/s)", f.radar);
  write_sensor(w, "imu", "attitude, y1 of psi, theta, phi (rad)", "(rad)", f.imu);
  write_measurement_error(w, "imu_error", "the attitude's large error per angle (rad)",
                          "(rad, despite the name): clamped to +-bound_m", f.imu_error);
  w.number("imu_acceleration_coupling", f.imu_acceleration_coupling,
           "share of the acceleration the accelerometer tilt sees, in [0, 1]");
  write_sensor(w, "gyro", "gyro rates, y2 of psi, theta, phi (rad/s)", "(rad/s)", f.gyro);
  w.end_map();
  write_baseline(w, s.baseline);
}

/// The built-in scenario a written preset names as its base: the scenario's own name when it
/// is a built-in of the same plant, else the default of its plant. Every field is written
/// under it, so only its plant matters.
std::string base_for(const Scenario& scenario) {
  const std::string& name = scenario_name(scenario);
  if (auto text = builtin_text(kScenarioKind, name)) {
    if (parse_scenario(*text, std::string(kBuiltinPrefix) + name).index() == scenario.index()) {
      return name;
    }
  }
  return std::string(scenario.index() == 1 ? kDefaultQuadrotorScenario : kDefaultScenario);
}

}  // namespace

std::string to_yaml(const Preset& preset) {
  Writer w;
  w.comment(
      "decotune preset, written by decotune.\n"
      "Units: a channel's position is in m (x, y, z) or rad (psi, theta, phi), time in s.");
  w.begin_document_map();
  w.string("name", preset.name);
  w.string("description", preset.description);
  write_estimators(w, preset.estimators);
  write_control(w, preset.control);
  write_tolerances(w, preset.tolerances);
  write_tuning(w, preset.tuning);
  // Every scenario field is written, so the preset means the same even if the base changes.
  w.begin_map("scenario", "the default scenario, in full");
  w.string("base", base_for(preset.scenario), "the built-in scenario the fields below replace");
  std::visit([&w](const auto& s) { write_scenario_fields(w, s); }, preset.scenario);
  w.end_map();
  w.end_map();
  return w.finish();
}

std::string to_yaml(const DoubleIntegratorScenario& scenario) {
  Writer w;
  w.comment(
      "decotune scenario, written by decotune: the uncertain double integrator of eq. (11).\n"
      "Units: positions in m, velocities in m/s, accelerations in m/s^2, time in s.");
  w.begin_document_map();
  write_scenario_fields(w, scenario);
  w.end_map();
  return w.finish();
}

std::string to_yaml(const QuadrotorScenario& scenario) {
  Writer w;
  w.comment(
      "decotune scenario, written by decotune: the quadrotor flight of section 6 (eqs. 20-21).\n"
      "Units: positions in m, angles in rad, forces in N, torques in N m, time in s.");
  w.begin_document_map();
  write_scenario_fields(w, scenario);
  w.end_map();
  return w.finish();
}

std::string to_yaml(const Scenario& scenario) {
  return std::visit([](const auto& s) { return to_yaml(s); }, scenario);
}

std::string_view plant_name(const Scenario& scenario) noexcept {
  return kPlantNames[scenario.index()];
}

const std::string& scenario_name(const Scenario& scenario) noexcept {
  return std::visit([](const auto& s) -> const std::string& { return s.name; }, scenario);
}

}  // namespace decotune::presets
