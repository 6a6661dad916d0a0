#pragma once
// Every prediction of a channel's analysis beside its measurement on the nonlinear discrete
// estimator (`decotune analyze --verify`, the workbench's slower stage; docs/theory.md 7b).
//
// Measured: the sensors' noise and the large GPS error in the estimates on the scenario (the RMS
// about its mean over the metric window of the change of xh1 or xh4 when that noise or error is
// switched off, same seed, the root mean square over the seeds), the signal paths' gains by sine-input identification at the set's
// scheme and Ts, the observer's natural frequency and damping (where it oscillates: the -90
// degree crossing of sigma -> xh4 and its gain 1/(2 zeta) there), and the chatter bands. A
// quantity the models cannot predict at this scheme and Ts has no prediction and says why. A rule
// that rests on a prediction takes the measured value when the two disagree beyond the
// quantity's tolerance, or when there is no prediction, and says so.

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "decotune/analysis/rules.hpp"
#include "decotune/engine/scenario.hpp"

namespace decotune::analysis {

struct VerifiedQuantity {
  std::string id;    ///< e.g. "corrector.position_noise_rms", "observer.gain_sigma_xh4@2.5"
  std::string unit;  ///< "m", "m/s^2", "rad/s", "1" (a ratio), ...
  std::optional<double> predicted;
  std::optional<double> measured;
  /// They agree when max(p/m, m/p) <= tolerance (for a gain: |H_m - H_p| / |H_m| <= tolerance - 1),
  /// or when both are at most `floor`.
  double tolerance;
  double floor;
  std::optional<bool> agrees;  ///< nullopt unless both are there
  std::string model;           ///< what predicted it, or why nothing does
  std::string measurement;     ///< what was simulated
};

struct VerifyOptions {
  /// Monte-Carlo seeds of the scenario (>= 1). The pinned corrector's GPS pass-through is
  /// heavy-tailed (a few large radar steps make it): its expectation needs about 8.
  int seeds{8};
  std::uint64_t first_seed{1};  ///< seeds first_seed, first_seed + 1, ...
};

struct Verification {
  std::vector<VerifiedQuantity> quantities;
  /// check_channel's rules with measured values where the predictions do not hold.
  std::vector<Rule> rules;
};

/// Throws std::invalid_argument when the scenario cannot be simulated, std::domain_error when a
/// gain k1..k4 is not > 0.
Verification verify_channel(const ChannelEstimators& estimators, Channel channel,
                            Discretisation scheme, double ts, const DesignTolerances& tol,
                            const DoubleIntegratorScenario& scenario,
                            const VerifyOptions& options = {});

}  // namespace decotune::analysis
