// Describing functions against their closed forms (section 4.2) and against the classical
// describing functions of saturation, relay and dead zone.
#include "decotune/analysis/describing_function.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <vector>

#include "decotune/engine/sig.hpp"

namespace decotune::analysis {
namespace {

constexpr double kPi = std::numbers::pi;

TEST(Omega, EndpointsAreFourOverPiAndOne) {
  EXPECT_NEAR(omega(0.0), 4.0 / kPi, 1e-15);
  EXPECT_NEAR(omega(1.0), 1.0, 1e-15);
}

// The Gamma-function form equals the defining integral (2/pi) int_0^pi |sin t|^(a+1) dt to
// 1e-12 across [0, 1]; the quadrature itself is checked on the exact endpoints above.
TEST(Omega, ClosedFormEqualsTheDefiningIntegral) {
  for (int i = 0; i <= 20; ++i) {
    const double a = i / 20.0;
    const double integral =
        2.0 / kPi *
        integrate_tanh_sinh([a](double t) { return std::pow(std::sin(t), a + 1); }, 0.0, kPi);
    EXPECT_NEAR(omega(a), integral, 1e-12) << "a = " << a;
  }
}

TEST(Omega, DecreasesFromFourOverPiToOne) {
  for (int i = 1; i <= 100; ++i) EXPECT_LT(omega(i / 100.0), omega((i - 1) / 100.0));
}

TEST(DescribingFunction, NumericalMatchesClosedFormOfTheSignedPower) {
  for (double a : {0.05, 0.1, 0.3, 0.6, 1.0}) {
    for (double amplitude : {1e-6, 0.01, 1.0, 30.0}) {
      const double numerical = describing_function([a](double x) { return sig(x, a); }, amplitude);
      const double closed = describing_function_gain(a, amplitude);
      EXPECT_NEAR(numerical, closed, 1e-12 * closed) << "a = " << a << ", A = " << amplitude;
    }
  }
}

// Relay of height M: N = 4M / (pi A).
TEST(DescribingFunction, Relay) {
  const double m = 2.5;
  for (double amplitude : {0.1, 1.0, 7.0}) {
    const double n =
        describing_function([m](double x) { return x > 0 ? m : (x < 0 ? -m : 0.0); }, amplitude);
    EXPECT_NEAR(n, 4 * m / (kPi * amplitude), 1e-13 * n);
  }
}

// Unit-slope saturation at d: N = (2/pi) [asin(r) + r sqrt(1 - r^2)], r = d/A, for A > d;
// a dead zone of half-width d is the identity minus that saturation: N_dz = 1 - N_sat.
TEST(DescribingFunction, SaturationAndDeadZone) {
  const double d = 0.4;
  const std::vector<double> knee{d};
  for (double amplitude : {0.5, 1.0, 3.0, 50.0}) {
    const double r = d / amplitude;
    const double expected = 2.0 / kPi * (std::asin(r) + r * std::sqrt(1 - r * r));
    const double sat =
        describing_function([d](double x) { return std::clamp(x, -d, d); }, amplitude, knee);
    const double dead = describing_function(
        [d](double x) { return std::fabs(x) <= d ? 0.0 : x - std::copysign(d, x); }, amplitude,
        knee);
    EXPECT_NEAR(sat, expected, 1e-13) << "A = " << amplitude;
    EXPECT_NEAR(dead, 1.0 - expected, 1e-13) << "A = " << amplitude;
  }
  // Below the knee the saturation is linear.
  EXPECT_NEAR(describing_function([d](double x) { return std::clamp(x, -d, d); }, 0.3, knee), 1.0,
              1e-14);
}

}  // namespace
}  // namespace decotune::analysis
