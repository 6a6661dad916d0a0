#include "decotune/engine/estimators.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "decotune/engine/bounded_root.hpp"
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

SignalCorrector::SignalCorrector(const CorrectorParams& params, double sample_period_s)
    : SignalCorrector(params) {
  if (sample_period_s > 0.0) {
    period_z_star_ = z_star(sample_period_s);
    period_ = sample_period_s;
  }
}

double SignalCorrector::z_star(double ts) const noexcept {
  if (period_ > 0.0 && ts == period_) return period_z_star_;
  const double alpha = params_.alpha_c;
  return (alpha > 0.0 && alpha < 1.0) ? std::pow(alpha * (ts * c2_), 1.0 / (1.0 - alpha)) : 0.0;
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
// In z = v - y2, F(z) = z + b + P(z) + Q(z) with b = y2 - xh2, P(z) = ts c1 sig(e1(z), rho),
// Q(z) = ts c2 sig(z, alpha_c) and e1(z) = xh1 + ts (y2 + z) - y1 is strictly increasing, so the
// root is unique; it lies between the smallest and largest of xh2 - y2, 0 and the z where e1 = 0,
// where every term changes sign. Inside |z| < z* = (alpha_c ts c2)^(1/(1 - alpha_c)), where
// Q' > 1, Newton in z diverges on |z|^a, so the unknown there is t = Q(z), in which that term is
// linear; outside it is t = z + sign(z) (t* - z*), t* = z* / alpha_c. t, dt/dz and G' are
// continuous at |z| = z*, and G(t) = F(z(t)) has G' >= 1 everywhere, which solve_bounded()
// needs (docs/theory.md 4.2 and 4.2.1; the firmware's deco_corrector_semi_implicit is the same).
namespace {

// The equation G(t) = 0 of one semi-implicit corrector step (above), with the step's first
// point and the bracket of the root. The step solves it with solve_bounded();
// step_semi_implicit() for several channels advances several at once.
struct CorrectorStep {
  CorrectorStep() = default;  // a placeholder, to be assigned a step before use
  CorrectorStep(const SignalCorrector& c, const CorrectorState& s, double y1, double y2_held,
                double ts_step) noexcept
      : ts(ts_step),
        y2(y2_held),
        rho(c.rho()),
        alpha(c.params().alpha_c),
        e1_at_y2(s.x1 - y1 + ts * y2),  // e1(0)
        b(y2 - s.x2),
        tc1(ts * c.c1()),
        tc2(ts * c.c2()),
        inv_alpha(alpha > 0.0 ? 1.0 / alpha : 0.0),
        z_star(c.z_star(ts)),
        t_star(z_star * inv_alpha),
        shift(t_star - z_star) {
    // Start from xh2+ = xh2 (z = xh2 - y2), the last root.
    const double z_start = s.x2 - y2;
    const double a_start = std::fabs(z_start);
    const double pow_start = abs_pow(a_start, alpha);
    if (a_start < z_star) {
      const double q_z = tc2 * std::copysign(pow_start, z_start);  // t = Q(z)
      const double a_q = std::fabs(q_z);
      at(q_z, z_start, q_z, a_q == 0.0 ? 0.0 : inv_alpha * a_start / a_q, 1.0, &first);
    } else {
      outer(z_start + std::copysign(shift, z_start), z_start, pow_start, &first);
    }
    // In t, a point inside (-z*, z*) is replaced by the end of (-t*, t*) on its side.
    const double z_kink = -e1_at_y2 / ts;  // e1(z_kink) = 0
    const double t_kink = std::fabs(z_kink) < z_star ? std::copysign(t_star, z_kink)
                                                     : z_kink + std::copysign(shift, z_kink);
    lo = std::min({first.t, 0.0, t_kink});
    hi = std::max({first.t, 0.0, t_kink});
  }

  // G at t given z = z(t), Q(z(t)) and the slopes dz/dt and dQ/dt there.
  void at(double t, double z, double q_z, double dz_dt, double dq_dt, RootPoint* e) const {
    const double e1 = e1_at_y2 + ts * z;
    const double a1 = std::fabs(e1);
    const double pow_rho = abs_pow(a1, rho);
    const double p1 = tc1 * pow_rho;
    const double dp_dz = ts * sig_slope(tc1, rho, a1, pow_rho);
    e->t = t;
    e->aux = z;
    e->daux = dz_dt;
    e->g = z + b + std::copysign(p1, e1) + q_z;
    e->slope = dz_dt * (1.0 + dp_dz) + dq_dt;
    if (std::isnan(e->slope)) e->slope = std::numeric_limits<double>::infinity();
    e->noise = std::fabs(z) + std::fabs(b) + p1 + std::fabs(q_z);
  }
  void outer(double t, double z, double pow_a, RootPoint* e) const {
    at(t, z, tc2 * std::copysign(pow_a, z), 1.0, sig_slope(tc2, alpha, std::fabs(z), pow_a), e);
  }
  [[nodiscard]] double z_of_t(double t) const {
    const double a_t = std::fabs(t);
    if (!(a_t < t_star)) return t - std::copysign(shift, t);
    return std::copysign(z_star * abs_pow(a_t / t_star, inv_alpha), t);
  }
  void at_t(double t, RootPoint* e) const {
    const double a_t = std::fabs(t);
    const double z = z_of_t(t);
    if (a_t < t_star) {
      at(t, z, t, a_t == 0.0 ? 0.0 : inv_alpha * std::fabs(z) / a_t, 1.0, e);
    } else {
      outer(t, z, abs_pow(std::fabs(z), alpha), e);
    }
  }
  // The estimates after the step, from the root's z.
  void finish(CorrectorState& s, double z) const {
    const double v = y2 + z;
    s.x1 += ts * v;
    s.x2 = v;
  }

  double ts, y2, rho, alpha, e1_at_y2, b, tc1, tc2, inv_alpha, z_star, t_star;
  double shift;  // t - z outside, for z > 0
  RootPoint first;
  double lo, hi;
};

bool finite_inputs(const CorrectorState& s, double y1, double y2, double ts) {
  return std::isfinite(s.x1) && std::isfinite(s.x2) && std::isfinite(y1) && std::isfinite(y2) &&
         std::isfinite(ts);
}

}  // namespace

void SignalCorrector::step_semi_implicit(CorrectorState& s, double y1, double y2,
                                         double ts) const noexcept {
  if (!finite_inputs(s, y1, y2, ts)) {
    // Nothing finite can come of it: pass the failure on rather than a made-up estimate.
    s = {std::numeric_limits<double>::quiet_NaN(), std::numeric_limits<double>::quiet_NaN()};
    return;
  }
  const CorrectorStep q(*this, s, y1, y2, ts);
  RootPoint e = q.first;
  solve_bounded(
      q.lo, q.hi, e, [&q](double t, RootPoint* p) { q.at_t(t, p); },
      [&q](double t) { return q.z_of_t(t); });
  q.finish(s, e.aux);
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
namespace {

// The equation of one semi-implicit observer step (above) in u = |e|, with its first point, as
// CorrectorStep is the corrector's.
struct ObserverStep {
  ObserverStep() = default;  // a placeholder, to be assigned a step before use
  ObserverStep(const UncertaintyObserver& o, const ObserverState& s, double y2_held, double h,
               double ts_step) noexcept
      : ts(ts_step),
        y2(y2_held),
        a(o.params().alpha_o),
        p(0.5 * (a + 1.0)),
        big_a(ts * ts * o.d3()),
        big_b(ts * o.d4()),
        r(s.x3 + ts * (s.x4 + h) - y2),
        abs_r(std::fabs(r)),
        finite(std::isfinite(r) && std::isfinite(s.x4)) {
    if (finite) eval(abs_r, &first);
  }

  void eval(double u, RootPoint* e) const {
    const double pow_a = abs_pow(u, a);
    const double pow_p = std::sqrt(u * pow_a);
    const double sum = u + big_a * pow_a + big_b * pow_p;
    e->t = u;
    e->aux = pow_a;
    e->daux = sig_slope(1.0, a, u, pow_a);
    e->g = sum - abs_r;
    e->slope = 1.0 + big_a * e->daux + sig_slope(big_b, p, u, pow_p);
    e->noise = sum + abs_r;
  }
  [[nodiscard]] double aux(double u) const { return abs_pow(u, a); }
  // The estimates after the step, from the root u and its aux |e|^alpha_o.
  void finish(ObserverState& s, double u, double pow_a) const {
    // xh4 from the equation the root satisfies, A |e|^alpha_o = |r| - |e| - B |e|^p, not from
    // |e|^alpha_o itself: the root carries a rounding error of a few ulp of |r|, which the power
    // alpha_o < 1 would amplify into xh4 (chatter for small alpha_o, nonsense for huge Ts).
    const double pow_p = std::sqrt(u * pow_a);
    const double ts_d3_pow_a = std::max(abs_r - u - big_b * pow_p, 0.0) / ts;  // ts d3 |e|^alpha_o
    s.x3 = y2 + std::copysign(u, r);
    s.x4 -= std::copysign(ts_d3_pow_a, r);
  }

  double ts, y2, a, p, big_a, big_b, r, abs_r;
  bool finite;  // whether r and xh4 are: else nothing finite can come of the step
  RootPoint first;
};

}  // namespace

void UncertaintyObserver::step_semi_implicit(ObserverState& s, double y2, double h,
                                             double ts) const noexcept {
  const ObserverStep q(*this, s, y2, h, ts);
  if (!q.finite) {
    s = {std::numeric_limits<double>::quiet_NaN(), std::numeric_limits<double>::quiet_NaN()};
    return;
  }
  RootPoint e = q.first;
  solve_bounded(
      0.0, q.abs_r, e, [&q](double u, RootPoint* pt) { q.eval(u, pt); },
      [&q](double u) { return q.aux(u); });
  q.finish(s, e.t, e.aux);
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

// ---------------------------------------------------------------------------------------------
// Several channels at once

void step_semi_implicit(std::span<const SignalCorrector> correctors,
                        std::span<const UncertaintyObserver> observers, std::span<CorrectorState> c,
                        std::span<ObserverState> o, std::span<const double> y1,
                        std::span<const double> y2, std::span<const double> h, double ts) noexcept {
  constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
  constexpr std::size_t kGroup = 6;  // channels advanced together
  for (std::size_t i0 = 0; i0 < correctors.size(); i0 += kGroup) {
    const std::size_t m = std::min(kGroup, correctors.size() - i0);
    // Plain arrays and flags: arrays of std::optional of these were zeroed whole at every call.
    std::array<CorrectorStep, kGroup> cq;
    std::array<ObserverStep, kGroup> oq;
    std::array<BoundedRootSearch, kGroup> cs, os;
    std::array<bool, kGroup> c_on{}, o_on{};
    for (std::size_t i = 0; i < m; ++i) {
      const std::size_t k = i0 + i;
      c_on[i] = finite_inputs(c[k], y1[k], y2[k], ts);
      if (c_on[i]) {
        cq[i] = CorrectorStep(correctors[k], c[k], y1[k], y2[k], ts);
        cs[i] = BoundedRootSearch(cq[i].lo, cq[i].hi, cq[i].first);
      } else {
        c[k] = {kNaN, kNaN};
      }
      oq[i] = ObserverStep(observers[k], o[k], y2[k], h[k], ts);
      o_on[i] = oq[i].finite;
      if (o_on[i]) {
        os[i] = BoundedRootSearch(0.0, oq[i].abs_r, oq[i].first);
      } else {
        o[k] = {kNaN, kNaN};
      }
    }
    // Rounds of one evaluation per unfinished search: first every next point, then every
    // evaluation, then every update, so that the evaluations of a round follow one another
    // with nothing between them that waits on their results.
    std::array<double, kGroup> ct{}, ot{};
    std::array<bool, kGroup> c_go{}, o_go{};
    while (true) {
      bool any = false;
      for (std::size_t i = 0; i < m; ++i) {
        c_go[i] = c_on[i] && cs[i].next(ct[i]);
        o_go[i] = o_on[i] && os[i].next(ot[i]);
        any = any || c_go[i] || o_go[i];
      }
      if (!any) break;
      for (std::size_t i = 0; i < m; ++i) {
        if (c_go[i]) cq[i].at_t(ct[i], &cs[i].point());
      }
      for (std::size_t i = 0; i < m; ++i) {
        if (o_go[i]) oq[i].eval(ot[i], &os[i].point());
      }
      for (std::size_t i = 0; i < m; ++i) {
        if (c_go[i]) cs[i].take();
        if (o_go[i]) os[i].take();
      }
    }
    for (std::size_t i = 0; i < m; ++i) {
      const std::size_t k = i0 + i;
      if (c_on[i]) {
        const RootPoint& e = cs[i].root();
        cq[i].finish(c[k], cs[i].aux_missing() ? cq[i].z_of_t(e.t) : e.aux);
      }
      if (o_on[i]) {
        const RootPoint& e = os[i].root();
        oq[i].finish(o[k], e.t, os[i].aux_missing() ? oq[i].aux(e.t) : e.aux);
      }
    }
  }
}

}  // namespace decotune
