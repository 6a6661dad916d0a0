#pragma once
// The preset and scenario file formats as data: which keys each map allows and which fields
// each component or noise type uses. The reader and the writer share these tables, so what is
// written is exactly what is read back.

#include <array>
#include <cstddef>
#include <span>
#include <string_view>

#include "decotune/engine/noise.hpp"
#include "decotune/engine/parameters.hpp"
#include "decotune/engine/scenario.hpp"
#include "decotune/engine/signals.hpp"
#include "yaml_reader.hpp"

namespace decotune::presets::detail {

inline constexpr std::string_view kDefaultScenario = "gps-large-error";
inline constexpr std::string_view kPlantDoubleIntegrator = "double-integrator";

inline constexpr std::array<std::string_view, 6> kPresetKeys{"name",    "description", "estimators",
                                                             "control", "tolerances",  "scenario"};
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

/// The keys of a scenario file, in the order the writer emits them.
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
/// The keys of a scenario's Kalman baseline.
inline constexpr std::array<std::string_view, 5> kBaselineKeys{
    "position_std", "velocity_std", "acceleration_std", "estimate_velocity_bias",
    "velocity_bias_walk"};
inline constexpr std::array<std::string_view, 2> kYesNo{"false", "true"};
/// A preset's `scenario` block: a base plus any scenario key.
inline constexpr auto kScenarioOverrideKeys = [] {
  std::array<std::string_view, kScenarioKeys.size() + 1> keys{"base"};
  for (std::size_t i = 0; i < kScenarioKeys.size(); ++i) keys[i + 1] = kScenarioKeys[i];
  return keys;
}();
inline constexpr std::array<std::string_view, 2> kInitialStateKeys{"x1_m", "x2_m_per_s"};
inline constexpr std::array<std::string_view, 2> kMeasurementErrorKeys{"bound_m", "components"};
inline constexpr std::array<std::string_view, 4> kSensorKeys{"rate_hz", "bias", "noise", "dropout"};
inline constexpr std::array<std::string_view, 2> kDropoutKeys{"probability", "mean_duration_s"};
inline constexpr std::array<std::string_view, 1> kPlantNames{kPlantDoubleIntegrator};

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

/// The number fields a signal component of kind `k` uses (a random one also uses `count`).
std::span<const SignalField> signal_fields(SignalComponent::Kind k) noexcept;
/// The fields a measurement error component of kind `k` uses.
std::span<const ErrorField> error_fields(ErrorComponent::Kind k) noexcept;
/// The fields a noise model of kind `k` uses.
std::span<const NoiseField> noise_fields(NoiseKind k) noexcept;

}  // namespace decotune::presets::detail
