#pragma once
// The preset and scenario file formats as data: which keys each map allows and which fields
// each component or noise type uses. The reader and the writer share these tables, so what is
// written is exactly what is read back.

#include <array>
#include <cstddef>
#include <span>
#include <string_view>

#include "decotune/engine/flight.hpp"
#include "decotune/engine/noise.hpp"
#include "decotune/engine/parameters.hpp"
#include "decotune/engine/scenario.hpp"
#include "decotune/engine/signals.hpp"
#include "yaml_reader.hpp"

namespace decotune::presets::detail {

inline constexpr std::string_view kDefaultScenario = "gps-large-error";
/// The base a written preset names for a quadrotor scenario that is not a built-in.
inline constexpr std::string_view kDefaultQuadrotorScenario = "paper-flight";
inline constexpr std::string_view kPlantDoubleIntegrator = "double-integrator";
inline constexpr std::string_view kPlantQuadrotor = "quadrotor";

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

/// The number fields a signal component of kind `k` uses (a random one also uses `count`).
std::span<const SignalField> signal_fields(SignalComponent::Kind k) noexcept;
/// The fields a measurement error component of kind `k` uses.
std::span<const ErrorField> error_fields(ErrorComponent::Kind k) noexcept;
/// The fields a noise model of kind `k` uses.
std::span<const NoiseField> noise_fields(NoiseKind k) noexcept;

}  // namespace decotune::presets::detail
