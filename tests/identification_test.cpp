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
// measurement itself is clean). With the exponent eq. (16) prints, every point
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

// The scheme overloads: RK4 is the default, step for step; with the flight code's scheme the
// measured response includes what that scheme does at Ts. The paper's corrector (alpha_c =
// 0.1) driven by y1 alone: semi-implicit, xh2 stays on y2 = 0 and xh1 does not follow (about
// -280 dB, as the quasi-linear model says); RK4 at Ts chatters and the chatter carries xh1
// along, by 20 dB less per decade of Ts (it vanishes as Ts -> 0).
TEST(Identification, SchemeOverloadsMeasureTheFlightCodesDiscretisation) {
  const CorrectorParams c{1.0, 30.0, 0.1, 1.0 / 1.2};
  const ObserverParams o{20.0, 4.0, 0.6, 1.0 / 1.1};
  const double w = 1.46;
  EXPECT_EQ(identify_corrector(c, 1.0, w, 0.01).gain,
            identify_corrector(c, 1.0, w, 0.01, Discretisation::kRk4).gain);
  EXPECT_EQ(identify_observer(o, 0.1, 5.0, 0.01).gain,
            identify_observer(o, 0.1, 5.0, 0.01, Discretisation::kRk4).gain);
  const auto db = [](std::complex<double> g) { return 20.0 * std::log10(std::abs(g)); };
  const SineResponse si = identify_corrector(c, 1.0, w, 0.01, Discretisation::kSemiImplicit);
  const SecondOrder model = corrector_quasi_linear(c, si.error_amplitude, w * std::abs(si.gain));
  EXPECT_LT(db(si.gain), -250.0);
  EXPECT_NEAR(db(si.gain), db(position_to_estimate(model).at(w)), 0.1);
  const double rk4_10ms = db(identify_corrector(c, 1.0, w, 0.01).gain);
  const double rk4_1ms = db(identify_corrector(c, 1.0, w, 0.001).gain);
  EXPECT_GT(rk4_10ms, -40.0);
  EXPECT_NEAR(rk4_10ms - rk4_1ms, 20.0, 1.0);
}

}  // namespace
}  // namespace decotune::analysis
