#include "decotune/analysis/identification.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <stdexcept>
#include <utility>
#include <vector>

#include "decotune/analysis/quasi_linear.hpp"

namespace decotune::analysis {

namespace {

using cd = std::complex<double>;

// Fundamental of a signal over whole periods: (2/N) sum x_k exp(-j w t_k), N samples per
// `periods` periods (ts must divide the period closely; the caller picks the step count).
struct Fundamental {
  double w;
  cd sum{0.0, 0.0};
  int n{0};
  void add(double t, double x) {
    sum += x * std::exp(cd(0.0, -w * t));
    ++n;
  }
  [[nodiscard]] cd value() const { return 2.0 * sum / static_cast<double>(n); }
};

// Calls step(t, ts, measuring) at t = k ts over settle + measured periods; ts is rounded down to
// a whole fraction of the period so the measured window is exactly `periods` periods.
template <class Step>
void drive(double w, double ts, int settle_periods, int periods, Step step) {
  if (!(w > 0.0 && ts > 0.0 && settle_periods >= 0 && periods >= 1)) {
    throw std::domain_error("identification: expected w > 0, ts > 0 and at least one period");
  }
  const double period = 2.0 * std::numbers::pi / w;
  const auto per_period = static_cast<long>(std::ceil(period / ts));
  const double h = period / static_cast<double>(per_period);
  const long settle = settle_periods * per_period;
  const long measure = periods * per_period;
  for (long k = 0; k < settle + measure; ++k) step(static_cast<double>(k) * h, h, k >= settle);
}

// Solves x = g(x) in log amplitudes by relaxed fixed-point iteration, halving the relaxation
// whenever a step fails to shrink the change; returns whether it converged.
template <class Map>
bool balance(std::vector<double>& x, Map g) {
  double relax = 0.5, last_change = 1e300;
  for (int it = 0; it < 5000; ++it) {
    const std::vector<double> next = g(x);
    double change = 0.0;
    for (std::size_t i = 0; i < x.size(); ++i) change += std::fabs(std::log(next[i] / x[i]));
    if (!std::isfinite(change)) return false;
    if (change < 1e-12) return true;
    if (change >= last_change) relax = std::max(relax * 0.5, 1e-3);
    last_change = change;
    for (std::size_t i = 0; i < x.size(); ++i) {
      x[i] = std::exp((1.0 - relax) * std::log(x[i]) + relax * std::log(next[i]));
    }
  }
  return false;
}

// Drives an estimator with A sin(w t) (held at each step's midpoint) and returns the gain of
// output() against the input and the amplitude of error(y), both from their fundamentals over
// the measured periods. step(y, h) advances the estimator by h with the input y held.
template <class Step, class Output, class Error>
SineResponse measure_response(double amplitude, double w, double ts, int settle_periods,
                              int periods, Step step, Output output, Error error) {
  Fundamental in{w}, out{w}, err{w};
  drive(w, ts, settle_periods, periods, [&](double t, double h, bool measuring) {
    const double y = amplitude * std::sin(w * t);
    if (measuring) {
      in.add(t, y);
      out.add(t, output());
      err.add(t, error(y));
    }
    step(amplitude * std::sin(w * (t + 0.5 * h)), h);
  });
  return {out.value() / in.value(), std::abs(err.value())};
}

}  // namespace

SineResponse identify_corrector(const CorrectorParams& p, double amplitude, double w, double ts,
                                int settle_periods, int periods) {
  return identify_corrector(p, amplitude, w, ts, Discretisation::kRk4, settle_periods, periods);
}

SineResponse identify_corrector(const CorrectorParams& p, double amplitude, double w, double ts,
                                Discretisation scheme, int settle_periods, int periods) {
  const SignalCorrector c(p);
  CorrectorState s;
  return measure_response(
      amplitude, w, ts, settle_periods, periods,
      [&](double y1, double h) { c.step(s, y1, 0.0, h, scheme); }, [&] { return s.x1; },
      [&](double y1) { return s.x1 - y1; });
}

SineResponse identify_observer(const ObserverParams& p, double amplitude, double w, double ts,
                               int settle_periods, int periods) {
  return identify_observer(p, amplitude, w, ts, Discretisation::kRk4, settle_periods, periods);
}

SineResponse identify_observer(const ObserverParams& p, double amplitude, double w, double ts,
                               Discretisation scheme, int settle_periods, int periods) {
  const UncertaintyObserver o(p);
  ObserverState s;
  return measure_response(
      amplitude, w, ts, settle_periods, periods,
      [&](double y2, double h) { o.step(s, y2, 0.0, h, scheme); }, [&] { return s.x4; },
      [&](double y2) { return s.x3 - y2; });
}

SineResponse predict_corrector(const CorrectorParams& p, double amplitude, double w,
                               double eps_exponent_shift) {
  const cd s(0.0, w);
  auto response = [&](const std::vector<double>& a) {
    SecondOrder m = corrector_quasi_linear(p, a[0], a[1]);
    m.a0 *= std::pow(p.eps_c, eps_exponent_shift);
    return m.a0 / (s * s + m.a1 * s + m.a0);
  };
  std::vector<double> a{amplitude, w * amplitude};  // A_c1, A_c2
  const bool ok = balance(a, [&](const std::vector<double>& x) {
    const cd h = response(x);
    return std::vector<double>{std::abs(h - 1.0) * amplitude, w * std::abs(h) * amplitude};
  });
  return {response(a), a[0], ok};
}

SineResponse predict_observer(const ObserverParams& p, double amplitude, double w) {
  const cd s(0.0, w);
  auto den = [&](double a_o) {
    const SecondOrder m = observer_quasi_linear(p, a_o);
    return std::pair{m.a0, s * s + m.a1 * s + m.a0};
  };
  std::vector<double> a{amplitude};  // A_o
  const bool ok = balance(a, [&](const std::vector<double>& x) {
    return std::vector<double>{std::abs(s * s / den(x[0]).second) * amplitude};
  });
  const auto [b0, d] = den(a[0]);
  return {b0 * s / d, a[0], ok};
}

}  // namespace decotune::analysis
