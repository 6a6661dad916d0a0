#include "schema.hpp"

namespace decotune::presets::detail {
namespace {

using SC = SignalComponent;
using EC = ErrorComponent;
using NM = NoiseModel;

// Ranges refuse only what has no meaning (a negative RMS, a non-positive correlation time);
// signs of amplitudes, times and slopes are the user's business.
constexpr SignalField kSignalConstant[] = {{"value", &SC::value, Range::kAny}};
constexpr SignalField kSignalSine[] = {{"amplitude", &SC::amplitude, Range::kAny},
                                       {"frequency_hz", &SC::frequency_hz, Range::kNonNegative},
                                       {"phase_rad", &SC::phase_rad, Range::kAny}};
constexpr SignalField kSignalStep[] = {{"time_s", &SC::time_s, Range::kAny},
                                       {"value", &SC::value, Range::kAny}};
constexpr SignalField kSignalRamp[] = {{"slope", &SC::slope, Range::kAny},
                                       {"start_s", &SC::start_s, Range::kAny},
                                       {"end_s", &SC::end_s, Range::kAny}};
constexpr SignalField kSignalRandom[] = {{"rms", &SC::rms, Range::kNonNegative},
                                         {"bandwidth_hz", &SC::bandwidth_hz, Range::kNonNegative}};

constexpr ErrorField kErrorConstant[] = {{"value", &EC::value, Range::kAny}};
constexpr ErrorField kErrorStep[] = {{"time_s", &EC::time_s, Range::kAny},
                                     {"value", &EC::value, Range::kAny}};
constexpr ErrorField kErrorSine[] = {{"amplitude", &EC::amplitude, Range::kAny},
                                     {"frequency_hz", &EC::frequency_hz, Range::kNonNegative},
                                     {"phase_rad", &EC::phase_rad, Range::kAny}};
constexpr ErrorField kErrorDrift[] = {{"rate_per_s", &EC::rate_per_s, Range::kAny}};
constexpr ErrorField kErrorJumps[] = {{"rate_hz", &EC::rate_hz, Range::kNonNegative},
                                      {"amplitude", &EC::amplitude, Range::kNonNegative}};
constexpr ErrorField kErrorGaussMarkov[] = {{"std", &EC::std, Range::kNonNegative},
                                            {"tau_s", &EC::tau_s, Range::kPositive}};

constexpr NoiseField kNoiseStd[] = {{"std", &NM::std, Range::kNonNegative}};
constexpr NoiseField kNoiseStudentT[] = {{"scale", &NM::scale, Range::kNonNegative},
                                         {"dof", &NM::dof, Range::kPositive}};
constexpr NoiseField kNoiseMixture[] = {
    {"std", &NM::std, Range::kNonNegative},
    {"outlier_probability", &NM::outlier_probability, Range::kUnit},
    {"outlier_std", &NM::outlier_std, Range::kNonNegative}};

}  // namespace

std::span<const SignalField> signal_fields(SignalComponent::Kind k) noexcept {
  switch (k) {
    case SC::Kind::kConstant:
      return kSignalConstant;
    case SC::Kind::kSine:
      return kSignalSine;
    case SC::Kind::kStep:
      return kSignalStep;
    case SC::Kind::kRamp:
      return kSignalRamp;
    case SC::Kind::kRandom:
      return kSignalRandom;
  }
  return {};
}

std::span<const ErrorField> error_fields(ErrorComponent::Kind k) noexcept {
  switch (k) {
    case EC::Kind::kConstant:
      return kErrorConstant;
    case EC::Kind::kStep:
      return kErrorStep;
    case EC::Kind::kSine:
      return kErrorSine;
    case EC::Kind::kDrift:
      return kErrorDrift;
    case EC::Kind::kJumps:
      return kErrorJumps;
    case EC::Kind::kGaussMarkov:
      return kErrorGaussMarkov;
  }
  return {};
}

std::span<const NoiseField> noise_fields(NoiseKind k) noexcept {
  switch (k) {
    case NoiseKind::kNone:
      return {};
    case NoiseKind::kGaussian:
    case NoiseKind::kLaplace:
    case NoiseKind::kUniform:
      return kNoiseStd;
    case NoiseKind::kStudentT:
      return kNoiseStudentT;
    case NoiseKind::kOutlierMixture:
      return kNoiseMixture;
  }
  return {};
}

}  // namespace decotune::presets::detail
