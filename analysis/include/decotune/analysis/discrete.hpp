#pragma once
// Discrete time: the chatter band a discretisation leaves near zero error.
//
// Near zero error a fractional term c sig(e, a), a < 1, has unbounded local gain, so an explicit
// scheme cannot follow it below some amplitude. For the scalar dynamics e' = -c sig(e, a) the
// map of one step is homogeneous: scaling e by lambda scales the step's effective length by
// lambda^(a-1). So the period-2 orbit +-lambda of the map follows from one number per scheme
// and exponent, tau*(a): the step length at which one step from 1 lands on -1. Then
// lambda = (Ts c / tau*)^(1/(1-a)).
//   forward Euler: tau* = 2 exactly; RK4: none (its step from 1 never reaches -1; it has a false
//   equilibrium instead, where the step returns to 1, see the tau map below); semi-implicit
//   (backward Euler): none (the step is a contraction), so no band.

#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "decotune/engine/estimators.hpp"

namespace decotune::analysis {

/// tau*(a) of the scheme for e' = -sig(e, a), or nullopt when the scheme has no period-2 orbit
/// (RK4, semi-implicit), a in [0, 1). The false equilibria are found by unit_orbits().
std::optional<double> period_two_step(Discretisation scheme, double a);

/// Half-width lambda of the period-2 orbit of e' = -c sig(e, a) stepped at Ts (units of e), or 0
/// when the scheme has none. Precondition c > 0, Ts > 0, 0 <= a < 1.
double chatter_amplitude(Discretisation scheme, double c, double a, double ts);

// ---------------------------------------------------------------------------------------------
// Fixed points and periodic orbits of any period (docs/theory.md 4.1).
//
// For e' = -c sig(e, a), 0 <= a < 1, one step of a scheme with step Ts is homogeneous,
// Phi_Ts(lambda u) = lambda Phi_(Ts lambda^(a-1))(u). With g(tau) one step of e' = -sig(e, a)
// from e = 1 with step tau, e_{k+1} = e_k g(tau_k) and tau_k = Ts c |e_k|^(a-1), so the dynamics
// of |e| reduce to the scalar map T(tau) = tau |g(tau)|^(a-1), undefined (+inf here) where
// g = 0 (the step lands exactly on 0). An orbit of T of period n is an orbit of e of period n
// (product of the signs of g positive) or 2n (negative); n = 1 with g = +1 is a false
// equilibrium (e+ = e != 0), n = 1 with g = -1 the period-2 orbit +-lambda.

/// g(tau): one step of the scheme on e' = -sig(e, a) from e = 1 with step tau > 0. Forward Euler
/// 1 - tau; RK4 the classical stages; semi-implicit (backward Euler) the root of
/// e + tau sig(e, a) = 1, which lies in (0, 1).
double unit_step(Discretisation scheme, double a, double tau);

/// T(tau) = tau |g(tau)|^(a-1); +inf where g(tau) = 0.
double tau_map(Discretisation scheme, double a, double tau);

/// A periodic orbit of a scalar map f found by periodic_orbits().
struct PeriodicOrbit {
  int period;                  ///< minimal period n
  std::vector<double> points;  ///< x, f(x), ..., f^(n-1)(x), starting at the smallest point
  double multiplier;           ///< d f^n / dx at the orbit: the product of f' over its points
  bool attracting;             ///< |multiplier| < 1
};

/// Where and how finely periodic_orbits() looks.
struct OrbitSearch {
  double lo{1e-3};  ///< the scanned interval [lo, hi] of starting points
  double hi{1e3};
  int grid_points{6001};  ///< scan points (log-spaced when log_grid, else uniform)
  bool log_grid{true};
  int max_period{4};  ///< periods 1 .. max_period
};

/// Every periodic orbit of f with a point in [lo, hi] and period 1..max_period that the scan
/// sees: each sign change of f^n(x) - x between neighbouring grid points where both values are
/// finite is refined by bisection, and kept when the residual |f^n(x) - x| is below
/// 1e-9 max(1, |x|) (a sign change across a pole or jump is not a root). Orbits whose minimal
/// period is a divisor of n, and cyclic shifts of an orbit already found, are dropped. The
/// multiplier is the chain-rule product of central differences of f (relative step 1e-6).
/// f may return a non-finite value where it is undefined. Tangential roots (no sign change) and
/// orbits narrower than the grid are not seen. Sorted by period, then by first point.
std::vector<PeriodicOrbit> periodic_orbits(const std::function<double(double)>& f,
                                           const OrbitSearch& search = {});

/// A periodic orbit of the scheme on e' = -c sig(e, a), stepped at Ts.
struct DiscreteOrbit {
  int period;               ///< of the tau map T
  int error_period;         ///< of e itself: period, or 2 period when e changes sign over it
  bool attracting;          ///< |d T^n / d tau| < 1 at the orbit
  double multiplier;        ///< d T^n / d tau at the orbit
  bool false_equilibrium;   ///< period 1 with g = +1: e+ = e != 0
  std::vector<double> tau;  ///< the orbit of T
  std::vector<double> g;    ///< g(tau_k): e_{k+1} = g_k e_k
  /// Signs of e over one period of e, starting at +1 ("++..." constant, "+-" alternating, ...).
  std::string signs;
  /// max over the orbit of |e_k| = (Ts c / tau_k)^(1/(1-a)) (units of e); with Ts c = 1 (the
  /// unit-scaled search) it is max tau_k^(-1/(1-a)).
  double max_amplitude;
};

/// The orbits of T for the scheme and exponent a in (0, 1), with Ts c = 1 (unit_orbits) or for
/// the given c > 0 and Ts > 0 (scalar_orbits, same orbits, amplitudes scaled); throws
/// std::domain_error otherwise. a = 0 is left out: e' = -c sign(e) is not contracted by any
/// step, T(tau) = tau / |g(tau)| has whole families of neutral orbits (multiplier 1), and
/// a search finds thousands of them. Results are cached per (scheme, a, search).
std::vector<DiscreteOrbit> unit_orbits(Discretisation scheme, double a,
                                       const OrbitSearch& search = {});
std::vector<DiscreteOrbit> scalar_orbits(Discretisation scheme, double c, double a, double ts,
                                         const OrbitSearch& search = {});
/// The orbits of the corrector's velocity term c2 sig(e2, alpha_c), c2 = SignalCorrector(c).c2(),
/// at Ts: the amplitudes are in m/s of xh2 - y2. Empty unless 0 < alpha_c < 1 and Ts > 0.
std::vector<DiscreteOrbit> corrector_orbits(const CorrectorParams& c, Discretisation scheme,
                                            double ts);
/// The attracting orbit of largest max_amplitude, or nullptr when none attracts.
const DiscreteOrbit* largest_attracting(const std::vector<DiscreteOrbit>& orbits);

/// The describing-function view of the same question: replace the term c sig(e, a) by its
/// quasi-linear gain c N_a(A) = c Omega(a) A^(a-1) and ask where one step of the scheme on
/// e' = -g e stops being a contraction. The step's multiplier is 1 - Ts g (forward Euler),
/// R(-Ts g) = 1 - z + z^2/2 - z^3/6 + z^4/24 at z = Ts g (RK4) or 1/(1 + Ts g) (semi-implicit).
/// |multiplier| < 1 exactly while Ts g < tau_max: 2 (Euler), 2.7853 (RK4), none (semi-implicit).
/// Returns the multiplier at amplitude A.
double quasi_linear_multiplier(Discretisation scheme, double c, double a, double ts,
                               double amplitude);
/// The amplitude below which the quasi-linear step loses stability,
/// A* = (Ts c Omega(a) / tau_max)^(1/(1-a)), or 0 when it never does (semi-implicit).
double quasi_linear_boundary(Discretisation scheme, double c, double a, double ts);

/// The observer's quasi-linear error dynamics at amplitude A_o, e3' = e4 - b1 e3,
/// e4' = -b0 e3 (J = [[-b1, 1], [-b0, 0]]), stepped by the scheme: the spectral radius of the
/// step's 2x2 matrix (I + Ts J; the RK4 polynomial of Ts J; (I - Ts J)^-1).
double observer_spectral_radius(const ObserverParams& o, Discretisation scheme, double ts,
                                double amplitude);
/// The corrector's quasi-linear error dynamics at A_c1 = amplitude (A_c2 balanced at w_c,
/// corrector_at_amplitude), e1' = e2, e2' = -a0 e1 - a1 e2, stepped by the scheme: the spectral
/// radius of the step.
double corrector_spectral_radius(const CorrectorParams& c, Discretisation scheme, double ts,
                                 double amplitude);

/// The amplitude A_o below which that spectral radius exceeds 1 (found on a log grid from 1e3
/// down to 1e-12 and refined by bisection), 0 when it never does, +inf when it does at 1e3.
double observer_quasi_linear_boundary(const ObserverParams& o, Discretisation scheme, double ts);

/// The observer's chatter band at Ts: peak-to-peak of xh3 - y2 (m/s) of the discrete observer
/// with constant y2 and h = 0 over the last 400 of 8000 steps, started at ten times the natural
/// amplitude (Ts d4 / 2)^(1/(1-p)), p = (1 + alpha_o)/2, so that the count of steps it needs to
/// settle does not depend on Ts (the observer is homogeneous).
double observer_chatter(const ObserverParams& o, Discretisation scheme, double ts);

/// The corrector's chatter band at Ts: the band about zero that its velocity error xh2 - y2
/// (m/s) stays in once settled, with constant measurements, beside the orbits that predict it.
struct ChatterBand {
  /// 2 lambda of the velocity term c2 sig(e2, alpha_c), where the scheme has a period-2 orbit
  /// +-lambda (forward Euler); nullopt otherwise.
  std::optional<double> predicted;
  /// 2 A* of the quasi-linear velocity term: the describing function's prediction (0 when the
  /// scheme never loses stability). It overestimates forward Euler's band by about a quarter
  /// and says nothing true about RK4 (docs/theory.md 4.3).
  double quasi_linear;
  /// Measured on the discrete corrector itself: 2 max |xh2 - y2| over the last 400 of 4000
  /// steps at Ts, y1 = y2 = 0, started at xh1 = 0 (no position error, so that what remains is
  /// the discretisation's and not the continuous corrector still pulling xh1 in) with a
  /// velocity error of 10 and of 0.01 times the natural amplitude (Ts c2 / 2)^(1/(1-alpha_c)),
  /// the larger of the two (one start above and one below every orbit; the corrector is
  /// homogeneous, so the steps it needs to settle do not depend on Ts). For a symmetric
  /// period-2 orbit this is its peak-to-peak; for a false equilibrium e* it is 2 |e*|, where a
  /// peak-to-peak would see nothing. Any scheme.
  double simulated;
  /// Peak-to-peak of xh2 - y2 over the same tail (the start of 10 natural amplitudes): what
  /// `simulated` measured before false equilibria were counted.
  double peak_to_peak{0.0};
  /// The periodic orbits of the velocity term (corrector_orbits), all of them.
  std::vector<DiscreteOrbit> orbits;
  /// 2 max_amplitude of the largest attracting orbit, nullopt when none attracts.
  std::optional<double> orbit_band;
  int orbit_period{0};                  ///< that orbit's period in e (error_period)
  bool orbit_false_equilibrium{false};  ///< whether it is a false equilibrium
};
ChatterBand corrector_chatter(const CorrectorParams& c, Discretisation scheme, double ts);

}  // namespace decotune::analysis
