#pragma once
// The plant integration of both simulators: the span between two events cut into equal RK4
// sub-steps no longer than the plant step.

#include <cmath>
#include <cstdint>

namespace decotune::detail {

struct Substeps {
  std::int64_t count;
  double length;  ///< span / count (s)
};

/// One sub-step in the common case that events come once per plant step (a span within 1e-9 of
/// h_max counts as one), else ceil(span / h_max) equal ones.
inline Substeps substeps(double span, double h_max) noexcept {
  if (span <= h_max * (1.0 + 1e-9)) return {1, span};
  const auto n = static_cast<std::int64_t>(std::ceil(span / h_max - 1e-9));
  return {n, span / static_cast<double>(n)};
}

}  // namespace decotune::detail
