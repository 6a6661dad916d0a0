#include "decotune/analysis/pass_through.hpp"

#include <math.h>  // lgamma_r (POSIX)

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <stdexcept>

#include "decotune/analysis/describing_function.hpp"

namespace decotune::analysis {

double random_input_gain(double a, double sigma) {
  if (!(sigma > 0.0)) throw std::domain_error("random-input gain: sigma must be > 0");
  if (!(a >= 0.0)) throw std::domain_error("random-input gain: a must be >= 0");
  // E|x|^(a+1) = sigma^(a+1) 2^((a+1)/2) Gamma(a/2 + 1) / sqrt(pi) for x ~ N(0, sigma^2).
  int sign = 0;
  return std::exp(0.5 * (a + 1.0) * std::numbers::ln2 + ::lgamma_r(0.5 * a + 1.0, &sign)) /
         std::sqrt(std::numbers::pi) * std::pow(sigma, a - 1.0);
}

namespace {

double gaussian_density(double s2, double x) {
  return std::exp(-0.5 * x * x / s2) / std::sqrt(2.0 * std::numbers::pi * s2);
}

double student_t_density(double scale, double dof, double x) {
  int sign = 0;
  const double log_c = ::lgamma_r(0.5 * (dof + 1.0), &sign) - ::lgamma_r(0.5 * dof, &sign) -
                       0.5 * std::log(dof * std::numbers::pi) - std::log(scale);
  const double u = x / scale;
  return std::exp(log_c - 0.5 * (dof + 1.0) * std::log1p(u * u / dof));
}

}  // namespace

double difference_density(const NoiseModel& n, double x) {
  switch (n.kind) {
    case NoiseKind::kNone:
      return 0.0;
    case NoiseKind::kGaussian:
      return n.std > 0.0 ? gaussian_density(2.0 * n.std * n.std, x) : 0.0;
    case NoiseKind::kLaplace: {
      if (!(n.std > 0.0)) return 0.0;
      const double b = n.std / std::numbers::sqrt2;
      const double u = std::fabs(x) / b;
      return (1.0 + u) * std::exp(-u) / (4.0 * b);
    }
    case NoiseKind::kUniform: {
      if (!(n.std > 0.0)) return 0.0;
      const double w = std::sqrt(3.0) * n.std;  // each draw on [-w, w]: a triangle on [-2w, 2w]
      return std::max(0.0, 2.0 * w - std::fabs(x)) / (4.0 * w * w);
    }
    case NoiseKind::kOutlierMixture: {
      const double p = n.outlier_probability, s2 = n.std * n.std, o2 = n.outlier_std * n.outlier_std;
      double f = 0.0;
      if ((1.0 - p) > 0.0 && s2 > 0.0) f += (1.0 - p) * (1.0 - p) * gaussian_density(2.0 * s2, x);
      if (p > 0.0 && (1.0 - p) > 0.0 && s2 + o2 > 0.0) {
        f += 2.0 * p * (1.0 - p) * gaussian_density(s2 + o2, x);
      }
      if (p > 0.0 && o2 > 0.0) f += p * p * gaussian_density(2.0 * o2, x);
      return f;
    }
    case NoiseKind::kStudentT: {
      if (!(n.scale > 0.0 && n.dof > 0.0)) return 0.0;
      // int f(t) f(t - x) dt over t = x/2 + scale sinh(v): the tails of both factors are
      // reached in a few units of v whatever the degrees of freedom.
      double sum = 0.0;
      const double dv = 0.02;
      for (double v = -12.0; v <= 12.0; v += dv) {
        const double t = 0.5 * x + n.scale * std::sinh(v);
        sum += student_t_density(n.scale, n.dof, t) * student_t_density(n.scale, n.dof, t - x) *
               n.scale * std::cosh(v) * dv;
      }
      return sum;
    }
  }
  return 0.0;
}

std::string_view to_string(CorrectorRegime r) noexcept {
  return r == CorrectorRegime::kPinned ? "pinned" : "quasi-linear";
}

namespace {

// The semi-implicit velocity step without its position term: z + C sig(z, a) = u. Returns the
// slope dz/du = 1 / (1 + C a |z|^(a-1)) at the root, 0 at u = 0 (where it is 0 for a < 1).
double velocity_step_slope(double u, double c, double a) {
  const double au = std::fabs(u);
  if (au == 0.0) return a < 1.0 ? 0.0 : 1.0 / (1.0 + c);
  // The root lies in (0, min(au, (au / c)^(1/a))]; bisect in log z.
  double hi = std::min(au, a > 0.0 ? std::pow(au / c, 1.0 / a) : au);
  double lo = hi * 1e-300 > 0.0 ? hi * 1e-300 : std::numeric_limits<double>::min();
  auto f = [&](double z) { return z + c * std::pow(z, a) - au; };
  if (f(hi) <= 0.0) lo = hi;
  for (int i = 0; i < 80 && lo < hi * (1.0 - 1e-13); ++i) {
    const double mid = std::sqrt(lo * hi);
    (f(mid) < 0.0 ? lo : hi) = mid;
  }
  const double z = std::sqrt(lo * hi);
  return 1.0 / (1.0 + c * a * std::pow(z, a - 1.0));
}

// E[dz/du] over the radar's step between fresh samples, times the share of steps with a fresh
// sample; steps without one have u ~ 0 and pass nothing.
double dither_share(const NoiseModel& noise, double step_std, double c, double a, double fresh) {
  if (!(step_std > 0.0)) return 0.0;
  // Trapezoid over u on a log grid from 1e-9 to 1e3 step standard deviations (both halves).
  const int n = 1500;
  const double lo = std::log(1e-9 * step_std), hi = std::log(1e3 * step_std);
  double sum = 0.0, previous_u = 0.0, previous_f = 0.0;
  for (int i = 0; i <= n; ++i) {
    const double u = std::exp(lo + (hi - lo) * i / n);
    const double f = difference_density(noise, u) * velocity_step_slope(u, c, a);
    if (i > 0) sum += 0.5 * (f + previous_f) * (u - previous_u);
    previous_u = u;
    previous_f = f;
  }
  return fresh * 2.0 * sum;
}

// Mean square of a random walk of intensity q (m^2/s) over the window, bounded by the
// low-pass g/(s + g) that the pull puts around it: q min(mean t over the window, 1/(2 g)).
double walk_mean_square(double q, double g, const RuleContext& ctx) {
  const double mean_t = 0.5 * (ctx.window_start_s + ctx.window_end_s);
  const double stationary = g > 0.0 ? 1.0 / (2.0 * g) : std::numeric_limits<double>::infinity();
  return q * std::min(mean_t > 0.0 ? mean_t : stationary, stationary);
}

}  // namespace

CorrectorPassThrough corrector_pass_through(const CorrectorParams& p, Discretisation scheme,
                                            double ts, const RuleContext& ctx,
                                            double design_amplitude) {
  if (!(p.k1 > 0.0 && p.k2 > 0.0)) {
    throw std::domain_error("corrector pass-through: needs k1, k2 > 0");
  }
  const SignalCorrector corrector(p);
  const double a = p.alpha_c, rho = corrector.rho();
  // The estimators read each sensor at the slower of its rate and 1/Ts.
  const double f1 = std::min(ctx.position_rate_hz, 1.0 / ts);
  const double f2 = std::min(ctx.velocity_rate_hz, 1.0 / ts);
  const double s1 = ctx.position_noise_std, s2 = ctx.velocity_noise_std;

  CorrectorPassThrough r{};
  CorrectorOperatingPoint& op = r.operating_point;
  op.position_error_std = ctx.position_error_std > 0.0 ? ctx.position_error_std
                                                        : design_amplitude / std::numbers::sqrt2;
  op.velocity_step_std = std::numbers::sqrt2 * s2;
  const double a_c1 = std::numbers::sqrt2 * op.position_error_std;
  const double w_c = corrector_quasi_linear(p, a_c1, 1.0).natural_frequency();
  op.balance = corrector_balance(p, a_c1, w_c);
  op.regime = s2 > 0.0 && op.balance.a_c2 < op.velocity_step_std ? CorrectorRegime::kPinned
                                                                  : CorrectorRegime::kQuasiLinear;
  const SecondOrder& m = op.balance.model;
  const std::string explicit_note =
      scheme == Discretisation::kSemiImplicit
          ? ""
          : "; the semi-implicit step's model: " + std::string(decotune::to_string(scheme)) +
                "'s response at Ts is not modelled (measure it: analyze --verify)";

  if (op.regime == CorrectorRegime::kQuasiLinear) {
    op.dither_share = 0.0;
    op.pull_gain = m.a0 / m.a1;  // the slow pole of s^2 + a1 s + a0 when heavily damped
    r.position_noise = {s1 > 0.0 ? std::optional(passed_noise_low_pass(m.a0, m.a1, s1, f1))
                                 : std::optional(0.0),
                        "quasi-linear: n1 through a0/(s^2 + a1 s + a0) at the balanced "
                        "amplitudes" + explicit_note};
    const double stationary = passed_noise_scaled(m.a1, m.a0, m.a1, s2, f2);
    const double walk = std::sqrt(walk_mean_square(s2 * s2 / f2, op.pull_gain, ctx));
    r.velocity_noise = {std::min(stationary, walk),
                        "quasi-linear: n2 through a1/(s^2 + a1 s + a0), at most its random walk "
                        "over the metric window" + explicit_note};
    return r;
  }
  // Pinned: per step the velocity term answers the radar's step u with z = Z(u), and the
  // position term p = Ts c1 sig(e1, rho) moves z by Z'(u) p; xh1 moves by Ts z.
  op.dither_share = dither_share(ctx.velocity_noise, op.velocity_step_std, ts * corrector.c2(), a,
                                 std::min(1.0, f2 * ts));
  const double slow_manifold = std::pow(corrector.c1() / corrector.c2(), 1.0 / a) *
                               random_input_gain(rho / a, op.position_error_std);
  op.pull_gain = std::max(op.dither_share * ts * corrector.c1() *
                              random_input_gain(rho, op.position_error_std),
                          slow_manifold);
  r.position_noise = {s1 * std::sqrt(op.pull_gain / (2.0 * f1)),
                      "pinned: n1 through the pull g/(s + g), g = E[Z'] Ts c1 N_rho(sigma_e1) "
                      "(the velocity term's answer to the radar's steps)" + explicit_note};
  r.velocity_noise = {std::sqrt(walk_mean_square(s2 * s2 / f2, op.pull_gain, ctx)),
                      "pinned: xh1 integrates y2, so n2 enters as a random walk over the "
                      "metric window" + explicit_note};
  return r;
}

Prediction observer_pass_through(const ObserverParams& p, double ts, const RuleContext& ctx,
                                 double observer_amplitude) {
  const SecondOrder m = observer_quasi_linear(p, observer_amplitude);
  const double f2 = std::min(ctx.velocity_rate_hz, 1.0 / ts);
  return {passed_noise_band_pass(m.a0, m.a1, ctx.velocity_noise_std, f2),
          "quasi-linear: n2 through b0 s/(s^2 + b1 s + b0) at A_o"};
}

}  // namespace decotune::analysis
