#pragma once
// The root of an increasing scalar function with slope >= 1 in a number of evaluations that has
// a proved bound (docs/theory.md section 4.2.1): Newton's method from the last point, each step
// held to the interval about the bracket's midpoint that still lets the bracket reach the stop
// width within the planned halvings plus one (the bound of the ITP method). The semi-implicit
// steps of both estimators solve their equations with it; firmware/decotune_estimators.c has
// the same algorithm in float.
#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdint>
#include <limits>

namespace decotune {

/// One evaluation of the function G being solved.
struct RootPoint {
  double t = 0.0;      ///< the point
  double g = 0.0;      ///< G(t)
  double slope = 1.0;  ///< G'(t) >= 1; +inf at a kink
  double noise = 0.0;  ///< the sum of the magnitudes of G's terms (G(t) is known to eps noise)
  double aux = 0.0;    ///< what the caller needs of the point besides t
  double daux = 0.0;   ///< d aux / dt
};

/// The most halvings solve_bounded() plans in double: a bracket of width <= 2 S reaches the stop
/// width 8 eps S in 50, S = max(|lo|, |hi|) after the first point.
inline constexpr int kMaxRootHalvings = 50;

/// The evaluations solve_bounded() makes at most, the first point's included.
inline constexpr int kMaxRootEvaluations = kMaxRootHalvings + 2;

/// The root of G in [lo, hi], which holds it, where G is increasing with G' >= 1, given the
/// evaluation `e` at a point of [lo, hi]; `eval(t, &point)` evaluates G at t, `aux(t)` computes
/// the aux field at a point not evaluated. On return `e` holds the root's t and aux; the result
/// lies within 8 eps S (plus 3 ulp(S) of rounding) of the root, or, where the residual stopped
/// it (|G(t)| <= eps times G's noise), within 2 |G(t)| of it. Returns the number of evaluations
/// made after the first, at most kMaxRootHalvings + 1.
template <class Eval, class Aux>
int solve_bounded(double lo, double hi, RootPoint& e, Eval&& eval, Aux&& aux) noexcept {
  constexpr double kEps = std::numeric_limits<double>::epsilon();
  constexpr double kInf = std::numeric_limits<double>::infinity();
  // Newton's step; at a kink (slope +inf) the step of slope 1, to the end of the bracket that
  // G' >= 1 gives, which is the root where the other terms are flat.
  auto newton = [](const RootPoint& p) { return p.t - (p.slope < kInf ? p.g / p.slope : p.g); };
  // True when the residual is at eps, so that the root is within |G| of t; then one more Newton
  // step, with aux to first order, takes out the residual's bias (no evaluation).
  auto converged = [](RootPoint& p) {
    if (std::fabs(p.g) > kEps * p.noise) return false;
    if (p.slope < kInf && p.daux < kInf) {
      const double step = p.g / p.slope;
      p.t -= step;
      p.aux -= p.daux * step;
    }
    return true;
  };
  // G' >= 1: the root lies within |G(t)| of t, on the side G's sign says.
  auto narrow = [&lo, &hi](const RootPoint& p) {
    if (p.g > 0.0) {
      hi = std::min(hi, p.t);
      lo = std::max(lo, p.t - p.g);
    } else if (p.g < 0.0) {
      lo = std::max(lo, p.t);
      hi = std::min(hi, p.t - p.g);
    }
    if (lo > hi) lo = hi = p.t;  // rounding in t - G(t)
  };
  if (converged(e)) return 0;
  narrow(e);
  const double scale = std::max(std::fabs(lo), std::fabs(hi));
  const double stop = 8.0 * kEps * scale;  // the width at which the bracket is the answer
  double radius = stop;
  int n = 0;
  // n is the least count of doublings that takes stop to hi - lo (at most kMaxRootHalvings).
  // Most of it comes from the exponents at once: doubling one at a time is a chain of up to 50
  // dependent additions, a fifth of a semi-implicit step. The estimate is never too large and
  // the loop adds the last one or two. Scaling a normal number by 2^n is exact, as each doubling
  // is, so radius is the same number either way.
  const double width = hi - lo;
  if (radius >= std::numeric_limits<double>::min() && radius < width && width < kInf) {
    const auto exponent = [](double x) {  // of a normal x > 0
      return static_cast<int>(std::bit_cast<std::uint64_t>(x) >> 52) - 1023;
    };
    n = std::clamp(exponent(width) - exponent(radius) - 1, 0, kMaxRootHalvings);
    radius *= std::bit_cast<double>(static_cast<std::uint64_t>(1023 + n) << 52);  // 2^n
  }
  for (; n < kMaxRootHalvings && radius < width; ++n) radius *= 2.0;
  // radius = (stop / 2) 2^(n + 1): after step k the width is at most radius / 2^k.
  int evaluations = 0;
  for (int k = 0; k <= n; ++k) {
    const double w = hi - lo;
    const double mid = lo + 0.5 * w;
    if (!(w > stop) || !(w > 4.0 * kEps * std::max(std::fabs(lo), std::fabs(hi)))) break;
    double x = newton(e);
    // A step below half an ulp: try the neighbour on the root's side.
    if (x == e.t) {
      x = e.t -
          std::copysign(std::max(std::fabs(e.t) * kEps, std::numeric_limits<double>::min()), e.g);
    }
    if (!(x >= lo && x <= hi)) x = mid;
    const double r = std::max(radius - 0.5 * w - kEps * scale, 0.0);
    x = std::clamp(x, mid - r, mid + r);
    radius *= 0.5;
    eval(x, &e);
    ++evaluations;
    if (converged(e)) return evaluations;
    narrow(e);
  }
  // The bracket is at the stop width: the answer is Newton's step from the last point where it
  // stays in the bracket (far closer to the root than the bracket's width), else the midpoint.
  e.t = newton(e);
  if (!(e.t >= lo && e.t <= hi)) e.t = lo + 0.5 * (hi - lo);
  e.aux = aux(e.t);
  return evaluations;
}

}  // namespace decotune
