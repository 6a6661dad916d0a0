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

/// The search of solve_bounded() one evaluation at a time, for a caller that advances several
/// independent searches together: evaluations of different searches do not wait on one
/// another, so the processor overlaps them (each costs a pow or two, whose latency a single
/// search spends waiting). The points evaluated, and so the root, are those of solve_bounded().
///
///   BoundedRootSearch search(lo, hi, e);
///   for (double t; search.next(t);) {
///     search.point() = G(t);
///     search.take();
///   }
///   root = search.root(); if (search.aux_missing()) root.aux = aux(root.t);
class BoundedRootSearch {
 public:
  /// A placeholder, to be assigned a search before use (arrays of searches).
  BoundedRootSearch() = default;
  /// As solve_bounded(): [lo, hi] holds the root and e is G at a point of it.
  BoundedRootSearch(double lo, double hi, const RootPoint& e) noexcept
      : lo_(lo),
        hi_(hi),
        e_(e),
        scale_(0.0),
        stop_(0.0),
        radius_(0.0),
        n_(0),
        k_(0),
        evaluations_(0),
        over_(false),
        aux_missing_(false) {
    if (converged(e_)) {
      over_ = true;
      return;
    }
    narrow(e_);
    scale_ = std::max(std::fabs(lo_), std::fabs(hi_));
    stop_ = 8.0 * kEps * scale_;  // the width at which the bracket is the answer
    radius_ = stop_;
    // n_ is the least count of doublings that takes stop to hi - lo (at most
    // kMaxRootHalvings). Most of it comes from the exponents at once: doubling one at a time is
    // a chain of up to 50 dependent additions, a fifth of a semi-implicit step. The estimate is
    // never too large and the loop adds the last one or two. Scaling a normal number by 2^n is
    // exact, as each doubling is, so radius is the same number either way.
    const double width = hi_ - lo_;
    if (radius_ >= std::numeric_limits<double>::min() && radius_ < width && width < kInf) {
      const auto exponent = [](double x) {  // of a normal x > 0
        return static_cast<int>(std::bit_cast<std::uint64_t>(x) >> 52) - 1023;
      };
      n_ = std::clamp(exponent(width) - exponent(radius_) - 1, 0, kMaxRootHalvings);
      radius_ *= std::bit_cast<double>(static_cast<std::uint64_t>(1023 + n_) << 52);  // 2^n
    }
    for (; n_ < kMaxRootHalvings && radius_ < width; ++n_) radius_ *= 2.0;
    // radius = (stop / 2) 2^(n + 1): after step k the width is at most radius / 2^k.
  }

  /// The next point at which to evaluate G, in t; false when the search is over.
  [[nodiscard]] bool next(double& t) noexcept {
    if (over_) return false;
    const double w = hi_ - lo_;
    const double mid = lo_ + 0.5 * w;
    if (k_ <= n_ && w > stop_ && w > 4.0 * kEps * std::max(std::fabs(lo_), std::fabs(hi_))) {
      double x = newton(e_);
      // A step below half an ulp: try the neighbour on the root's side.
      if (x == e_.t) {
        x = e_.t - std::copysign(
                       std::max(std::fabs(e_.t) * kEps, std::numeric_limits<double>::min()), e_.g);
      }
      if (!(x >= lo_ && x <= hi_)) x = mid;
      const double r = std::max(radius_ - 0.5 * w - kEps * scale_, 0.0);
      t = std::clamp(x, mid - r, mid + r);
      radius_ *= 0.5;
      ++k_;
      return true;
    }
    // The bracket is at the stop width: the answer is Newton's step from the last point where
    // it stays in the bracket (far closer to the root than the bracket's width), else the
    // midpoint.
    e_.t = newton(e_);
    if (!(e_.t >= lo_ && e_.t <= hi_)) e_.t = mid;
    aux_missing_ = true;
    over_ = true;
    return false;
  }

  /// Where G at the point next() gave goes, before take().
  [[nodiscard]] RootPoint& point() noexcept { return e_; }
  /// Takes G at the point next() gave from point().
  void take() noexcept {
    ++evaluations_;
    if (converged(e_)) {
      over_ = true;
      return;
    }
    narrow(e_);
  }

  /// Once over: the root's t, and its aux unless aux_missing().
  [[nodiscard]] const RootPoint& root() const noexcept { return e_; }
  /// Whether the root is not a point evaluated, so that its aux is still to be computed.
  [[nodiscard]] bool aux_missing() const noexcept { return aux_missing_; }
  /// The evaluations taken, the first point's not counted.
  [[nodiscard]] int evaluations() const noexcept { return evaluations_; }

 private:
  static constexpr double kEps = std::numeric_limits<double>::epsilon();
  static constexpr double kInf = std::numeric_limits<double>::infinity();

  // Newton's step; at a kink (slope +inf) the step of slope 1, to the end of the bracket that
  // G' >= 1 gives, which is the root where the other terms are flat.
  static double newton(const RootPoint& p) noexcept {
    return p.t - (p.slope < kInf ? p.g / p.slope : p.g);
  }
  // True when the residual is at eps, so that the root is within |G| of t; then one more Newton
  // step, with aux to first order, takes out the residual's bias (no evaluation).
  static bool converged(RootPoint& p) noexcept {
    if (std::fabs(p.g) > kEps * p.noise) return false;
    if (p.slope < kInf && p.daux < kInf) {
      const double step = p.g / p.slope;
      p.t -= step;
      p.aux -= p.daux * step;
    }
    return true;
  }
  // G' >= 1: the root lies within |G(t)| of t, on the side G's sign says.
  void narrow(const RootPoint& p) noexcept {
    if (p.g > 0.0) {
      hi_ = std::min(hi_, p.t);
      lo_ = std::max(lo_, p.t - p.g);
    } else if (p.g < 0.0) {
      lo_ = std::max(lo_, p.t);
      hi_ = std::min(hi_, p.t - p.g);
    }
    if (lo_ > hi_) lo_ = hi_ = p.t;  // rounding in t - G(t)
  }

  // No default values: arrays of placeholders are made at every step of several channels, and
  // the constructor sets every member.
  double lo_, hi_;
  RootPoint e_;  // the last point evaluated
  double scale_, stop_, radius_;
  int n_;  // the halvings planned
  int k_;  // the steps made
  int evaluations_;
  bool over_;
  bool aux_missing_;
};

/// The root of G in [lo, hi], which holds it, where G is increasing with G' >= 1, given the
/// evaluation `e` at a point of [lo, hi]; `eval(t, &point)` evaluates G at t, `aux(t)` computes
/// the aux field at a point not evaluated. On return `e` holds the root's t and aux; the result
/// lies within 8 eps S (plus 3 ulp(S) of rounding) of the root, or, where the residual stopped
/// it (|G(t)| <= eps times G's noise), within 2 |G(t)| of it. Returns the number of evaluations
/// made after the first, at most kMaxRootHalvings + 1.
template <class Eval, class Aux>
int solve_bounded(double lo, double hi, RootPoint& e, Eval&& eval, Aux&& aux) noexcept {
  BoundedRootSearch search(lo, hi, e);
  for (double t; search.next(t);) {
    eval(t, &search.point());
    search.take();
  }
  e = search.root();
  if (search.aux_missing()) e.aux = aux(e.t);
  return search.evaluations();
}

}  // namespace decotune
