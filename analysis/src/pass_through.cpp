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
      const double dv = 0.04;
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

double window_mean_square(double q, double g, double window) {
  if (!(q > 0.0)) return 0.0;
  if (!(window > 0.0) || !std::isfinite(window)) {
    return g > 0.0 ? q / (2.0 * g) : std::numeric_limits<double>::infinity();
  }
  const double x = g * window;
  if (x < 1e-4) return q * window * (1.0 / 6.0 - x / 24.0);
  return q / (2.0 * g) * (1.0 - 2.0 / x + 2.0 * (-std::expm1(-x)) / (x * x));
}

double window_mean_square(const std::function<double(double)>& spectrum,
                          const std::function<double(double)>& gain2, double window) {
  if (!(window > 0.0) || !std::isfinite(window)) return 0.0;
  const int n = 2400;  // 100 points a decade
  const double lo = std::log(1e-12), hi = std::log(1e12);
  double sum = 0.0, previous = 0.0;
  for (int i = 0; i <= n; ++i) {
    const double w = std::exp(lo + (hi - lo) * i / n);
    const double x = 0.5 * w * window;
    // 1 - sinc^2 without cancellation for small x: x^2/3 - 2 x^4/45.
    const double not_mean = x < 1e-3 ? x * x / 3.0 - 2.0 * x * x * x * x / 45.0
                                     : 1.0 - (std::sin(x) / x) * (std::sin(x) / x);
    const double f = spectrum(w) * gain2(w) * not_mean * w;  // d w = w d(log w)
    if (i > 0) sum += 0.5 * (f + previous) * (hi - lo) / n;
    previous = f;
  }
  return sum / std::numbers::pi;
}

namespace {

// The large error's components as stationary processes: Gauss-Markov and jumps (Poisson times,
// a new level uniform on +-A: correlation e^(-rate |t|), variance A^2/3) are first-order, a
// sine a line. Its mean square within the window through |H|^2; constants, steps and drifts
// pass as offsets or ramps that the model leaves out (docs/theory.md 7a).
double large_error_window_mean_square(const MeasurementErrorSpec& d,
                                      const std::function<double(double)>& gain2, double window) {
  using K = ErrorComponent::Kind;
  double total = 0.0;
  for (const ErrorComponent& c : d.components) {
    double variance = 0.0, rate = 0.0;
    if (c.kind == K::kGaussMarkov && c.tau_s > 0.0) {
      variance = c.std * c.std;
      rate = 1.0 / c.tau_s;
    } else if (c.kind == K::kJumps && c.rate_hz > 0.0) {
      variance = c.amplitude * c.amplitude / 3.0;
      rate = c.rate_hz;
    } else if (c.kind == K::kSine) {
      const double w = 2.0 * std::numbers::pi * std::fabs(c.frequency_hz);
      const double x = 0.5 * w * window;
      const double sinc = x > 0.0 ? std::sin(x) / x : 1.0;
      total += 0.5 * c.amplitude * c.amplitude * gain2(w) * (1.0 - sinc * sinc);
      continue;
    }
    if (!(variance > 0.0)) continue;
    total += window_mean_square(
        [&](double w) { return 2.0 * variance * rate / (rate * rate + w * w); }, gain2, window);
  }
  return total;
}

}  // namespace

std::string_view to_string(CorrectorRegime r) noexcept {
  return r == CorrectorRegime::kPinned ? "pinned" : "quasi-linear";
}

namespace {

// The semi-implicit velocity step without its position term: the root z of z + C sig(z, a) = u
// (0 at u = 0), and its slope dz/du = 1 / (1 + C a |z|^(a-1)) there (0 at u = 0 for a < 1).
struct VelocityStep {
  double z;
  double slope;
};
VelocityStep velocity_step(double u, double c, double a) {
  const double au = std::fabs(u);
  if (au == 0.0) return {0.0, a < 1.0 ? 0.0 : 1.0 / (1.0 + c)};
  // In v = log z, phi(v) = e^v + c e^(a v) - |u| is increasing and convex, so Newton's method
  // from hi = min(|u|, (|u| / c)^(1/a)), which is not below the root, falls monotonically onto it.
  // Worked in logs throughout: z underflows for small |u| at small a.
  const double log_u = std::log(au);
  double v = a > 0.0 ? std::min(log_u, (log_u - std::log(c)) / a) : log_u;
  for (int i = 0; i < 100; ++i) {
    const double z = std::exp(v), za = c * std::exp(a * v);
    const double step = (z + za - au) / (z + a * za);
    v -= step;
    if (!(std::fabs(step) > 1e-14)) break;
  }
  return {std::copysign(std::exp(v), u), 1.0 / (1.0 + c * a * std::exp((a - 1.0) * v))};
}

}  // namespace

DitherShare dither_share(const NoiseModel& noise, double step_std, double c, double a,
                         int steps_per_reading) {
  DitherShare d{0.0, 0.0};
  if (!(step_std > 0.0) || steps_per_reading < 1) return d;
  // After a fresh reading moves y2 by u, the velocity error relaxes as z_(k+1) = Z(z_k), and a
  // constant position term p reaches z_(k+1) as r_(k+1) p with r_(k+1) = Z'(z_k) (1 + r_k): the
  // chain's total R = sum r_k over the steps until the next reading. Its first two moments
  // over u, by the trapezoid rule on a log grid from 1e-9 to 1e3 step deviations (both halves).
  const int n = 400;
  const double lo = std::log(1e-9 * step_std), hi = std::log(1e3 * step_std);
  double previous_u = 0.0, previous_m1 = 0.0, previous_m2 = 0.0;
  for (int i = 0; i <= n; ++i) {
    const double u = std::exp(lo + (hi - lo) * i / n);
    double z = u, r = 0.0, total = 0.0;
    for (int k = 0; k < steps_per_reading; ++k) {
      const VelocityStep v = velocity_step(z, c, a);
      r = v.slope * (1.0 + r);
      z = v.z;
      total += r;
      if (r < 1e-300 || z == 0.0) break;
    }
    const double f = difference_density(noise, u);
    const double m1 = f * total, m2 = f * total * total;
    if (i > 0) {
      d.mean += (m1 + previous_m1) * (u - previous_u);  // 2 halves x trapezoid's 1/2
      d.mean_square += (m2 + previous_m2) * (u - previous_u);
    }
    previous_u = u;
    previous_m1 = m1;
    previous_m2 = m2;
  }
  return d;
}

namespace {

// The same for a process given by its stationary RMS s and rate g (the intensity 2 g s^2).
double window_rms(double s, double g, double window) {
  if (!(s > 0.0)) return 0.0;
  return std::sqrt(window_mean_square(2.0 * g * s * s, g, window));
}

// The slowest pole's rate of s^2 + a1 s + a0 (1/s): the real part of the pair, or the slow real
// pole 2 a0 / (a1 + sqrt(a1^2 - 4 a0)) without cancellation.
double slowest_rate(const SecondOrder& m) {
  const double disc = m.a1 * m.a1 - 4.0 * m.a0;
  return disc <= 0.0 ? 0.5 * m.a1 : 2.0 * m.a0 / (m.a1 + std::sqrt(disc));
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

  const double window = ctx.window_end_s - ctx.window_start_s;
  if (op.regime == CorrectorRegime::kQuasiLinear) {
    op.dither_share = 0.0;
    op.pull_gain = slowest_rate(m);
    const double s1_stationary = passed_noise_low_pass(m.a0, m.a1, s1, f1);
    const double s2_stationary = passed_noise_scaled(m.a1, m.a0, m.a1, s2, f2);
    r.position_noise = {window_rms(s1_stationary, op.pull_gain, window),
                        "quasi-linear: n1 through a0/(s^2 + a1 s + a0) at the balanced "
                        "amplitudes, over the metric window" + explicit_note};
    r.velocity_noise = {window_rms(s2_stationary, op.pull_gain, window),
                        "quasi-linear: n2 through a1/(s^2 + a1 s + a0), over the metric window" +
                            explicit_note};
    const auto low_pass2 = [&](double w) {
      return std::norm(position_to_estimate(m).at(w));
    };
    r.large_error = {std::sqrt(large_error_window_mean_square(ctx.position_error, low_pass2, window)),
                     "quasi-linear: d through a0/(s^2 + a1 s + a0), its components' spectra, "
                     "over the metric window" + explicit_note};
    return r;
  }
  // Pinned: a fresh radar reading moves y2 by u, the velocity term answers with the chain z_k
  // of dither_share, and the position term p = Ts c1 sig(e1, rho) reaches xh1 by Ts r_k p a
  // step. Linearised with the random-input gain N of sig(., rho) at sigma_e1, the GPS noise n1
  // (held for H1 steps, M = H1 / H2 readings of the radar) walks xh1 with intensity
  //   q = (Ts Ts c1 N std1)^2 (M E[R^2] + M (M - 1) E[R]^2) / (H1 Ts)
  // and the pull g = E[R] / H2 Ts c1 N holds it (docs/theory.md 7a).
  const double steps_per_reading = 1.0 / (f2 * ts);       // H2 (>= 1: f2 <= 1/Ts)
  const double steps_per_fix = std::max(1.0, 1.0 / (f1 * ts));  // H1
  const int chain = std::max(1, static_cast<int>(std::lround(steps_per_reading)));
  const DitherShare d =
      dither_share(ctx.velocity_noise, op.velocity_step_std, ts * corrector.c2(), a, chain);
  const double readings_per_fix = std::max(1.0, steps_per_fix / chain);  // M
  const double n_rho = random_input_gain(rho, op.position_error_std);
  op.dither_share = d.mean / chain;
  const double slow_manifold = std::pow(corrector.c1() / corrector.c2(), 1.0 / a) *
                               random_input_gain(rho / a, op.position_error_std);
  op.pull_gain = std::max(op.dither_share * ts * corrector.c1() * n_rho, slow_manifold);
  // The walk's intensity: the dither's bursts, plus the continuous slow manifold's low-pass of
  // the held noise (s1^2 g^2 / f1, the intensity whose stationary variance is s1^2 g / (2 f1)).
  const double hold_moments = readings_per_fix * d.mean_square +
                              readings_per_fix * (readings_per_fix - 1.0) * d.mean * d.mean;
  const double increment = ts * ts * corrector.c1() * n_rho * s1;  // per unit share (m)
  const double q_dither =
      hold_moments > 0.0 ? std::pow(increment * std::sqrt(hold_moments), 2) / (steps_per_fix * ts)
                         : 0.0;
  const double q = q_dither + s1 * s1 * slow_manifold * slow_manifold / f1;
  r.position_noise = {std::sqrt(window_mean_square(q, op.pull_gain, window)),
                      "pinned: n1 through the share of the position term the velocity term's "
                      "answer to the radar's steps lets through, over the metric window" +
                          explicit_note};
  r.velocity_noise = {std::sqrt(window_mean_square(s2 * s2 / f2, op.pull_gain, window)),
                      "pinned: xh1 integrates y2, so n2 walks xh1 over the metric window" +
                          explicit_note};
  // The large error, slow beside the radar: the mean pull g/(s + g) of its spectra, plus the
  // bursts' spread about that mean (each radar chain moves xh1 by Ts^2 c1 N R d, R random).
  const double g = op.pull_gain;
  const auto pull2 = [&](double w) { return g * g / (g * g + w * w); };
  const double d2 = std::max(
      op.position_error_std * op.position_error_std - s1 * s1, 0.0);  // mean square of d
  const double burst = ts * ts * corrector.c1() * n_rho;
  const double spread = std::max(d.mean_square - d.mean * d.mean, 0.0);
  const double q_bursts =
      spread > 0.0 ? std::pow(burst * std::sqrt(d2 * spread), 2) / (chain * ts) : 0.0;
  r.large_error = {
      std::sqrt(large_error_window_mean_square(ctx.position_error, pull2, window) +
                window_mean_square(q_bursts, g, window)),
      "pinned: d through the mean pull g/(s + g), plus the spread of the radar's bursts, over "
      "the metric window" + explicit_note};
  return r;
}

Prediction observer_pass_through(const ObserverParams& p, double ts, const RuleContext& ctx,
                                 double observer_amplitude) {
  const SecondOrder m = observer_quasi_linear(p, observer_amplitude);
  const double f2 = std::min(ctx.velocity_rate_hz, 1.0 / ts);
  const double stationary = passed_noise_band_pass(m.a0, m.a1, ctx.velocity_noise_std, f2);
  return {window_rms(stationary, slowest_rate(m), ctx.window_end_s - ctx.window_start_s),
          "quasi-linear: n2 through b0 s/(s^2 + b1 s + b0) at A_o, over the metric window"};
}

}  // namespace decotune::analysis
