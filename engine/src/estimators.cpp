#include "decotune/engine/estimators.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "decotune/engine/sig.hpp"
#include "validation.hpp"

namespace decotune {

std::string_view to_string(Discretisation d) noexcept {
  switch (d) {
    case Discretisation::kForwardEuler:
      return "forward-euler";
    case Discretisation::kRk4:
      return "rk4";
    case Discretisation::kSemiImplicit:
      return "semi-implicit";
  }
  return "forward-euler";
}

std::optional<Discretisation> parse_discretisation(std::string_view name) noexcept {
  for (auto d :
       {Discretisation::kForwardEuler, Discretisation::kRk4, Discretisation::kSemiImplicit}) {
    if (name == to_string(d)) return d;
  }
  return std::nullopt;
}

namespace {

using detail::fail;

// Shared range checks of both parameter structs.
bool check_estimator_params(std::string* why, const char* k_a_name, double k_a,
                            const char* k_b_name, double k_b, const char* alpha_name, double alpha,
                            const char* eps_name, double eps) {
  const std::pair<const char*, double> all[] = {
      {k_a_name, k_a}, {k_b_name, k_b}, {alpha_name, alpha}, {eps_name, eps}};
  for (const auto& [name, value] : all) {
    if (!std::isfinite(value)) return fail(why, std::string(name) + " must be a finite number");
  }
  if (k_a < 0.0) return fail(why, std::string(k_a_name) + " must be >= 0");
  if (k_b < 0.0) return fail(why, std::string(k_b_name) + " must be >= 0");
  if (!(alpha >= 0.0 && alpha <= 1.0)) {
    return fail(why, std::string(alpha_name) + " must lie in [0, 1]");
  }
  if (!(eps > 0.0)) return fail(why, std::string(eps_name) + " must be > 0");
  return true;
}

// Root of a non-decreasing function f on [lo, hi] with f(lo) <= 0 <= f(hi), by Newton's method
// safeguarded with bisection. `f(x, &slope)` returns f(x) and writes f'(x) (may be +inf at the
// kinks of the fractional powers). Converges to the last bits of double precision.
template <class F>
double solve_monotone(double lo, double hi, double x, F&& f) noexcept {
  if (!(lo < hi)) return lo;
  x = std::clamp(x, lo, hi);
  const double scale = std::max({std::fabs(lo), std::fabs(hi), std::numeric_limits<double>::min()});
  const double tol = 4.0 * std::numeric_limits<double>::epsilon() * scale;
  for (int it = 0; it < 200; ++it) {
    double slope = 0.0;
    const double fx = f(x, &slope);
    if (fx == 0.0) return x;
    if (fx < 0.0)
      lo = x;
    else
      hi = x;
    if (hi - lo <= tol) break;
    double next = x - fx / slope;
    if (!(next > lo && next < hi) || next == x) next = 0.5 * (lo + hi);
    if (std::fabs(next - x) <= tol) {
      x = next;
      break;
    }
    x = next;
  }
  return x;
}

// d/de of c*sig(e, a) given |e|^a already computed: c a |e|^(a-1), +inf at e = 0 for a < 1.
inline double sig_slope(double c, double a, double abs_e, double abs_e_pow_a) noexcept {
  if (abs_e == 0.0) return a < 1.0 ? std::numeric_limits<double>::infinity() : c;
  return c * a * abs_e_pow_a / abs_e;
}

}  // namespace

bool CorrectorParams::is_valid(std::string* why) const {
  if (!check_estimator_params(why, "k1", k1, "k2", k2, "alpha_c", alpha_c, "eps_c", eps_c)) {
    return false;
  }
  // The derived gains of eq. (13) divided by eps_c^3 must be numbers too.
  if (!std::isfinite(k1 * std::pow(eps_c, rho() - 3.0)) ||
      !std::isfinite(k2 / (eps_c * eps_c * eps_c))) {
    return fail(why, "eps_c is too small: k1 eps_c^(rho-3) and k2 / eps_c^3 overflow");
  }
  return true;
}

bool ObserverParams::is_valid(std::string* why) const {
  if (!check_estimator_params(why, "k3", k3, "k4", k4, "alpha_o", alpha_o, "eps_o", eps_o)) {
    return false;
  }
  if (!std::isfinite(k3 / (eps_o * eps_o)) || !std::isfinite(k4 / eps_o)) {
    return fail(why, "eps_o is too small: k3 / eps_o^2 and k4 / eps_o overflow");
  }
  return true;
}

// ---------------------------------------------------------------------------------------------
// Signal corrector, eq. (13)

SignalCorrector::SignalCorrector(const CorrectorParams& params) : params_(params) {
  std::string why;
  if (!params.is_valid(&why)) throw std::invalid_argument("corrector: " + why);
  rho_ = params.rho();
  // sig(eps (xh1 - y1), rho) = eps^rho sig(xh1 - y1, rho); divide eq. (13) by eps^3.
  c1_ = params.k1 * std::pow(params.eps_c, rho_ - 3.0);
  c2_ = params.k2 / (params.eps_c * params.eps_c * params.eps_c);
}

CorrectorState SignalCorrector::derivative(const CorrectorState& s, double y1,
                                           double y2) const noexcept {
  return {s.x2, -c1_ * sig(s.x1 - y1, rho_) - c2_ * sig(s.x2 - y2, params_.alpha_c)};
}

void SignalCorrector::step_forward_euler(CorrectorState& s, double y1, double y2,
                                         double ts) const noexcept {
  const CorrectorState d = derivative(s, y1, y2);
  s.x1 += ts * d.x1;
  s.x2 += ts * d.x2;
}

void SignalCorrector::step_rk4(CorrectorState& s, double y1, double y2, double ts) const noexcept {
  const CorrectorState k1 = derivative(s, y1, y2);
  const CorrectorState k2 = derivative({s.x1 + 0.5 * ts * k1.x1, s.x2 + 0.5 * ts * k1.x2}, y1, y2);
  const CorrectorState k3 = derivative({s.x1 + 0.5 * ts * k2.x1, s.x2 + 0.5 * ts * k2.x2}, y1, y2);
  const CorrectorState k4 = derivative({s.x1 + ts * k3.x1, s.x2 + ts * k3.x2}, y1, y2);
  s.x1 += ts / 6.0 * (k1.x1 + 2.0 * k2.x1 + 2.0 * k3.x1 + k4.x1);
  s.x2 += ts / 6.0 * (k1.x2 + 2.0 * k2.x2 + 2.0 * k3.x2 + k4.x2);
}

// Backward Euler in (xh1, xh2) with y held:
//   xh1+ = xh1 + ts v,   v = xh2+,
//   v = xh2 - ts [c1 sig(xh1 + ts v - y1, rho) + c2 sig(v - y2, alpha_c)].
// In z = v - y2, F(z) = z + (y2 - xh2) + ts c1 sig(e1(z), rho) + ts c2 sig(z, alpha_c) with
// e1(z) = xh1 + ts (y2 + z) - y1 is strictly increasing, so the root is unique; it lies between
// the smallest and largest of xh2 - y2, 0 and the z where e1 = 0, where every term changes sign.
// Newton's method diverges on |z|^a for a < 1/2, so where the fractional term dominates the
// linear one (|z| < z* = (ts c2)^(1/(1 - alpha_c))) the solve runs in w = sig(z, alpha_c),
// in which that term is linear and z = sig(w, 1/alpha_c) smooth; outside, it runs in z.
void SignalCorrector::step_semi_implicit(CorrectorState& s, double y1, double y2,
                                         double ts) const noexcept {
  const double alpha = params_.alpha_c;
  if (!(std::isfinite(s.x1) && std::isfinite(s.x2) && std::isfinite(y1) && std::isfinite(y2) &&
        std::isfinite(ts))) {
    // Nothing finite can come of it: pass the failure on rather than a made-up estimate.
    s = {std::numeric_limits<double>::quiet_NaN(), std::numeric_limits<double>::quiet_NaN()};
    return;
  }
  const double e1_at_y2 = s.x1 - y1 + ts * y2;  // e1(0)
  const double z_kink = -e1_at_y2 / ts;         // e1(z_kink) = 0
  const double z_start = s.x2 - y2;
  double lo = std::min({z_start, 0.0, z_kink});
  double hi = std::max({z_start, 0.0, z_kink});

  auto position_term = [&](double z, double* slope) {  // ts c1 sig(e1(z), rho), d/dz
    const double e1 = e1_at_y2 + ts * z;
    const double a1 = std::fabs(e1);
    const double p1 = abs_pow(a1, rho_);
    *slope = ts * ts * sig_slope(c1_, rho_, a1, p1);
    return ts * c1_ * std::copysign(p1, e1);
  };
  auto f_z = [&](double z, double* slope) {
    double dp;
    const double p = position_term(z, &dp);
    const double az = std::fabs(z);
    const double q = abs_pow(az, alpha);
    *slope = 1.0 + dp + ts * sig_slope(c2_, alpha, az, q);
    return z + (y2 - s.x2) + p + ts * c2_ * std::copysign(q, z);
  };

  double z;
  const double z_star = alpha < 1.0 ? std::pow(ts * c2_, 1.0 / (1.0 - alpha)) : 0.0;
  double unused;
  if (alpha == 0.0 || alpha >= 1.0 || !(z_star > 0.0)) {
    z = solve_monotone(lo, hi, z_start, f_z);
  } else if (hi > z_star && f_z(z_star, &unused) < 0.0) {
    z = solve_monotone(z_star, hi, z_start, f_z);
  } else if (lo < -z_star && f_z(-z_star, &unused) > 0.0) {
    z = solve_monotone(lo, -z_star, z_start, f_z);
  } else {
    const double inv_alpha = 1.0 / alpha;
    lo = std::max(lo, -z_star);
    hi = std::min(hi, z_star);
    const double w = solve_monotone(
        sig(lo, alpha), sig(hi, alpha), sig(z_start, alpha), [&](double x, double* slope) {
          const double ax = std::fabs(x);
          const double az = abs_pow(ax, inv_alpha);  // |z|
          const double zz = std::copysign(az, x);
          double dp;
          const double p = position_term(zz, &dp);
          const double dz_dw = ax == 0.0 ? 0.0 : inv_alpha * az / ax;
          *slope = dz_dw == 0.0 ? ts * c2_ : dz_dw * (1.0 + dp) + ts * c2_;
          if (std::isnan(*slope)) *slope = std::numeric_limits<double>::infinity();
          return zz + (y2 - s.x2) + p + ts * c2_ * x;
        });
    z = sig(w, inv_alpha);
  }
  const double v = y2 + z;
  s.x1 += ts * v;
  s.x2 = v;
}

void SignalCorrector::step(CorrectorState& s, double y1, double y2, double ts,
                           Discretisation d) const noexcept {
  switch (d) {
    case Discretisation::kForwardEuler:
      step_forward_euler(s, y1, y2, ts);
      return;
    case Discretisation::kRk4:
      step_rk4(s, y1, y2, ts);
      return;
    case Discretisation::kSemiImplicit:
      step_semi_implicit(s, y1, y2, ts);
      return;
  }
}

// ---------------------------------------------------------------------------------------------
// Uncertainty observer, eq. (14)

UncertaintyObserver::UncertaintyObserver(const ObserverParams& params) : params_(params) {
  std::string why;
  if (!params.is_valid(&why)) throw std::invalid_argument("observer: " + why);
  d4_ = params.k4 / params.eps_o;
  d3_ = params.k3 / (params.eps_o * params.eps_o);
}

ObserverState UncertaintyObserver::derivative(const ObserverState& s, double y2,
                                              double h) const noexcept {
  const double e = s.x3 - y2;
  const double abs_e = std::fabs(e);
  const double pa = abs_pow(abs_e, params_.alpha_o);  // |e|^alpha_o
  const double pp = std::sqrt(abs_e * pa);            // |e|^((alpha_o + 1)/2)
  return {s.x4 - d4_ * std::copysign(pp, e) + h, -d3_ * (e == 0.0 ? 0.0 : std::copysign(pa, e))};
}

void UncertaintyObserver::step_forward_euler(ObserverState& s, double y2, double h,
                                             double ts) const noexcept {
  const ObserverState d = derivative(s, y2, h);
  s.x3 += ts * d.x3;
  s.x4 += ts * d.x4;
}

void UncertaintyObserver::step_rk4(ObserverState& s, double y2, double h,
                                   double ts) const noexcept {
  const ObserverState k1 = derivative(s, y2, h);
  const ObserverState k2 = derivative({s.x3 + 0.5 * ts * k1.x3, s.x4 + 0.5 * ts * k1.x4}, y2, h);
  const ObserverState k3 = derivative({s.x3 + 0.5 * ts * k2.x3, s.x4 + 0.5 * ts * k2.x4}, y2, h);
  const ObserverState k4 = derivative({s.x3 + ts * k3.x3, s.x4 + ts * k3.x4}, y2, h);
  s.x3 += ts / 6.0 * (k1.x3 + 2.0 * k2.x3 + 2.0 * k3.x3 + k4.x3);
  s.x4 += ts / 6.0 * (k1.x4 + 2.0 * k2.x4 + 2.0 * k3.x4 + k4.x4);
}

// Backward Euler in (xh3, xh4) with y2 and h held. Eliminating xh4+ leaves one equation for
// the new error e = xh3+ - y2:
//   e + A sig(e, alpha_o) + B sig(e, p) = r,  A = ts^2 d3, B = ts d4, r = xh3 + ts (xh4 + h) - y2,
// whose left side is odd and strictly increasing: e has the sign of r and |e| <= |r|.
void UncertaintyObserver::step_semi_implicit(ObserverState& s, double y2, double h,
                                             double ts) const noexcept {
  const double a = params_.alpha_o;
  const double p = 0.5 * (a + 1.0);
  const double big_a = ts * ts * d3_;
  const double big_b = ts * d4_;
  const double r = s.x3 + ts * (s.x4 + h) - y2;
  const double abs_r = std::fabs(r);
  if (!(std::isfinite(r) && std::isfinite(s.x4))) {
    s = {std::numeric_limits<double>::quiet_NaN(), std::numeric_limits<double>::quiet_NaN()};
    return;
  }
  const double u = solve_monotone(0.0, abs_r, abs_r, [&](double x, double* slope) {
    const double pow_a = abs_pow(x, a);
    const double pow_p = std::sqrt(x * pow_a);
    *slope = 1.0 + sig_slope(big_a, a, x, pow_a) + sig_slope(big_b, p, x, pow_p);
    return x + big_a * pow_a + big_b * pow_p - abs_r;
  });
  // xh4 from the equation the root satisfies, A |e|^alpha_o = |r| - |e| - B |e|^p, not from
  // |e|^alpha_o itself: the root carries a rounding error of a few ulp of |r|, which the power
  // alpha_o < 1 would amplify into xh4 (chatter for small alpha_o, nonsense for huge Ts).
  const double pow_p = std::sqrt(u * abs_pow(u, a));
  const double ts_d3_pow_a = std::max(abs_r - u - big_b * pow_p, 0.0) / ts;  // ts d3 |e|^alpha_o
  s.x3 = y2 + std::copysign(u, r);
  s.x4 -= std::copysign(ts_d3_pow_a, r);
}

void UncertaintyObserver::step(ObserverState& s, double y2, double h, double ts,
                               Discretisation d) const noexcept {
  switch (d) {
    case Discretisation::kForwardEuler:
      step_forward_euler(s, y2, h, ts);
      return;
    case Discretisation::kRk4:
      step_rk4(s, y2, h, ts);
      return;
    case Discretisation::kSemiImplicit:
      step_semi_implicit(s, y2, h, ts);
      return;
  }
}

}  // namespace decotune
