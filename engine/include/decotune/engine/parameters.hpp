#pragma once
// The parameter set of a vehicle: one corrector and one observer per channel, the discrete-time
// algorithm they run as in firmware, and the control gains of eqs. (27) and (29).

#include <array>
#include <cstddef>
#include <optional>
#include <string_view>

#include "decotune/engine/estimators.hpp"

namespace decotune {

/// The six channels of section 5: positions x, y, z (m) and attitude angles psi, theta, phi (rad).
enum class Channel { kX, kY, kZ, kPsi, kTheta, kPhi };
inline constexpr std::array<Channel, 6> kAllChannels{Channel::kX,   Channel::kY,     Channel::kZ,
                                                     Channel::kPsi, Channel::kTheta, Channel::kPhi};

/// Whether the channel is an attitude angle (psi, theta, phi: rad) rather than a position (m).
constexpr bool is_angular(Channel c) noexcept {
  return c == Channel::kPsi || c == Channel::kTheta || c == Channel::kPhi;
}
/// The unit of the channel's position-like quantity: "rad" or "m".
constexpr std::string_view position_unit(Channel c) noexcept { return is_angular(c) ? "rad" : "m"; }

/// "x", "y", "z", "psi", "theta", "phi".
std::string_view to_string(Channel c) noexcept;
std::optional<Channel> parse_channel(std::string_view name) noexcept;

/// The estimators of one channel.
struct ChannelEstimators {
  CorrectorParams corrector;
  ObserverParams observer;
  friend bool operator==(const ChannelEstimators&, const ChannelEstimators&) = default;
};

/// Every channel's estimators plus how they are discretised.
struct EstimatorSet {
  std::array<ChannelEstimators, 6> channels{};
  Discretisation discretisation{Discretisation::kSemiImplicit};
  double sample_period_s{0.01};  ///< Ts, the flight code's estimator period (s)

  [[nodiscard]] const ChannelEstimators& operator[](Channel c) const noexcept {
    return channels[static_cast<std::size_t>(c)];
  }
  [[nodiscard]] ChannelEstimators& operator[](Channel c) noexcept {
    return channels[static_cast<std::size_t>(c)];
  }
  friend bool operator==(const EstimatorSet&, const EstimatorSet&) = default;
};

/// Gains of the position law (27) and the attitude law (29).
struct ControlGains {
  double kp1{2.5};  ///< position error gain (1/s^2)
  double kp2{4.0};  ///< velocity error gain (1/s)
  double ka1{2.5};  ///< attitude error gain (1/s^2)
  double ka2{4.0};  ///< attitude rate error gain (1/s)
  friend bool operator==(const ControlGains&, const ControlGains&) = default;
};

/// The tolerances a parameter set is checked against (`decotune check`), beside the paper's own
/// rules of section 4.3, which need none.
struct DesignTolerances {
  /// Amplitude of xh1 - y1 at which the corrector's quasi-linear model is judged (m or rad).
  double corrector_amplitude{1.0};
  /// Amplitude of xh3 - y2 at which the observer's quasi-linear model is judged (m/s or rad/s).
  double observer_amplitude{0.1};
  /// Largest sensing-error effect delta_c = 2^(1-rho) k1 L_d^rho + L_p of eq. (62).
  double sensing_error_max{5.0};
  /// Largest RMS of the position sensor's noise passed to xh1 (m or rad).
  double position_noise_max{0.1};
  /// Largest RMS of the velocity sensor's noise passed to xh4 (m/s^2 or rad/s^2).
  double uncertainty_noise_max{0.1};
  /// Largest predicted chatter band of the discrete corrector's velocity error at Ts (m/s).
  double chatter_max{0.01};
  friend bool operator==(const DesignTolerances&, const DesignTolerances&) = default;
};

}  // namespace decotune
