// Properties of the discrete estimators of eqs. (13) and (14): the signed power, finite-time
// convergence, the convergence order of each discretisation, and chatter near zero error.
#include "decotune/engine/estimators.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdint>
#include <limits>
#include <utility>
#include <vector>

#include "decotune/engine/sig.hpp"

namespace decotune {
namespace {

TEST(Sig, IsExactAtZeroForEveryExponent) {
  for (double a : {0.0, 1e-300, 0.1, 0.5, 1.0}) {
    EXPECT_EQ(sig(0.0, a), 0.0) << "a = " << a;
    EXPECT_EQ(sig(-0.0, a), 0.0) << "a = " << a;
  }
}

TEST(Sig, ZeroExponentIsTheSignFunction) {
  EXPECT_EQ(sig(3.5, 0.0), 1.0);
  EXPECT_EQ(sig(-1e-300, 0.0), -1.0);
  // and the limit a -> 0 agrees with it
  EXPECT_NEAR(sig(2.0, 1e-12), 1.0, 1e-11);
}

TEST(Sig, IsOddAndMatchesThePower) {
  for (double x : {1e-300, 1e-8, 0.3, 1.0, 7.0, 1e200}) {
    for (double a : {0.05, 0.6, 1.0}) {
      EXPECT_DOUBLE_EQ(sig(x, a), std::pow(x, a));
      EXPECT_DOUBLE_EQ(sig(-x, a), -std::pow(x, a));
    }
  }
}

TEST(Sig, NeverNaNForFiniteInput) {
  const double xs[] = {0.0, -0.0, std::numeric_limits<double>::denorm_min(),
                       -std::numeric_limits<double>::max(), 1.0};
  for (double x : xs) {
    for (double a : {0.0, 1e-9, 0.5, 1.0}) EXPECT_FALSE(std::isnan(sig(x, a)));
  }
}

TEST(Params, RefuseWhatCannotBeSimulatedAndNameTheField) {
  std::string why;
  EXPECT_TRUE(CorrectorParams{}.is_valid(&why));
  EXPECT_FALSE((CorrectorParams{1, 30, 0.1, 0.0}).is_valid(&why));
  EXPECT_NE(why.find("eps_c"), std::string::npos);
  EXPECT_FALSE((CorrectorParams{1, 30, std::nan(""), 0.5}).is_valid(&why));
  EXPECT_NE(why.find("alpha_c"), std::string::npos);
  EXPECT_FALSE((ObserverParams{-1, 4, 0.6, 0.9}).is_valid(&why));
  EXPECT_NE(why.find("k3"), std::string::npos);
  EXPECT_FALSE((ObserverParams{20, 4, 1.5, 0.9}).is_valid(&why));
  EXPECT_NE(why.find("alpha_o"), std::string::npos);
  EXPECT_THROW(SignalCorrector(CorrectorParams{1, 30, 0.1, -1.0}), std::invalid_argument);
  // The paper's design rules are not validity: eps >= 1 and alpha = 1 can be simulated.
  EXPECT_TRUE((CorrectorParams{1, 30, 1.0, 2.0}).is_valid());
}

TEST(Corrector, DerivativeIsEquation13) {
  const CorrectorParams p{1.3, 7.0, 0.4, 0.7};
  const SignalCorrector c(p);
  const CorrectorState s{0.2, -0.5};
  const double y1 = 1.1, y2 = 0.3;
  const double rho = p.alpha_c / (2 - p.alpha_c);
  const double expected =
      (-p.k1 * sig(p.eps_c * (s.x1 - y1), rho) - p.k2 * sig(s.x2 - y2, p.alpha_c)) /
      std::pow(p.eps_c, 3);
  const CorrectorState d = c.derivative(s, y1, y2);
  EXPECT_DOUBLE_EQ(d.x1, s.x2);
  EXPECT_NEAR(d.x2, expected, 1e-13 * std::fabs(expected));
}

TEST(Observer, DerivativeIsEquation14) {
  const ObserverParams p{20.0, 4.0, 0.6, 0.9};
  const UncertaintyObserver o(p);
  const ObserverState s{0.7, -0.2};
  const double y2 = 0.1, h = 0.35;
  const double e = s.x3 - y2;
  const double x3dot =
      (p.eps_o * s.x4 - p.k4 * sig(e, (p.alpha_o + 1) / 2) + p.eps_o * h) / p.eps_o;
  const double x4dot = -p.k3 * sig(e, p.alpha_o) / (p.eps_o * p.eps_o);
  const ObserverState d = o.derivative(s, y2, h);
  EXPECT_NEAR(d.x3, x3dot, 1e-13 * std::fabs(x3dot));
  EXPECT_NEAR(d.x4, x4dot, 1e-13 * std::fabs(x4dot));
}

// Time at which max|error| first falls below each threshold, with constant inputs.
struct CrossingTimes {
  double coarse = -1, fine = -1;
};

template <class Step, class Error>
CrossingTimes crossing_times(Step step, Error error, double ts, double t_end, double coarse,
                             double fine) {
  CrossingTimes c;
  for (double t = 0; t < t_end; t += ts) {
    const double e = error();
    if (c.coarse < 0 && e < coarse) c.coarse = t;
    if (c.fine < 0 && e < fine) {
      c.fine = t;
      break;
    }
    step();
  }
  return c;
}

// Finite-time convergence: once near the origin the error collapses (the time from 1e-4 to
// 1e-12 is a small fraction of the time to reach 1e-4), whereas the linear estimator
// (alpha = 1) needs about as long again for every further factor of 1e-4.
TEST(Corrector, ConvergesInFiniteTimeWithoutNoise) {
  auto run = [](double alpha) {
    const SignalCorrector c({2.0, 3.0, alpha, 0.8});
    CorrectorState s{0.0, 0.0};
    const double y1 = 1.0, y2 = 0.0, ts = 1e-3;
    return crossing_times([&] { c.step_semi_implicit(s, y1, y2, ts); },
                          [&] { return std::max(std::fabs(s.x1 - y1), std::fabs(s.x2 - y2)); }, ts,
                          200.0, 1e-4, 1e-12);
  };
  const CrossingTimes fractional = run(0.5);
  const CrossingTimes linear = run(1.0);
  ASSERT_GT(fractional.fine, 0.0) << "did not converge to 1e-12 in 200 s";
  ASSERT_GT(linear.fine, 0.0);
  EXPECT_LT(fractional.fine - fractional.coarse, 0.1 * fractional.coarse);
  EXPECT_GT(linear.fine - linear.coarse, 0.5 * linear.coarse);
}

TEST(Observer, ConvergesInFiniteTimeWithoutNoise) {
  auto run = [](double alpha) {
    const UncertaintyObserver o({20.0, 9.0, alpha, 0.9});
    ObserverState s{0.0, 0.0};
    const double y2 = 1.0, h = 0.0, ts = 1e-3;
    return crossing_times([&] { o.step_semi_implicit(s, y2, h, ts); },
                          [&] { return std::max(std::fabs(s.x3 - y2), std::fabs(s.x4)); }, ts,
                          200.0, 1e-4, 1e-12);
  };
  const CrossingTimes fractional = run(0.6);
  const CrossingTimes linear = run(1.0);
  ASSERT_GT(fractional.fine, 0.0);
  ASSERT_GT(linear.fine, 0.0);
  EXPECT_LT(fractional.fine - fractional.coarse, 0.1 * fractional.coarse);
  EXPECT_GT(linear.fine - linear.coarse, 0.5 * linear.coarse);
}

// With the observer's input y2 = x2 of a plant with constant uncertainty sigma and h = 0 held
// exactly (y2 is then linear in t), xh4 settles on sigma: the ramp is a fixed point of the
// discrete observer (xh3 - y2 constant, xh4 = sigma), so the estimate is exact to rounding.
TEST(Observer, EstimatesAConstantUncertainty) {
  const UncertaintyObserver o({20.0, 9.0, 0.6, 0.9});
  const double sigma = 0.8, ts = 1e-3;
  for (auto d : {Discretisation::kForwardEuler, Discretisation::kSemiImplicit}) {
    ObserverState s;
    for (int k = 0; k < 20000; ++k) o.step(s, sigma * k * ts, 0.0, ts, d);
    EXPECT_NEAR(s.x4, sigma, 1e-9) << to_string(d);
  }
}

// Convergence order. With constant inputs the zero-order hold is exact, so the discrete
// estimator converges to the continuous one at the order of its scheme. The window is chosen
// so no error crosses zero (the right-hand side is smooth there); the test checks that.
struct OrderCase {
  Discretisation method;
  double order;
};

std::string order_case_name(const ::testing::TestParamInfo<OrderCase>& info) {
  std::string name(to_string(info.param.method));
  std::erase(name, '-');
  return name;
}

class CorrectorOrder : public ::testing::TestWithParam<OrderCase> {};

TEST_P(CorrectorOrder, ErrorShrinksAtTheSchemesOrder) {
  const SignalCorrector c({2.0, 3.0, 0.7, 0.8});
  const double y1 = 1.0, y2 = 0.0, t_end = 0.4;
  const CorrectorState start{0.0, 0.9};
  auto solve = [&](Discretisation d, int n) {
    CorrectorState s = start;
    double min_e1 = 1e9, min_e2 = 1e9;
    for (int k = 0; k < n; ++k) {
      c.step(s, y1, y2, t_end / n, d);
      min_e1 = std::min(min_e1, std::fabs(s.x1 - y1));
      min_e2 = std::min(min_e2, std::fabs(s.x2 - y2));
    }
    EXPECT_GT(std::min(min_e1, min_e2), 1e-2) << "an error reached zero: the window is not smooth";
    return s;
  };
  const CorrectorState reference = solve(Discretisation::kRk4, 20000);
  const auto [method, order] = GetParam();
  std::vector<double> errors;
  for (int n : {40, 80, 160}) {
    const CorrectorState s = solve(method, n);
    errors.push_back(std::hypot(s.x1 - reference.x1, s.x2 - reference.x2));
  }
  for (std::size_t i = 1; i < errors.size(); ++i) {
    const double observed = std::log2(errors[i - 1] / errors[i]);
    EXPECT_NEAR(observed, order, 0.15 * order) << to_string(method) << " at halving " << i;
  }
}

INSTANTIATE_TEST_SUITE_P(AllDiscretisations, CorrectorOrder,
                         ::testing::Values(OrderCase{Discretisation::kForwardEuler, 1.0},
                                           OrderCase{Discretisation::kRk4, 4.0},
                                           OrderCase{Discretisation::kSemiImplicit, 1.0}),
                         order_case_name);

class ObserverOrder : public ::testing::TestWithParam<OrderCase> {};

TEST_P(ObserverOrder, ErrorShrinksAtTheSchemesOrder) {
  const UncertaintyObserver o({20.0, 9.0, 0.6, 0.9});
  const double y2 = 1.0, h = 0.3, t_end = 0.1;
  const ObserverState start{0.0, 0.0};
  auto solve = [&](Discretisation d, int n) {
    ObserverState s = start;
    double min_e = 1e9;
    for (int k = 0; k < n; ++k) {
      o.step(s, y2, h, t_end / n, d);
      min_e = std::min(min_e, std::fabs(s.x3 - y2));
    }
    EXPECT_GT(min_e, 1e-2) << "the error reached zero: the window is not smooth";
    return s;
  };
  const ObserverState reference = solve(Discretisation::kRk4, 20000);
  const auto [method, order] = GetParam();
  std::vector<double> errors;
  for (int n : {40, 80, 160}) {
    const ObserverState s = solve(method, n);
    errors.push_back(std::hypot(s.x3 - reference.x3, s.x4 - reference.x4));
  }
  for (std::size_t i = 1; i < errors.size(); ++i) {
    const double observed = std::log2(errors[i - 1] / errors[i]);
    EXPECT_NEAR(observed, order, 0.15 * order) << to_string(method) << " at halving " << i;
  }
}

INSTANTIATE_TEST_SUITE_P(AllDiscretisations, ObserverOrder,
                         ::testing::Values(OrderCase{Discretisation::kForwardEuler, 1.0},
                                           OrderCase{Discretisation::kRk4, 4.0},
                                           OrderCase{Discretisation::kSemiImplicit, 1.0}),
                         order_case_name);

// Peak-to-peak of f over the last `tail` steps of `steps` steps.
template <class Step, class F>
double residual_band(Step step, F f, int steps, int tail) {
  double lo = 1e300, hi = -1e300;
  for (int k = 0; k < steps; ++k) {
    step();
    if (k >= steps - tail) {
      lo = std::min(lo, f());
      hi = std::max(hi, f());
    }
  }
  return hi - lo;
}

// The paper's corrector at Ts = 10 ms: forward Euler settles into a limit cycle around zero
// velocity error (the fractional term's local gain is unbounded there); the semi-implicit step
// lands on the fixed point.
TEST(Chatter, SemiImplicitChattersFarLessThanForwardEulerInTheCorrector) {
  const SignalCorrector c({1.0, 30.0, 0.1, 1.0 / 1.2});
  const double ts = 0.01, y1 = 0.5, y2 = 0.2;
  auto band = [&](Discretisation d) {
    CorrectorState s{0.0, 0.0};
    return residual_band([&] { c.step(s, y1, y2, ts, d); }, [&] { return s.x2 - y2; }, 1000, 200);
  };
  const double euler = band(Discretisation::kForwardEuler);
  const double semi_implicit = band(Discretisation::kSemiImplicit);
  EXPECT_GT(euler, 1e-2) << "forward Euler was expected to chatter at this Ts";
  EXPECT_LT(semi_implicit, 1e-6 * euler);
}

TEST(Chatter, SemiImplicitChattersFarLessThanForwardEulerInTheObserver) {
  // The paper's observer at Ts = 50 ms. (With a smaller alpha_o the semi-implicit residual is
  // set by the rounding of xh3 - y2 in double precision, amplified by |e|^alpha_o: about 1e-5
  // for alpha_o = 0.2 at Ts = 20 ms, still 3e-5 of forward Euler's band.)
  const UncertaintyObserver o({20.0, 4.0, 0.6, 1.0 / 1.1});
  const double ts = 0.05, y2 = 0.4, h = 0.0;
  auto band = [&](Discretisation d) {
    ObserverState s{0.0, 0.0};
    return residual_band([&] { o.step(s, y2, h, ts, d); }, [&] { return s.x4; }, 2000, 200);
  };
  const double euler = band(Discretisation::kForwardEuler);
  const double semi_implicit = band(Discretisation::kSemiImplicit);
  EXPECT_GT(euler, 1e-3) << "forward Euler was expected to chatter at this Ts";
  EXPECT_LT(semi_implicit, 1e-6 * euler);
}

// Forward Euler's chatter band (docs/theory.md): the scalar map e -> e - Ts c2 sig(e, alpha_c)
// has the period-2 orbit +-e* with e* = (Ts c2 / 2)^(1/(1 - alpha_c)); the corrector's velocity
// error settles on it, so its peak-to-peak is 2 e*. Measured within 1% for the paper's corrector
// at Ts = 5, 10 and 20 ms (the position term shifts the orbit's centre, not its width).
TEST(Chatter, ForwardEulerBandIsThePeriodTwoOrbitOfTheVelocityTerm) {
  const SignalCorrector c({1.0, 30.0, 0.1, 1.0 / 1.2});
  for (double ts : {0.005, 0.01, 0.02}) {
    CorrectorState s{0.0, 0.0};
    const double band = residual_band([&] { c.step_forward_euler(s, 0.5, 0.2, ts); },
                                      [&] { return s.x2 - 0.2; }, 2000, 200);
    const double e_star = std::pow(ts * c.c2() / 2.0, 1.0 / (1.0 - 0.1));
    EXPECT_NEAR(band, 2.0 * e_star, 0.03 * 2.0 * e_star) << "Ts = " << ts;
  }
}

// The corrector's slow manifold (docs/theory.md): once the velocity error has settled,
// c2 sig(e2, alpha_c) balances -c1 sig(e1, rho), so the position error decays as
//   e1' = -(c1/c2)^(1/alpha_c) sig(e1, rho/alpha_c),   rho/alpha_c = 1/(2 - alpha_c).
// With noise-free, constant measurements the measured rate agrees within 2% (time-scale
// separation is only approximate at alpha_c = 0.7).
TEST(Corrector, PositionErrorFollowsTheSlowManifold) {
  for (double alpha : {0.3, 0.5, 0.7}) {
    const SignalCorrector c({1.0, 3.0, alpha, 0.8});
    CorrectorState s{0.0, 0.0};
    const double ts = 1e-4, y1 = 1.0;
    for (int k = 0; k < 20000; ++k) c.step_rk4(s, y1, 0.0, ts);  // 2 s: past the fast transient
    const double e1 = s.x1 - y1;
    const double x1_before = s.x1;
    for (int k = 0; k < 1000; ++k) c.step_rk4(s, y1, 0.0, ts);
    const double rate = (s.x1 - x1_before) / (1000 * ts);
    const double predicted =
        std::pow(c.c1() / c.c2() * std::pow(std::fabs(e1), c.rho()), 1.0 / alpha);
    EXPECT_NEAR(rate, predicted, 0.02 * predicted) << "alpha_c = " << alpha;
  }
}

// The semi-implicit step is well posed for any Ts: one-second steps (a hundred times the
// flight rate) land on the measurement without overshoot, and the observer's xh4 on zero.
TEST(SemiImplicit, IsStableForLargeSteps) {
  const SignalCorrector c({1.0, 3.0, 0.5, 0.8});
  CorrectorState s{0.0, 0.0};
  for (int k = 0; k < 200; ++k) {
    c.step_semi_implicit(s, 3.0, 0.0, 1.0);
    ASSERT_TRUE(std::isfinite(s.x1) && std::isfinite(s.x2));
    ASSERT_LE(s.x1, 3.0 + 1e-12) << "overshoot at step " << k;
  }
  EXPECT_NEAR(s.x1, 3.0, 1e-6);
  EXPECT_NEAR(s.x2, 0.0, 1e-6);
  const UncertaintyObserver o({20.0, 4.0, 0.6, 1.0 / 1.1});
  ObserverState q{0.0, 0.0};
  for (int k = 0; k < 50; ++k) {
    o.step_semi_implicit(q, 2.0, 0.0, 1.0);
    ASSERT_TRUE(std::isfinite(q.x3) && std::isfinite(q.x4));
  }
  EXPECT_NEAR(q.x3, 2.0, 1e-9);
  EXPECT_NEAR(q.x4, 0.0, 1e-9);
  // Absurd steps stay sane: xh4 is taken from the equation the root satisfies.
  ObserverState big{0.5, 0.2};
  o.step_semi_implicit(big, 1.0, 0.0, 1e6);
  EXPECT_NEAR(big.x3, 1.0, 1e-9);
  EXPECT_LT(std::fabs(big.x4), 1e-5);
}

// Regression (review of the foundation work): the observer's xh4 was recomputed from
// |e|^alpha_o of the root, whose last-ulp error the small power amplified into chatter.
TEST(SemiImplicit, ObserverHasNoChatterForSmallAlpha) {
  for (double alpha : {0.001, 0.01, 0.05, 0.2}) {
    const UncertaintyObserver o({20.0, 4.0, alpha, 1.0 / 1.1});
    ObserverState s{0.0, 0.0};
    const double band = residual_band([&] { o.step_semi_implicit(s, 0.4, 0.0, 0.01); },
                                      [&] { return s.x4; }, 4000, 200);
    EXPECT_LT(band, 1e-12) << "alpha_o = " << alpha;
  }
}

// A NaN or infinite input cannot give a finite estimate: the semi-implicit steps pass it on
// (as the explicit ones do) instead of inventing a value.
TEST(SemiImplicit, NonFiniteInputsPropagate) {
  const SignalCorrector c({1.0, 30.0, 0.1, 1.0 / 1.2});
  const UncertaintyObserver o({20.0, 4.0, 0.6, 1.0 / 1.1});
  const double nan = std::nan(""), inf = std::numeric_limits<double>::infinity();
  for (auto [y1, y2] : {std::pair{nan, 0.0}, {0.0, nan}, {inf, 0.0}}) {
    CorrectorState s{0.0, 0.0};
    c.step_semi_implicit(s, y1, y2, 0.01);
    EXPECT_TRUE(std::isnan(s.x1) && std::isnan(s.x2)) << y1 << ", " << y2;
  }
  for (auto [y2, h] : {std::pair{nan, 0.0}, {0.0, nan}, {inf, 0.0}}) {
    ObserverState s{0.0, 0.0};
    o.step_semi_implicit(s, y2, h, 0.01);
    EXPECT_TRUE(std::isnan(s.x3) && std::isnan(s.x4)) << y2 << ", " << h;
  }
  ObserverState bad{nan, 0.0};
  o.step_semi_implicit(bad, 1.0, 0.0, 0.01);
  EXPECT_TRUE(std::isnan(bad.x3));
}

// The steps of several channels at once are each channel's own, to the bit: seven channels
// (more than one group), parameters of their own, a correctors' period that is not the step's,
// noisy inputs over many steps and a channel fed a NaN.
TEST(SemiImplicit, ChannelsSteppedTogetherAreSteppedAlone) {
  const double ts = 0.01;
  std::vector<SignalCorrector> correctors;
  std::vector<UncertaintyObserver> observers;
  for (int i = 0; i < 7; ++i) {
    const double alpha_c = 0.05 + 0.13 * i;
    correctors.emplace_back(CorrectorParams{1.0 + i, 30.0 / (1 + i), alpha_c, 0.8},
                            i == 3 ? 2.0 * ts : ts);
    observers.emplace_back(ObserverParams{20.0, 4.0 + i, 0.1 + 0.12 * i, 0.9});
  }
  std::vector<CorrectorState> c(7), c_alone(7);
  std::vector<ObserverState> o(7), o_alone(7);
  std::vector<double> y1(7), y2(7), h(7);
  for (int k = 0; k < 500; ++k) {
    for (std::size_t i = 0; i < 7; ++i) {
      const double t = ts * k + 0.37 * static_cast<double>(i);
      y1[i] = std::sin(t) + 0.3 * std::sin(97.0 * t);
      y2[i] = std::cos(t) + 0.05 * std::sin(131.0 * t);
      h[i] = 0.2 * std::sin(3.0 * t);
    }
    if (k == 250) y1[5] = std::nan("");
    step_semi_implicit(correctors, observers, c, o, y1, y2, h, ts);
    for (std::size_t i = 0; i < 7; ++i) {
      correctors[i].step_semi_implicit(c_alone[i], y1[i], y2[i], ts);
      observers[i].step_semi_implicit(o_alone[i], y2[i], h[i], ts);
      // Bit for bit (NaN included: then both are NaN).
      ASSERT_EQ(std::bit_cast<std::uint64_t>(c[i].x1), std::bit_cast<std::uint64_t>(c_alone[i].x1))
          << "step " << k << ", channel " << i;
      ASSERT_EQ(std::bit_cast<std::uint64_t>(c[i].x2), std::bit_cast<std::uint64_t>(c_alone[i].x2));
      ASSERT_EQ(std::bit_cast<std::uint64_t>(o[i].x3), std::bit_cast<std::uint64_t>(o_alone[i].x3));
      ASSERT_EQ(std::bit_cast<std::uint64_t>(o[i].x4), std::bit_cast<std::uint64_t>(o_alone[i].x4));
    }
  }
  EXPECT_TRUE(std::isnan(c[5].x1));
  EXPECT_TRUE(std::isfinite(c[4].x1) && std::isfinite(o[6].x4));
}

TEST(Params, DerivedGainsMustBeFinite) {
  std::string why;
  EXPECT_FALSE((CorrectorParams{1.0, 30.0, 0.1, 1e-120}).is_valid(&why));
  EXPECT_NE(why.find("eps_c"), std::string::npos) << why;
  EXPECT_FALSE((ObserverParams{20.0, 4.0, 0.6, 1e-170}).is_valid(&why));
  EXPECT_NE(why.find("eps_o"), std::string::npos) << why;
}

}  // namespace
}  // namespace decotune
