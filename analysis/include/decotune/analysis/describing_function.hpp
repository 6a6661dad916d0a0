#pragma once
// Describing functions (section 4.2): the gain of the fundamental harmonic a static
// nonlinearity passes when driven by A sin(wt).

#include <functional>
#include <span>

namespace decotune::analysis {

/// Omega(a) = (2/pi) * integral_0^pi |sin t|^(a+1) dt
///          = (2/sqrt(pi)) Gamma(a/2 + 1) / Gamma(a/2 + 3/2),   a >= 0.
/// Omega(0) = 4/pi, Omega(1) = 1, decreasing in between.
double omega(double a);

/// Describing function of sig(x, a) = |x|^a sign(x) for the input A sin(wt), A > 0:
/// N_a(A) = Omega(a) A^(a-1).
double describing_function_gain(double a, double amplitude);

/// Integral of f over [a, b] by tanh-sinh (double-exponential) quadrature, refined until two
/// levels agree to `rel_tol` (at most 10 refinements; it does not report non-convergence).
/// Full accuracy for smooth integrands and for endpoint behaviour like |x - a|^p with p >= 0
/// (the describing-function integrands: bounded, with a kink or jump at the end); integrable
/// singularities p < 0 lose accuracy (1.9e-4 for p = -0.9), because the abscissae near a
/// non-zero end are formed as x, not as the distance to the end. Split at interior kinks.
double integrate_tanh_sinh(const std::function<double(double)>& f, double a, double b,
                           double rel_tol = 1e-14);

/// Describing function of an odd static nonlinearity f for the input A sin(theta), A > 0:
///   N(A) = (4 / (pi A)) * integral_0^(pi/2) f(A sin theta) sin theta d theta.
/// `breakpoints` are the inputs x > 0 where f is not smooth (a saturation's knee, a dead
/// zone's edge); the integral is split there so the quadrature stays accurate.
double describing_function(const std::function<double(double)>& f, double amplitude,
                           std::span<const double> breakpoints = {});

}  // namespace decotune::analysis
