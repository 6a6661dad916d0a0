#pragma once
// The signed power sig(x, a) = |x|^a sign(x) used by the corrector (eq. 13) and the observer
// (eq. 14), and the few helpers that let a step share logarithms between its power terms.

#include <cmath>

namespace decotune {

/// sig(x, a) = |x|^a * sign(x), a >= 0.
/// Exact at x = 0 (returns 0 for every a, including a = 0 where sign(0) = 0) and for a = 0
/// (returns sign(x)); never NaN for finite x and a >= 0.
inline double sig(double x, double a) noexcept {
  if (x == 0.0) return 0.0;
  if (a == 0.0) return x > 0.0 ? 1.0 : (x < 0.0 ? -1.0 : x);  // NaN stays NaN
  return std::copysign(std::pow(std::fabs(x), a), x);
}

/// |x|^a for x >= 0 with 0^a = 0 for every a >= 0 (the convention sig() needs).
inline double abs_pow(double abs_x, double a) noexcept {
  if (abs_x == 0.0) return 0.0;
  if (a == 0.0) return 1.0;
  return std::pow(abs_x, a);
}

}  // namespace decotune
