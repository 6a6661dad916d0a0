#include "decotune/analysis/discrete.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <complex>
#include <limits>
#include <stdexcept>

#include "decotune/analysis/describing_function.hpp"
#include "decotune/analysis/quasi_linear.hpp"
#include "decotune/engine/sig.hpp"

namespace decotune::analysis {

namespace {

// One RK4 step of e' = -sig(e, a) from e = 1 with step tau.
double rk4_from_one(double a, double tau) {
  auto f = [a](double e) { return -sig(e, a); };
  const double k1 = f(1.0);
  const double k2 = f(1.0 + 0.5 * tau * k1);
  const double k3 = f(1.0 + 0.5 * tau * k2);
  const double k4 = f(1.0 + tau * k3);
  return 1.0 + tau / 6.0 * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
}

}  // namespace

std::optional<double> period_two_step(Discretisation scheme, double a) {
  if (!(a >= 0.0 && a < 1.0)) throw std::domain_error("period_two_step: a must lie in [0, 1)");
  switch (scheme) {
    case Discretisation::kForwardEuler:
      return 2.0;  // 1 - tau = -1
    case Discretisation::kSemiImplicit:
      return std::nullopt;
    case Discretisation::kRk4: {
      // The smallest tau > 0 with rk4_from_one(tau) = -1: bracket by scanning, then bisect.
      double lo = 0.0, hi = 0.0;
      for (double tau = 0.05; tau < 10.0; tau += 0.05) {
        if (rk4_from_one(a, tau) <= -1.0) {
          hi = tau;
          lo = tau - 0.05;
          break;
        }
      }
      if (hi == 0.0) return std::nullopt;
      for (int i = 0; i < 200 && hi - lo > 1e-15 * hi; ++i) {
        const double mid = 0.5 * (lo + hi);
        (rk4_from_one(a, mid) <= -1.0 ? hi : lo) = mid;
      }
      return 0.5 * (lo + hi);
    }
  }
  return std::nullopt;
}

double chatter_amplitude(Discretisation scheme, double c, double a, double ts) {
  const std::optional<double> tau = period_two_step(scheme, a);
  if (!tau || !(c > 0.0) || !(ts > 0.0)) return 0.0;
  return std::pow(ts * c / *tau, 1.0 / (1.0 - a));
}

namespace {
// |1 - z + z^2/2 - z^3/6 + z^4/24| = 1 at z = tau_max (the other root of R = 1 besides 0).
double rk4_tau_max() {
  auto r = [](double z) { return 1.0 - z + z * z / 2.0 - z * z * z / 6.0 + z * z * z * z / 24.0; };
  double lo = 2.0, hi = 3.0;  // r(2) = 1/3 < 1 < r(3) = 1.375
  for (int i = 0; i < 100; ++i) {
    const double mid = 0.5 * (lo + hi);
    (r(mid) < 1.0 ? lo : hi) = mid;
  }
  return 0.5 * (lo + hi);
}
}  // namespace

double quasi_linear_multiplier(Discretisation scheme, double c, double a, double ts,
                               double amplitude) {
  const double z = ts * c * describing_function_gain(a, amplitude);
  switch (scheme) {
    case Discretisation::kForwardEuler:
      return 1.0 - z;
    case Discretisation::kRk4:
      return 1.0 - z + z * z / 2.0 - z * z * z / 6.0 + z * z * z * z / 24.0;
    case Discretisation::kSemiImplicit:
      return 1.0 / (1.0 + z);
  }
  return 1.0;
}

double quasi_linear_boundary(Discretisation scheme, double c, double a, double ts) {
  if (!(a < 1.0) || !(c > 0.0) || !(ts > 0.0)) return 0.0;
  double tau_max = 0.0;
  switch (scheme) {
    case Discretisation::kForwardEuler:
      tau_max = 2.0;
      break;
    case Discretisation::kRk4:
      tau_max = rk4_tau_max();
      break;
    case Discretisation::kSemiImplicit:
      return 0.0;
  }
  return std::pow(ts * c * omega(a) / tau_max, 1.0 / (1.0 - a));
}

namespace {

using Matrix2 = std::array<std::array<double, 2>, 2>;

// Spectral radius of one step of x' = J x by the scheme, given Ts J.
double step_spectral_radius(const Matrix2& j, Discretisation scheme) {
  auto mul = [](const Matrix2& a, const Matrix2& b) {
    Matrix2 c{};
    for (int r = 0; r < 2; ++r)
      for (int k = 0; k < 2; ++k) c[r][k] = a[r][0] * b[0][k] + a[r][1] * b[1][k];
    return c;
  };
  Matrix2 step{};
  switch (scheme) {
    case Discretisation::kForwardEuler:
      step = {{{1.0 + j[0][0], j[0][1]}, {j[1][0], 1.0 + j[1][1]}}};
      break;
    case Discretisation::kRk4: {
      const Matrix2 j2 = mul(j, j), j3 = mul(j2, j), j4 = mul(j3, j);
      for (int r = 0; r < 2; ++r)
        for (int k = 0; k < 2; ++k)
          step[r][k] = (r == k) + j[r][k] + j2[r][k] / 2 + j3[r][k] / 6 + j4[r][k] / 24;
      break;
    }
    case Discretisation::kSemiImplicit: {
      // (I - Ts J)^-1
      const double a = 1.0 - j[0][0], b = -j[0][1], c = -j[1][0], d = 1.0 - j[1][1];
      const double det = a * d - b * c;
      step = {{{d / det, -b / det}, {-c / det, a / det}}};
      break;
    }
  }
  // Eigenvalues of a 2x2 matrix: tr/2 +- sqrt(tr^2/4 - det).
  const double tr = step[0][0] + step[1][1];
  const double det = step[0][0] * step[1][1] - step[0][1] * step[1][0];
  const std::complex<double> disc = std::sqrt(std::complex<double>(tr * tr / 4.0 - det, 0.0));
  return std::max(std::abs(tr / 2.0 + disc), std::abs(tr / 2.0 - disc));
}

}  // namespace

double observer_spectral_radius(const ObserverParams& o, Discretisation scheme, double ts,
                                double amplitude) {
  const SecondOrder q = observer_quasi_linear(o, amplitude);
  return step_spectral_radius({{{-ts * q.a1, ts}, {-ts * q.a0, 0.0}}}, scheme);
}

double corrector_spectral_radius(const CorrectorParams& c, Discretisation scheme, double ts,
                                 double amplitude) {
  const SecondOrder q = corrector_at_amplitude(c, amplitude);
  return step_spectral_radius({{{0.0, ts}, {-ts * q.a0, -ts * q.a1}}}, scheme);
}

double observer_quasi_linear_boundary(const ObserverParams& o, Discretisation scheme, double ts) {
  // The gains grow as the amplitude falls, so scan downwards for the first unstable amplitude.
  double stable = 1e3;
  if (observer_spectral_radius(o, scheme, ts, stable) > 1.0) {
    return std::numeric_limits<double>::infinity();  // unstable at every amplitude tried
  }
  for (double a = stable / 2; a > 1e-12; a /= 2) {
    if (observer_spectral_radius(o, scheme, ts, a) > 1.0) {
      double lo = a, hi = stable;  // unstable at lo, stable at hi
      for (int i = 0; i < 100; ++i) {
        const double mid = std::sqrt(lo * hi);
        (observer_spectral_radius(o, scheme, ts, mid) > 1.0 ? lo : hi) = mid;
      }
      return std::sqrt(lo * hi);
    }
    stable = a;
  }
  return 0.0;
}

namespace {

// Peak-to-peak of value() over the last `tail` of `steps` calls of step(); +inf if it stops
// being finite.
template <class Step, class Value>
double settled_band(Step step, Value value, int steps, int tail) {
  double lo = 0.0, hi = 0.0;
  for (int k = 0; k < steps; ++k) {
    step();
    const double v = value();
    if (!std::isfinite(v)) return std::numeric_limits<double>::infinity();
    if (k == steps - tail) lo = hi = v;
    if (k > steps - tail) {
      lo = std::min(lo, v);
      hi = std::max(hi, v);
    }
  }
  return hi - lo;
}

// The natural amplitude of the term c sig(e, a) at Ts: (Ts c / 2)^(1/(1-a)). The estimators are
// homogeneous, so started at a fixed multiple of it they settle in a number of steps that does
// not depend on Ts (a start fixed in m/s would need ever more steps as Ts shrinks).
double natural_amplitude(double c, double a, double ts) {
  if (!(a < 1.0)) return 1.0;
  return std::max(std::pow(ts * c / 2.0, 1.0 / (1.0 - a)), 1e-250);
}

}  // namespace

double observer_chatter(const ObserverParams& o, Discretisation scheme, double ts) {
  const UncertaintyObserver observer(o);
  ObserverState s{10.0 * natural_amplitude(observer.d4(), 0.5 * (1.0 + o.alpha_o), ts), 0.0};
  return settled_band([&] { observer.step(s, 0.0, 0.0, ts, scheme); }, [&] { return s.x3; }, 8000,
                      400);
}

ChatterBand corrector_chatter(const CorrectorParams& c, Discretisation scheme, double ts) {
  const SignalCorrector corrector(c);
  ChatterBand band{std::nullopt, 0.0, 0.0};
  band.quasi_linear = 2.0 * quasi_linear_boundary(scheme, corrector.c2(), c.alpha_c, ts);
  if (c.alpha_c < 1.0 && period_two_step(scheme, c.alpha_c)) {
    band.predicted = 2.0 * chatter_amplitude(scheme, corrector.c2(), c.alpha_c, ts);
  }
  CorrectorState s{0.0, 10.0 * natural_amplitude(corrector.c2(), c.alpha_c, ts)};
  band.simulated = settled_band([&] { corrector.step(s, 0.0, 0.0, ts, scheme); },
                                [&] { return s.x2; }, 4000, 400);
  return band;
}

}  // namespace decotune::analysis
