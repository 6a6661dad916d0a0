// The rule checks on hand-built sets that pass and fail each rule, and the discrete-time chatter
// prediction against the simulated discrete corrector over a grid of Ts and alpha.
#include "decotune/analysis/rules.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <optional>
#include <string>
#include <variant>

#include "decotune/analysis/discrete.hpp"
#include "decotune/analysis/quasi_linear.hpp"
#include "decotune/engine/signals.hpp"
#include "decotune/engine/simulator.hpp"
#include "decotune/engine/uncertain.hpp"
#include "decotune/presets/presets.hpp"

namespace decotune::analysis {
namespace {

// By value: callers pass the temporary rules_of(...) returns, which a reference would outlive.
Rule find(const std::vector<Rule>& rules, const std::string& id) {
  const auto it =
      std::find_if(rules.begin(), rules.end(), [&](const Rule& r) { return r.id == id; });
  if (it == rules.end()) throw std::runtime_error("no rule " + id);
  return *it;
}

// A set that passes every rule: well damped, narrow band, semi-implicit.
ChannelEstimators good() { return {{1.0, 30.0, 0.5, 0.8}, {4.0, 5.0, 0.6, 0.9}}; }

RuleContext quiet() {
  RuleContext c;
  c.l_d = 5.0;
  c.l_p = 0.5;
  c.position_noise_std = 0.5;
  c.position_rate_hz = 10.0;
  c.velocity_noise_std = 0.01;
  c.velocity_rate_hz = 100.0;
  return c;
}

std::vector<Rule> rules_of(const ChannelEstimators& e,
                           Discretisation d = Discretisation::kSemiImplicit, double ts = 0.01,
                           DesignTolerances tol = {}) {
  return check_channel(e, Channel::kX, d, ts, tol, quiet());
}

TEST(Rules, AGoodSetPassesEveryRule) {
  for (const Rule& r : rules_of(good())) {
    EXPECT_TRUE(r.passed) << r.id << ": " << r.value << " " << r.relation << " " << r.threshold;
    EXPECT_FALSE(r.equation.empty()) << r.id;
    EXPECT_FALSE(r.hint.empty()) << r.id;
  }
}

TEST(Rules, RangesAndHurwitzAreErrors) {
  ChannelEstimators e = good();
  e.corrector.k1 = 0.0;
  e.observer.alpha_o = 1.0;
  e.observer.eps_o = 1.2;
  const auto rules = rules_of(e);
  for (const char* id : {"corrector.range.k1", "corrector.hurwitz", "observer.range.alpha_o.upper",
                         "observer.range.eps_o.upper"}) {
    const Rule r = find(rules, id);
    EXPECT_FALSE(r.passed) << id;
    EXPECT_EQ(r.severity, Severity::kError) << id;
  }
  CheckReport report{rules};
  EXPECT_FALSE(report.passed());
}

TEST(Rules, NoOscillationIsTheInequalityOfSection43) {
  ChannelEstimators e = good();
  // k2^2 >= 4 eps^(4 alpha) k1: with eps = 0.8, alpha = 0.5, k1 = 1 the bound on k2 is
  // 2 * 0.8 = 1.6.
  e.corrector.k2 = 1.61;
  EXPECT_TRUE(find(rules_of(e), "corrector.no_oscillation").passed);
  e.corrector.k2 = 1.59;
  const Rule r = find(rules_of(e), "corrector.no_oscillation");
  EXPECT_FALSE(r.passed);
  EXPECT_EQ(r.severity, Severity::kWarning);
  EXPECT_NEAR(r.threshold, 2 * std::pow(0.8, 1.0) * std::sqrt(1.0), 1e-12);
  // k4^2 >= 4 k3: the paper's own observer (k3 = 20, k4 = 4) fails it.
  e = good();
  e.observer.k3 = 20.0;
  e.observer.k4 = 4.0;
  EXPECT_FALSE(find(rules_of(e), "observer.no_oscillation").passed);
  CheckReport report{rules_of(e)};
  EXPECT_TRUE(report.passed()) << "a warning does not fail the check";
  EXPECT_FALSE(report.passed_strict());
}

TEST(Rules, SensingErrorIsEquation62) {
  ChannelEstimators e = good();
  const double rho = 0.5 / 1.5;
  const double delta = std::pow(2.0, 1 - rho) * 1.0 * std::pow(5.0, rho) + 0.5;
  const Rule r = find(rules_of(e), "corrector.sensing_error");
  EXPECT_NEAR(r.value, delta, 1e-12);
  DesignTolerances tight;
  tight.sensing_error_max = delta - 1e-9;
  EXPECT_FALSE(
      find(rules_of(e, Discretisation::kSemiImplicit, 0.01, tight), "corrector.sensing_error")
          .passed);
}

// L_p of eq. (62) bounds the acceleration x2' = h + sigma (the appendix's e2' = xh2' - x2'). On
// gps-large-error h is 0.2 sin, sigma two sines of 0.3/2.01 and 0.2/2.01 plus a random term of 16
// sines of amplitude 0.05 sqrt(2/16): L_p = 0.2 + 0.1493 + 0.0995 + 0.05 sqrt(32) = 0.7316 m/s^2,
// and the section 6 set (k1 = 1, rho = 0.1/1.9) gives delta_c = 2^(1-rho) 20^rho + L_p = 2.989.
// The acceleration of the scenario's runs never exceeds L_p, whatever the seed.
TEST(Rules, SensingErrorOnGpsLargeErrorIsTheClosedForm) {
  const presets::Preset paper = presets::load_preset("paper");
  const auto s = std::get<DoubleIntegratorScenario>(presets::load_scenario("gps-large-error"));
  const RuleContext ctx = rule_context(s);
  const double l_p = 0.2 + 0.3 / 2.01 + 0.2 / 2.01 + 0.05 * std::sqrt(32.0);
  EXPECT_NEAR(ctx.l_p, l_p, 1e-12);
  const double rho = 0.1 / 1.9;
  const double delta_c = std::pow(2.0, 1.0 - rho) * std::pow(20.0, rho) + l_p;
  const Rule r = find(
      check_channel(paper.estimators[Channel::kX], Channel::kX, paper.estimators.discretisation,
                    paper.estimators.sample_period_s, paper.tolerances, ctx),
      "corrector.sensing_error");
  EXPECT_NEAR(r.value, delta_c, 1e-12);
  EXPECT_NEAR(r.value, 2.989, 5e-4);
  for (std::uint64_t seed : {1u, 2u, 3u}) {
    const Signal h(s.known_input, Rng(seed)), sigma(s.uncertainty, Rng(seed + 100));
    double peak = 0.0;
    for (double t = 0.0; t <= s.duration_s; t += 0.001)
      peak = std::max(peak, std::fabs(h(t) + sigma(t)));
    EXPECT_LE(peak, ctx.l_p) << "seed " << seed;
  }
}

// A scenario's L_d, L_p and noise are in its channel's unit: on gps-large-error (channel x, m)
// the three scenario rules are evaluated on x, y, z and left out on psi, theta, phi, and the
// report says so; a scenario on theta (rad) the other way round; a context built by hand (no
// scenario channel) keeps them everywhere.
TEST(Rules, ScenarioRulesOnlyOnChannelsOfTheScenariosKind) {
  const presets::Preset paper = presets::load_preset("paper");
  auto s = std::get<DoubleIntegratorScenario>(presets::load_scenario("gps-large-error"));
  const auto count = [](const CheckReport& r, Channel c, std::string_view id) {
    return std::count_if(r.rules.begin(), r.rules.end(),
                         [&](const Rule& x) { return x.channel == c && x.id == id; });
  };
  for (Channel scenario_channel : {Channel::kX, Channel::kTheta}) {
    s.channel = scenario_channel;
    const RuleContext ctx = rule_context(s);
    ASSERT_EQ(ctx.scenario_channel, scenario_channel);
    const CheckReport report = check(paper.estimators, paper.tolerances, ctx);
    std::vector<Channel> left;
    for (const LeftOutRules& l : report.left_out) {
      left.push_back(l.channel);
      EXPECT_EQ(l.rule_ids,
                (std::vector<std::string>(kScenarioRuleIds.begin(), kScenarioRuleIds.end())));
      const bool angle = is_angular(scenario_channel);
      EXPECT_EQ(l.reason, "the scenario's channel " + std::string(to_string(scenario_channel)) +
                              " is in " + (angle ? "rad" : "m") + ", channel " +
                              std::string(to_string(l.channel)) + " in " + (angle ? "m" : "rad"));
    }
    for (Channel c : kAllChannels) {
      const bool same = is_angular(c) == is_angular(scenario_channel);
      for (std::string_view id : kScenarioRuleIds) {
        EXPECT_EQ(count(report, c, id), same ? 1 : 0) << to_string(c) << " " << id;
      }
      EXPECT_EQ(count(report, c, "corrector.hurwitz"), 1) << to_string(c);
      EXPECT_EQ(std::count(left.begin(), left.end(), c), same ? 0 : 1) << to_string(c);
      EXPECT_EQ(scenario_rules_apply(c, ctx), same);
    }
    EXPECT_EQ(report.rules.size(), 6u * 21u - 3u * 3u);
  }
  const CheckReport any = check(paper.estimators, paper.tolerances, quiet());
  EXPECT_TRUE(any.left_out.empty());
  for (Channel c : kAllChannels) EXPECT_EQ(count(any, c, "corrector.sensing_error"), 1);
}

TEST(Rules, FilteringFailsWhenTheBandIsTooWide) {
  ChannelEstimators e = good();
  e.observer.eps_o = 0.05;  // w_o grows as 1/eps_o: far more radar noise reaches xh4
  EXPECT_FALSE(find(rules_of(e), "observer.filtering").passed);
  e = good();
  e.corrector.k1 = 1e4;  // a stiff pull towards the GPS lets its noise through
  EXPECT_FALSE(find(rules_of(e), "corrector.filtering").passed);
}

TEST(Rules, ChatterFailsForForwardEulerAtTheFlightRate) {
  const ChannelEstimators paper{{1.0, 30.0, 0.1, 1 / 1.2}, {20.0, 4.0, 0.6, 1 / 1.1}};
  const Rule& euler =
      find(rules_of(paper, Discretisation::kForwardEuler, 0.01), "corrector.chatter");
  EXPECT_FALSE(euler.passed);
  EXPECT_NEAR(euler.value, 0.433, 0.001);  // measured; the period-2 orbit predicts 0.446
  EXPECT_TRUE(
      find(rules_of(paper, Discretisation::kSemiImplicit, 0.01), "corrector.chatter").passed);
}

TEST(Rules, ExistenceExponentsOfTheorem41) {
  const ExistenceExponents x = existence_exponents(good(), Channel::kZ);
  EXPECT_DOUBLE_EQ(x.gamma_c_lower_bound, (6 - 3 * 0.5) / 0.5);
  EXPECT_EQ(x.gamma_o_lower_bound, 1.0);
  EXPECT_EQ(x.channel, Channel::kZ);
}

// Regression (review of the analysis work): k2^2 overflowed for huge gains and failed the rule,
// a1 a0 overflowed for tiny eps and passed the filtering rule.
TEST(Rules, HugeAndTinyValuesDoNotOverflowIntoWrongVerdicts) {
  ChannelEstimators e = good();
  e.corrector.k2 = 1e300;
  EXPECT_TRUE(find(rules_of(e), "corrector.no_oscillation").passed);
  // eps_c = 3e-102 makes c1 = 1e271 and c2 = 1e306: the balanced a1 overflows to +inf, the
  // corrector is pinned, and its GPS pull (c1/c2)^(1/alpha_c) = 1e-71 passes nothing: a finite,
  // tiny value, not the NaN of inf * 0.
  e = good();
  e.corrector.eps_c = 3e-102;
  const Rule f = find(rules_of(e), "corrector.filtering");
  EXPECT_TRUE(std::isfinite(f.value));
  EXPECT_LT(f.value, 1e-30);
  EXPECT_TRUE(f.passed);
}

// The noise density follows the rate the estimators read a sensor at: a sensor faster than
// 1/Ts passes as much noise as one at 1/Ts (its samples in between are never read).
TEST(Rules, FilteringUsesTheRateTheEstimatorReadsAt) {
  RuleContext fast = quiet();
  fast.velocity_rate_hz = 1000.0;
  RuleContext at_ts = quiet();
  at_ts.velocity_rate_hz = 100.0;  // = 1 / Ts
  const auto a = check_channel(good(), Channel::kX, Discretisation::kSemiImplicit, 0.01, {}, fast);
  const auto b = check_channel(good(), Channel::kX, Discretisation::kSemiImplicit, 0.01, {}, at_ts);
  EXPECT_DOUBLE_EQ(find(a, "observer.filtering").value, find(b, "observer.filtering").value);
}

// The observer.filtering prediction against simulation: on gps-large-error the radar noise
// dominates the paper observer's uncertainty error, so the simulated RMS error should be the
// predicted passed noise. Measured (seed 1): prediction 0.1227 / 0.0867 / 0.0867 against
// simulation 0.1191 / 0.0847 / 0.0876 for radar rates of 50 / 100 / 1000 Hz at Ts = 10 ms. The
// scenario at its nominal values: the prediction reads them, so the simulation runs them too,
// not seed 1's draw of the radar noise level (uniform in 0.03-0.07 m/s).
TEST(Rules, ObserverFilteringPredictsTheSimulatedUncertaintyError) {
  const presets::Preset paper = presets::load_preset("paper");
  for (double rate : {50.0, 100.0, 1000.0}) {
    auto s = nominal(std::get<DoubleIntegratorScenario>(presets::load_scenario("gps-large-error")));
    s.velocity_sensor.rate_hz = rate;
    const auto rules =
        check_channel(paper.estimators[Channel::kX], Channel::kX, paper.estimators.discretisation,
                      paper.estimators.sample_period_s, paper.tolerances, rule_context(s));
    const double predicted = find(rules, "observer.filtering").value;
    const double simulated =
        simulate(s, paper.estimators, {.seed = 1}).metrics.uncertainty_error.rms();
    EXPECT_NEAR(simulated / predicted, 1.0, 0.05) << "radar at " << rate << " Hz";
  }
}

TEST(Rules, EveryChannelIsChecked) {
  EstimatorSet set;
  for (auto& c : set.channels) c = good();
  set[Channel::kTheta].corrector.k2 = -1.0;
  const CheckReport report = check(set, {}, quiet());
  int failed_theta = 0, failed_other = 0;
  for (const Rule& r : report.rules) {
    if (!r.passed) ++(r.channel == Channel::kTheta ? failed_theta : failed_other);
  }
  EXPECT_GT(failed_theta, 0);
  EXPECT_EQ(failed_other, 0);
  EXPECT_FALSE(report.passed());
}

// Forward Euler's period-2 prediction against the simulated discrete corrector over a grid of
// Ts and alpha_c. The simulated band is narrower than the scalar orbit of the velocity term by
// the position term's share: measured 2.98% (alpha_c = 0.1), 2.30% (0.3), 1.68% (0.5), the same
// at every Ts, as homogeneity says it must be. The bound is 4%.
TEST(Chatter, PeriodTwoPredictionMatchesTheDiscreteCorrector) {
  for (double alpha : {0.1, 0.3, 0.5}) {
    double first_ratio = 0.0;
    for (double ts : {0.005, 0.01, 0.02}) {
      const ChatterBand band =
          corrector_chatter({1.0, 30.0, alpha, 1 / 1.2}, Discretisation::kForwardEuler, ts);
      ASSERT_TRUE(band.predicted.has_value());
      const double ratio = band.simulated / *band.predicted;
      EXPECT_NEAR(ratio, 1.0, 0.04) << "alpha_c = " << alpha << ", Ts = " << ts;
      if (first_ratio == 0.0) first_ratio = ratio;
      EXPECT_NEAR(ratio, first_ratio, 1e-6) << "homogeneity: the ratio may not depend on Ts";
    }
  }
}

// The describing-function boundary: below A* the quasi-linear step's multiplier leaves the unit
// circle (|1 - Ts g| for Euler, |R(-Ts g)| for RK4), never for the semi-implicit step.
TEST(Chatter, QuasiLinearMultiplierCrossesOneAtTheBoundary) {
  const double c = 51.84, a = 0.1, ts = 0.01;
  for (auto scheme : {Discretisation::kForwardEuler, Discretisation::kRk4}) {
    const double boundary = quasi_linear_boundary(scheme, c, a, ts);
    ASSERT_GT(boundary, 0.0);
    EXPECT_NEAR(std::fabs(quasi_linear_multiplier(scheme, c, a, ts, boundary)), 1.0, 1e-9);
    EXPECT_LT(std::fabs(quasi_linear_multiplier(scheme, c, a, ts, 1.01 * boundary)), 1.0);
    EXPECT_GT(std::fabs(quasi_linear_multiplier(scheme, c, a, ts, 0.99 * boundary)), 1.0);
  }
  EXPECT_EQ(quasi_linear_boundary(Discretisation::kSemiImplicit, c, a, ts), 0.0);
  for (double amplitude : {1e-12, 1e-3, 1.0}) {
    EXPECT_LT(quasi_linear_multiplier(Discretisation::kSemiImplicit, c, a, ts, amplitude), 1.0);
  }
}

// How good the describing function is at this: for forward Euler its band 2 A* is wider than
// the discrete corrector's by a constant factor (measured 0.767, 0.781, 0.794 for alpha_c =
// 0.1, 0.3, 0.5; A*/e* = Omega(alpha)^(1/(1-alpha)), less the position term's 2-3%); for RK4
// the corrector at rest does not oscillate but holds a false equilibrium, and 2 A* overstates
// its band 2 max|e2| by a factor of 2.2 to 2.8.
TEST(Chatter, QuasiLinearBoundaryAgainstTheDiscreteCorrector) {
  for (double alpha : {0.1, 0.3, 0.5}) {
    for (double ts : {0.005, 0.01, 0.02}) {
      const CorrectorParams p{1.0, 30.0, alpha, 1 / 1.2};
      const ChatterBand euler = corrector_chatter(p, Discretisation::kForwardEuler, ts);
      const double ratio = euler.simulated / euler.quasi_linear;
      EXPECT_GT(ratio, 0.75) << alpha << " " << ts;
      EXPECT_LT(ratio, 0.80) << alpha << " " << ts;
      const ChatterBand rk4 = corrector_chatter(p, Discretisation::kRk4, ts);
      EXPECT_GT(rk4.quasi_linear, 0.02);
      // RK4 has no oscillating band (its peak-to-peak is below 1e-3 of 2 A*), but it sits on a
      // false equilibrium 0.36 (alpha_c = 0.1), 0.39 (0.3), 0.45 (0.5) times 2 A* wide.
      EXPECT_LT(rk4.peak_to_peak, 1e-3 * rk4.quasi_linear);
      const double rk4_ratio = rk4.simulated / rk4.quasi_linear;
      EXPECT_GT(rk4_ratio, 0.34) << alpha << " " << ts;
      EXPECT_LT(rk4_ratio, 0.47) << alpha << " " << ts;
    }
  }
}

// The observer's 2x2 quasi-linear step against the discrete observer, over alpha_o in {0.3,
// 0.6} and Ts in {10, 20, 50} ms (k3 = 20, k4 = 4, eps_o = 1/1.1). Measured band / (2 A*):
// forward Euler 0.740 (alpha_o = 0.3), 1.028 (0.6); RK4 0.167, 0.472; the same at every Ts.
// The semi-implicit step is stable at every amplitude and its band is zero.
TEST(Chatter, ObserverQuasiLinearBoundaryAgainstTheDiscreteObserver) {
  const struct {
    double alpha;
    Discretisation scheme;
    double lo, hi;
  } cases[] = {{0.3, Discretisation::kForwardEuler, 0.7, 0.78},
               {0.6, Discretisation::kForwardEuler, 0.95, 1.1},
               {0.3, Discretisation::kRk4, 0.12, 0.22},
               {0.6, Discretisation::kRk4, 0.4, 0.55}};
  for (const auto& c : cases) {
    double first = 0.0;
    for (double ts : {0.01, 0.02, 0.05}) {
      const ObserverParams p{20.0, 4.0, c.alpha, 1 / 1.1};
      const double ratio = observer_chatter(p, c.scheme, ts) /
                           (2.0 * observer_quasi_linear_boundary(p, c.scheme, ts));
      EXPECT_GT(ratio, c.lo) << c.alpha << " " << to_string(c.scheme) << " " << ts;
      EXPECT_LT(ratio, c.hi) << c.alpha << " " << to_string(c.scheme) << " " << ts;
      if (first == 0.0) first = ratio;
      EXPECT_NEAR(ratio, first, 1e-3 * first) << "homogeneity";
    }
  }
  const ObserverParams paper{20.0, 4.0, 0.6, 1 / 1.1};
  EXPECT_EQ(observer_quasi_linear_boundary(paper, Discretisation::kSemiImplicit, 0.05), 0.0);
  EXPECT_EQ(observer_chatter(paper, Discretisation::kSemiImplicit, 0.05), 0.0);
  EXPECT_LT(observer_spectral_radius(paper, Discretisation::kSemiImplicit, 0.05, 1e-9), 1.0);
}

// Regression (review of the analysis work): started at a fixed 1 m/s, the estimators had not
// settled after the fixed step count at short Ts, and the rule reported the transient as
// chatter of the semi-implicit scheme. Started at a multiple of the natural amplitude they
// settle in a Ts-independent number of steps.
TEST(Chatter, ShortSamplePeriodsMeasureTheSettledBand) {
  const CorrectorParams c{1.0, 30.0, 0.1, 1 / 1.2};
  const ObserverParams o{20.0, 4.0, 0.6, 1 / 1.1};
  for (double ts : {2e-6, 1e-4}) {
    EXPECT_LT(corrector_chatter(c, Discretisation::kSemiImplicit, ts).simulated, 1e-12) << ts;
    EXPECT_LT(observer_chatter(o, Discretisation::kSemiImplicit, ts), 1e-12) << ts;
    const ChatterBand euler = corrector_chatter(c, Discretisation::kForwardEuler, ts);
    EXPECT_NEAR(euler.simulated / *euler.predicted, 0.9702, 1e-3) << ts;
  }
}

// The corrector's 2x2 quasi-linear step at the balanced amplitudes: the semi-implicit one never
// expands (its slow eigenvalue 1/(1 + Ts a0/a1) is 1 - 1e-17 for the paper's set, which rounds to
// 1); forward Euler's, whose balanced velocity gain a1 = 4e14 at every amplitude puts Ts a1 far
// beyond 2, expands at every amplitude: the quasi-linear view of its chatter. A well-damped
// set (zeta = 2.5 balanced) contracts under both at large amplitudes.
TEST(Chatter, CorrectorStepSpectralRadiusAgainstAmplitude) {
  const CorrectorParams p{1.0, 30.0, 0.1, 1 / 1.2};
  for (double a : {1e-8, 1e-4, 1.0, 10.0}) {
    EXPECT_LE(corrector_spectral_radius(p, Discretisation::kSemiImplicit, 0.01, a), 1.0) << a;
    EXPECT_GT(corrector_spectral_radius(p, Discretisation::kForwardEuler, 0.01, a), 1.0) << a;
  }
  const CorrectorParams damped{0.5, 2.0, 0.8, 0.9};
  for (double a : {1.0, 10.0}) {
    EXPECT_LT(corrector_spectral_radius(damped, Discretisation::kSemiImplicit, 0.01, a), 1.0);
    EXPECT_LT(corrector_spectral_radius(damped, Discretisation::kForwardEuler, 0.01, a), 1.0);
  }
  EXPECT_GT(corrector_spectral_radius(damped, Discretisation::kForwardEuler, 0.01, 1e-12), 1.0);
}

// Semi-implicit: no orbit and no band. RK4: no peak-to-peak (1.4e-17), but a false equilibrium
// at xh2 - y2 = 0.0704 m/s, so its band 2 max|e2| is 0.141 m/s, a third of forward Euler's
// 0.433 (docs/theory.md 4.1).
TEST(Chatter, SemiImplicitHasNoBandAndRk4SitsOnItsFalseEquilibrium) {
  const CorrectorParams p{1.0, 30.0, 0.1, 1 / 1.2};
  const ChatterBand si = corrector_chatter(p, Discretisation::kSemiImplicit, 0.01);
  EXPECT_FALSE(si.predicted.has_value());
  EXPECT_FALSE(si.orbit_band.has_value());
  EXPECT_TRUE(si.orbits.empty());
  EXPECT_LT(si.simulated, 1e-12);
  const ChatterBand rk4 = corrector_chatter(p, Discretisation::kRk4, 0.01);
  const ChatterBand euler = corrector_chatter(p, Discretisation::kForwardEuler, 0.01);
  EXPECT_LT(rk4.peak_to_peak, 1e-15);
  EXPECT_NEAR(rk4.simulated, 0.1409, 5e-4);
  ASSERT_TRUE(rk4.orbit_band.has_value());
  EXPECT_NEAR(*rk4.orbit_band, 2 * 0.07379, 1e-4);
  EXPECT_TRUE(rk4.orbit_false_equilibrium);
  EXPECT_NEAR(euler.simulated, 0.433, 0.001);
  EXPECT_NEAR(euler.peak_to_peak, euler.simulated, 1e-6);  // the symmetric orbit +-lambda
}

// firmware.step_time: only when a flight computer is named; the worst six-channel step from the
// proved bound and the target's measured costs against 80 % of Ts.
TEST(Rules, StepTimeOnTheTargetAgainstTs) {
  const presets::Preset paper = presets::load_preset("paper");
  const RuleContext ctx =
      rule_context(std::get<DoubleIntegratorScenario>(presets::load_scenario("gps-large-error")));
  auto step_rule = [&](const EstimatorSet& set, const TargetTiming* target) {
    const CheckReport report = check(set, paper.tolerances, ctx, target);
    const auto it = std::find_if(report.rules.begin(), report.rules.end(),
                                 [](const Rule& r) { return r.id == "firmware.step_time"; });
    return it == report.rules.end() ? std::optional<Rule>() : std::optional<Rule>(*it);
  };
  EXPECT_FALSE(step_rule(paper.estimators, nullptr));
  // The model: 6 (corrector + observer), each fixed + evaluations x per evaluation + calls x cost.
  const double corrector = kAtmega2560.corrector.semi_implicit.fixed +
                           23 * kAtmega2560.corrector.semi_implicit.per_evaluation +
                           47 * kAtmega2560.pow;
  const double observer = kAtmega2560.observer.semi_implicit.fixed +
                          22 * kAtmega2560.observer.semi_implicit.per_evaluation +
                          23 * (kAtmega2560.pow + kAtmega2560.sqrtf);
  EXPECT_DOUBLE_EQ(six_channel_step_s(kAtmega2560, Discretisation::kSemiImplicit),
                   6 * (corrector + observer) / 16e6);
  const auto semi = step_rule(paper.estimators, &kAtmega2560);
  ASSERT_TRUE(semi);
  EXPECT_DOUBLE_EQ(semi->value, six_channel_step_s(kAtmega2560, Discretisation::kSemiImplicit));
  EXPECT_DOUBLE_EQ(semi->threshold, 0.8 * 0.01);
  EXPECT_EQ(semi->relation, "<=");
  EXPECT_FALSE(semi->passed);
  EXPECT_EQ(semi->severity, Severity::kError);
  // Nothing fits 8 ms on the ATmega2560: forward Euler's worst is above it.
  EXPECT_NE(semi->hint.find("no scheme fits 80 %"), std::string::npos) << semi->hint;
  EstimatorSet euler = paper.estimators;
  euler.discretisation = Discretisation::kForwardEuler;
  const double euler_s = six_channel_step_s(kAtmega2560, Discretisation::kForwardEuler);
  EXPECT_GT(euler_s, 0.008);
  EXPECT_FALSE(step_rule(euler, &kAtmega2560)->passed);
  euler.sample_period_s = 1.25 * euler_s * 1.001;
  EXPECT_TRUE(step_rule(euler, &kAtmega2560)->passed);
  EstimatorSet slow = paper.estimators;
  slow.sample_period_s = 1.25 * six_channel_step_s(kAtmega2560, Discretisation::kSemiImplicit);
  EXPECT_TRUE(step_rule(slow, &kAtmega2560)->passed);
  // The Cortex-M4F at the stated assumption: every scheme fits 8 ms.
  const auto m4 = step_rule(paper.estimators, &kCortexM4f);
  ASSERT_TRUE(m4);
  EXPECT_TRUE(m4->passed) << m4->value;
  EXPECT_NE(m4->equation.find("instructions under QEMU"), std::string::npos);
  EXPECT_EQ(find_target("host"), &kHost);
  EXPECT_EQ(find_target("avr"), nullptr);
}

}  // namespace
}  // namespace decotune::analysis
