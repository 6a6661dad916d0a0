#include "decotune/analysis/describing_function.hpp"

#include <cmath>
#include <numbers>

namespace decotune::analysis {

double omega(double a) {
  // Through log-Gamma so it stays accurate for every a >= 0.
  return 2.0 / std::sqrt(std::numbers::pi) *
         std::exp(std::lgamma(0.5 * a + 1.0) - std::lgamma(0.5 * a + 1.5));
}

double describing_function_gain(double a, double amplitude) {
  return omega(a) * std::pow(amplitude, a - 1.0);
}

}  // namespace decotune::analysis
