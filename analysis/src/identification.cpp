#include "decotune/analysis/identification.hpp"

#include <cmath>
#include <numbers>
#include <stdexcept>

#include "decotune/analysis/quasi_linear.hpp"

namespace decotune::analysis {

namespace {

using cd = std::complex<double>;

// Fundamental of a signal over whole periods: (2/N) sum x_k exp(-j w t_k), N samples per
// `periods` periods (ts must divide the period closely; the caller picks the step count).
struct Fundamental {
  double w, t0;
  cd sum{0.0, 0.0};
  int n{0};
  void add(double t, double x) {
    sum += x * std::exp(cd(0.0, -w * (t - t0)));
    ++n;
  }
  [[nodiscard]] cd value() const { return 2.0 * sum / static_cast<double>(n); }
};

template <class Step>
void drive(double w, double ts, int settle_periods, int periods, Step step) {
  if (!(w > 0.0 && ts > 0.0 && settle_periods >= 0 && periods >= 1)) {
    throw std::domain_error("identification: expected w > 0, ts > 0 and at least one period");
  }
  const double period = 2.0 * std::numbers::pi / w;
  const auto settle = static_cast<long>(std::llround(settle_periods * period / ts));
  const auto measure = static_cast<long>(std::llround(periods * period / ts));
  for (long k = 0; k < settle + measure; ++k) step(static_cast<double>(k) * ts, k >= settle);
}

}  // namespace

SineResponse identify_corrector(const CorrectorParams& p, double amplitude, double w, double ts,
                                int settle_periods, int periods) {
  const SignalCorrector c(p);
  CorrectorState s;
  Fundamental in{w, 0.0}, out{w, 0.0}, err{w, 0.0};
  drive(w, ts, settle_periods, periods, [&](double t, bool measuring) {
    const double y1 = amplitude * std::sin(w * t);
    if (measuring) {
      in.add(t, y1);
      out.add(t, s.x1);
      err.add(t, s.x1 - y1);
    }
    c.step_rk4(s, y1, 0.0, ts);
  });
  return {out.value() / in.value(), std::abs(err.value())};
}

SineResponse identify_observer(const ObserverParams& p, double amplitude, double w, double ts,
                               int settle_periods, int periods) {
  const UncertaintyObserver o(p);
  ObserverState s;
  Fundamental in{w, 0.0}, out{w, 0.0}, err{w, 0.0};
  drive(w, ts, settle_periods, periods, [&](double t, bool measuring) {
    const double y2 = amplitude * std::sin(w * t);
    if (measuring) {
      in.add(t, y2);
      out.add(t, s.x4);
      err.add(t, s.x3 - y2);
    }
    o.step_rk4(s, y2, 0.0, ts);
  });
  return {out.value() / in.value(), std::abs(err.value())};
}

SineResponse predict_corrector(const CorrectorParams& p, double amplitude, double w,
                               double eps_exponent_shift) {
  const cd s(0.0, w);
  double a_c1 = amplitude, a_c2 = w * amplitude;
  cd h;
  for (int it = 0; it < 200; ++it) {
    SecondOrder m = corrector_quasi_linear(p, a_c1, a_c2);
    m.a0 *= std::pow(p.eps_c, eps_exponent_shift);
    h = m.a0 / (s * s + m.a1 * s + m.a0);
    // Damped in the logarithm: the amplitudes enter the gains through powers.
    const double next1 = std::abs(h - 1.0) * amplitude;
    const double next2 = w * std::abs(h) * amplitude;
    const double change = std::fabs(std::log(next1 / a_c1)) + std::fabs(std::log(next2 / a_c2));
    a_c1 = std::sqrt(a_c1 * next1);
    a_c2 = std::sqrt(a_c2 * next2);
    if (change < 1e-12) break;
  }
  return {h, a_c1};
}

SineResponse predict_observer(const ObserverParams& p, double amplitude, double w) {
  const cd s(0.0, w);
  double a_o = amplitude;
  cd h;
  for (int it = 0; it < 200; ++it) {
    const SecondOrder m = observer_quasi_linear(p, a_o);
    const cd den = s * s + m.a1 * s + m.a0;
    h = m.a0 * s / den;
    const double next = std::abs(s * s / den) * amplitude;
    const double change = std::fabs(std::log(next / a_o));
    a_o = std::sqrt(a_o * next);
    if (change < 1e-12) break;
  }
  return {h, a_o};
}

}  // namespace decotune::analysis
