#pragma once
// The parameters the window edits, as a table: one corrector and one observer per channel
// (eqs. 13 and 14) plus the set's sample period and discretisation. Names, units and the
// editing scale of each, how to read and write it in an EstimatorSet, and whether a value is
// acceptable (the engine's own checks, CorrectorParams::is_valid and ObserverParams::is_valid).
// No widget here, so the panels and the undo commands share one definition.
#include <optional>
#include <span>
#include <string>
#include <string_view>

#include "decotune/engine/parameters.hpp"

namespace decotune::gui {

/// The eight parameters of one channel's estimators.
enum class Field { kK1, kK2, kAlphaC, kEpsC, kK3, kK4, kAlphaO, kEpsO };

struct FieldInfo {
  Field field;
  std::string_view name;    ///< as in presets: "k1", "alpha_c", ...
  std::string_view symbol;  ///< as the window labels it: "k₁", "α_c", ...
  bool gain;                ///< a gain (> 0, edited on a log scale) rather than alpha or eps
  bool corrector;           ///< of the signal corrector (eq. 13) rather than the observer (eq. 14)
  std::string_view meaning;
};

/// Every field, corrector first, in the order of the paper.
std::span<const FieldInfo> all_fields() noexcept;
const FieldInfo& info(Field field) noexcept;

/// The unit of `field` on `channel` (position in m, or rad on psi, theta, phi), from
/// docs/presets.md: k1 in m^(1-rho) s^-2 (rho = alpha_c/(2-alpha_c)), k2 in m^(1-alpha_c)
/// s^(alpha_c-2), ...; a dash for the dimensionless alphas and eps.
std::string unit(Field field, Channel channel);

double get(const EstimatorSet& set, Channel channel, Field field) noexcept;
/// `set` with `field` of `channel` replaced by `value` (nothing checked).
EstimatorSet with(EstimatorSet set, Channel channel, Field field, double value) noexcept;

/// Whether `value` is acceptable for `field` of `channel` in `set`: the engine's validation of
/// the estimator it belongs to. Returns the engine's reason when not, std::nullopt when it is.
std::optional<std::string> refusal(const EstimatorSet& set, Channel channel, Field field,
                                   double value);
/// The same for the sample period Ts (s): a finite number > 0.
std::optional<std::string> sample_period_refusal(double ts_s);

}  // namespace decotune::gui
