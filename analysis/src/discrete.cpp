#include "decotune/analysis/discrete.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <complex>
#include <limits>
#include <map>
#include <mutex>
#include <stdexcept>
#include <tuple>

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

double unit_step(Discretisation scheme, double a, double tau) {
  switch (scheme) {
    case Discretisation::kForwardEuler:
      return 1.0 - tau;
    case Discretisation::kRk4:
      return rk4_from_one(a, tau);
    case Discretisation::kSemiImplicit: {
      // e + tau e^a = 1 with e in (0, 1). In w = e^a it reads f(w) = w^(1/a) + tau w - 1 = 0,
      // f increasing and convex on [0, 1], so Newton from a point right of the root,
      // w0 = min(1, 1/tau) (f(w0) >= 0), falls monotonically onto it. In w the root is of
      // order 1/tau even where e = w^(1/a) is far below 1e-16.
      if (!(tau > 0.0)) return 1.0;
      if (a == 0.0) return tau < 1.0 ? 1.0 - tau : 0.0;  // e + tau sign(e) = 1
      const double inv_a = 1.0 / a;
      double w = std::min(1.0, 1.0 / tau);
      for (int i = 0; i < 100; ++i) {
        const double wp = std::pow(w, inv_a);
        const double f = wp + tau * w - 1.0;
        const double slope = inv_a * wp / w + tau;
        const double next = w - f / slope;
        if (!(next < w) || !(next > 0.0)) break;  // converged (monotone from the right)
        w = next;
      }
      return std::pow(w, inv_a);
    }
  }
  return 1.0;
}

double tau_map(Discretisation scheme, double a, double tau) {
  const double g = unit_step(scheme, a, tau);
  if (g == 0.0 || !std::isfinite(g)) return std::numeric_limits<double>::infinity();
  return tau * std::pow(std::fabs(g), a - 1.0);
}

namespace {

double iterate(const std::function<double(double)>& f, double x, int n) {
  for (int k = 0; k < n; ++k) {
    x = f(x);
    if (!std::isfinite(x)) return std::numeric_limits<double>::quiet_NaN();
  }
  return x;
}

bool close_to(double x, double y) { return std::fabs(x - y) <= 1e-9 * std::max(1.0, std::fabs(x)); }

}  // namespace

std::vector<PeriodicOrbit> periodic_orbits(const std::function<double(double)>& f,
                                           const OrbitSearch& search) {
  if (!(search.lo < search.hi) || search.grid_points < 2 || search.max_period < 1 ||
      (search.log_grid && !(search.lo > 0.0))) {
    throw std::invalid_argument(
        "periodic_orbits: need lo < hi (lo > 0 on a log grid), "
        "grid_points >= 2, max_period >= 1");
  }
  std::vector<double> x(static_cast<std::size_t>(search.grid_points));
  for (std::size_t i = 0; i < x.size(); ++i) {
    const double t = static_cast<double>(i) / static_cast<double>(x.size() - 1);
    x[i] = search.log_grid ? search.lo * std::pow(search.hi / search.lo, t)
                           : search.lo + (search.hi - search.lo) * t;
  }
  x.back() = search.hi;
  std::vector<PeriodicOrbit> found;
  std::vector<double> h(x.size());
  std::vector<double> y = x;  // f^n(x) on the grid, one more f per period
  for (int n = 1; n <= search.max_period; ++n) {
    for (std::size_t i = 0; i < x.size(); ++i) {
      if (std::isfinite(y[i])) y[i] = f(y[i]);
      if (!std::isfinite(y[i])) y[i] = std::numeric_limits<double>::quiet_NaN();
      h[i] = y[i] - x[i];
    }
    for (std::size_t i = 0; i + 1 < x.size(); ++i) {
      if (!std::isfinite(h[i]) || !std::isfinite(h[i + 1])) continue;
      double root;
      if (h[i] == 0.0) {
        root = x[i];
      } else if ((h[i] < 0.0) != (h[i + 1] < 0.0) && h[i + 1] != 0.0) {
        double lo = x[i], hi = x[i + 1];
        const bool lo_negative = h[i] < 0.0;
        for (int k = 0; k < 200; ++k) {
          const double mid = 0.5 * (lo + hi);
          if (!(mid > lo && mid < hi)) break;
          const double v = iterate(f, mid, n) - mid;
          if (!std::isfinite(v)) break;  // a pole inside the bracket: give up on this one
          ((v < 0.0) == lo_negative ? lo : hi) = mid;
        }
        root = 0.5 * (lo + hi);
      } else {
        continue;
      }
      const double back = iterate(f, root, n);
      if (!std::isfinite(back) || !close_to(root, back)) continue;  // a jump, not a root
      // The orbit, its minimal period, and a canonical start (the smallest point).
      std::vector<double> points{root};
      for (int k = 1; k < n; ++k) points.push_back(f(points.back()));
      int minimal = n;
      for (int m = 1; m < n; ++m) {
        if (n % m == 0 && close_to(root, points[static_cast<std::size_t>(m)])) {
          minimal = m;
          break;
        }
      }
      if (minimal < n) continue;  // found (or missed) at its own period
      std::rotate(points.begin(), std::min_element(points.begin(), points.end()), points.end());
      bool duplicate = false;
      for (const PeriodicOrbit& o : found) {
        if (o.period != n) continue;
        bool same = true;
        for (int k = 0; k < n && same; ++k) {
          same = std::fabs(o.points[static_cast<std::size_t>(k)] -
                           points[static_cast<std::size_t>(k)]) <=
                 1e-7 * std::max(1.0, std::fabs(points[static_cast<std::size_t>(k)]));
        }
        if (same) duplicate = true;
      }
      if (duplicate) continue;
      double multiplier = 1.0;
      for (double p : points) {
        const double d = 1e-6 * (p == 0.0 ? 1.0 : std::fabs(p));
        multiplier *= (f(p + d) - f(p - d)) / (2.0 * d);
      }
      found.push_back({n, points, multiplier, std::fabs(multiplier) < 1.0});
    }
  }
  std::sort(found.begin(), found.end(), [](const PeriodicOrbit& a, const PeriodicOrbit& b) {
    return a.period != b.period ? a.period < b.period : a.points.front() < b.points.front();
  });
  return found;
}

namespace {

// periodic_orbits of the tau map, cached: the search costs some 10 ms and corrector_chatter
// runs it per candidate in tuning, where the scheme and often alpha_c stay fixed. The result
// depends only on the key, so the cache changes no answer.
std::vector<PeriodicOrbit> tau_map_orbits(Discretisation scheme, double a,
                                          const OrbitSearch& search) {
  using Key = std::tuple<int, double, double, double, int, bool, int>;
  static std::mutex mutex;
  static std::map<Key, std::vector<PeriodicOrbit>> cache;
  const Key key{
      static_cast<int>(scheme), a, search.lo, search.hi, search.grid_points, search.log_grid,
      search.max_period};
  {
    const std::lock_guard<std::mutex> lock(mutex);
    if (const auto it = cache.find(key); it != cache.end()) return it->second;
  }
  std::vector<PeriodicOrbit> orbits =
      periodic_orbits([&](double tau) { return tau_map(scheme, a, tau); }, search);
  const std::lock_guard<std::mutex> lock(mutex);
  if (cache.size() >= 256) cache.clear();
  cache.emplace(key, orbits);
  return orbits;
}

}  // namespace

std::vector<DiscreteOrbit> scalar_orbits(Discretisation scheme, double c, double a, double ts,
                                         const OrbitSearch& search) {
  if (!(a > 0.0 && a < 1.0)) throw std::domain_error("scalar_orbits: a must lie in (0, 1)");
  if (!(c > 0.0) || !(ts > 0.0)) throw std::domain_error("scalar_orbits: need c > 0, Ts > 0");
  const std::vector<PeriodicOrbit> orbits = tau_map_orbits(scheme, a, search);
  std::vector<DiscreteOrbit> out;
  for (const PeriodicOrbit& p : orbits) {
    DiscreteOrbit o;
    o.period = p.period;
    o.attracting = p.attracting;
    o.multiplier = p.multiplier;
    o.tau = p.points;
    o.max_amplitude = 0.0;
    int sign = 1;
    for (double tau : p.points) {
      const double g = unit_step(scheme, a, tau);
      o.g.push_back(g);
      if (g < 0.0) sign = -sign;
      o.max_amplitude = std::max(o.max_amplitude, std::pow(ts * c / tau, 1.0 / (1.0 - a)));
    }
    o.error_period = sign > 0 ? p.period : 2 * p.period;
    int e = 1;
    for (int k = 0; k < o.error_period; ++k) {
      o.signs += e > 0 ? '+' : '-';
      if (o.g[static_cast<std::size_t>(k % p.period)] < 0.0) e = -e;
    }
    o.false_equilibrium = p.period == 1 && o.g.front() > 0.0;
    out.push_back(std::move(o));
  }
  return out;
}

std::vector<DiscreteOrbit> unit_orbits(Discretisation scheme, double a, const OrbitSearch& search) {
  return scalar_orbits(scheme, 1.0, a, 1.0, search);
}

std::vector<DiscreteOrbit> corrector_orbits(const CorrectorParams& c, Discretisation scheme,
                                            double ts) {
  if (!(c.alpha_c > 0.0 && c.alpha_c < 1.0) || !(ts > 0.0)) return {};
  return scalar_orbits(scheme, SignalCorrector(c).c2(), c.alpha_c, ts);
}

const DiscreteOrbit* largest_attracting(const std::vector<DiscreteOrbit>& orbits) {
  const DiscreteOrbit* best = nullptr;
  for (const DiscreteOrbit& o : orbits) {
    if (o.attracting && (!best || o.max_amplitude > best->max_amplitude)) best = &o;
  }
  return best;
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
// being finite. With `largest`, it also returns max |value()| over that tail (+inf likewise).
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

// max |value()| over the last `tail` of `steps` calls of step() (+inf if it stops being
// finite); the peak-to-peak over the same tail into *peak_to_peak.
template <class Step, class Value>
double settled_band(Step step, Value value, int steps, int tail, double* peak_to_peak) {
  double lo = 0.0, hi = 0.0;
  for (int k = 0; k < steps; ++k) {
    step();
    const double v = value();
    if (!std::isfinite(v)) {
      *peak_to_peak = std::numeric_limits<double>::infinity();
      return std::numeric_limits<double>::infinity();
    }
    if (k == steps - tail) lo = hi = v;
    if (k > steps - tail) {
      lo = std::min(lo, v);
      hi = std::max(hi, v);
    }
  }
  *peak_to_peak = hi - lo;
  return std::max(std::fabs(lo), std::fabs(hi));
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
  if (c.alpha_c > 0.0 && c.alpha_c < 1.0 && ts > 0.0) {
    band.orbits = corrector_orbits(c, scheme, ts);
    if (const DiscreteOrbit* o = largest_attracting(band.orbits)) {
      band.orbit_band = 2.0 * o->max_amplitude;
      band.orbit_period = o->error_period;
      band.orbit_false_equilibrium = o->false_equilibrium;
    }
  }
  const double natural = natural_amplitude(corrector.c2(), c.alpha_c, ts);
  band.simulated = 0.0;
  for (const double start : {10.0, 0.01}) {
    CorrectorState s{0.0, start * natural};
    double peak_to_peak = 0.0;
    const double largest = settled_band([&] { corrector.step(s, 0.0, 0.0, ts, scheme); },
                                        [&] { return s.x2; }, 4000, 400, &peak_to_peak);
    if (start == 10.0) band.peak_to_peak = peak_to_peak;
    band.simulated = std::max(band.simulated, 2.0 * largest);
  }
  return band;
}

}  // namespace decotune::analysis
