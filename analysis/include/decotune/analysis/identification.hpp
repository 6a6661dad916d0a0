#pragma once
// Describing-function identification by simulation: drive the nonlinear estimator with a
// sinusoid, extract the fundamental of its response over whole periods after the transient,
// and compare with the quasi-linear model solved self-consistently (harmonic balance: the
// error amplitudes the model predicts are the ones its gains are evaluated at).
//
// Corrector: y1 = A sin(w t), y2 = 0, so xh1 = a0/(s^2 + a1 s + a0) y1 with A_c1 = |xh1 - y1|
// and A_c2 = |xh2| = w |xh1|. Observer: y2 = A sin(w t), h = 0, so
// xh4 = b0 s/(s^2 + b1 s + b0) y2 with A_o = |xh3 - y2| = |s^2/(s^2 + b1 s + b0)| A.

#include <complex>

#include "decotune/engine/estimators.hpp"

namespace decotune::analysis {

struct SineResponse {
  std::complex<double> gain;  ///< output fundamental / input fundamental (complex)
  double error_amplitude;     ///< A_c1 (corrector) or A_o (observer) of the fundamental
  /// Predictions: whether the harmonic balance reached a fixed point (change below 1e-12 in
  /// the log amplitudes). Where the balance has several solutions (a jump resonance of a
  /// lightly damped observer) the one reached from the input amplitude is returned.
  bool converged{true};
};

/// Simulated: the discrete estimator (RK4) driven for `settle_periods`, then the fundamental
/// over `periods` whole periods. The step is shortened to the nearest whole fraction of the
/// period, and the input held over each step is its value at the step's midpoint, so the hold
/// adds no half-step delay to the measured phase.
SineResponse identify_corrector(const CorrectorParams& p, double amplitude, double w, double ts,
                                int settle_periods = 30, int periods = 10);
SineResponse identify_observer(const ObserverParams& p, double amplitude, double w, double ts,
                               int settle_periods = 30, int periods = 10);
/// The same with the estimator stepped by `scheme` (the flight code's discretisation), so the
/// measured response includes what that scheme does at Ts (chatter, for instance).
SineResponse identify_corrector(const CorrectorParams& p, double amplitude, double w, double ts,
                                Discretisation scheme, int settle_periods = 30, int periods = 10);
SineResponse identify_observer(const ObserverParams& p, double amplitude, double w, double ts,
                               Discretisation scheme, int settle_periods = 30, int periods = 10);

/// Predicted by the quasi-linear model with self-consistent amplitudes. `eps_exponent_shift`
/// adds to the exponent of eps_c in a0 (0 for the derivation, rho - 3; the misprinted eq. (16)
/// exponent -(6 - 3 alpha_c)/(2 - alpha_c) differs from it by -alpha_c/(2 - alpha_c)), so tests
/// can show which exponent the simulation follows.
SineResponse predict_corrector(const CorrectorParams& p, double amplitude, double w,
                               double eps_exponent_shift = 0.0);
SineResponse predict_observer(const ObserverParams& p, double amplitude, double w);

}  // namespace decotune::analysis
