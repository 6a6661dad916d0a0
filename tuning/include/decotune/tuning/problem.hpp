#pragma once
// The tuning problem: which parameters are free and within which bounds, the objective (weighted
// metrics of simulation runs aggregated over Monte-Carlo seeds) and the constraints (the rules of
// `decotune check` and the user's own). It is plain data, read from a preset's `tuning:` section;
// evaluate.hpp turns it into numbers and optimizer.hpp searches it.

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "decotune/engine/parameters.hpp"
#include "decotune/tuning/optimizer.hpp"

namespace decotune::tuning {

/// A tunable number of a parameter set.
enum class Quantity {
  kK1,
  kK2,
  kAlphaC,
  kEpsC,  ///< corrector, eq. (13)
  kK3,
  kK4,
  kAlphaO,
  kEpsO,  ///< observer, eq. (14)
  kKp1,
  kKp2,
  kKa1,
  kKa2,  ///< control gains, eqs. (27) and (29): closed-loop scenarios only
};
/// "k1", "k2", "alpha_c", "eps_c", "k3", "k4", "alpha_o", "eps_o", "kp1", "kp2", "ka1", "ka2".
std::string_view to_string(Quantity q) noexcept;
std::optional<Quantity> parse_quantity(std::string_view name) noexcept;
bool is_corrector(Quantity q) noexcept;
bool is_observer(Quantity q) noexcept;
bool is_control(Quantity q) noexcept;

/// One free parameter.
struct FreeParameter {
  Quantity quantity{Quantity::kK1};
  /// The channel it belongs to; std::nullopt ties one value across all six channels. Ignored
  /// for the control gains, which are not per channel.
  std::optional<Channel> channel;
  double lower{0.0};
  double upper{1.0};
  /// Search in log(value) (both bounds > 0): the default for gains, whose useful values span
  /// decades.
  bool log_scale{false};
  friend bool operator==(const FreeParameter&, const FreeParameter&) = default;
};

/// The decotune default: k1..k4, alpha_c, alpha_o, eps_c, eps_o tied across channels, gains on a
/// log scale in [1e-2, 1e3], alphas in [0.05, 0.95], eps in [0.05, 0.99].
std::vector<FreeParameter> default_parameters();

/// How one run's cost is aggregated over the seeds.
enum class Aggregation {
  kMean,
  kWorst,         ///< the largest
  kMeanPlusKStd,  ///< mean + k * (population) standard deviation
  kCvar,          ///< conditional value at risk: the mean of the worst ceil(alpha n) costs
};
/// "mean", "worst", "mean-plus-k-std", "cvar".
std::string_view to_string(Aggregation a) noexcept;
std::optional<Aggregation> parse_aggregation(std::string_view name) noexcept;

/// Weights of one run's metrics in its cost: cost = sum of weight * metric, each metric in its
/// SI unit over the scenario's metric window. A zero weight leaves the metric out (and, in
/// decoupled tuning, a sub-problem whose metrics all have zero weight is skipped).
struct ObjectiveWeights {
  // Corrector metrics.
  double position_rms{1.0};   ///< RMS of xh1 - x1 (m; for a flight the 3-D norm)
  double position_max{0.0};   ///< max |xh1 - x1| (m)
  double velocity_rms{0.0};   ///< RMS of xh2 - x2 (m/s)
  double settling_time{0.0};  ///< position settling time (s; the run's length when unsettled)
  /// The predicted chatter band of the discrete corrector at Ts (m/s, analysis/discrete.hpp):
  /// residual chatter, a property of the parameters rather than of a run.
  double chatter{0.0};
  // Observer metric.
  double uncertainty_rms{
      0.1};  ///< RMS of xh4 - sigma (m/s^2; for a flight of delta_hat - delta, N)
  // Closed loop (flight scenarios) only.
  double tracking_rms{0.0};    ///< RMS of |p - p_d| (m)
  double control_effort{0.0};  ///< RMS of the torques |u_a| (N m)
  friend bool operator==(const ObjectiveWeights&, const ObjectiveWeights&) = default;
};

/// The weights a flight is scored with unless the preset gives its own
/// (`objective.flight_weights`): the estimated position (1 per m), the tracking of the
/// reference (1 per m: the flight is what the estimates are for) and the uncertainty estimate
/// delta_hat - delta (0.05 per N: 0.1 per m/s^2 of the 2 kg vehicle's acceleration, the open
/// loop's default).
constexpr ObjectiveWeights default_flight_weights() noexcept {
  ObjectiveWeights w;
  w.position_rms = 1.0;
  w.tracking_rms = 1.0;
  w.uncertainty_rms = 0.05;
  return w;
}

/// How the costs of several training scenarios combine into the one the search minimises.
enum class ScenarioAggregation {
  kMean,   ///< their mean
  kWorst,  ///< the largest: minimax, good on every scenario of the list
};
/// "mean", "worst".
std::string_view to_string(ScenarioAggregation a) noexcept;
std::optional<ScenarioAggregation> parse_scenario_aggregation(std::string_view name) noexcept;

/// A scenario a tuning section names: a built-in name or a file, with some of its uncertain
/// numbers fixed (`set`: field path as the scenario file spells it, value), so that one scenario
/// gives the variants of a list ("velocity_sensor.bias" at -0.005, 0 and +0.005 m/s).
struct ScenarioRef {
  std::string scenario;
  std::vector<std::pair<std::string, double>> set;
  friend bool operator==(const ScenarioRef&, const ScenarioRef&) = default;
};

struct Objective {
  ObjectiveWeights weights;                                   ///< a double-integrator run's
  ObjectiveWeights flight_weights{default_flight_weights()};  ///< a flight's
  Aggregation aggregation{Aggregation::kMean};
  double k{1.0};            ///< for mean-plus-k-std, >= 0
  double cvar_alpha{0.25};  ///< for cvar, in (0, 1]
  friend bool operator==(const Objective&, const Objective&) = default;
};

/// Constraints g(x) <= 0 besides the bounds. Every rule of `decotune check` of severity error is
/// always one (an unstable estimator is never a result); the warnings are too unless `warnings`
/// is false; rules whose id starts with an entry of `ignore` are left out. A rule's constraint
/// is its margin scaled by its threshold: (threshold - value)/s for > and >=, the negative of
/// that for < and <=, with s = |threshold|, or 1 when the threshold is 0 (ranges, Hurwitz).
struct Constraints {
  bool warnings{true};
  std::vector<std::string> ignore;
  // The user's own, at the preset's design amplitudes (tolerances corrector_amplitude and
  // observer_amplitude), on every channel a free parameter touches.
  std::optional<double> min_corrector_damping;    ///< zeta_c >= this
  std::optional<double> min_observer_damping;     ///< zeta_o >= this
  std::optional<double> max_corrector_bandwidth;  ///< w_c <= this (rad/s)
  std::optional<double> max_observer_bandwidth;   ///< w_o <= this (rad/s)
  std::optional<double> max_chatter;              ///< predicted chatter band at Ts <= this (m/s)
  friend bool operator==(const Constraints&, const Constraints&) = default;
};

/// A preset's `tuning:` section.
struct TuningSpec {
  std::vector<FreeParameter> parameters{default_parameters()};
  Objective objective;
  Constraints constraints;
  int training_seeds{8};    ///< Monte-Carlo runs per evaluation, >= 1
  int validation_seeds{8};  ///< held-out runs the result is reported on, >= 0
  std::uint64_t base_seed{1};
  /// In an open-loop scenario with the mean aggregation, tune the corrector and the observer as
  /// two independent sub-problems (the paper's decoupling: neither's parameters move the
  /// other's metrics, and the mean of their sum is the sum of their means).
  bool decoupled{true};
  /// Scenarios the cost is taken over besides the one tuned on (`scenarios.training`), combined
  /// with it by `scenario_aggregation`. std::nullopt: the default, none for an open-loop
  /// scenario or a flight with an uncertainty Delta, paper-uncertainty for a flight without one
  /// (an observer given nothing to estimate scores best estimating nothing).
  std::optional<std::vector<ScenarioRef>> training_scenarios;
  ScenarioAggregation scenario_aggregation{ScenarioAggregation::kMean};
  /// Scenarios the start and the tuned set are compared on after the search, on the validation
  /// seeds (`scenarios.validation`). std::nullopt: the default, the closed-loop paper-flight (a
  /// flight tuned on paper-flight: paper-uncertainty).
  std::optional<std::vector<ScenarioRef>> validation_scenarios;
  Algorithm algorithm{Algorithm::kSbplx};
  Algorithm local_algorithm{Algorithm::kSbplx};
  int max_evaluations{300};  ///< per sub-problem
  double max_time_s{0.0};    ///< 0 = no limit
  double ftol_rel{1e-4};
  double xtol_rel{1e-4};
  int starts{1};

  /// Every value in range (bounds finite with lower < upper, log-scale bounds > 0, alphas within
  /// [0, 1], eps > 0, no quantity given twice for one channel, seeds >= 1, ...). On failure
  /// writes the reason, naming the field (parameters[2].upper, objective.k, ...), to *why.
  [[nodiscard]] bool is_valid(std::string* why = nullptr) const;
  friend bool operator==(const TuningSpec&, const TuningSpec&) = default;
};

/// The value of a quantity in a parameter set (the channel's, or channel x's for a tied one).
double get(const EstimatorSet& set, const ControlGains& gains, const FreeParameter& p);
/// Sets a quantity (on every channel when tied).
void set(EstimatorSet& set, ControlGains& gains, const FreeParameter& p, double value);

}  // namespace decotune::tuning
