// Quasi-linear models (section 4.2) against their closed forms: eqs. (18) and (19), the
// observer's amplitude-free damping, the complementary corrector, bandwidth and noise formulas.
#include "decotune/analysis/quasi_linear.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <complex>
#include <numbers>

#include "decotune/analysis/describing_function.hpp"
#include "decotune/analysis/rules.hpp"

namespace decotune::analysis {
namespace {

// Eq. (18): w_c = sqrt(Omega(rho) k1) / (eps_c^((3 - 2 alpha)/(2 - alpha)) A_c1^((1 - alpha)/(2 -
// alpha))).
TEST(QuasiLinear, CorrectorNaturalFrequencyIsEquation18) {
  for (double alpha : {0.1, 0.4, 0.8}) {
    for (double eps : {0.3, 0.8333}) {
      for (double amplitude : {1e-3, 0.5, 20.0}) {
        const CorrectorParams p{1.7, 30.0, alpha, eps};
        const double rho = alpha / (2 - alpha);
        const double eq18 =
            std::sqrt(omega(rho) * p.k1) / (std::pow(eps, (3 - 2 * alpha) / (2 - alpha)) *
                                            std::pow(amplitude, (1 - alpha) / (2 - alpha)));
        const double w = corrector_quasi_linear(p, amplitude, 1.0).natural_frequency();
        EXPECT_NEAR(w, eq18, 1e-12 * eq18);
      }
    }
  }
}

// Eq. (19): w_o = sqrt(Omega(alpha_o) k3) / (eps_o A_o^((1 - alpha_o)/2)).
TEST(QuasiLinear, ObserverNaturalFrequencyIsEquation19) {
  for (double alpha : {0.1, 0.6, 0.95}) {
    for (double amplitude : {1e-4, 0.1, 3.0}) {
      const ObserverParams p{20.0, 4.0, alpha, 1 / 1.1};
      const double eq19 =
          std::sqrt(omega(alpha) * p.k3) / (p.eps_o * std::pow(amplitude, (1 - alpha) / 2));
      EXPECT_NEAR(observer_quasi_linear(p, amplitude).natural_frequency(), eq19, 1e-12 * eq19);
    }
  }
}

TEST(QuasiLinear, ObserverDampingDependsOnNeitherAmplitudeNorEps) {
  const ObserverParams p{20.0, 4.0, 0.6, 0.9};
  const double expected = p.k4 * omega(0.8) / (2 * std::sqrt(p.k3 * omega(0.6)));
  for (double eps : {0.1, 0.5, 0.99}) {
    ObserverParams q = p;
    q.eps_o = eps;
    for (double amplitude : {1e-6, 1e-2, 1.0, 1e3}) {
      EXPECT_NEAR(observer_quasi_linear(q, amplitude).damping(), expected, 1e-12 * expected);
    }
  }
}

// The corrector's damping at its balanced amplitudes: tests CorrectorBalance.* in
// operating_point_test.cpp (the convention A_c2 = w_c A_c1 it replaces is false at the operating
// point, docs/theory.md section 7).

// The corrector is a complementary filter: with consistent measurements (y2 = d/dt y1), the
// two paths add up to the identity minus s^2/(s^2 + a1 s + a0).
TEST(QuasiLinear, CorrectorPathsAreComplementary) {
  const SecondOrder c = corrector_at_amplitude({1.0, 3.0, 0.5, 0.8}, 0.3);
  for (double w : {0.01, 0.3, 1.0, 7.0, 100.0}) {
    const std::complex<double> s(0.0, w);
    const std::complex<double> both =
        position_to_estimate(c).at(w) + s * velocity_to_estimate(c).at(w);
    const std::complex<double> complement = s * s / (s * s + c.a1 * s + c.a0);
    EXPECT_LT(std::abs(both + complement - 1.0), 1e-12);
  }
}

TEST(QuasiLinear, LowPassBandwidthIsWhereTheGainIsMinus3dB) {
  for (double zeta : {0.1, 0.7071, 1.0, 15.0}) {
    const SecondOrder m{4.0, 2 * zeta * 2.0};
    const double wb = low_pass_bandwidth(m);
    EXPECT_NEAR(std::abs(position_to_estimate(m).at(wb)), 1 / std::sqrt(2.0), 1e-12) << zeta;
  }
}

TEST(QuasiLinear, BodeOfTheObserverNoisePath) {
  const SecondOrder o = observer_quasi_linear({20.0, 4.0, 0.6, 1 / 1.1}, 0.1);
  const Bode b = bode(noise_to_uncertainty_estimate(o), log_grid(1e-3, 1e4, 500));
  ASSERT_EQ(b.frequency_rad_s.size(), 500u);
  // b0 s / (s^2 + b1 s + b0): +20 dB/decade below w_o, -20 dB/decade above; +90 deg to -90 deg.
  EXPECT_NEAR(b.magnitude_db[1] - b.magnitude_db[0],
              20 * std::log10(b.frequency_rad_s[1] / b.frequency_rad_s[0]), 1e-6);
  EXPECT_NEAR(b.phase_deg.front(), 90.0, 0.1);
  EXPECT_NEAR(b.phase_deg.back(), -90.0, 0.1);
}

// The noise formulas of the filtering rules against a numerical integral of |H(j 2 pi f)|^2
// times the one-sided density 2 std^2 / rate of sampled white noise.
TEST(QuasiLinear, PassedNoiseFormulasMatchTheIntegralOfTheGain) {
  const double a0 = 3.0, a1 = 1.3, std = 0.7, rate = 50.0;
  auto integral = [&](auto gain2) {
    // int_0^inf gain2(2 pi f) df with f = tan(u), u in (0, pi/2).
    return integrate_tanh_sinh(
        [&](double u) {
          const double f = std::tan(u);
          return gain2(2 * std::numbers::pi * f) / (std::cos(u) * std::cos(u));
        },
        0.0, std::numbers::pi / 2, 1e-13);
  };
  auto den2 = [&](double w) { return std::norm(std::complex<double>(a0 - w * w, a1 * w)); };
  const double density = 2 * std * std / rate;
  EXPECT_NEAR(passed_noise_low_pass(a0, a1, std, rate),
              std::sqrt(density * integral([&](double w) { return a0 * a0 / den2(w); })), 1e-10);
  EXPECT_NEAR(passed_noise_scaled(a1, a0, a1, std, rate),
              std::sqrt(density * integral([&](double w) { return a1 * a1 / den2(w); })), 1e-10);
  EXPECT_NEAR(passed_noise_band_pass(a0, a1, std, rate),
              std::sqrt(density * integral([&](double w) { return a0 * a0 * w * w / den2(w); })),
              1e-10);
}

}  // namespace
}  // namespace decotune::analysis
