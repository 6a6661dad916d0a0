#pragma once
// Describing function of the signed power sig(x, a) = |x|^a sign(x) (section 4.2).

namespace decotune::analysis {

/// Omega(a) = (2/pi) * integral_0^pi |sin t|^(a+1) dt = (2/sqrt(pi)) Gamma(a/2 + 1) / Gamma(a/2 +
/// 3/2), for a >= 0. Omega(0) = 4/pi, Omega(1) = 1.
double omega(double a);

/// Describing function of sig(x, a) for the input A sin(wt), A > 0: N_a(A) = Omega(a) A^(a-1).
double describing_function_gain(double a, double amplitude);

}  // namespace decotune::analysis
