#pragma once
// A quantity with its first two time derivatives, and the arithmetic that carries them along:
// second-order forward-mode (Taylor-mode) differentiation in one direction, time. Evaluating a
// smooth function on jets gives the function and its first two time derivatives exactly (to
// rounding), by the chain rule, with no differencing. The flight controller uses it for the
// derivatives of the attitude set-points.

#include <cmath>

namespace decotune {

/// f, f' and f'' at one time.
struct Jet2 {
  double v{0.0};   ///< f
  double d1{0.0};  ///< f'
  double d2{0.0};  ///< f''

  /// A constant: both derivatives 0.
  static constexpr Jet2 constant(double value) noexcept { return {value, 0.0, 0.0}; }
  friend constexpr bool operator==(const Jet2&, const Jet2&) = default;
};

/// The value of a jet or of a plain number, so templates can branch on values.
constexpr double value_of(double x) noexcept { return x; }
constexpr double value_of(const Jet2& x) noexcept { return x.v; }

constexpr Jet2 operator+(const Jet2& a, const Jet2& b) noexcept {
  return {a.v + b.v, a.d1 + b.d1, a.d2 + b.d2};
}
constexpr Jet2 operator-(const Jet2& a, const Jet2& b) noexcept {
  return {a.v - b.v, a.d1 - b.d1, a.d2 - b.d2};
}
constexpr Jet2 operator-(const Jet2& a) noexcept { return {-a.v, -a.d1, -a.d2}; }
/// (ab)'' = a'' b + 2 a' b' + a b''.
constexpr Jet2 operator*(const Jet2& a, const Jet2& b) noexcept {
  return {a.v * b.v, a.d1 * b.v + a.v * b.d1, a.d2 * b.v + 2.0 * a.d1 * b.d1 + a.v * b.d2};
}
constexpr Jet2 operator*(double s, const Jet2& a) noexcept { return {s * a.v, s * a.d1, s * a.d2}; }
constexpr Jet2 operator*(const Jet2& a, double s) noexcept { return s * a; }
/// r = a/b from r b = a: r' = (a' - r b')/b, r'' = (a'' - 2 r' b' - r b'')/b.
constexpr Jet2 operator/(const Jet2& a, const Jet2& b) noexcept {
  const double r = a.v / b.v;
  const double r1 = (a.d1 - r * b.d1) / b.v;
  return {r, r1, (a.d2 - 2.0 * r1 * b.d1 - r * b.d2) / b.v};
}

/// r = sqrt(a) from r^2 = a: r' = a'/(2r), r'' = (a'' - 2 r'^2)/(2r). Infinite derivatives at 0.
inline Jet2 sqrt(const Jet2& a) noexcept {
  const double r = std::sqrt(a.v);
  const double r1 = a.d1 / (2.0 * r);
  return {r, r1, (a.d2 - 2.0 * r1 * r1) / (2.0 * r)};
}
inline Jet2 sin(const Jet2& a) noexcept {
  const double s = std::sin(a.v), c = std::cos(a.v);
  return {s, c * a.d1, c * a.d2 - s * a.d1 * a.d1};
}
inline Jet2 cos(const Jet2& a) noexcept {
  const double s = std::sin(a.v), c = std::cos(a.v);
  return {c, -s * a.d1, -s * a.d2 - c * a.d1 * a.d1};
}
/// sqrt(a^2 + b^2 + ...), from r r' = sum a a' and r'^2 + r r'' = sum (a'^2 + a a''); the value by
/// std::hypot, so it neither overflows nor underflows. At r = 0, where |.| is not
/// differentiable, the derivatives are NaN.
inline Jet2 hypot(const Jet2& a, const Jet2& b, const Jet2& c) noexcept {
  const double r = std::hypot(a.v, b.v, c.v);
  const double r1 = (a.v * a.d1 + b.v * b.d1 + c.v * c.d1) / r;
  const double sum = a.d1 * a.d1 + a.v * a.d2 + b.d1 * b.d1 + b.v * b.d2 + c.d1 * c.d1 + c.v * c.d2;
  return {r, r1, (sum - r1 * r1) / r};
}
inline Jet2 hypot(const Jet2& a, const Jet2& b) noexcept {
  return hypot(a, b, Jet2::constant(0.0));
}
/// The angle of (x, y): theta' = n/q with n = x y' - y x', q = x^2 + y^2, so
/// theta'' = (n' q - n q')/q^2 with n' = x y'' - y x'' and q' = 2 (x x' + y y').
inline Jet2 atan2(const Jet2& y, const Jet2& x) noexcept {
  const double q = x.v * x.v + y.v * y.v;
  const double n = x.v * y.d1 - y.v * x.d1;
  const double n1 = x.v * y.d2 - y.v * x.d2;
  const double q1 = 2.0 * (x.v * x.d1 + y.v * y.d1);
  return {std::atan2(y.v, x.v), n / q, (n1 * q - n * q1) / (q * q)};
}

}  // namespace decotune
