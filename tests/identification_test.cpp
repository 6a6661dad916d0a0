// Describing-function identification by simulation: the nonlinear estimators driven by
// sinusoids against their quasi-linear models, and the eps exponent of the corrector's a0.
#include "decotune/analysis/identification.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "decotune/analysis/quasi_linear.hpp"

namespace decotune::analysis {
namespace {

double relative_error(std::complex<double> measured, std::complex<double> predicted) {
  return std::abs(measured - predicted) / std::abs(measured);
}

// Grid: alpha_c in {0.3, 0.5, 0.8}, eps_c in {0.4, 0.6, 0.8}, w in {0.5, 1, 2} w_c, A = 0.5 m,
// k1 = k2 = 1; RK4 at Ts = 2 ms / max(1, w_c). The complex gain y1 -> xh1 measured from the
// fundamental agrees with the self-consistent quasi-linear model within the worst errors
// measured (docs/theory.md table): 18.9% at alpha_c = 0.3, 7.5% at 0.5, 0.9% at 0.8, and
// 7e-7 at alpha_c = 1, where the describing function is exact (the control case: it shows the
// measurement itself is clean). With the exponent eq. (15) prints, every point
// with eps_c <= 0.6 is at least 2.2 times worse, and the gap grows as eps_c falls: the
// simulation follows rho - 3, not -(6 - 3 alpha_c)/(2 - alpha_c).
TEST(Identification, CorrectorFollowsTheQuasiLinearModelAndTheDerivedEpsExponent) {
  const double bound[] = {0.20, 0.08, 0.012, 1e-5};
  const double alphas[] = {0.3, 0.5, 0.8, 1.0};
  for (int i = 0; i < 4; ++i) {
    const double alpha = alphas[i];
    double printed_gap_at_04 = 0.0, printed_gap_at_08 = 1e9;
    for (double eps : {0.4, 0.6, 0.8}) {
      const CorrectorParams p{1.0, 1.0, alpha, eps};
      const double w_c = corrector_at_amplitude(p, 0.5).natural_frequency();
      for (double f : {0.5, 1.0, 2.0}) {
        const double w = f * w_c;
        const SineResponse sim = identify_corrector(p, 0.5, w, 2e-3 / std::max(1.0, w_c));
        const double derived = relative_error(sim.gain, predict_corrector(p, 0.5, w).gain);
        const double printed =
            relative_error(sim.gain, predict_corrector(p, 0.5, w, -alpha / (2 - alpha)).gain);
        EXPECT_LT(derived, bound[i]) << "alpha " << alpha << " eps " << eps << " w/w_c " << f;
        if (eps <= 0.6) {
          EXPECT_GT(printed, 2.2 * derived)
              << "alpha " << alpha << " eps " << eps << " w/w_c " << f;
        }
        if (eps == 0.4) printed_gap_at_04 = std::max(printed_gap_at_04, printed);
        if (eps == 0.8) printed_gap_at_08 = std::min(printed_gap_at_08, printed);
      }
    }
    EXPECT_GT(printed_gap_at_04, printed_gap_at_08) << "alpha " << alpha;
  }
}

// The observer: y2 = A sin(w t) -> xh4 against b0 s/(s^2 + b1 s + b0) with A_o self-consistent.
// Measured worst error 5.4% (alpha_o = 0.3 at w = w_o), 1.15% (0.6), 0.055% (0.9), and
// 1.7e-7 at alpha_o = 1 (exact describing function: the control case).
TEST(Identification, ObserverFollowsTheQuasiLinearModel) {
  const double bound[] = {0.06, 0.015, 0.001, 1e-5};
  const double alphas[] = {0.3, 0.6, 0.9, 1.0};
  for (int i = 0; i < 4; ++i) {
    const ObserverParams p{20.0, 4.0, alphas[i], 0.9};
    const double w_o = observer_quasi_linear(p, 0.5).natural_frequency();
    for (double f : {0.5, 1.0, 2.0}) {
      const SineResponse sim = identify_observer(p, 0.5, f * w_o, 1e-3 / std::max(1.0, w_o));
      const SineResponse pred = predict_observer(p, 0.5, f * w_o);
      ASSERT_TRUE(pred.converged);
      EXPECT_LT(relative_error(sim.gain, pred.gain), bound[i])
          << "alpha " << alphas[i] << " w/w_o " << f;
    }
  }
}

}  // namespace
}  // namespace decotune::analysis
