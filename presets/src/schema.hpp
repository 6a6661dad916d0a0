#pragma once
// The preset and scenario file formats as data: which keys each map allows and which fields
// each component or noise type uses. The reader and the writer share these tables, so what is
// written is exactly what is read back.

#include <array>
#include <cstddef>
#include <optional>
#include <span>
#include <string_view>

#include "decotune/engine/flight.hpp"
#include "decotune/engine/noise.hpp"
#include "decotune/engine/parameters.hpp"
#include "decotune/engine/scenario.hpp"
#include "decotune/engine/signals.hpp"
#include "decotune/tuning/optimizer.hpp"
#include "decotune/tuning/problem.hpp"
#include "yaml_reader.hpp"

namespace decotune::presets::detail {

inline constexpr std::string_view kDefaultScenario = "gps-large-error";
/// The base a written preset names for a quadrotor scenario that is not a built-in.
inline constexpr std::string_view kDefaultQuadrotorScenario = "paper-flight";
inline constexpr std::string_view kPlantDoubleIntegrator = "double-integrator";
inline constexpr std::string_view kPlantQuadrotor = "quadrotor";

/// The keys of a preset, in the order the writer emits them.
inline constexpr std::array<std::string_view, 7> kPresetKeys{
    "name", "description", "estimators", "control", "tolerances", "tuning", "scenario"};
inline constexpr std::array<std::string_view, 5> kEstimatorKeys{
    "sample_period_s", "discretisation", "corrector", "observer", "channels"};
inline constexpr std::array<std::string_view, 2> kChannelOverrideKeys{"corrector", "observer"};
inline constexpr std::array<std::string_view, 4> kControlKeys{"kp1", "kp2", "ka1", "ka2"};
/// The keys of `tolerances` and the DesignTolerances members they fill, in the same order.
inline constexpr std::array<std::string_view, 6> kToleranceKeys{
    "corrector_amplitude", "observer_amplitude",    "sensing_error_max",
    "position_noise_max",  "uncertainty_noise_max", "chatter_max"};
inline constexpr std::array<double DesignTolerances::*, 6> kToleranceMembers{
    &DesignTolerances::corrector_amplitude,   &DesignTolerances::observer_amplitude,
    &DesignTolerances::sensing_error_max,     &DesignTolerances::position_noise_max,
    &DesignTolerances::uncertainty_noise_max, &DesignTolerances::chatter_max};

/// The keys of a double-integrator scenario file, in the order the writer emits them.
inline constexpr std::array<std::string_view, 17> kScenarioKeys{"name",
                                                                "description",
                                                                "plant",
                                                                "channel",
                                                                "duration_s",
                                                                "plant_step_s",
                                                                "settle_after_s",
                                                                "position_tolerance_m",
                                                                "uncertainty_tolerance",
                                                                "initial_state",
                                                                "estimator_start",
                                                                "known_input",
                                                                "uncertainty",
                                                                "measurement_error",
                                                                "position_sensor",
                                                                "velocity_sensor",
                                                                "baseline"};
/// The keys of a quadrotor scenario file, in the order the writer emits them.
inline constexpr std::array<std::string_view, 13> kQuadrotorScenarioKeys{"name",
                                                                         "description",
                                                                         "plant",
                                                                         "duration_s",
                                                                         "plant_step_s",
                                                                         "settle_after_s",
                                                                         "position_tolerance_m",
                                                                         "estimator_start",
                                                                         "vehicle",
                                                                         "trajectory",
                                                                         "delta",
                                                                         "sensors",
                                                                         "baseline"};
/// The keys of a quadrotor scenario's `sensors`, in the order of FlightSensors.
inline constexpr std::array<std::string_view, 7> kFlightSensorKeys{
    "gps", "gps_error", "radar", "imu", "imu_error", "imu_acceleration_coupling", "gyro"};
/// The key of a preset's `scenario` block that names the scenario the other keys override.
inline constexpr std::string_view kBaseKey = "base";
/// The keys of a scenario's Kalman baseline.
inline constexpr std::array<std::string_view, 5> kBaselineKeys{
    "position_std", "velocity_std", "acceleration_std", "estimate_velocity_bias",
    "velocity_bias_walk"};
inline constexpr std::array<std::string_view, 2> kYesNo{"false", "true"};
inline constexpr std::array<std::string_view, 2> kInitialStateKeys{"x1_m", "x2_m_per_s"};
inline constexpr std::array<std::string_view, 2> kMeasurementErrorKeys{"bound_m", "components"};
inline constexpr std::array<std::string_view, 4> kSensorKeys{"rate_hz", "bias", "noise", "dropout"};
inline constexpr std::array<std::string_view, 2> kDropoutKeys{"probability", "mean_duration_s"};
/// The plants, in the order of the alternatives of presets::Scenario.
inline constexpr std::array<std::string_view, 2> kPlantNames{kPlantDoubleIntegrator,
                                                             kPlantQuadrotor};

/// The four numbers of an estimator (corrector or observer) and their keys.
template <class Params>
struct EstimatorSchema {
  std::string_view what;                 ///< "corrector parameters"
  std::array<std::string_view, 5> keys;  ///< k_a, k_b, alpha, eps, inv_eps
  double Params::*k_a;
  double Params::*k_b;
  double Params::*alpha;
  double Params::*eps;
};

inline constexpr EstimatorSchema<CorrectorParams> kCorrectorSchema{
    "corrector parameters",    {"k1", "k2", "alpha_c", "eps_c", "inv_eps_c"},
    &CorrectorParams::k1,      &CorrectorParams::k2,
    &CorrectorParams::alpha_c, &CorrectorParams::eps_c};
inline constexpr EstimatorSchema<ObserverParams> kObserverSchema{
    "observer parameters",    {"k3", "k4", "alpha_o", "eps_o", "inv_eps_o"},
    &ObserverParams::k3,      &ObserverParams::k4,
    &ObserverParams::alpha_o, &ObserverParams::eps_o};

/// One number field of a struct T as a file spells it.
template <class T>
struct NumberField {
  std::string_view key;
  double T::*member;
  Range range;
};

/// A number field that the writer annotates with its meaning and unit.
template <class T>
struct NotedField {
  std::string_view key;
  double T::*member;
  Range range;
  std::string_view note;  ///< "mass (kg)"
};

/// The fields of a quadrotor scenario's `vehicle` (QuadrotorParams, Table I), in struct order.
/// Ranges are those of QuadrotorParams::is_valid.
inline constexpr std::array<NotedField<QuadrotorParams>, 15> kVehicleFields{{
    {"m", &QuadrotorParams::m, Range::kPositive, "mass (kg)"},
    {"g", &QuadrotorParams::g, Range::kPositive, "gravity acceleration (m/s^2)"},
    {"l", &QuadrotorParams::l, Range::kPositive, "rotor to centre of gravity (m)"},
    {"j_psi", &QuadrotorParams::j_psi, Range::kPositive, "moment of inertia, yaw (kg m^2)"},
    {"j_theta", &QuadrotorParams::j_theta, Range::kPositive, "moment of inertia, pitch (kg m^2)"},
    {"j_phi", &QuadrotorParams::j_phi, Range::kPositive, "moment of inertia, roll (kg m^2)"},
    {"b", &QuadrotorParams::b, Range::kPositive, "rotor force F_i = b w_i^2 (N s^2/rad^2)"},
    {"k", &QuadrotorParams::k, Range::kNonNegative, "rotor torque Q_i = k w_i^2 (N m s^2/rad^2)"},
    {"f_max", &QuadrotorParams::f_max, Range::kPositive, "largest force of one rotor (N)"},
    {"k_x", &QuadrotorParams::k_x, Range::kNonNegative, "drag along x (N s/m)"},
    {"k_y", &QuadrotorParams::k_y, Range::kNonNegative, "drag along y (N s/m)"},
    {"k_z", &QuadrotorParams::k_z, Range::kNonNegative, "drag along z (N s/m)"},
    {"k_psi", &QuadrotorParams::k_psi, Range::kNonNegative, "yaw drag (N m s/rad)"},
    {"k_theta", &QuadrotorParams::k_theta, Range::kNonNegative, "pitch drag, times l (N s/rad)"},
    {"k_phi", &QuadrotorParams::k_phi, Range::kNonNegative, "roll drag, times l (N s/rad)"},
}};

/// The number fields of a quadrotor scenario's `trajectory` (TakeoffCircleParams), in struct
/// order; `clockwise` (true or false) follows them. Ranges are those of
/// TakeoffCircleParams::is_valid but for altitude > z0, which the engine's check reports.
inline constexpr std::array<NotedField<TakeoffCircleParams>, 12> kTrajectoryFields{{
    {"x0", &TakeoffCircleParams::x0, Range::kAny, "take-off point (m)"},
    {"y0", &TakeoffCircleParams::y0, Range::kAny, "take-off point (m)"},
    {"z0", &TakeoffCircleParams::z0, Range::kAny, "ground altitude at take-off (m)"},
    {"altitude", &TakeoffCircleParams::altitude, Range::kAny, "circle altitude, > z0 (m)"},
    {"radius", &TakeoffCircleParams::radius, Range::kPositive, "circle radius (m)"},
    {"speed", &TakeoffCircleParams::speed, Range::kNonNegative, "speed on the circle (m/s)"},
    {"start_angle", &TakeoffCircleParams::start_angle, Range::kAny,
     "take-off point seen from the centre (rad)"},
    {"yaw", &TakeoffCircleParams::yaw, Range::kAny, "psi_d, held (rad)"},
    {"ground_s", &TakeoffCircleParams::ground_s, Range::kNonNegative,
     "at rest before lift-off (s)"},
    {"climb_s", &TakeoffCircleParams::climb_s, Range::kPositive, "climb duration (s)"},
    {"hover_s", &TakeoffCircleParams::hover_s, Range::kNonNegative,
     "at rest at altitude before the circle (s)"},
    {"spin_up_s", &TakeoffCircleParams::spin_up_s, Range::kPositive,
     "speed-up onto the circle (s)"},
}};
inline constexpr std::string_view kClockwiseKey = "clockwise";
/// The keys of `trajectory`.
inline constexpr auto kTrajectoryKeys = [] {
  std::array<std::string_view, kTrajectoryFields.size() + 1> keys{};
  for (std::size_t i = 0; i < kTrajectoryFields.size(); ++i) keys[i] = kTrajectoryFields[i].key;
  keys[kTrajectoryFields.size()] = kClockwiseKey;
  return keys;
}();
/// The keys of `vehicle`.
inline constexpr auto kVehicleKeys = [] {
  std::array<std::string_view, kVehicleFields.size()> keys{};
  for (std::size_t i = 0; i < kVehicleFields.size(); ++i) keys[i] = kVehicleFields[i].key;
  return keys;
}();

using SignalField = NumberField<SignalComponent>;
using ErrorField = NumberField<ErrorComponent>;
using NoiseField = NumberField<NoiseModel>;

inline constexpr std::array<SignalComponent::Kind, 5> kSignalKinds{
    SignalComponent::Kind::kConstant, SignalComponent::Kind::kSine, SignalComponent::Kind::kStep,
    SignalComponent::Kind::kRamp, SignalComponent::Kind::kRandom};
inline constexpr std::array<ErrorComponent::Kind, 6> kErrorKinds{
    ErrorComponent::Kind::kConstant, ErrorComponent::Kind::kStep,
    ErrorComponent::Kind::kSine,     ErrorComponent::Kind::kDrift,
    ErrorComponent::Kind::kJumps,    ErrorComponent::Kind::kGaussMarkov};
inline constexpr std::array<NoiseKind, 6> kNoiseKinds{
    NoiseKind::kNone,     NoiseKind::kGaussian, NoiseKind::kLaplace,
    NoiseKind::kStudentT, NoiseKind::kUniform,  NoiseKind::kOutlierMixture};
inline constexpr std::array<Discretisation, 3> kDiscretisations{
    Discretisation::kForwardEuler, Discretisation::kRk4, Discretisation::kSemiImplicit};
inline constexpr std::array<EstimatorStart, 2> kEstimatorStarts{EstimatorStart::kZero,
                                                                EstimatorStart::kMeasurement};

/// The `count` key of a random signal component (an integer, so not in the number tables).
inline constexpr std::string_view kCountKey = "count";
inline constexpr int kMinCount = 1;
inline constexpr int kMaxCount = 4096;

// ---------------------------------------------------------------------------------------------
// The `tuning:` section (decotune::tuning::TuningSpec)

/// The keys of `tuning`, in the order the writer emits them.
inline constexpr std::array<std::string_view, 7> kTuningKeys{
    "parameters", "objective", "constraints", "seeds", "scenarios", "decoupled", "optimizer"};
/// The keys of one entry of `tuning.parameters` (a FreeParameter).
inline constexpr std::array<std::string_view, 5> kFreeParameterKeys{"name", "channel", "lower",
                                                                    "upper", "scale"};
/// A free parameter's `channel` when it is tied across the six channels (std::nullopt).
inline constexpr std::string_view kTiedChannel = "all";
/// A free parameter's `scale`: FreeParameter::log_scale false, true.
inline constexpr std::array<std::string_view, 2> kScaleNames{"linear", "log"};
inline constexpr std::array<std::string_view, 5> kObjectiveKeys{"weights", "flight_weights",
                                                                "aggregation", "k", "cvar_alpha"};
/// The keys of `tuning.scenarios`, of one of its lists' map entries, and the aggregations.
inline constexpr std::array<std::string_view, 3> kScenarioListKeys{"aggregation", "training",
                                                                   "validation"};
inline constexpr std::array<std::string_view, 2> kScenarioRefKeys{"scenario", "set"};
inline constexpr std::array<tuning::ScenarioAggregation, 2> kScenarioAggregations{
    tuning::ScenarioAggregation::kMean, tuning::ScenarioAggregation::kWorst};
inline constexpr std::array<std::string_view, 3> kSeedKeys{"training", "validation", "base"};

/// The quantities, aggregations and algorithms in the order of their enums; their names are
/// the tuning library's to_string.
inline constexpr std::array<tuning::Quantity, 12> kQuantities{
    tuning::Quantity::kK1,     tuning::Quantity::kK2,   tuning::Quantity::kAlphaC,
    tuning::Quantity::kEpsC,   tuning::Quantity::kK3,   tuning::Quantity::kK4,
    tuning::Quantity::kAlphaO, tuning::Quantity::kEpsO, tuning::Quantity::kKp1,
    tuning::Quantity::kKp2,    tuning::Quantity::kKa1,  tuning::Quantity::kKa2};
inline constexpr std::array<tuning::Aggregation, 4> kAggregations{
    tuning::Aggregation::kMean, tuning::Aggregation::kWorst, tuning::Aggregation::kMeanPlusKStd,
    tuning::Aggregation::kCvar};
inline constexpr std::array<tuning::Algorithm, 10> kAlgorithms{
    tuning::Algorithm::kCobyla,     tuning::Algorithm::kBobyqa,  tuning::Algorithm::kSbplx,
    tuning::Algorithm::kNelderMead, tuning::Algorithm::kDirectL, tuning::Algorithm::kCrs2,
    tuning::Algorithm::kIsres,      tuning::Algorithm::kEsch,    tuning::Algorithm::kMlsl,
    tuning::Algorithm::kAuglag};

/// The scale a free parameter of `q` has when its entry names none: log for the gains (k1..k4
/// and the control gains, whose useful values span decades), linear for the alphas and eps.
constexpr bool default_log_scale(tuning::Quantity q) noexcept {
  using Q = tuning::Quantity;
  return !(q == Q::kAlphaC || q == Q::kEpsC || q == Q::kAlphaO || q == Q::kEpsO);
}

/// The fields of `objective.weights` (ObjectiveWeights), in struct order; each >= 0.
inline constexpr std::array<NotedField<tuning::ObjectiveWeights>, 8> kWeightFields{{
    {"position_rms", &tuning::ObjectiveWeights::position_rms, Range::kNonNegative,
     "RMS of xh1 - x1 (m; a flight: the 3-D norm)"},
    {"position_max", &tuning::ObjectiveWeights::position_max, Range::kNonNegative,
     "max |xh1 - x1| (m)"},
    {"velocity_rms", &tuning::ObjectiveWeights::velocity_rms, Range::kNonNegative,
     "RMS of xh2 - x2 (m/s)"},
    {"settling_time", &tuning::ObjectiveWeights::settling_time, Range::kNonNegative,
     "position settling time (s; the run's length when unsettled)"},
    {"chatter", &tuning::ObjectiveWeights::chatter, Range::kNonNegative,
     "predicted chatter band of the discrete corrector at Ts (m/s)"},
    {"uncertainty_rms", &tuning::ObjectiveWeights::uncertainty_rms, Range::kNonNegative,
     "RMS of xh4 - sigma (m/s^2; a flight: of delta_hat - delta, N)"},
    {"tracking_rms", &tuning::ObjectiveWeights::tracking_rms, Range::kNonNegative,
     "RMS of |p - p_d| (m; flights only)"},
    {"control_effort", &tuning::ObjectiveWeights::control_effort, Range::kNonNegative,
     "RMS of the torques |u_a| (N m; flights only)"},
}};
inline constexpr auto kWeightKeys = [] {
  std::array<std::string_view, kWeightFields.size()> keys{};
  for (std::size_t i = 0; i < kWeightFields.size(); ++i) keys[i] = kWeightFields[i].key;
  return keys;
}();

/// One optional number of `constraints` (null: no such constraint).
struct OptionalLimit {
  std::string_view key;
  std::optional<double> tuning::Constraints::*member;
  Range range;
  std::string_view note;
};
inline constexpr std::array<OptionalLimit, 5> kLimitFields{{
    {"min_corrector_damping", &tuning::Constraints::min_corrector_damping, Range::kNonNegative,
     "zeta_c >= this (dimensionless)"},
    {"min_observer_damping", &tuning::Constraints::min_observer_damping, Range::kNonNegative,
     "zeta_o >= this (dimensionless)"},
    {"max_corrector_bandwidth", &tuning::Constraints::max_corrector_bandwidth, Range::kNonNegative,
     "w_c <= this (rad/s)"},
    {"max_observer_bandwidth", &tuning::Constraints::max_observer_bandwidth, Range::kNonNegative,
     "w_o <= this (rad/s)"},
    {"max_chatter", &tuning::Constraints::max_chatter, Range::kNonNegative,
     "predicted chatter band at Ts <= this (m/s)"},
}};
inline constexpr std::string_view kWarningsKey = "warnings";
inline constexpr std::string_view kIgnoreKey = "ignore";
inline constexpr auto kConstraintKeys = [] {
  std::array<std::string_view, kLimitFields.size() + 2> keys{kWarningsKey, kIgnoreKey};
  for (std::size_t i = 0; i < kLimitFields.size(); ++i) keys[i + 2] = kLimitFields[i].key;
  return keys;
}();

/// The integers of `seeds` and `optimizer` and their least values.
struct IntegerField {
  std::string_view key;
  int tuning::TuningSpec::*member;
  int least;
  std::string_view note;
};
/// `seeds.training` and `seeds.validation` (`seeds.base`, an unsigned 64-bit integer, follows).
inline constexpr std::array<IntegerField, 2> kSeedCountFields{{
    {"training", &tuning::TuningSpec::training_seeds, 1, "Monte-Carlo runs per evaluation"},
    {"validation", &tuning::TuningSpec::validation_seeds, 0,
     "held-out runs the result is reported on"},
}};
inline constexpr std::string_view kBaseSeedKey = "base";

/// The numbers of `optimizer` after `algorithm` and `local_algorithm`, in the order written.
struct OptimizerField {
  std::string_view key;
  int tuning::TuningSpec::*integer;  ///< one of integer and number is set
  double tuning::TuningSpec::*number;
  int least;    ///< for an integer
  Range range;  ///< for a number
  std::string_view note;
};
inline constexpr std::array<OptimizerField, 5> kOptimizerFields{{
    {"max_evaluations", &tuning::TuningSpec::max_evaluations, nullptr, 1, Range::kAny,
     "cost evaluations per sub-problem, over all starts"},
    {"max_time_s", nullptr, &tuning::TuningSpec::max_time_s, 0, Range::kNonNegative,
     "wall time (s); 0 = no limit"},
    {"ftol_rel", nullptr, &tuning::TuningSpec::ftol_rel, 0, Range::kNonNegative,
     "converged at this relative change of the cost (dimensionless); 0 = off"},
    {"xtol_rel", nullptr, &tuning::TuningSpec::xtol_rel, 0, Range::kNonNegative,
     "converged at this relative change of the scaled parameters (dimensionless); 0 = off"},
    {"starts", &tuning::TuningSpec::starts, nullptr, 1, Range::kAny,
     "the preset's values, then starts - 1 uniform draws in the bounds"},
}};
inline constexpr std::string_view kAlgorithmKey = "algorithm";
inline constexpr std::string_view kLocalAlgorithmKey = "local_algorithm";
inline constexpr auto kOptimizerKeys = [] {
  std::array<std::string_view, kOptimizerFields.size() + 2> keys{kAlgorithmKey, kLocalAlgorithmKey};
  for (std::size_t i = 0; i < kOptimizerFields.size(); ++i) keys[i + 2] = kOptimizerFields[i].key;
  return keys;
}();

/// A TuningSpec field as TuningSpec::is_valid may name it and where the `tuning:` section has
/// it: {"training_seeds", "seeds.training"}. Member names of a FreeParameter are translated
/// inside `parameters[i]` ({"quantity", "name"}, {"log_scale", "scale"}); names that are
/// already the section's paths need no entry.
struct FieldAlias {
  std::string_view spec;
  std::string_view yaml;
};
inline constexpr std::array<FieldAlias, 10> kSpecFieldAliases{{
    {"training_seeds", "seeds.training"},
    {"validation_seeds", "seeds.validation"},
    {"base_seed", "seeds.base"},
    {"algorithm", "optimizer.algorithm"},
    {"local_algorithm", "optimizer.local_algorithm"},
    {"max_evaluations", "optimizer.max_evaluations"},
    {"max_time_s", "optimizer.max_time_s"},
    {"ftol_rel", "optimizer.ftol_rel"},
    {"xtol_rel", "optimizer.xtol_rel"},
    {"starts", "optimizer.starts"},
}};
/// Struct names a field may be qualified with ("OptimizerOptions.starts") and the part of the
/// section they stand for ("" for the spec itself).
inline constexpr std::array<FieldAlias, 6> kSpecStructAliases{{
    {"TuningSpec", ""},
    {"OptimizerOptions", "optimizer"},
    {"Objective", "objective"},
    {"ObjectiveWeights", "objective.weights"},
    {"Constraints", "constraints"},
    {"weights", "objective.weights"},
}};
inline constexpr std::array<FieldAlias, 2> kFreeParameterAliases{{
    {"quantity", "name"},
    {"log_scale", "scale"},
}};

/// The number fields a signal component of kind `k` uses (a random one also uses `count`).
std::span<const SignalField> signal_fields(SignalComponent::Kind k) noexcept;
/// The fields a measurement error component of kind `k` uses.
std::span<const ErrorField> error_fields(ErrorComponent::Kind k) noexcept;
/// The fields a noise model of kind `k` uses.
std::span<const NoiseField> noise_fields(NoiseKind k) noexcept;

}  // namespace decotune::presets::detail
