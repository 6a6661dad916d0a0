#pragma once
// Discrete time: the chatter band a discretisation leaves near zero error.
//
// Near zero error a fractional term c sig(e, a), a < 1, has unbounded local gain, so an explicit
// scheme cannot follow it below some amplitude. For the scalar dynamics e' = -c sig(e, a) the
// map of one step is homogeneous: scaling e by lambda scales the step's effective length by
// lambda^(a-1). So the period-2 orbit +-lambda of the map, which is where the discrete error
// settles, follows from one number per scheme and exponent, tau*(a): the step length at which one
// step from 1 lands on -1. Then lambda = (Ts c / tau*)^(1/(1-a)).
//   forward Euler: tau* = 2 exactly; RK4: tau* found numerically; semi-implicit (backward Euler):
//   no period-2 orbit exists (the step is a contraction), so no band.

#include <optional>

#include "decotune/engine/estimators.hpp"

namespace decotune::analysis {

/// tau*(a) of the scheme for e' = -sig(e, a), or nullopt when the scheme has no period-2 orbit
/// (semi-implicit), a in [0, 1).
std::optional<double> period_two_step(Discretisation scheme, double a);

/// Half-width lambda of the period-2 orbit of e' = -c sig(e, a) stepped at Ts (units of e), or 0
/// when the scheme has none. Precondition c > 0, Ts > 0, 0 <= a < 1.
double chatter_amplitude(Discretisation scheme, double c, double a, double ts);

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
/// The corrector's quasi-linear error dynamics at A_c1 = amplitude (A_c2 = w_c A_c1),
/// e1' = e2, e2' = -a0 e1 - a1 e2, stepped by the scheme: the spectral radius of the step.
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

/// The corrector's chatter band at Ts: peak-to-peak of its velocity error xh2 - y2 (m/s) once
/// settled, with constant measurements.
struct ChatterBand {
  /// 2 lambda of the velocity term c2 sig(e2, alpha_c), where the scheme has a period-2 orbit
  /// (forward Euler); nullopt otherwise.
  std::optional<double> predicted;
  /// 2 A* of the quasi-linear velocity term: the describing function's prediction (0 when the
  /// scheme never loses stability). It overestimates forward Euler's band by about a quarter
  /// and predicts an RK4 band the discrete corrector does not show (docs/theory.md 4.3).
  double quasi_linear;
  /// Measured on the discrete corrector itself: started with a velocity error of ten times the
  /// natural amplitude (Ts c2 / 2)^(1/(1-alpha_c)) (the corrector is homogeneous, so the steps it
  /// needs to settle do not depend on Ts), stepped 4000 times at Ts, peak-to-peak over the last
  /// 400 steps. Any scheme.
  double simulated;
};
ChatterBand corrector_chatter(const CorrectorParams& c, Discretisation scheme, double ts);

}  // namespace decotune::analysis
