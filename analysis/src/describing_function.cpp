#include "decotune/analysis/describing_function.hpp"

#include <math.h>  // lgamma_r (POSIX)

#include <algorithm>
#include <cmath>
#include <numbers>
#include <stdexcept>
#include <vector>

namespace decotune::analysis {

double omega(double a) {
  if (!(a >= 0.0)) throw std::domain_error("omega: a must be >= 0");
  // Through log-Gamma so it stays accurate for every a >= 0. lgamma_r, not std::lgamma: the
  // latter writes the process-global signgam, a data race when several threads (the window's
  // worker, the tuning pool) evaluate rules at once. The arguments are >= 1, so the sign is +.
  int sign = 0;
  return 2.0 / std::sqrt(std::numbers::pi) *
         std::exp(::lgamma_r(0.5 * a + 1.0, &sign) - ::lgamma_r(0.5 * a + 1.5, &sign));
}

double describing_function_gain(double a, double amplitude) {
  if (!(amplitude > 0.0)) throw std::domain_error("describing function: amplitude must be > 0");
  return omega(a) * std::pow(amplitude, a - 1.0);
}

double integrate_tanh_sinh(const std::function<double(double)>& f, double a, double b,
                           double rel_tol) {
  if (a == b) return 0.0;
  const double half_pi = 0.5 * std::numbers::pi;
  const double width = b - a;
  // x = a + width s(t), s = 1/(1 + exp(-2u)), u = (pi/2) sinh t. Points near either end are
  // formed from their distance to that end, so no accuracy is lost there.
  auto term = [&](double t) {
    const double u = half_pi * std::sinh(t);
    const double e = std::exp(-2.0 * std::fabs(u));  // in (0, 1]
    const double near = e / (1.0 + e);               // distance to the nearer end / width
    const double x = u < 0.0 ? a + width * near : b - width * near;
    const double weight = width * 2.0 * near * (1.0 - near) * half_pi * std::cosh(t);
    if (weight == 0.0 || x <= a || x >= b) return 0.0;
    return weight * f(x);
  };
  constexpr double kTMax = 4.0;  // weights below 1e-35 of the width beyond
  double h = 0.5;
  double sum = term(0.0);
  for (double t = h; t <= kTMax; t += h) sum += term(t) + term(-t);
  double estimate = h * sum;
  for (int level = 0; level < 10; ++level) {
    h *= 0.5;
    double added = 0.0;
    for (double t = h; t <= kTMax; t += 2.0 * h) added += term(t) + term(-t);
    sum += added;
    const double next = h * sum;
    const bool converged = std::fabs(next - estimate) <= rel_tol * std::fabs(next);
    estimate = next;
    if (converged && level >= 2) break;
  }
  return estimate;
}

double describing_function(const std::function<double(double)>& f, double amplitude,
                           std::span<const double> breakpoints) {
  if (!(amplitude > 0.0)) throw std::domain_error("describing function: amplitude must be > 0");
  std::vector<double> cuts{0.0};
  for (double x : breakpoints) {
    if (x > 0.0 && x < amplitude) cuts.push_back(std::asin(x / amplitude));
  }
  cuts.push_back(0.5 * std::numbers::pi);
  std::sort(cuts.begin(), cuts.end());
  double integral = 0.0;
  for (std::size_t i = 1; i < cuts.size(); ++i) {
    integral += integrate_tanh_sinh(
        [&](double theta) { return f(amplitude * std::sin(theta)) * std::sin(theta); }, cuts[i - 1],
        cuts[i]);
  }
  return 4.0 / (std::numbers::pi * amplitude) * integral;
}

}  // namespace decotune::analysis
