#include "decotune/analysis/quasi_linear.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <stdexcept>

#include "decotune/analysis/describing_function.hpp"

namespace decotune::analysis {

namespace {
void require_amplitude(double a, const char* what) {
  if (!(a > 0.0) || !std::isfinite(a)) {
    throw std::domain_error(std::string(what) + ": amplitude must be a finite number > 0");
  }
}
}  // namespace

double SecondOrder::natural_frequency() const { return std::sqrt(a0); }
double SecondOrder::damping() const { return a1 / (2.0 * std::sqrt(a0)); }

SecondOrder corrector_quasi_linear(const CorrectorParams& p, double a_c1, double a_c2) {
  require_amplitude(a_c1, "corrector A_c1");
  require_amplitude(a_c2, "corrector A_c2");
  const double rho = p.rho();
  const double a0 = p.k1 * omega(rho) * std::pow(p.eps_c, rho - 3.0) * std::pow(a_c1, rho - 1.0);
  const double a1 =
      p.k2 * omega(p.alpha_c) * std::pow(p.eps_c, -3.0) * std::pow(a_c2, p.alpha_c - 1.0);
  return {a0, a1};
}

CorrectorBalance corrector_balance(const CorrectorParams& p, double a_c1, double w) {
  require_amplitude(a_c1, "corrector A_c1");
  if (!(w > 0.0) || !std::isfinite(w)) {
    throw std::domain_error("corrector balance: frequency must be a finite number > 0");
  }
  if (!(p.k1 > 0.0 && p.k2 > 0.0)) throw std::domain_error("corrector balance: needs k1, k2 > 0");
  const double a0 = corrector_quasi_linear(p, a_c1, 1.0).a0;
  const double gain = p.k2 * omega(p.alpha_c) * std::pow(p.eps_c, -3.0);  // a1 = gain A_c2^(a-1)
  const double a = p.alpha_c;
  // f(u) = u - log(gain) - (a - 1) (log(a0 A_c1) - log|j w + e^u|), u = log a1; f' >= a > 0
  // (and f' = 1 at a = 1, where a1 = gain).
  const double log_w = std::log(w);
  auto f = [&](double u) {
    // log|j w + e^u| without overflow for any u.
    const double log_mag = u > log_w ? u + 0.5 * std::log1p(std::exp(2.0 * (log_w - u)))
                                     : log_w + 0.5 * std::log1p(std::exp(2.0 * (u - log_w)));
    return u - std::log(gain) - (a - 1.0) * (std::log(a0 * a_c1) - log_mag);
  };
  // Start from the limits a1 >> w (f = a u - log(gain) - (a-1) log(a0 A_c1)) and a1 << w: the
  // larger of their roots is the root with |j w + e^u| replaced by max(w, e^u), which it exceeds
  // by at most sqrt(2), so the root lies at most (1 - a) log(2) / (2 a) above it.
  const double log_a0a = std::log(a0 * a_c1);
  const double u_fast = a > 0.0 ? (std::log(gain) + (a - 1.0) * log_a0a) / a : std::log(gain);
  const double u_slow = std::log(gain) + (a - 1.0) * (log_a0a - log_w);
  const double u0 = std::isfinite(u_fast) ? std::max(u_fast, u_slow) : std::log(gain);
  double lo = u0 - 0.5, hi = u0 + 0.5;
  double step = 1.0;
  for (int k = 0; k < 64 && f(lo) > 0.0; ++k, step *= 2.0) lo -= step;
  step = 1.0;
  for (int k = 0; k < 64 && f(hi) < 0.0; ++k, step *= 2.0) hi += step;
  if (!(f(lo) <= 0.0 && f(hi) >= 0.0)) {
    throw std::domain_error("corrector balance: no finite a1 at this amplitude");
  }
  // Newton in u, f'(u) = 1 + (a - 1) e^(2u) / (w^2 + e^(2u)) >= a, kept inside the bracket.
  double u = std::clamp(u0, lo, hi);
  for (int i = 0; i < 200 && hi - lo > 1e-15 * std::max(1.0, std::fabs(hi)); ++i) {
    const double fu = f(u);
    if (fu == 0.0) break;
    (fu < 0.0 ? lo : hi) = u;
    const double share = 1.0 / (1.0 + std::exp(2.0 * (log_w - u)));  // e^(2u) / (w^2 + e^(2u))
    const double next = u - fu / (1.0 + (a - 1.0) * share);
    if (!(next > lo && next < hi)) {
      u = 0.5 * (lo + hi);  // Newton left the bracket: bisect
      continue;
    }
    const double change = std::fabs(next - u);
    u = next;
    if (change <= 1e-15 * std::max(1.0, std::fabs(u))) break;
  }
  lo = hi = u;
  // a1 may exceed the range of a double (alpha_c near 0 at a small amplitude): then it is +inf
  // and A_c2 is 0, the velocity term pinning xh2 to y2 exactly.
  const double a1 = std::exp(0.5 * (lo + hi));
  return {{a0, a1}, a_c1, std::isfinite(a1) ? a0 * a_c1 / std::hypot(w, a1) : 0.0, w};
}

SecondOrder corrector_at_amplitude(const CorrectorParams& p, double amplitude) {
  require_amplitude(amplitude, "corrector");
  // a0 does not depend on A_c2: take w_c from it, then balance A_c2 at w_c.
  const double w_c = corrector_quasi_linear(p, amplitude, 1.0).natural_frequency();
  return corrector_balance(p, amplitude, w_c).model;
}

SecondOrder observer_quasi_linear(const ObserverParams& p, double a_o) {
  require_amplitude(a_o, "observer A_o");
  const double a = p.alpha_o;
  const double b1 = p.k4 * omega(0.5 * (1.0 + a)) / (p.eps_o * std::pow(a_o, 0.5 * (1.0 - a)));
  const double b0 = p.k3 * omega(a) / (p.eps_o * p.eps_o * std::pow(a_o, 1.0 - a));
  return {b0, b1};
}

std::complex<double> TransferFunction::operator()(std::complex<double> s) const {
  auto horner = [s](const std::vector<double>& c) {
    std::complex<double> v = 0.0;
    for (double x : c) v = v * s + x;
    return v;
  };
  return horner(num) / horner(den);
}

TransferFunction position_to_estimate(const SecondOrder& c) { return {{c.a0}, {1.0, c.a1, c.a0}}; }
TransferFunction velocity_to_estimate(const SecondOrder& c) { return {{c.a1}, {1.0, c.a1, c.a0}}; }
TransferFunction uncertainty_to_estimate(const SecondOrder& o) {
  return {{o.a0}, {1.0, o.a1, o.a0}};
}
TransferFunction noise_to_uncertainty_estimate(const SecondOrder& o) {
  return {{o.a0, 0.0}, {1.0, o.a1, o.a0}};
}

double low_pass_bandwidth(const SecondOrder& m) {
  const double z = m.damping();
  const double q = 1.0 - 2.0 * z * z;
  const double r = std::sqrt(q * q + 1.0);
  // q + r loses its digits for heavy damping (q << 0): there use 1 / (r - q), the same number.
  return m.natural_frequency() * std::sqrt(q >= 0.0 ? q + r : 1.0 / (r - q));
}

std::vector<double> log_grid(double w_min, double w_max, int points) {
  if (!(w_min > 0.0 && w_max > w_min && points >= 2)) {
    throw std::domain_error("log_grid: expected 0 < w_min < w_max and at least 2 points");
  }
  std::vector<double> w(static_cast<std::size_t>(points));
  const double step = std::log(w_max / w_min) / (points - 1);
  for (int i = 0; i < points; ++i) w[static_cast<std::size_t>(i)] = w_min * std::exp(step * i);
  return w;
}

Bode bode(const TransferFunction& h, const std::vector<double>& frequencies_rad_s) {
  Bode b;
  b.frequency_rad_s = frequencies_rad_s;
  double previous = 0.0;
  for (std::size_t i = 0; i < frequencies_rad_s.size(); ++i) {
    const std::complex<double> v = h.at(frequencies_rad_s[i]);
    b.magnitude_db.push_back(20.0 * std::log10(std::abs(v)));
    double phase = std::arg(v) * 180.0 / std::numbers::pi;
    if (i > 0) {
      while (phase - previous > 180.0) phase -= 360.0;
      while (phase - previous < -180.0) phase += 360.0;
    }
    b.phase_deg.push_back(phase);
    previous = phase;
  }
  return b;
}

}  // namespace decotune::analysis
