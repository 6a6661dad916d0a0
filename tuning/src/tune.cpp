#include "decotune/tuning/tune.hpp"

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <functional>
#include <limits>
#include <memory>
#include <optional>
#include <sstream>
#include <stdexcept>
#include <thread>
#include <utility>
#include <variant>

#include "decotune/analysis/discrete.hpp"
#include "decotune/analysis/quasi_linear.hpp"
#include "decotune/analysis/rules.hpp"
#include "decotune/engine/simulator.hpp"
#include "thread_pool.hpp"

namespace decotune::tuning {

namespace {

// The cost of a run that diverged or gave a non-finite metric, and the value of a constraint
// that cannot be computed (its rule is undefined at the candidate, or its value is not finite).
constexpr double kPenalty = 1e6;
constexpr double kViolated = 1e6;
// At most this many estimator samples are recorded over all seeds of an open-loop scenario
// (56 bytes each: 1.1 GB).
constexpr double kMaxRecordedSamples = 2e7;

std::size_t index(Channel c) noexcept { return static_cast<std::size_t>(c); }

// What the replay of an open-loop run needs of each estimator sample: the truth, the inputs the
// estimators read, and the time (the metric window and the settling tracker use it).
struct Sample {
  double t, x1, x2, sigma, h, y1, y2;
};

// The constraints of one channel, in check_channel's order, then the user's own.
enum class ConstraintKind {
  kRule,
  kMinCorrectorDamping,
  kMaxCorrectorBandwidth,
  kMaxChatter,
  kMinObserverDamping,
  kMaxObserverBandwidth,
};

struct ConstraintEntry {
  Channel channel;
  ConstraintKind kind;
  std::string rule_id;  // for kRule: the rule's id without the channel
  bool corrector;       // of the corrector's part (else the observer's)
  std::string id;       // "x:corrector.hurwitz", "x:min_corrector_damping"
};

bool in_part(const ConstraintEntry& e, Part part) noexcept {
  return part == Part::kAll || (part == Part::kCorrector) == e.corrector;
}

// g = (threshold - value)/s for > and >=, the negative for < and <=, with s = |threshold|, or 1
// for a zero threshold (problem.hpp, Constraints); a non-finite g counts as violated. Dividing
// by a tiny number instead would give the optimiser margins of 1e12 beside margins of order 1,
// which AUGLAG's and COBYLA's penalty scaling handles badly.
double scaled_margin(double value, bool at_least, double threshold) {
  const double scale = threshold != 0.0 ? std::fabs(threshold) : 1.0;
  const double g = at_least ? (threshold - value) / scale : (value - threshold) / scale;
  return std::isfinite(g) ? g : kViolated;
}

double rule_margin(const analysis::Rule& r) {
  const bool at_least = r.relation == ">" || r.relation == ">=";
  return scaled_margin(r.value, at_least, r.threshold);
}

bool has_corrector_model(const CorrectorParams& c) {
  return c.is_valid() && c.k1 > 0.0 && c.k2 > 0.0;
}
bool has_observer_model(const ObserverParams& o) {
  return o.is_valid() && o.k3 > 0.0 && o.k4 > 0.0;
}

double run_cost(const RunMetrics& m, Part part, const ObjectiveWeights& w, double chatter) {
  double cost = 0.0;
  if (part != Part::kObserver) {
    cost += w.position_rms * m.position_rms + w.position_max * m.position_max +
            w.velocity_rms * m.velocity_rms + w.settling_time * m.settling_time;
    if (w.chatter > 0.0) cost += w.chatter * chatter;
  }
  if (part != Part::kCorrector) cost += w.uncertainty_rms * m.uncertainty_rms;
  if (part == Part::kAll)
    cost += w.tracking_rms * m.tracking_rms + w.control_effort * m.control_effort;
  return cost;
}

// The discrete-time figures of one channel's parameters (analysis/discrete.hpp); the ones not
// asked for stay at zero (their rules are then left out of the result).
struct ChannelFigures {
  analysis::ChatterBand band{std::nullopt, 0.0, 0.0};
  bool band_done{false};
  double observer_band{0.0};
  double observer_boundary{0.0};
  bool observer_done{false};
};

}  // namespace

std::string_view to_string(Part p) noexcept {
  switch (p) {
    case Part::kAll:
      return "all";
    case Part::kCorrector:
      return "corrector";
    case Part::kObserver:
      return "observer";
  }
  return "all";
}

double aggregate(std::span<const double> costs, const Objective& objective) {
  const std::size_t n = costs.size();
  if (n == 0) return std::numeric_limits<double>::quiet_NaN();
  double sum = 0.0;
  for (const double c : costs) sum += c;
  const double mean = sum / static_cast<double>(n);
  switch (objective.aggregation) {
    case Aggregation::kMean:
      return mean;
    case Aggregation::kWorst:
      return *std::max_element(costs.begin(), costs.end());
    case Aggregation::kMeanPlusKStd: {
      double ss = 0.0;
      for (const double c : costs) ss += (c - mean) * (c - mean);
      return mean + objective.k * std::sqrt(ss / static_cast<double>(n));
    }
    case Aggregation::kCvar: {
      std::vector<double> sorted(costs.begin(), costs.end());
      std::sort(sorted.begin(), sorted.end(), std::greater<>());
      // ceil(alpha n) with alpha n rounded to 1e-9 first, so that 0.3 * 10 (3.0000000000000004)
      // counts 3 runs, not 4.
      const double an = std::round(objective.cvar_alpha * static_cast<double>(n) * 1e9) / 1e9;
      const auto m = std::clamp<std::size_t>(static_cast<std::size_t>(std::ceil(an)), 1, n);
      double tail = 0.0;
      for (std::size_t i = 0; i < m; ++i) tail += sorted[i];
      return tail / static_cast<double>(m);
    }
  }
  return mean;
}

// ---------------------------------------------------------------------------------------------
// Evaluator

struct Evaluator::Impl {
  Scenario scenario;
  Candidate base;
  DesignTolerances tolerances;
  TuningSpec spec;
  const DoubleIntegratorScenario* open{nullptr};  // into `scenario`, when open loop
  const QuadrotorScenario* flight{nullptr};
  std::vector<std::uint64_t> training, validation;
  // Open loop: each seed's estimator samples, recorded once (the truth does not depend on the
  // estimators, which do not act on the plant).
  std::vector<std::vector<Sample>> training_runs, validation_runs;
  double window_tol{0.0};  // simulate()'s tolerance of event times
  std::array<analysis::RuleContext, 6> contexts{};
  // Which estimators of which channels the free parameters touch.
  std::array<bool, 6> corrector_touched{}, observer_touched{};
  std::vector<ConstraintEntry> constraints;  // Part::kAll's, in constraint_ids() order
  // Nothing here changes after construction: evaluate() keeps no container (or anything else)
  // per evaluation, so memory does not grow with the number of evaluations.
  mutable detail::ThreadPool pool;  // evaluate() is const; the pool serialises its calls

  Impl(Scenario s, Candidate b, DesignTolerances t, TuningSpec sp, int threads)
      : scenario(std::move(s)),
        base(std::move(b)),
        tolerances(t),
        spec(std::move(sp)),
        pool(threads) {}

  [[nodiscard]] double duration() const { return open ? open->duration_s : flight->duration_s; }
  /// The weights of this scenario's runs: a flight's own (objective.flight_weights).
  [[nodiscard]] const ObjectiveWeights& weights() const {
    return flight ? spec.objective.flight_weights : spec.objective.weights;
  }

  void record();
  void build_constraints();
  [[nodiscard]] RunMetrics replay(const std::vector<Sample>& run, const Candidate& c,
                                  Part part) const;
  [[nodiscard]] RunMetrics fly(std::uint64_t seed, const Candidate& c) const;
  void analyse(const Candidate& c, Part part, std::vector<double>& g, double& chatter) const;
};

namespace {

int resolve_threads(int threads) {
  if (threads > 0) return std::min(threads, kMaxThreads);
  const unsigned hw = std::thread::hardware_concurrency();
  return hw == 0 ? 1 : static_cast<int>(std::min(hw, static_cast<unsigned>(kMaxThreads)));
}

void require(bool ok, const std::string& message) {
  if (!ok) throw std::invalid_argument(message);
}

}  // namespace

Evaluator::Evaluator(Scenario scenario, Candidate base, DesignTolerances tolerances,
                     TuningSpec spec, int threads) {
  std::string why;
  require(spec.is_valid(&why), why);
  require(std::isfinite(tolerances.corrector_amplitude) && tolerances.corrector_amplitude > 0.0,
          "tolerances.corrector_amplitude must be a finite number > 0");
  require(std::isfinite(tolerances.observer_amplitude) && tolerances.observer_amplitude > 0.0,
          "tolerances.observer_amplitude must be a finite number > 0");
  require(std::isfinite(base.estimators.sample_period_s) && base.estimators.sample_period_s > 0.0,
          "estimators.sample_period_s must be a finite number > 0");

  auto impl = std::make_unique<Impl>(std::move(scenario), std::move(base), tolerances,
                                     std::move(spec), resolve_threads(threads));
  Impl& m = *impl;
  if (const auto* di = std::get_if<DoubleIntegratorScenario>(&m.scenario)) {
    m.open = di;
    require(is_valid(*di, &why), "scenario: " + why);
  } else {
    m.flight = &std::get<QuadrotorScenario>(m.scenario);
    require(is_valid(*m.flight, &why), "scenario: " + why);
    const double events =
        flight_events(*m.flight, m.base.estimators.sample_period_s, m.flight->duration_s);
    require(events <= kMaxSimulationEvents,
            "scenario: duration_s, plant_step_s, the sensor rates and sample_period_s ask for "
            "more plant steps and samples than a run may take (shorten the flight)");
  }
  const double settle_after = m.open ? m.open->settle_after_s : m.flight->settle_after_s;
  require(settle_after < m.duration(),
          "scenario: settle_after_s must be < duration_s for tuning (the metric window is empty)");

  for (std::size_t i = 0; i < m.spec.parameters.size(); ++i) {
    const FreeParameter& p = m.spec.parameters[i];
    const std::string name = "parameters[" + std::to_string(i) + "]";
    if (m.open) {
      require(!is_control(p.quantity),
              name + ": " + std::string(to_string(p.quantity)) +
                  " is a control gain, which only a closed-loop (quadrotor) scenario uses");
      if (p.channel && *p.channel != m.open->channel) {
        throw std::invalid_argument(name + ": channel " + std::string(to_string(*p.channel)) +
                                    " does not run in the open-loop scenario (its channel is " +
                                    std::string(to_string(m.open->channel)) + ")");
      }
    }
    if (is_control(p.quantity)) continue;
    for (Channel c : kAllChannels) {
      const bool touched = p.channel ? *p.channel == c : (m.flight || c == m.open->channel);
      if (!touched) continue;
      (is_corrector(p.quantity) ? m.corrector_touched : m.observer_touched)[index(c)] = true;
    }
  }

  m.training = make_seeds(m.spec.base_seed, SeedRole::kTraining, m.spec.training_seeds);
  m.validation = make_seeds(m.spec.base_seed, SeedRole::kValidation, m.spec.validation_seeds);

  if (m.open) {
    m.contexts.fill(analysis::rule_context(*m.open));
  } else {
    // A flight's rules see its sensors: GPS and radar for the positions, IMU and gyro for the
    // angles. L_p, the bound of |x2'|, is 0: in closed loop x2' depends on the controller and
    // has no a priori bound the scenario states (so the sensing-error rule counts L_d alone).
    const FlightSensors& s = m.flight->sensors;
    for (Channel c : kAllChannels) {
      analysis::RuleContext& ctx = m.contexts[index(c)];
      const bool angle = is_angular(c);
      ctx.l_d = angle ? s.imu_error.bound_m : s.gps_error.bound_m;
      ctx.l_p = 0.0;
      const SensorSpec& pos = angle ? s.imu : s.gps;
      const SensorSpec& vel = angle ? s.gyro : s.radar;
      ctx.position_noise_std = pos.noise.standard_deviation();
      ctx.position_rate_hz = pos.rate_hz;
      ctx.velocity_noise_std = vel.noise.standard_deviation();
      ctx.velocity_rate_hz = vel.rate_hz;
    }
  }
  m.build_constraints();
  if (m.open) m.record();
  impl_ = impl.release();
}

Evaluator::~Evaluator() { delete impl_; }

bool Evaluator::open_loop() const noexcept { return impl_->open != nullptr; }

int Evaluator::threads() const noexcept { return impl_->pool.threads(); }

const std::vector<std::uint64_t>& Evaluator::seeds(SeedRole role) const noexcept {
  return role == SeedRole::kTraining ? impl_->training : impl_->validation;
}

void Evaluator::Impl::record() {
  const DoubleIntegratorScenario& s = *open;
  const double ts = base.estimators.sample_period_s;
  const double per_run = std::floor(s.duration_s / ts) + 2.0;
  const double total = per_run * static_cast<double>(training.size() + validation.size());
  require(total <= kMaxRecordedSamples,
          "scenario: duration_s / sample_period_s and the seeds ask for " +
              std::to_string(static_cast<long long>(total)) +
              " recorded samples; at most 2e7 are kept (shorten the run or use fewer seeds)");
  // simulate()'s tolerance of event times: events closer than it are simultaneous.
  window_tol = 1e-9 * std::min({1.0 / s.position_sensor.rate_hz, 1.0 / s.velocity_sensor.rate_hz,
                                ts, s.plant_step_s});

  // The recording runs estimators that cannot diverge (the paper's set, semi-implicit), so it
  // covers the whole run unless the plant itself leaves the simulator's range; the candidate's
  // own estimators are replayed on it.
  EstimatorSet recorder;
  recorder.discretisation = Discretisation::kSemiImplicit;
  recorder.sample_period_s = ts;

  training_runs.resize(training.size());
  validation_runs.resize(validation.size());
  const std::size_t n_train = training.size();
  pool.parallel_for(n_train + validation.size(), [&](std::size_t i) {
    const bool train = i < n_train;
    std::vector<Sample>& out = train ? training_runs[i] : validation_runs[i - n_train];
    out.reserve(static_cast<std::size_t>(per_run));
    SimulationOptions options;
    options.seed = train ? training[i] : validation[i - n_train];
    options.trace = [&out](const TraceSample& t) {
      out.push_back({t.t, t.x1, t.x2, t.sigma, t.h, t.y1, t.y2});
    };
    (void)simulate(s, recorder, options);
  });
}

void Evaluator::Impl::build_constraints() {
  // The ids (and their order) come from a set with every rule defined: check_channel leaves a
  // rule out where it is undefined (a filtering rule without positive gains), and an undefined
  // rule at a candidate then counts as violated. The chatter figures are not needed for ids.
  const analysis::ChatterBand no_band{std::nullopt, 0.0, 0.0};
  const analysis::DiscreteFigures none{&no_band, 0.0, 0.0};
  const Constraints& k = spec.constraints;
  auto ignored = [&](const std::string& id, Channel c) {
    const std::string full = std::string(to_string(c)) + ":" + id;
    for (const std::string& prefix : k.ignore) {
      if (id.starts_with(prefix) || full.starts_with(prefix)) return true;
    }
    return false;
  };
  for (Channel c : kAllChannels) {
    const bool corr = corrector_touched[index(c)];
    const bool obs = observer_touched[index(c)];
    if (!corr && !obs) continue;
    const std::string prefix = std::string(to_string(c)) + ":";
    const std::vector<analysis::Rule> rules = analysis::check_channel(
        ChannelEstimators{}, c, base.estimators.discretisation, base.estimators.sample_period_s,
        tolerances, contexts[index(c)], &none);
    for (const analysis::Rule& r : rules) {
      const bool is_corr = r.id.starts_with("corrector.");
      if (!(is_corr ? corr : obs)) continue;
      if (r.severity == analysis::Severity::kWarning && !k.warnings) continue;
      if (ignored(r.id, c)) continue;
      constraints.push_back({c, ConstraintKind::kRule, r.id, is_corr, prefix + r.id});
    }
    auto user = [&](bool on, ConstraintKind kind, bool is_corr, const char* name) {
      if (on) constraints.push_back({c, kind, "", is_corr, prefix + name});
    };
    user(corr && k.min_corrector_damping, ConstraintKind::kMinCorrectorDamping, true,
         "min_corrector_damping");
    user(corr && k.max_corrector_bandwidth, ConstraintKind::kMaxCorrectorBandwidth, true,
         "max_corrector_bandwidth");
    user(corr && k.max_chatter, ConstraintKind::kMaxChatter, true, "max_chatter");
    user(obs && k.min_observer_damping, ConstraintKind::kMinObserverDamping, false,
         "min_observer_damping");
    user(obs && k.max_observer_bandwidth, ConstraintKind::kMaxObserverBandwidth, false,
         "max_observer_bandwidth");
  }
}

std::vector<std::string> Evaluator::constraint_ids(Part part) const {
  std::vector<std::string> ids;
  for (const ConstraintEntry& e : impl_->constraints) {
    if (in_part(e, part)) ids.push_back(e.id);
  }
  return ids;
}

RunMetrics Evaluator::Impl::replay(const std::vector<Sample>& run, const Candidate& cand,
                                   Part part) const {
  // The arithmetic of simulate() (engine/src/simulator.cpp) sample by sample, so the metrics are
  // the same to the last bit: estimator_start at k = 0, the settling tracker over every sample,
  // the window t >= settle_after_s - tol, the step, the divergence test.
  const DoubleIntegratorScenario& s = *open;
  const ChannelEstimators& params = cand.estimators[s.channel];
  const bool do_c = part != Part::kObserver;
  const bool do_o = part != Part::kCorrector;
  const Discretisation method = cand.estimators.discretisation;
  const double ts = cand.estimators.sample_period_s;
  const double window_start = s.settle_after_s - window_tol;
  const bool measured_start = s.estimator_start == EstimatorStart::kMeasurement;

  RunMetrics out;
  std::optional<SignalCorrector> corrector;
  std::optional<UncertaintyObserver> observer;
  try {
    if (do_c) corrector.emplace(params.corrector);
    if (do_o) observer.emplace(params.observer);
  } catch (const std::invalid_argument&) {
    out.diverged = true;  // parameters that cannot be simulated
    return out;
  }
  ErrorStats position, velocity, uncertainty;
  SettlingTracker settling(s.position_tolerance_m);
  CorrectorState c;
  ObserverState o;
  constexpr double kLimit = 1e12;
  bool diverged = false;
  for (std::size_t k = 0; k < run.size(); ++k) {
    const Sample& x = run[k];
    if (k == 0 && measured_start) {
      c = {x.y1, x.y2};
      o = {x.y2, 0.0};
    }
    const bool in_window = x.t >= window_start;
    if (do_c) {
      const double e_pos = c.x1 - x.x1;
      settling.add(x.t, e_pos);
      if (in_window) {
        position.add(e_pos);
        velocity.add(c.x2 - x.x2);
      }
      corrector->step(c, x.y1, x.y2, ts, method);
    }
    if (do_o) {
      if (in_window) uncertainty.add(o.x4 - x.sigma);
      observer->step(o, x.y2, x.h, ts, method);
    }
    // NaN fails every comparison, so this also catches non-finite states.
    bool ok = std::fabs(x.x1) < kLimit && std::fabs(x.x2) < kLimit && std::isfinite(x.y1) &&
              std::isfinite(x.y2);
    if (do_c) ok = ok && std::fabs(c.x1) < kLimit && std::fabs(c.x2) < kLimit;
    if (do_o) ok = ok && std::fabs(o.x3) < kLimit && std::fabs(o.x4) < kLimit;
    if (!ok) {
      diverged = true;
      break;
    }
  }
  if (do_c) {
    out.position_rms = position.rms();
    out.position_max = position.max_abs();
    out.velocity_rms = velocity.rms();
    out.settling_time = diverged ? duration() : settling.settling_time().value_or(duration());
  }
  if (do_o) out.uncertainty_rms = uncertainty.rms();
  out.diverged = diverged;
  return out;
}

RunMetrics Evaluator::Impl::fly(std::uint64_t seed, const Candidate& c) const {
  RunMetrics out;
  FlightOptions options;
  options.seed = seed;
  options.baseline = false;  // no cost reads the Kalman baseline's figures
  FlightResult r;
  try {
    r = simulate_flight(*flight, c.estimators, c.control, options);
  } catch (const std::invalid_argument&) {
    out.diverged = true;  // parameters that cannot be flown
    return out;
  }
  const FlightMetrics& m = r.metrics;
  out.position_rms = m.position_error.rms();
  out.position_max = m.position_error.max_abs();
  double ss = 0.0;
  for (std::size_t i = 0; i < 3; ++i) ss += m.rate_error[i].rms() * m.rate_error[i].rms();
  out.velocity_rms = std::sqrt(ss);
  out.settling_time = m.position_settling_time_s.value_or(flight->duration_s);
  out.uncertainty_rms = m.uncertainty_norm_error.rms();
  out.tracking_rms = m.tracking_error.rms();
  out.control_effort = m.torque.rms();
  // A lost vehicle (it tumbled) counts as diverged: its metrics stop at the loss and can look
  // better than a whole flight's.
  out.diverged = r.status != SimulationStatus::kCompleted;
  return out;
}

void Evaluator::Impl::analyse(const Candidate& cand, Part part, std::vector<double>& g,
                              double& chatter) const {
  const EstimatorSet& set = cand.estimators;
  const Discretisation scheme = set.discretisation;
  const double ts = set.sample_period_s;
  const Constraints& k = spec.constraints;

  // Which discrete-time figures are needed, per channel.
  std::array<bool, 6> need_band{}, need_observer{};
  for (const ConstraintEntry& e : constraints) {
    if (!in_part(e, part)) continue;
    if (e.kind == ConstraintKind::kMaxChatter || e.rule_id == "corrector.chatter") {
      need_band[index(e.channel)] = true;
    }
    if (e.rule_id == "observer.chatter") need_observer[index(e.channel)] = true;
  }
  const bool chatter_cost = weights().chatter > 0.0 && part != Part::kObserver;
  if (chatter_cost) {
    for (Channel c : kAllChannels) {
      if (flight || c == open->channel) need_band[index(c)] = true;
    }
  }

  // Computed once per distinct parameter set: tied channels share theirs.
  std::array<ChannelFigures, 6> figures;
  for (Channel c : kAllChannels) {
    const std::size_t i = index(c);
    ChannelFigures& f = figures[i];
    const CorrectorParams& cp = set[c].corrector;
    const ObserverParams& op = set[c].observer;
    if (need_band[i] && cp.is_valid()) {
      for (std::size_t j = 0; j < i && !f.band_done; ++j) {
        if (figures[j].band_done && set.channels[j].corrector == cp) {
          f.band = figures[j].band;
          f.band_done = true;
        }
      }
      if (!f.band_done) {
        f.band = analysis::corrector_chatter(cp, scheme, ts);
        f.band_done = true;
      }
    }
    if (need_observer[i] && op.is_valid()) {
      for (std::size_t j = 0; j < i && !f.observer_done; ++j) {
        if (figures[j].observer_done && set.channels[j].observer == op) {
          f.observer_band = figures[j].observer_band;
          f.observer_boundary = figures[j].observer_boundary;
          f.observer_done = true;
        }
      }
      if (!f.observer_done) {
        f.observer_band = analysis::observer_chatter(op, scheme, ts);
        f.observer_boundary = analysis::observer_quasi_linear_boundary(op, scheme, ts);
        f.observer_done = true;
      }
    }
  }

  chatter = 0.0;
  if (chatter_cost) {
    for (Channel c : kAllChannels) {
      const ChannelFigures& f = figures[index(c)];
      if (!need_band[index(c)]) continue;
      chatter = std::max(chatter,
                         f.band_done ? f.band.simulated : std::numeric_limits<double>::infinity());
    }
  }

  // The constraints, channel by channel in the order of `constraints`.
  g.clear();
  std::size_t e = 0;
  while (e < constraints.size()) {
    const Channel c = constraints[e].channel;
    std::size_t end = e;
    bool any = false;
    while (end < constraints.size() && constraints[end].channel == c) {
      any = any || in_part(constraints[end], part);
      ++end;
    }
    if (!any) {
      e = end;
      continue;
    }
    const ChannelFigures& f = figures[index(c)];
    const analysis::DiscreteFigures discrete{&f.band, f.observer_band, f.observer_boundary};
    const std::vector<analysis::Rule> rules =
        analysis::check_channel(set[c], c, scheme, ts, tolerances, contexts[index(c)], &discrete);
    const CorrectorParams& cp = set[c].corrector;
    const ObserverParams& op = set[c].observer;
    std::size_t r = 0;  // rules come in the order the entries were made from
    for (; e < end; ++e) {
      const ConstraintEntry& entry = constraints[e];
      if (!in_part(entry, part)) continue;
      double value = kViolated;
      switch (entry.kind) {
        case ConstraintKind::kRule: {
          std::size_t found = r;
          while (found < rules.size() && rules[found].id != entry.rule_id) ++found;
          if (found < rules.size()) {
            value = rule_margin(rules[found]);
            r = found + 1;
          }
          break;
        }
        case ConstraintKind::kMinCorrectorDamping:
          if (has_corrector_model(cp)) {
            const auto m = analysis::corrector_at_amplitude(cp, tolerances.corrector_amplitude);
            value = scaled_margin(m.damping(), true, *k.min_corrector_damping);
          }
          break;
        case ConstraintKind::kMaxCorrectorBandwidth:
          if (has_corrector_model(cp)) {
            const auto m = analysis::corrector_at_amplitude(cp, tolerances.corrector_amplitude);
            value = scaled_margin(m.natural_frequency(), false, *k.max_corrector_bandwidth);
          }
          break;
        case ConstraintKind::kMaxChatter:
          if (f.band_done) value = scaled_margin(f.band.simulated, false, *k.max_chatter);
          break;
        case ConstraintKind::kMinObserverDamping:
          if (has_observer_model(op)) {
            const auto m = analysis::observer_quasi_linear(op, tolerances.observer_amplitude);
            value = scaled_margin(m.damping(), true, *k.min_observer_damping);
          }
          break;
        case ConstraintKind::kMaxObserverBandwidth:
          if (has_observer_model(op)) {
            const auto m = analysis::observer_quasi_linear(op, tolerances.observer_amplitude);
            value = scaled_margin(m.natural_frequency(), false, *k.max_observer_bandwidth);
          }
          break;
      }
      g.push_back(value);
    }
  }
}

CostReport Evaluator::evaluate(const Candidate& c, SeedRole role, Part part) const {
  const Impl& m = *impl_;
  if (m.open) {
    if (c.estimators.sample_period_s != m.base.estimators.sample_period_s) {
      throw std::invalid_argument(
          "candidate: estimators.sample_period_s must equal the one the runs were recorded at (" +
          std::to_string(m.base.estimators.sample_period_s) + " s)");
    }
  } else if (part != Part::kAll) {
    throw std::invalid_argument(
        "a flight couples corrector, observer and control: only Part::kAll applies");
  }
  const std::vector<std::uint64_t>& seeds = role == SeedRole::kTraining ? m.training : m.validation;
  const std::size_t n = seeds.size();

  CostReport report;
  report.seed_costs.resize(n);
  report.runs.resize(n);
  double chatter = 0.0;
  // Task 0 is the analysis (rules, chatter), the longest single task: handed out first.
  m.pool.parallel_for(n + 1, [&](std::size_t i) {
    if (i == 0) {
      m.analyse(c, part, report.constraints, chatter);
      return;
    }
    const std::size_t s = i - 1;
    if (m.open) {
      const auto& runs = role == SeedRole::kTraining ? m.training_runs : m.validation_runs;
      report.runs[s] = m.replay(runs[s], c, part);
    } else {
      report.runs[s] = m.fly(seeds[s], c);
    }
  });

  const ObjectiveWeights& w = m.weights();
  for (std::size_t s = 0; s < n; ++s) {
    RunMetrics& run = report.runs[s];
    const double cost = run_cost(run, part, w, chatter);
    if (run.diverged || !std::isfinite(cost)) {
      run.diverged = true;
      report.seed_costs[s] = kPenalty;
    } else {
      report.seed_costs[s] = cost;
    }
  }
  report.cost = aggregate(report.seed_costs, m.spec.objective);
  return report;
}

// ---------------------------------------------------------------------------------------------
// tune()

namespace {

double to_variable(const FreeParameter& p, double value) {
  return p.log_scale ? std::log(value) : value;
}
double to_value(const FreeParameter& p, double x) {
  return std::clamp(p.log_scale ? std::exp(x) : x, p.lower, p.upper);
}

bool corrector_weighted(const ObjectiveWeights& w) {
  return w.position_rms > 0.0 || w.position_max > 0.0 || w.velocity_rms > 0.0 ||
         w.settling_time > 0.0 || w.chatter > 0.0;
}

}  // namespace

namespace {

std::vector<SensitivityRow> sensitivity_rows(
    const std::function<CostReport(const Candidate&)>& evaluate, const Candidate& tuned,
    std::span<const FreeParameter> parameters, std::span<const double> factors);

// The scenarios the cost is taken over: the one tuned on and TuneOptions::training_scenarios,
// each with its own evaluator, combined by TuningSpec::scenario_aggregation.
class TrainingSet {
 public:
  TrainingSet(const Scenario& scenario, const Candidate& start, const DesignTolerances& tolerances,
              const TuningSpec& spec, const TuneOptions& options)
      : how_(spec.scenario_aggregation) {
    evaluators_.push_back(
        std::make_unique<Evaluator>(scenario, start, tolerances, spec, options.threads));
    names_.emplace_back();
    for (std::size_t i = 0; i < options.training_scenarios.size(); ++i) {
      const NamedScenario& n = options.training_scenarios[i];
      try {
        evaluators_.push_back(
            std::make_unique<Evaluator>(n.scenario, start, tolerances, spec, options.threads));
      } catch (const std::invalid_argument& e) {
        throw std::invalid_argument("scenarios.training[" + std::to_string(i) + "] (" + n.name +
                                    "): " + e.what());
      }
      names_.push_back(n.name);
    }
  }

  [[nodiscard]] std::size_t size() const noexcept { return evaluators_.size(); }
  [[nodiscard]] const Evaluator& operator[](std::size_t i) const { return *evaluators_[i]; }
  [[nodiscard]] const std::string& name(std::size_t i) const { return names_[i]; }
  [[nodiscard]] bool open_loop() const noexcept {
    return std::all_of(evaluators_.begin(), evaluators_.end(),
                       [](const auto& e) { return e->open_loop(); });
  }
  [[nodiscard]] std::vector<std::string> constraint_ids(Part part) const {
    std::vector<std::string> ids;
    for (std::size_t i = 0; i < size(); ++i) {
      for (std::string& id : evaluators_[i]->constraint_ids(part)) {
        ids.push_back(i == 0 ? std::move(id) : names_[i] + "/" + id);
      }
    }
    return ids;
  }
  [[nodiscard]] std::vector<CostReport> evaluate_each(const Candidate& c, SeedRole role,
                                                      Part part) const {
    std::vector<CostReport> out;
    out.reserve(size());
    for (const auto& e : evaluators_) out.push_back(e->evaluate(c, role, part));
    return out;
  }
  /// One scenario's report as it is; several: their costs combined, their seed costs, runs and
  /// constraints in scenario order.
  [[nodiscard]] CostReport combine(std::vector<CostReport> each) const {
    if (each.size() == 1) return std::move(each.front());
    CostReport out;
    double sum = 0.0, worst = -std::numeric_limits<double>::infinity();
    for (CostReport& r : each) {
      sum += r.cost;
      worst = std::max(worst, r.cost);
      out.seed_costs.insert(out.seed_costs.end(), r.seed_costs.begin(), r.seed_costs.end());
      out.runs.insert(out.runs.end(), r.runs.begin(), r.runs.end());
      out.constraints.insert(out.constraints.end(), r.constraints.begin(), r.constraints.end());
    }
    out.cost = how_ == ScenarioAggregation::kWorst ? worst : sum / static_cast<double>(each.size());
    return out;
  }
  [[nodiscard]] CostReport evaluate(const Candidate& c, SeedRole role, Part part) const {
    return combine(evaluate_each(c, role, part));
  }

 private:
  ScenarioAggregation how_;
  std::vector<std::unique_ptr<Evaluator>> evaluators_;
  std::vector<std::string> names_;
};

// The free parameters that act on a scenario: an open-loop one runs one channel's estimators
// and no controller.
std::vector<FreeParameter> acting_on(const Scenario& scenario,
                                     const std::vector<FreeParameter>& parameters) {
  const auto* open = std::get_if<DoubleIntegratorScenario>(&scenario);
  std::vector<FreeParameter> out;
  for (const FreeParameter& p : parameters) {
    if (open && (is_control(p.quantity) || (p.channel && *p.channel != open->channel))) continue;
    out.push_back(p);
  }
  return out;
}

// The start and the tuned set on a validation scenario's validation seeds.
ScenarioOutcome validation_outcome(const NamedScenario& n, const Candidate& start,
                                   const Candidate& tuned, const DesignTolerances& tolerances,
                                   const TuningSpec& spec, int threads) {
  ScenarioOutcome o;
  o.name = n.name;
  o.flight = std::holds_alternative<QuadrotorScenario>(n.scenario);
  TuningSpec own = spec;
  own.parameters = acting_on(n.scenario, spec.parameters);
  if (own.parameters.empty()) {
    o.skipped = "no free parameter acts on it";
    return o;
  }
  // Its runs need no training seeds: one keeps the recording short.
  own.training_seeds = 1;
  try {
    const Evaluator e(n.scenario, start, tolerances, own, threads);
    o.before = e.evaluate(start, SeedRole::kValidation, Part::kAll);
    o.after = e.evaluate(tuned, SeedRole::kValidation, Part::kAll);
  } catch (const std::invalid_argument& e) {
    throw std::invalid_argument("scenarios.validation (" + n.name + "): " + e.what());
  }
  return o;
}

}  // namespace

namespace {

// The held-out check of each sub-problem's result (HeldOut): one whose change does not beat the
// validation seeds' noise is returned to the start, so that a search that fitted the training
// seeds' draws does not hand over a set that is worse elsewhere. Checked on the mean over the
// seeds and scenarios only (the paired change of a worst case or a CVaR is not its change), and
// with at least two validation seeds (one has no noise estimate).
void held_out_check(const TrainingSet& evaluator, const TuningSpec& spec, const Candidate& start,
                    Candidate& tuned, std::vector<SubProblemResult>& subs) {
  const bool mean =
      spec.objective.aggregation == Aggregation::kMean &&
      (evaluator.size() == 1 || spec.scenario_aggregation == ScenarioAggregation::kMean);
  if (!mean || spec.validation_seeds < 2) return;
  for (SubProblemResult& sr : subs) {
    Candidate only = start;  // the start with this search's parameters at their result
    for (const FreeParameter& p : sr.parameters) {
      set(only.estimators, only.control, p, get(tuned.estimators, tuned.control, p));
    }
    if (only == start) continue;
    const CostReport before = evaluator.evaluate(start, SeedRole::kValidation, sr.part);
    const CostReport after = evaluator.evaluate(only, SeedRole::kValidation, sr.part);
    const std::size_t n = before.seed_costs.size();
    double sum = 0.0;
    for (std::size_t i = 0; i < n; ++i) sum += after.seed_costs[i] - before.seed_costs[i];
    const double d = sum / static_cast<double>(n);
    double ss = 0.0;
    for (std::size_t i = 0; i < n; ++i) {
      const double e = after.seed_costs[i] - before.seed_costs[i] - d;
      ss += e * e;
    }
    HeldOut& h = sr.held_out;
    h.checked = true;
    h.mean_change = d;
    h.standard_error =
        std::sqrt(ss / static_cast<double>(n - 1)) / std::sqrt(static_cast<double>(n));
    char change[96];
    std::snprintf(change, sizeof change, "%.3g +- %.2g per run on %zu validation runs", d,
                  h.standard_error, n);
    if (d < -kHeldOutMargin * h.standard_error) {
      h.reason = std::string("better than the start: cost change ") + change;
      continue;
    }
    // A start that breaks a constraint the result meets is not returned to.
    const CostReport start_training = evaluator.evaluate(start, SeedRole::kTraining, sr.part);
    const CostReport tuned_training = evaluator.evaluate(only, SeedRole::kTraining, sr.part);
    const auto feasible = [](const CostReport& r) {
      return std::all_of(r.constraints.begin(), r.constraints.end(),
                         [](double g) { return g <= 0.0; });
    };
    if (!feasible(start_training) && feasible(tuned_training)) {
      h.reason = std::string(
                     "kept although not better than the start beyond the seeds' noise "
                     "(cost change ") +
                 change + "): the start breaks a constraint the result meets";
      continue;
    }
    h.kept_start = true;
    h.reason = std::string("not better than the start beyond the seeds' noise (cost change ") +
               change + "): the start's values are kept";
    for (const FreeParameter& p : sr.parameters) {
      set(tuned.estimators, tuned.control, p, get(start.estimators, start.control, p));
    }
  }
}

}  // namespace

TuneResult tune(const Scenario& scenario, const Candidate& start,
                const DesignTolerances& tolerances, const TuningSpec& spec_in,
                const TuneOptions& options) {
  const auto t0 = std::chrono::steady_clock::now();
  TuningSpec spec = spec_in;
  if (options.training_seeds) spec.training_seeds = *options.training_seeds;
  if (options.algorithm) spec.algorithm = *options.algorithm;
  if (options.max_evaluations) spec.max_evaluations = *options.max_evaluations;

  const TrainingSet evaluator(scenario, start, tolerances, spec, options);

  TuneResult result;
  result.constraint_ids = evaluator.constraint_ids(Part::kAll);

  // The sub-problems and their free parameters (indices into spec.parameters).
  struct Sub {
    Part part;
    std::vector<std::size_t> params;
  };
  std::vector<Sub> subs;
  const ObjectiveWeights& w = spec.objective.weights;
  // The split is exact for the mean only: the mean of a sum is the sum of the means, but the
  // worst case, mean + k std and CVaR of the whole are not the sums of the parts', so with those
  // the problem is searched whole.
  if (evaluator.open_loop() && spec.decoupled && spec.objective.aggregation == Aggregation::kMean &&
      (evaluator.size() == 1 || spec.scenario_aggregation == ScenarioAggregation::kMean)) {
    result.decoupled = true;
    Sub corrector{Part::kCorrector, {}}, observer{Part::kObserver, {}};
    for (std::size_t i = 0; i < spec.parameters.size(); ++i) {
      (is_corrector(spec.parameters[i].quantity) ? corrector : observer).params.push_back(i);
    }
    if (!corrector.params.empty() && corrector_weighted(w)) subs.push_back(std::move(corrector));
    if (!observer.params.empty() && w.uncertainty_rms > 0.0) subs.push_back(std::move(observer));
  } else {
    Sub all{Part::kAll, {}};
    for (std::size_t i = 0; i < spec.parameters.size(); ++i) all.params.push_back(i);
    subs.push_back(std::move(all));
  }
  if (subs.empty()) {
    throw std::invalid_argument(
        "nothing to tune: the metrics of every free parameter's estimator have zero weight in "
        "objective.weights");
  }

  // The start, clamped into the bounds. A tied parameter starts from the value of the channel an
  // open-loop scenario runs (the only one its cost sees), channel x's for a flight.
  const auto* open_loop_scenario = std::get_if<DoubleIntegratorScenario>(&scenario);
  Candidate current = start;
  for (const FreeParameter& p : spec.parameters) {
    FreeParameter read = p;
    if (!read.channel && open_loop_scenario) read.channel = open_loop_scenario->channel;
    set(current.estimators, current.control, p,
        std::clamp(get(start.estimators, start.control, read), p.lower, p.upper));
  }
  Candidate tuned = current;
  result.initial = current;

  bool stopped = false;
  Termination last = Termination::kConverged;
  for (const Sub& sub : subs) {
    if (stopped) break;
    OptimizationProblem problem;
    for (const std::size_t i : sub.params) {
      const FreeParameter& p = spec.parameters[i];
      problem.lower.push_back(to_variable(p, p.lower));
      problem.upper.push_back(to_variable(p, p.upper));
      problem.start.push_back(to_variable(p, get(current.estimators, current.control, p)));
    }
    problem.constraint_count = evaluator.constraint_ids(sub.part).size();
    auto candidate_at = [&](std::span<const double> x) {
      Candidate c = current;
      for (std::size_t j = 0; j < sub.params.size(); ++j) {
        const FreeParameter& p = spec.parameters[sub.params[j]];
        set(c.estimators, c.control, p, to_value(p, x[j]));
      }
      return c;
    };
    problem.evaluate = [&](std::span<const double> x) {
      const CostReport r = evaluator.evaluate(candidate_at(x), SeedRole::kTraining, sub.part);
      return Evaluation{r.cost, r.constraints};
    };

    OptimizerOptions opt;
    opt.algorithm = spec.algorithm;
    opt.local_algorithm = spec.local_algorithm;
    opt.max_evaluations = spec.max_evaluations;
    opt.max_time_s = spec.max_time_s;
    opt.ftol_rel = spec.ftol_rel;
    opt.xtol_rel = spec.xtol_rel;
    opt.starts = spec.starts;
    opt.seed = spec.base_seed;
    opt.penalty = kPenalty;
    if (options.progress || options.abandon) {
      opt.progress = [&](const Progress& p) {
        if (!options.progress) {
          const bool go_on = !options.abandon();
          stopped = stopped || !go_on;
          return go_on;
        }
        // The best set so far: this search's best point over the results of the earlier ones.
        Candidate best = tuned;
        for (std::size_t j = 0; j < sub.params.size() && j < p.best_x.size(); ++j) {
          const FreeParameter& fp = spec.parameters[sub.params[j]];
          set(best.estimators, best.control, fp, to_value(fp, p.best_x[j]));
        }
        Progress with_parameters = p;
        with_parameters.parameters.reserve(spec.parameters.size());
        for (const FreeParameter& fp : spec.parameters) {
          with_parameters.parameters.push_back(get(best.estimators, best.control, fp));
        }
        const bool go_on =
            options.progress(sub.part, with_parameters) && !(options.abandon && options.abandon());
        stopped = stopped || !go_on;
        return go_on;
      };
    }

    SubProblemResult sr;
    sr.part = sub.part;
    for (const std::size_t i : sub.params) sr.parameters.push_back(spec.parameters[i]);
    sr.summary = minimize(problem, opt);
    if (sr.summary.x.size() == sub.params.size()) {
      const Candidate best = candidate_at(sr.summary.x);
      for (const std::size_t i : sub.params) {
        const FreeParameter& p = spec.parameters[i];
        set(tuned.estimators, tuned.control, p, get(best.estimators, best.control, p));
      }
    }
    if (sr.summary.termination == Termination::kStopped) stopped = true;
    // A failure or a roundoff-limited search of any part is what the run reports, not hidden
    // behind a later part's convergence.
    if (last != Termination::kFailure && last != Termination::kRoundoffLimited) {
      last = sr.summary.termination;
    }
    result.evaluations += sr.summary.evaluations;
    result.sub_problems.push_back(std::move(sr));
  }
  result.termination = stopped ? Termination::kStopped : last;
  if (!stopped && !(options.abandon && options.abandon())) {
    held_out_check(evaluator, spec, current, tuned, result.sub_problems);
  }
  result.tuned = tuned;
  if (options.abandon && options.abandon()) {
    // The caller drops the result: the four evaluations of the whole set on every seed, the
    // longest part of a stopped run with many seeds, are not worth waiting for.
    constexpr double kNotEvaluated = std::numeric_limits<double>::quiet_NaN();
    result.abandoned = true;
    result.termination = Termination::kStopped;
    result.initial_cost = result.final_cost = kNotEvaluated;
    result.initial_validation_cost = result.final_validation_cost = kNotEvaluated;
    result.elapsed_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    return result;
  }

  result.initial_training = evaluator.evaluate(current, SeedRole::kTraining, Part::kAll);
  result.final_training = evaluator.evaluate(tuned, SeedRole::kTraining, Part::kAll);
  std::vector<CostReport> before =
      evaluator.evaluate_each(current, SeedRole::kValidation, Part::kAll);
  std::vector<CostReport> after = evaluator.evaluate_each(tuned, SeedRole::kValidation, Part::kAll);
  // Each scenario on the validation seeds (with none, there is nothing to compare).
  for (std::size_t i = 0; spec.validation_seeds > 0 && i < evaluator.size(); ++i) {
    ScenarioOutcome o;
    o.name = i == 0 ? std::string() : evaluator.name(i);
    o.training = true;
    o.flight = !evaluator[i].open_loop();
    o.before = before[i];
    o.after = after[i];
    result.scenarios.push_back(std::move(o));
  }
  result.initial_validation = evaluator.combine(std::move(before));
  result.final_validation = evaluator.combine(std::move(after));
  result.initial_cost = result.initial_training.cost;
  result.final_cost = result.final_training.cost;
  result.initial_validation_cost = result.initial_validation.cost;
  result.final_validation_cost = result.final_validation.cost;
  if (spec.validation_seeds > 0) {
    for (const NamedScenario& n : options.validation_scenarios) {
      result.scenarios.push_back(
          validation_outcome(n, current, tuned, tolerances, spec, options.threads));
    }
  }
  result.worse = worsenings(result.scenarios, spec.objective);
  const auto t1 = std::chrono::steady_clock::now();
  result.elapsed_s = std::chrono::duration<double>(t1 - t0).count();
  if (options.sensitivity && !stopped && spec.validation_seeds > 0) {
    result.sensitivity = sensitivity_rows(
        [&](const Candidate& c) {
          return evaluator.evaluate(c, SeedRole::kValidation, Part::kAll);
        },
        tuned, spec.parameters, kSensitivityFactors);
    result.sensitivity_elapsed_s =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - t1).count();
  }
  return result;
}

std::vector<SensitivityRow> sensitivity(const Evaluator& evaluator, const Candidate& tuned,
                                        std::span<const FreeParameter> parameters,
                                        std::span<const double> factors, SeedRole role) {
  return sensitivity_rows(
      [&](const Candidate& c) { return evaluator.evaluate(c, role, Part::kAll); }, tuned,
      parameters, factors);
}

namespace {

std::vector<SensitivityRow> sensitivity_rows(
    const std::function<CostReport(const Candidate&)>& evaluate, const Candidate& tuned,
    std::span<const FreeParameter> parameters, std::span<const double> factors) {
  std::vector<SensitivityRow> rows;
  rows.reserve(parameters.size() * factors.size());
  for (std::size_t i = 0; i < parameters.size(); ++i) {
    const FreeParameter& p = parameters[i];
    const double at = get(tuned.estimators, tuned.control, p);
    for (const double factor : factors) {
      SensitivityRow row;
      row.parameter = i;
      row.factor = factor;
      const double wanted = at * factor;
      row.value = std::clamp(wanted, p.lower, p.upper);
      row.clipped = row.value != wanted;
      Candidate c = tuned;
      set(c.estimators, c.control, p, row.value);
      row.report = evaluate(c);
      rows.push_back(std::move(row));
    }
  }
  return rows;
}

}  // namespace

namespace {

// The validity limit beyond a bound of a quantity (k > 0; alpha and eps in (0, 1): the range
// rules of `decotune check`, errors; a control gain >= 0, TuningSpec::is_valid), and why.
struct Limit {
  double value;
  const char* why;
};

std::optional<Limit> validity_limit(Quantity q, bool upper) {
  const bool fraction = q == Quantity::kAlphaC || q == Quantity::kAlphaO || q == Quantity::kEpsC ||
                        q == Quantity::kEpsO;
  if (upper) {
    if (fraction) return Limit{1.0, "must be < 1, a range rule of check, paper section 4.3"};
    return std::nullopt;
  }
  if (is_control(q)) return Limit{0.0, "is a gain, >= 0"};
  return Limit{0.0, "must be > 0, a range rule of check, paper section 4.3"};
}

std::string number(double v) {
  std::ostringstream s;
  s.precision(6);
  s << v;
  return s.str();
}

}  // namespace

std::vector<BoundFlag> bound_flags(std::span<const FreeParameter> parameters,
                                   const Candidate& tuned) {
  std::vector<BoundFlag> flags;
  for (std::size_t i = 0; i < parameters.size(); ++i) {
    const FreeParameter& p = parameters[i];
    const double v = get(tuned.estimators, tuned.control, p);
    const auto scaled = [&](double x) { return p.log_scale ? std::log(x) : x; };
    const double width = scaled(p.upper) - scaled(p.lower);
    if (!(width > 0.0) || !std::isfinite(v)) continue;
    const double from_lower = (scaled(v) - scaled(p.lower)) / width;
    const double from_upper = (scaled(p.upper) - scaled(v)) / width;
    if (!(from_lower <= kBoundTolerance) && !(from_upper <= kBoundTolerance)) continue;
    BoundFlag f;
    f.parameter = i;
    f.upper = from_upper < from_lower;
    f.value = v;
    f.limit = f.upper ? p.upper : p.lower;
    const std::string name(to_string(p.quantity));
    const std::optional<Limit> limit = validity_limit(p.quantity, f.upper);
    // The room left between the bound and the validity limit, on the parameter's own scale: none
    // on a linear scale within the tolerance of the range; on a log scale a lower bound > 0 can
    // always go down a decade.
    bool room = true;
    if (limit) {
      if (p.log_scale && !f.upper) {
        room = f.limit > limit->value;
      } else {
        room = std::fabs(f.limit - limit->value) > kBoundTolerance * (p.upper - p.lower);
      }
    }
    f.hard = !room;
    if (f.hard) {
      f.advice = "the bound is the validity limit: " + name + " " + limit->why +
                 ", so it cannot be widened; the optimum lies at the edge of the valid set";
    } else {
      f.advice = std::string("widen the range: ") + (f.upper ? "raise " : "lower ") + name + "'s " +
                 (f.upper ? "upper" : "lower") + " bound in the preset's tuning.parameters";
      if (limit) {
        f.advice += std::string(f.upper ? " (below " : " (above ") + number(limit->value) + ": " +
                    name + " " + limit->why + ")";
      }
      f.advice += " and tune again; the optimum may lie beyond it";
    }
    flags.push_back(std::move(f));
  }
  return flags;
}

Spread spread(std::span<const double> values) {
  constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
  if (values.empty() ||
      std::any_of(values.begin(), values.end(), [](double v) { return std::isnan(v); })) {
    return {kNaN, kNaN, kNaN, kNaN};
  }
  const double n = static_cast<double>(values.size());
  double sum = 0.0;
  for (const double v : values) sum += v;
  Spread s;
  s.mean = sum / n;
  double ss = 0.0;
  for (const double v : values) ss += (v - s.mean) * (v - s.mean);
  s.std = std::sqrt(ss / n);
  std::vector<double> sorted(values.begin(), values.end());
  std::sort(sorted.begin(), sorted.end());
  s.worst = sorted.back();
  const double rank = 0.9 * (n - 1.0);
  const auto lo = static_cast<std::size_t>(std::floor(rank));
  const std::size_t hi = std::min(lo + 1, sorted.size() - 1);
  s.p90 = sorted[lo] + (rank - static_cast<double>(lo)) * (sorted[hi] - sorted[lo]);
  return s;
}

std::vector<Worsening> worsenings(std::span<const ScenarioOutcome> outcomes,
                                  const Objective& objective) {
  struct Metric {
    const char* name;
    double RunMetrics::*value;
    double ObjectiveWeights::*weight;
  };
  static constexpr Metric kMetrics[] = {
      {"position_rms", &RunMetrics::position_rms, &ObjectiveWeights::position_rms},
      {"position_max", &RunMetrics::position_max, &ObjectiveWeights::position_max},
      {"velocity_rms", &RunMetrics::velocity_rms, &ObjectiveWeights::velocity_rms},
      {"settling_time", &RunMetrics::settling_time, &ObjectiveWeights::settling_time},
      {"uncertainty_rms", &RunMetrics::uncertainty_rms, &ObjectiveWeights::uncertainty_rms},
      {"tracking_rms", &RunMetrics::tracking_rms, &ObjectiveWeights::tracking_rms},
      {"control_effort", &RunMetrics::control_effort, &ObjectiveWeights::control_effort},
  };
  const auto mean = [](const std::vector<RunMetrics>& runs, double RunMetrics::*m) {
    double sum = 0.0;
    for (const RunMetrics& r : runs) sum += r.*m;
    return sum / static_cast<double>(runs.size());
  };
  const auto diverged = [](const std::vector<RunMetrics>& runs) {
    return static_cast<double>(
        std::count_if(runs.begin(), runs.end(), [](const RunMetrics& r) { return r.diverged; }));
  };
  const auto grew = [](double before, double after) {
    return after > before + kWorseTolerance * std::fabs(before);
  };
  std::vector<Worsening> out;
  for (const ScenarioOutcome& o : outcomes) {
    if (!o.skipped.empty() || o.before.runs.empty() || o.after.runs.empty()) continue;
    if (grew(o.before.cost, o.after.cost)) {
      out.push_back({o.name, "cost", o.before.cost, o.after.cost});
    }
    const ObjectiveWeights& w = o.flight ? objective.flight_weights : objective.weights;
    for (const Metric& m : kMetrics) {
      const bool flight_purpose = o.flight && (m.value == &RunMetrics::position_rms ||
                                               m.value == &RunMetrics::tracking_rms);
      if (!(w.*m.weight > 0.0) && !flight_purpose) continue;
      const double before = mean(o.before.runs, m.value), after = mean(o.after.runs, m.value);
      if (grew(before, after)) out.push_back({o.name, m.name, before, after});
    }
    const double d0 = diverged(o.before.runs), d1 = diverged(o.after.runs);
    if (d1 > d0) out.push_back({o.name, "diverged_runs", d0, d1});
  }
  return out;
}

}  // namespace decotune::tuning
