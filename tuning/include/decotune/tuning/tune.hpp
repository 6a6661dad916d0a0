#pragma once
// A tuning run: the problem of a preset's `tuning:` section on a scenario, evaluated over
// Monte-Carlo seeds (in parallel, bit-identical for any thread count), searched by the NLopt
// wrapper, validated on held-out seeds. No file formats and no printing here: the app writes the
// preset, report and header from the result.

#include <array>
#include <atomic>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <optional>
#include <span>
#include <string>
#include <variant>
#include <vector>

#include "decotune/engine/flight.hpp"
#include "decotune/engine/parameters.hpp"
#include "decotune/engine/scenario.hpp"
#include "decotune/tuning/optimizer.hpp"
#include "decotune/tuning/problem.hpp"
#include "decotune/tuning/seeds.hpp"

namespace decotune::tuning {

/// What a tuning job runs on (the same type as presets::Scenario).
using Scenario = std::variant<DoubleIntegratorScenario, QuadrotorScenario>;

/// A parameter set as tuning sees it.
struct Candidate {
  EstimatorSet estimators;
  ControlGains control;
  friend bool operator==(const Candidate&, const Candidate&) = default;
};

/// The metrics of one run (one seed), in the units of ObjectiveWeights.
struct RunMetrics {
  double position_rms{0.0};
  double position_max{0.0};
  double velocity_rms{0.0};
  double settling_time{0.0};
  double uncertainty_rms{0.0};
  double tracking_rms{0.0};    ///< flights only (0 otherwise)
  double control_effort{0.0};  ///< flights only (0 otherwise)
  bool diverged{false};        ///< the run diverged or gave a non-finite metric
};

/// Which metrics a (sub-)problem counts: all of them, or, in decoupled tuning, the corrector's
/// (position, velocity, settling, chatter) or the observer's (uncertainty).
enum class Part { kAll, kCorrector, kObserver };
std::string_view to_string(Part p) noexcept;

/// The cost and constraints of a candidate on one seed set.
struct CostReport {
  double cost{0.0};                 ///< aggregated over the seeds (penalised for divergence)
  std::vector<double> seed_costs;   ///< one per seed, in seed order
  std::vector<RunMetrics> runs;     ///< one per seed, in seed order
  std::vector<double> constraints;  ///< g_i <= 0 is feasible, in constraint_ids() order
};

/// The aggregated cost of per-seed costs (in seed order): kMean their mean; kWorst the largest;
/// kMeanPlusKStd mean + k * sqrt(sum (c - mean)^2 / n) (population standard deviation); kCvar
/// the mean of the ceil(cvar_alpha n) largest (alpha n rounded to 1e-9 first, so that 0.3 of 10
/// runs is 3 runs; at least one). NaN when there are no costs.
double aggregate(std::span<const double> costs, const Objective& objective);

/// Evaluates candidates on a scenario. For a double-integrator scenario each seed's truth and
/// measurements are generated once, at construction, and replayed for every evaluation (the
/// estimators do not act on the plant, so this is exact: the metrics equal simulate()'s); a
/// flight is simulated for every evaluation. Seeds run on `threads` threads; each seed's result
/// lands in its own slot and the aggregation runs in seed order, so the result does not depend
/// on the thread count. Nothing per evaluation is kept: memory does not grow with evaluations.
///
/// Open loop: the runs are recorded at the sample period of `base`, so a candidate must have
/// that sample_period_s (evaluate() throws std::invalid_argument otherwise); the candidate's
/// discretisation is used. Neither is a tunable Quantity. Part::kCorrector steps and scores the
/// corrector only, Part::kObserver the observer only (the decoupling: the cost of one part does
/// not depend on the other's parameters, exactly). Free parameters must be of the scenario's
/// channel (or tied), and control gains are refused (std::invalid_argument naming
/// parameters[i]). Flights: every evaluation flies the closed loop, which couples everything, so
/// only Part::kAll applies (evaluate() throws for the others).
///
/// Per run: cost = sum of weight * metric over the part's metrics (kCorrector: position_rms,
/// position_max, velocity_rms, settling_time, chatter; kObserver: uncertainty_rms; kAll: all of
/// them and tracking_rms, control_effort); an unsettled run's settling time is its duration. A
/// run that diverged or gave a non-finite cost costs 1e6 and is marked diverged. The chatter
/// metric is the `simulated` band of analysis::corrector_chatter at the candidate's Ts and
/// discretisation (the figure the corrector.chatter rule holds to chatter_max), of the
/// scenario's channel (a flight: the largest over the six), computed once per evaluation.
///
/// Constraints: analysis::check_channel's rules on every channel whose corrector (observer) a
/// free parameter touches, the corrector.* (observer.*) ones; a tied parameter touches the
/// scenario's channel in open loop and all six in a flight. Errors always, warnings unless
/// constraints.warnings is false, minus the rules whose id (or "channel:id") starts with an
/// `ignore` entry; then the user's constraints (quasi-linear damping and natural frequency at
/// the tolerances' design amplitudes, the chatter band). g is the scaled margin of problem.hpp;
/// a rule check_channel leaves undefined at the candidate (a filtering rule with a zero gain)
/// or a non-finite margin counts 1e6 (violated). A rule with a strict relation (">") is met at
/// g = 0 only in the limit. Open loop uses analysis::rule_context(scenario); a flight, its
/// sensors (L_d the GPS or IMU error bound, noise and rates of GPS and radar for x, y, z, of IMU
/// and gyro for the angles) with L_p = 0 (no a priori bound of x2' in closed loop).
/// The most threads an evaluation runs its seeds on; a larger request is capped.
inline constexpr int kMaxThreads = 256;

class Evaluator {
 public:
  /// Throws std::invalid_argument for an invalid spec or scenario (the message names the field).
  Evaluator(Scenario scenario, Candidate base, DesignTolerances tolerances, TuningSpec spec,
            int threads);
  ~Evaluator();
  Evaluator(const Evaluator&) = delete;
  Evaluator& operator=(const Evaluator&) = delete;

  [[nodiscard]] CostReport evaluate(const Candidate& c, SeedRole role, Part part) const;
  /// The ids of the constraints evaluate() returns for `part`: rule ids with their channel
  /// ("x:corrector.hurwitz") and the user constraints ("x:min_corrector_damping").
  [[nodiscard]] std::vector<std::string> constraint_ids(Part part) const;
  [[nodiscard]] bool open_loop() const noexcept;
  [[nodiscard]] const std::vector<std::uint64_t>& seeds(SeedRole role) const noexcept;
  /// The threads the seeds run on: those asked for (at most kMaxThreads), or fewer when the
  /// system would not start them all.
  [[nodiscard]] int threads() const noexcept;

 private:
  struct Impl;
  Impl* impl_;
};

/// The held-out check of a search's result: is it better than the start on the validation
/// seeds, beyond their noise? With d_i the change of seed i's cost (the sub-problem's part,
/// tuned minus start) over the n validation seeds, the result is kept when
/// mean(d) < -kHeldOutMargin * std(d) / sqrt(n) (std with n - 1), the start otherwise, unless
/// the start breaks a constraint the result meets.
struct HeldOut {
  bool checked{false};  ///< false: not checked (see tune()), the search's result is kept
  double mean_change{0.0};
  double standard_error{0.0};
  bool kept_start{false};
  /// What was decided and why, for the report: "better by 0.0021 +- 0.0004 per run".
  std::string reason;
};
/// Two standard errors: a one-sided test at about 95 % for 8 seeds and more.
inline constexpr double kHeldOutMargin = 2.0;

/// One optimisation of a tuning run.
struct SubProblemResult {
  Part part{Part::kAll};
  std::vector<FreeParameter> parameters;  ///< the free parameters it searched
  Summary summary;
  HeldOut held_out;
};

/// A scenario of a tuning run's lists, with the name its report gives it.
struct NamedScenario {
  std::string name;
  Scenario scenario;
};

struct TuneOptions {
  int threads{0};  ///< 0: all cores
  /// The scenarios of the spec's `scenarios.training` and `scenarios.validation`, loaded by the
  /// caller (the tuning library reads no files). The cost is taken over the scenario tuned on and
  /// `training_scenarios`, combined by TuningSpec::scenario_aggregation; after the search the
  /// start and the tuned set are compared on every one of them and on `validation_scenarios`.
  std::vector<NamedScenario> training_scenarios;
  std::vector<NamedScenario> validation_scenarios;
  /// Overrides of the spec, from the command line, when set.
  std::optional<Algorithm> algorithm;
  std::optional<int> max_evaluations;
  std::optional<int> training_seeds;
  /// After each evaluation: the sub-problem, its progress (with Progress::parameters, the free
  /// parameters' values in the best set so far). Returning false stops the run; the best
  /// candidate so far is still returned.
  std::function<bool(Part, const Progress&)> progress;
  /// For a caller that will drop the result (a window closing, a new problem replacing the one
  /// under way). Polled after each evaluation and once the searches have ended; when it returns
  /// true the run stops as a false from `progress` would, and tune() returns at once without the
  /// before/after evaluations: TuneResult::abandoned is true, its costs are NaN and its four
  /// CostReports empty. A stop through `progress` alone (Ctrl-C of `decotune tune`) still
  /// evaluates the best set.
  std::function<bool()> abandon;
  /// After the before/after evaluations, evaluate the local sensitivity of the tuned set on the
  /// validation seeds (TuneResult::sensitivity). Skipped for a stopped or abandoned run and when
  /// there are no validation seeds.
  bool sensitivity{false};
};

/// The factors of the local sensitivity: each tuned parameter times 1 - 0.5, 1 - 0.1, 1 + 0.1 and
/// 1 + 0.5, one at a time.
inline constexpr std::array<double, 4> kSensitivityFactors{0.5, 0.9, 1.1, 1.5};

/// One point of the local sensitivity: parameters[parameter] of the tuned set times `factor`,
/// clipped to its bounds, the other parameters at their tuned values.
struct SensitivityRow {
  std::size_t parameter{0};  ///< index into TuningSpec::parameters
  double factor{1.0};
  double value{0.0};    ///< the value evaluated: tuned value * factor, clipped to the bounds
  bool clipped{false};  ///< tuned value * factor lay outside the bounds
  CostReport report;    ///< Part::kAll on the seeds asked for
};

/// The local sensitivity of `tuned`: for each parameter (in order) and each factor (in order) one
/// evaluation of Part::kAll on the seeds of `role`. The evaluations run one after the other, each
/// on the evaluator's threads, so the rows do not depend on the thread count. A factor of 1 gives
/// the tuned set's own report.
std::vector<SensitivityRow> sensitivity(const Evaluator& evaluator, const Candidate& tuned,
                                        std::span<const FreeParameter> parameters,
                                        std::span<const double> factors,
                                        SeedRole role = SeedRole::kValidation);

/// A tuned parameter within 1 % of a bound: of the range's width for a linear parameter, of
/// log(upper) - log(lower) for a log-scale one.
struct BoundFlag {
  std::size_t parameter{0};  ///< index into TuningSpec::parameters
  bool upper{false};         ///< at the upper bound (else the lower)
  double value{0.0};         ///< the tuned value
  double limit{0.0};         ///< the bound
  /// The bound is at the parameter's validity limit (k > 0, alpha and eps in (0, 1): the range
  /// rules of `decotune check`, errors), so widening it is no option.
  bool hard{false};
  /// What to do: widen the bound (and how far it may go), or why it cannot be widened.
  std::string advice;
};

/// The relative distance within which a tuned value counts as on its bound.
inline constexpr double kBoundTolerance = 0.01;

/// The parameters of `tuned` on (within kBoundTolerance of) a bound, in parameter order; a range
/// so narrow that a value is near both bounds flags the nearer one.
std::vector<BoundFlag> bound_flags(std::span<const FreeParameter> parameters,
                                   const Candidate& tuned);

/// The spread of one metric over seeds: mean, population standard deviation, worst (the
/// largest: every metric and cost is better lower) and 90th percentile (linear interpolation
/// between the order statistics: the value at rank 0.9 (n - 1) of the sorted values). NaN for
/// no values.
struct Spread {
  double mean{0.0};
  double std{0.0};
  double worst{0.0};
  double p90{0.0};
};
Spread spread(std::span<const double> values);

/// The start and the tuned set on one scenario of the run: Part::kAll on the validation seeds.
struct ScenarioOutcome {
  std::string name;
  bool training{false};  ///< the cost was taken over it (the first outcome: the one tuned on)
  bool flight{false};
  CostReport before, after;
  /// Why it was not evaluated (no free parameter acts on it); before and after are then empty.
  std::string skipped;
};

/// A metric the tuned set made worse than the start on a scenario's validation seeds.
struct Worsening {
  std::string scenario;
  /// "cost", a RunMetrics field the scenario's weights count ("position_rms", ...), or
  /// "diverged_runs".
  std::string metric;
  double before{0.0};  ///< the mean over the seeds (diverged_runs: the count)
  double after{0.0};
  friend bool operator==(const Worsening&, const Worsening&) = default;
};

/// A mean counts as worse when it grew by more than this share of the start's.
inline constexpr double kWorseTolerance = 0.01;

/// The worsenings of `outcomes`: on each evaluated scenario, the cost and each metric its
/// weights count (a flight's `flight_weights`, with position_rms and tracking_rms always, the
/// flight's purpose) whose mean over the seeds grew by more than kWorseTolerance, and more
/// diverged runs. In outcome order, metrics in RunMetrics order after the cost.
std::vector<Worsening> worsenings(std::span<const ScenarioOutcome> outcomes,
                                  const Objective& objective);

struct TuneResult {
  Candidate initial;
  Candidate tuned;
  bool decoupled{false};  ///< whether corrector and observer were tuned separately
  std::vector<SubProblemResult> sub_problems;
  // Costs of the whole problem (Part::kAll) before and after, on both seed sets.
  double initial_cost{0.0};  ///< training seeds
  double final_cost{0.0};    ///< training seeds
  double initial_validation_cost{0.0};
  double final_validation_cost{0.0};
  CostReport initial_training, final_training, initial_validation, final_validation;
  std::vector<std::string> constraint_ids;  ///< of Part::kAll
  int evaluations{0};                       ///< over all sub-problems
  /// The termination of the run: kStopped if any sub-problem was stopped, else the first
  /// kFailure or kRoundoffLimited of a sub-problem, else the last sub-problem's.
  Termination termination{Termination::kFailure};
  double elapsed_s{0.0};
  /// TuneOptions::abandon asked to abandon the run: initial and tuned are set, the before/after
  /// evaluations were skipped (the costs are NaN, the CostReports empty).
  bool abandoned{false};
  /// With TuneOptions::sensitivity: the local sensitivity of the tuned set on the validation
  /// seeds, kSensitivityFactors for each parameter (empty when skipped), and the time it took
  /// (not counted in elapsed_s).
  std::vector<SensitivityRow> sensitivity;
  double sensitivity_elapsed_s{0.0};
  /// Every scenario of the run on the validation seeds: the training ones (the one tuned on
  /// first), then TuneOptions::validation_scenarios. Empty when abandoned or without validation
  /// seeds.
  std::vector<ScenarioOutcome> scenarios;
  std::vector<Worsening> worse;  ///< worsenings(scenarios, objective)
};

/// Tunes `start` on `scenario` as `spec` says. Throws std::invalid_argument for invalid input.
///
/// With TuneOptions::training_scenarios the training cost (and the constraints, the other
/// scenarios' ids prefixed "name/") is over every training scenario: their costs' mean or, with
/// ScenarioAggregation::kWorst, the largest (minimax); a CostReport's seed costs and runs are
/// then those of every scenario in order. The search is decoupled only when every training
/// scenario is open loop and both aggregations are the mean. TuneResult::initial_cost and the
/// other costs are of the combination.
///
/// Open loop with spec.decoupled: two searches, the corrector's parameters on Part::kCorrector
/// and the observer's on Part::kObserver (a sub-problem without free parameters or whose
/// metrics all have zero weight is skipped; if both are, std::invalid_argument); otherwise one
/// on Part::kAll. Variables are log(value) for log-scale parameters, the value otherwise; the
/// search starts at the start's values clamped into the bounds (that clamped set is
/// TuneResult::initial). max_evaluations and max_time_s apply to each sub-problem. A progress
/// callback returning false ends the current search and skips the rest. The tuned set is the
/// start with each search's best point applied; before and after are compared on Part::kAll.
TuneResult tune(const Scenario& scenario, const Candidate& start,
                const DesignTolerances& tolerances, const TuningSpec& spec,
                const TuneOptions& options = {});

}  // namespace decotune::tuning
