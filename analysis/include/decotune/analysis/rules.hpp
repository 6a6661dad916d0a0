#pragma once
// The parameter selection rules of section 4.3, plus the filtering and discrete-time rules the
// product adds. Every rule reports its value, its threshold, how the two compare, the equation
// it comes from, its severity, and what to change to pass it.

#include <array>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "decotune/engine/parameters.hpp"
#include "decotune/engine/scenario.hpp"

namespace decotune::analysis {

enum class Severity {
  kError,    ///< the estimator is undefined or unstable (ranges, Hurwitz), or too slow for the
             ///< target named (firmware.step_time)
  kWarning,  ///< a recommendation of the paper or of discrete time
};
std::string_view to_string(Severity s) noexcept;

struct Rule {
  std::string id;  ///< e.g. "corrector.hurwitz"
  Channel channel;
  bool passed;
  double value;
  std::string relation;  ///< how value must compare to threshold: ">", ">=", "<", "<="
  double threshold;
  std::string equation;  ///< where it comes from: "section 4.3", "eq. (62)", ...
  Severity severity;
  std::string hint;  ///< what to change to pass
  /// Where the value comes from: "closed form" (the parameters alone), "predicted" (a model of
  /// the estimator on the scenario), "simulated" (the discrete estimator itself, at rest) or
  /// "measured" (the estimator simulated on the scenario, analyze --verify).
  std::string source{"closed form"};
};

/// What the rules need from a scenario: the bounds of eq. (62) and the sensors' noise.
struct RuleContext {
  /// The channel of the double-integrator scenario the figures come from (rule_context sets
  /// it): its bounds and noise are in m for x, y, z and in rad for psi, theta, phi, so the
  /// scenario's rules hold only on channels of the same kind. Empty for a context that is no
  /// one scenario's (built per channel, as a flight's): then they hold on every channel.
  std::optional<Channel> scenario_channel;
  double l_d{0.0};                 ///< L_d, bound of the large measurement error (m)
  double l_p{0.0};                 ///< L_p, bound of the acceleration |x2'| = |h + sigma| (m/s^2)
  double position_noise_std{0.0};  ///< of n1 (m)
  double position_rate_hz{1.0};    ///< of the position sensor
  double velocity_noise_std{0.0};  ///< of n2 (m/s)
  double velocity_rate_hz{1.0};    ///< of the velocity sensor
  /// RMS of the position reading's whole error d + n1 (m): sets the corrector's operating point
  /// (0: none given, the design amplitude is used).
  double position_error_std{0.0};
  NoiseModel velocity_noise;            ///< n2's model: its steps set the pinned corrector's pull
  MeasurementErrorSpec position_error;  ///< the large error d's components (their spectra)
  double window_start_s{0.0};  ///< the scenario's metric window (s): a random walk's length
  double window_end_s{0.0};
};
RuleContext rule_context(const DoubleIntegratorScenario& scenario);

/// The rules whose figures come from the scenario: corrector.sensing_error (L_d, L_p),
/// corrector.filtering and observer.filtering (the sensors' noise).
inline constexpr std::array<std::string_view, 3> kScenarioRuleIds{
    "corrector.sensing_error", "corrector.filtering", "observer.filtering"};

/// Whether the scenario's rules hold on `channel`: when the context names no scenario channel,
/// or names one of the same kind (both angular, or both positions; is_angular).
bool scenario_rules_apply(Channel channel, const RuleContext& context) noexcept;

/// The scenario's rules that check_channel leaves out on a channel, and why.
struct LeftOutRules {
  Channel channel;
  std::vector<std::string> rule_ids;  ///< kScenarioRuleIds
  std::string reason;  ///< e.g. "the scenario's channel x is in m, channel psi in rad"
};
/// What check_channel leaves out on `channel` in `context`; empty when the rules apply.
std::optional<LeftOutRules> left_out_rules(Channel channel, const RuleContext& context);

/// RMS of white measurement noise of standard deviation `std`, sampled at `rate_hz` and held,
/// after the low-pass a0/(s^2 + a1 s + a0): std sqrt(w_n / (4 zeta rate_hz)) (its one-sided
/// density 2 std^2 / rate_hz times the filter's noise bandwidth w_n / (8 zeta)); valid while the
/// filter's bandwidth is well below rate_hz / 2.
double passed_noise_low_pass(double a0, double a1, double std, double rate_hz);
/// The same through c/(s^2 + a1 s + a0): std |c| sqrt(1 / (2 a1 a0 rate_hz)).
double passed_noise_scaled(double c, double a0, double a1, double std, double rate_hz);
/// The same through b0 s/(s^2 + b1 s + b0): std b0 sqrt(1 / (2 b1 rate_hz)).
double passed_noise_band_pass(double b0, double b1, double std, double rate_hz);

struct ChatterBand;

struct CorrectorPassThrough;
struct Prediction;

/// The figures the chatter and filtering rules use, when the caller has them already.
struct DiscreteFigures {
  const ChatterBand* corrector_band;  ///< corrector_chatter(corrector, scheme, ts)
  double observer_band;               ///< observer_chatter(observer, scheme, ts)
  double observer_boundary;           ///< observer_quasi_linear_boundary(observer, scheme, ts)
  /// corrector_pass_through(corrector, scheme, ts, context, tol.corrector_amplitude), or null.
  const CorrectorPassThrough* corrector_pass{nullptr};
  /// observer_pass_through(observer, ts, context, tol.observer_amplitude), or null.
  const Prediction* observer_pass{nullptr};
};

/// Every rule for one channel. `discrete`, when given, saves recomputing the chatter bands and
/// (where it carries them) the noise pass-through.
/// The scenario's rules (kScenarioRuleIds) are left out where scenario_rules_apply is false.
std::vector<Rule> check_channel(const ChannelEstimators& estimators, Channel channel,
                                Discretisation scheme, double ts, const DesignTolerances& tol,
                                const RuleContext& context,
                                const DiscreteFigures* discrete = nullptr);

/// Gives `rule` a measured value in place of its prediction: the verdict is taken again, the
/// source becomes "measured" and `how` (what was simulated, and the prediction it replaces) is
/// appended to its equation.
void use_measured(Rule& rule, double measured, const std::string& how);

/// The existence exponents of Theorem 4.1 (informational: no verdict). The estimate errors are
/// O(eps_c^(rho gamma_c - 1)) and O(eps_o^(2 gamma_o - 1)) for some gamma_c above
/// (6 - 3 alpha_c)/alpha_c and gamma_o above 1; the lower bounds show how fast the guaranteed
/// order grows as eps falls.
struct ExistenceExponents {
  Channel channel;
  double gamma_c_lower_bound;  ///< (6 - 3 alpha_c) / alpha_c
  double gamma_o_lower_bound;  ///< 1
};
ExistenceExponents existence_exponents(const ChannelEstimators& e, Channel channel);

struct CheckReport {
  std::vector<Rule> rules;
  std::vector<ExistenceExponents> exponents;  ///< one per channel, informational
  /// One per channel whose scenario rules were not evaluated (left_out_rules), channel order.
  std::vector<LeftOutRules> left_out;
  /// No rule of severity error failed.
  [[nodiscard]] bool passed() const;
  /// No rule failed at all.
  [[nodiscard]] bool passed_strict() const;
};

/// The cost model of the flight code on a target (docs/firmware.md section 6): the worst time of
/// one step of an estimator is
///   other.fixed + evaluations x other.per_evaluation + powf calls x pow + sqrtf calls x sqrtf,
/// with the counts of the proved bound (StepBound) and each cost the worst measured on the
/// target (test FirmwareCost.*, which asserts these constants are at least what it measures).
/// `other` is the step's work outside powf and sqrtf. All costs are in the target's unit.
struct StepCost {
  double fixed{0.0};           ///< the step's other work outside the equation's evaluations
  double per_evaluation{0.0};  ///< the other work of one evaluation of the semi-implicit equation
};
struct EstimatorCosts {
  StepCost forward_euler;
  StepCost rk4;
  StepCost semi_implicit;
};
struct TargetTiming {
  const char* id;            ///< the name `check --target` takes
  const char* name;          ///< e.g. "ATmega2560 at 16 MHz"
  const char* unit;          ///< of the costs: "cycles", "instructions", "ns"
  const char* measured_how;  ///< e.g. "cycles under simavr"
  /// units per second: the clock for cycles, 1e9 for ns; for instructions an assumed clock over
  /// an assumed cycles per instruction (`assumption` says which)
  double units_per_second;
  const char* assumption;  ///< what the conversion to seconds assumes ("" when it is measured)
  /// One call of the power function the firmware is built with (DECO_POWF, avr-libc's or
  /// newlib's powf here): the worst over x in [1e-30, 1e4] and the estimators' exponents. A
  /// faster power function is another TargetTiming with its own figure here.
  double pow;
  double sqrtf;  ///< one sqrtf, the worst over [1e-38, 1e8]
  EstimatorCosts corrector;
  EstimatorCosts observer;
};

/// The proved bound on the operations of one step (docs/theory.md 4.2.1, the header of
/// firmware/decotune_estimators.h): evaluations of the semi-implicit equation, and powf and sqrtf
/// calls, at dt = the exported Ts.
struct StepBound {
  int evaluations;
  int pow_calls;
  int sqrtf_calls;
};
StepBound corrector_step_bound(Discretisation scheme) noexcept;
StepBound observer_step_bound(Discretisation scheme) noexcept;

/// The paper's flight computer: an ATmega2560 at 16 MHz, avr-gcc -Os, avr-libc's powf, cycles
/// counted under simavr (test FirmwareCost.Atmega2560CostsAreWithinTheCompiledModel).
extern const TargetTiming kAtmega2560;
/// A Cortex-M4F (-mcpu=cortex-m4 -mfloat-abi=hard -mfpu=fpv4-sp-d16 -O2, newlib's powf):
/// instructions counted under QEMU's mps2-an386 with -icount (cycles not modelled), converted
/// at an assumed 168 MHz and 2 cycles per instruction.
extern const TargetTiming kCortexM4f;
/// This build machine: gcc -O2, glibc, measured in ns (FirmwareCost.HostCostsAreNearTheModel).
extern const TargetTiming kHost;
/// The same targets with the firmware exported with `--fast-pow` (deco_fast_powf instead of the C
/// library's powf, docs/firmware.md 2.2): their own measured `pow`, the other work unchanged
/// (the same code around the calls; FirmwareCost.* measures both builds).
extern const TargetTiming kAtmega2560FastPow;
extern const TargetTiming kCortexM4fFastPow;
extern const TargetTiming kHostFastPow;
/// Every target `check --target` takes, in the order the help names them.
inline constexpr std::array<const TargetTiming*, 3> kTargets{&kAtmega2560, &kCortexM4f, &kHost};
/// The target of that id, or null; with `fast_pow`, its variant for a `--fast-pow` export.
const TargetTiming* find_target(std::string_view id, bool fast_pow = false) noexcept;
/// "atmega2560, cortex-m4f, host".
std::string target_ids();

/// The share of Ts the estimators may take: the rest of the period is the flight code's.
inline constexpr double kStepBudgetShare = 0.8;
/// Worst-case time (in the target's unit) of one step of one corrector and one observer with the
/// set's channel parameters; the bound does not depend on them.
double corrector_step_worst(const TargetTiming& target, Discretisation scheme) noexcept;
double observer_step_worst(const TargetTiming& target, Discretisation scheme) noexcept;
/// Seconds one step of all six channels (six correctors, six observers) of `scheme` takes on
/// `target` at worst, from the proved bound and the target's costs.
double six_channel_step_s(const TargetTiming& target, Discretisation scheme) noexcept;

/// Every rule for every channel of the set and, when a flight computer is named, the set's own
/// rule `firmware.step_time`: the worst six-channel step of the set's scheme on `target` must fit
/// in kStepBudgetShare of Ts (error; reported on channel x; its hint names the schemes that fit
/// and the shortest Ts the set's scheme fits).
CheckReport check(const EstimatorSet& set, const DesignTolerances& tol, const RuleContext& context,
                  const TargetTiming* target = nullptr);

}  // namespace decotune::analysis
