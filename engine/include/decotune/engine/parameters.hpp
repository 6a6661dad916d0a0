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

}  // namespace decotune
