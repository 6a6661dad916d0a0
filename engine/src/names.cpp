// Names of the engine's enumerations as presets and the command line spell them.
#include <array>
#include <utility>

#include "decotune/engine/name_table.hpp"
#include "decotune/engine/noise.hpp"
#include "decotune/engine/parameters.hpp"
#include "decotune/engine/scenario.hpp"
#include "decotune/engine/signals.hpp"
#include "decotune/engine/simulator.hpp"

namespace decotune {
namespace {

using detail::name_of;
using detail::value_of;

constexpr std::array<std::pair<Channel, std::string_view>, 6> kChannelNames{
    {{Channel::kX, "x"},
     {Channel::kY, "y"},
     {Channel::kZ, "z"},
     {Channel::kPsi, "psi"},
     {Channel::kTheta, "theta"},
     {Channel::kPhi, "phi"}}};

constexpr std::array<std::pair<NoiseKind, std::string_view>, 6> kNoiseNames{
    {{NoiseKind::kNone, "none"},
     {NoiseKind::kGaussian, "gaussian"},
     {NoiseKind::kLaplace, "laplace"},
     {NoiseKind::kStudentT, "student-t"},
     {NoiseKind::kUniform, "uniform"},
     {NoiseKind::kOutlierMixture, "outlier-mixture"}}};

using SK = SignalComponent::Kind;
constexpr std::array<std::pair<SK, std::string_view>, 5> kSignalNames{{{SK::kConstant, "constant"},
                                                                       {SK::kSine, "sine"},
                                                                       {SK::kStep, "step"},
                                                                       {SK::kRamp, "ramp"},
                                                                       {SK::kRandom, "random"}}};

using EK = ErrorComponent::Kind;
constexpr std::array<std::pair<EK, std::string_view>, 6> kErrorNames{
    {{EK::kConstant, "constant"},
     {EK::kStep, "step"},
     {EK::kSine, "sine"},
     {EK::kDrift, "drift"},
     {EK::kJumps, "jumps"},
     {EK::kGaussMarkov, "gauss-markov"}}};

constexpr std::array<std::pair<EstimatorStart, std::string_view>, 2> kStartNames{
    {{EstimatorStart::kZero, "zero"}, {EstimatorStart::kMeasurement, "measurement"}}};

}  // namespace

std::string_view to_string(Channel c) noexcept { return name_of(kChannelNames, c); }
std::optional<Channel> parse_channel(std::string_view n) noexcept {
  return value_of(kChannelNames, n);
}
std::string_view to_string(NoiseKind k) noexcept { return name_of(kNoiseNames, k); }
std::optional<NoiseKind> parse_noise_kind(std::string_view n) noexcept {
  return value_of(kNoiseNames, n);
}
std::string_view to_string(SK k) noexcept { return name_of(kSignalNames, k); }
std::optional<SK> parse_signal_kind(std::string_view n) noexcept {
  return value_of(kSignalNames, n);
}
std::string_view to_string(EK k) noexcept { return name_of(kErrorNames, k); }
std::optional<EK> parse_error_kind(std::string_view n) noexcept { return value_of(kErrorNames, n); }
std::string_view to_string(EstimatorStart s) noexcept { return name_of(kStartNames, s); }
std::optional<EstimatorStart> parse_estimator_start(std::string_view n) noexcept {
  return value_of(kStartNames, n);
}

std::string_view to_string(SimulationStatus s) noexcept {
  switch (s) {
    case SimulationStatus::kCompleted:
      return "completed";
    case SimulationStatus::kDiverged:
      return "diverged";
    case SimulationStatus::kLost:
      return "lost";
  }
  return "?";
}

}  // namespace decotune
