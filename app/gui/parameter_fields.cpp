#include "parameter_fields.hpp"

#include <array>
#include <cmath>

namespace decotune::gui {
namespace {

constexpr std::array<FieldInfo, 8> kFields{{
    {Field::kK1, "k1", "k₁", true, true, "position-error gain"},
    {Field::kK2, "k2", "k₂", true, true, "velocity-error gain"},
    {Field::kAlphaC, "alpha_c", "α_c", false, true, "fractional exponent"},
    {Field::kEpsC, "eps_c", "ε_c", false, true, "time-scale parameter"},
    {Field::kK3, "k3", "k₃", true, false, "uncertainty-estimate gain"},
    {Field::kK4, "k4", "k₄", true, false, "velocity-error gain"},
    {Field::kAlphaO, "alpha_o", "α_o", false, false, "fractional exponent"},
    {Field::kEpsO, "eps_o", "ε_o", false, false, "time-scale parameter"},
}};

double& member(ChannelEstimators& e, Field field) noexcept {
  switch (field) {
    case Field::kK1:
      return e.corrector.k1;
    case Field::kK2:
      return e.corrector.k2;
    case Field::kAlphaC:
      return e.corrector.alpha_c;
    case Field::kEpsC:
      return e.corrector.eps_c;
    case Field::kK3:
      return e.observer.k3;
    case Field::kK4:
      return e.observer.k4;
    case Field::kAlphaO:
      return e.observer.alpha_o;
    case Field::kEpsO:
      break;
  }
  return e.observer.eps_o;
}

}  // namespace

std::span<const FieldInfo> all_fields() noexcept { return kFields; }

const FieldInfo& info(Field field) noexcept { return kFields[static_cast<std::size_t>(field)]; }

std::string unit(Field field, Channel channel) {
  const std::string p(position_unit(channel));
  switch (field) {
    case Field::kK1:
      return p + "^(1-ρ) s⁻²";
    case Field::kK2:
      return p + "^(1-α_c) s^(α_c-2)";
    case Field::kK3:
      return p + "^(1-α_o) s^(α_o-3)";
    case Field::kK4:
      return p + "^((1-α_o)/2) s^((α_o-3)/2)";
    case Field::kAlphaC:
    case Field::kEpsC:
    case Field::kAlphaO:
    case Field::kEpsO:
      break;
  }
  return "–";
}

double get(const EstimatorSet& set, Channel channel, Field field) noexcept {
  ChannelEstimators e = set[channel];
  return member(e, field);
}

EstimatorSet with(EstimatorSet set, Channel channel, Field field, double value) noexcept {
  member(set[channel], field) = value;
  return set;
}

std::optional<std::string> refusal(const EstimatorSet& set, Channel channel, Field field,
                                   double value) {
  const ChannelEstimators e = with(set, channel, field, value)[channel];
  std::string why;
  const bool ok = info(field).corrector ? e.corrector.is_valid(&why) : e.observer.is_valid(&why);
  if (ok) return std::nullopt;
  return why;
}

std::optional<std::string> sample_period_refusal(double ts_s) {
  if (std::isfinite(ts_s) && ts_s > 0.0) return std::nullopt;
  return "Ts must be a finite number > 0 (s)";
}

}  // namespace decotune::gui
