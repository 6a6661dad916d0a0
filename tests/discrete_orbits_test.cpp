// Fixed points and periodic orbits of the discretised corrector (docs/theory.md 4.1): the tau
// map T(tau) = tau |g(tau)|^(a-1) against its closed forms, the generic periodic-orbit finder on
// a map with known cycles, the predicted amplitudes against the full 2-D discrete corrector, and
// the chatter rule's verdict on a preset that locks onto a false equilibrium.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "cli.hpp"
#include "cli_support.hpp"
#include "decotune/analysis/discrete.hpp"
#include "decotune/analysis/rules.hpp"
#include "decotune/engine/estimators.hpp"
#include "decotune/engine/sig.hpp"

namespace decotune::analysis {
namespace {

constexpr double kAlphas[] = {0.1, 0.3, 0.5, 0.7, 0.9};
const CorrectorParams kPaper{1.0, 30.0, 0.1, 1 / 1.2};

// One step of e' = -c sig(e, a) by the scheme, written out here apart from the library.
double scalar_step(Discretisation d, double c, double a, double ts, double e) {
  auto f = [&](double x) { return -c * sig(x, a); };
  switch (d) {
    case Discretisation::kForwardEuler:
      return e + ts * f(e);
    case Discretisation::kRk4: {
      const double k1 = f(e), k2 = f(e + 0.5 * ts * k1), k3 = f(e + 0.5 * ts * k2),
                   k4 = f(e + ts * k3);
      return e + ts / 6.0 * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
    }
    case Discretisation::kSemiImplicit:
      break;
  }
  return e;
}

// Forward Euler: g = 1 - tau, so T(tau) = tau |1 - tau|^(a-1) = tau exactly at tau = 2 (g = -1),
// the period-2 orbit +-lambda; T'(2) = 1 + (a-1) 2 / 1 = 2a - 1, inside (-1, 1): attracting. It is
// the only orbit of period 1 to 4 the search finds.
TEST(DiscreteOrbits, ForwardEulerHasOnlyThePeriodTwoOrbitAtTauTwo) {
  for (double a : kAlphas) {
    const std::vector<DiscreteOrbit> orbits = unit_orbits(Discretisation::kForwardEuler, a);
    ASSERT_EQ(orbits.size(), 1u) << a;
    const DiscreteOrbit& o = orbits[0];
    EXPECT_EQ(o.period, 1);
    EXPECT_EQ(o.error_period, 2);
    EXPECT_EQ(o.signs, "+-");
    EXPECT_FALSE(o.false_equilibrium);
    EXPECT_NEAR(o.tau[0], 2.0, 1e-12) << a;
    EXPECT_NEAR(o.g[0], -1.0, 1e-12) << a;
    // Central differences of relative step 1e-6: truncation ~1e-12 times T''', rounding ~1e-10.
    EXPECT_NEAR(o.multiplier, 2.0 * a - 1.0, 1e-7) << a;
    EXPECT_TRUE(o.attracting);
    // Unit scaling: |e| = (Ts c / tau)^(1/(1-a)) with Ts c = 1.
    EXPECT_NEAR(o.max_amplitude, std::pow(0.5, 1.0 / (1.0 - a)), 1e-12);
    EXPECT_DOUBLE_EQ(*period_two_step(Discretisation::kForwardEuler, a), 2.0);
  }
}

// RK4: one fixed point of T, where the step from 1 returns to 1 (g(tau*) = +1, a false
// equilibrium), attracting, at every alpha; no orbit of period 2 to 4 and no period-2 orbit of
// e (g never reaches -1), so period_two_step has none either.
TEST(DiscreteOrbits, Rk4HasAnAttractingFalseEquilibriumWhereTheStepReturnsToOne) {
  const double expected_tau[] = {5.41330, 4.89808, 4.05729, 3.32577, 2.90848};  // measured
  for (std::size_t i = 0; i < std::size(kAlphas); ++i) {
    const double a = kAlphas[i];
    const std::vector<DiscreteOrbit> orbits = unit_orbits(Discretisation::kRk4, a);
    ASSERT_EQ(orbits.size(), 1u) << a;
    const DiscreteOrbit& o = orbits[0];
    EXPECT_EQ(o.period, 1);
    EXPECT_EQ(o.error_period, 1);
    EXPECT_EQ(o.signs, "+");
    EXPECT_TRUE(o.false_equilibrium);
    EXPECT_NEAR(unit_step(Discretisation::kRk4, a, o.tau[0]), 1.0, 1e-12) << a;
    EXPECT_NEAR(o.tau[0], expected_tau[i], 1e-5) << a;
    EXPECT_TRUE(o.attracting) << a << ": multiplier " << o.multiplier;
    EXPECT_FALSE(period_two_step(Discretisation::kRk4, a).has_value()) << a;
  }
  // The multiplier against T itself, one step from tau* (1 + 1e-4): the distance to tau* shrinks
  // by the multiplier, to the second-order term (~1e-4 relative).
  const DiscreteOrbit o = unit_orbits(Discretisation::kRk4, 0.1)[0];
  const double tau = o.tau[0], d = 1e-4 * tau;
  EXPECT_NEAR((tau_map(Discretisation::kRk4, 0.1, tau + d) - tau) / d, o.multiplier, 1e-3);
}

// As a -> 1 the RK4 step becomes linear, g(tau) -> R(-tau) = 1 - tau + tau^2/2 - tau^3/6 +
// tau^4/24, and the false equilibrium tends to where R(-tau) = +1 besides 0, the root of
// tau^3 - 4 tau^2 + 12 tau - 24 = 0 (2.7853, the quasi-linear tau_max of section 4.3): the
// false equilibrium is the nonlinear form of RK4's multiplier leaving the unit circle through +1.
// Measured tau* = 2.7958 at a = 0.99; the gap closes like 1 - a.
TEST(DiscreteOrbits, Rk4FalseEquilibriumTendsToTheLinearStabilityLimit) {
  double lo = 2.0, hi = 3.0;  // p(2) = -16 < 0 < p(3) = 3
  for (int i = 0; i < 200; ++i) {
    const double mid = 0.5 * (lo + hi);
    (mid * mid * mid - 4 * mid * mid + 12 * mid - 24 < 0 ? lo : hi) = mid;
  }
  const double tau_max = 0.5 * (lo + hi);
  EXPECT_NEAR(tau_max, 2.7853, 1e-4);
  const std::vector<DiscreteOrbit> near_one = unit_orbits(Discretisation::kRk4, 0.999);
  ASSERT_EQ(near_one.size(), 1u);
  EXPECT_TRUE(near_one[0].false_equilibrium);
  EXPECT_NEAR(near_one[0].tau[0], tau_max, 2e-3);
  const std::vector<DiscreteOrbit> at_99 = unit_orbits(Discretisation::kRk4, 0.99);
  ASSERT_EQ(at_99.size(), 1u);
  EXPECT_NEAR(at_99[0].tau[0] - tau_max, 0.0105, 1e-3);
}

// Semi-implicit (backward Euler): g in (0, 1) solves g + tau g^a = 1, so T(tau) > tau everywhere:
// no orbit of any period.
TEST(DiscreteOrbits, SemiImplicitHasNone) {
  for (double a : kAlphas) {
    EXPECT_TRUE(unit_orbits(Discretisation::kSemiImplicit, a).empty()) << a;
    for (double tau = 1e-3; tau < 1e3; tau *= 1.37) {
      const double g = unit_step(Discretisation::kSemiImplicit, a, tau);
      ASSERT_GT(g, 0.0);
      ASSERT_LT(g, 1.0);
      EXPECT_NEAR(g + tau * std::pow(g, a), 1.0, 1e-12) << a << " " << tau;
      EXPECT_GT(tau_map(Discretisation::kSemiImplicit, a, tau), tau);
    }
    EXPECT_TRUE(
        corrector_orbits({1.0, 30.0, a, 1 / 1.2}, Discretisation::kSemiImplicit, 0.01).empty());
  }
}

// Where g = 0 the step lands exactly on 0 and T is undefined (+inf): RK4 at alpha = 0.1 dips
// below 0 (min g = -0.043), so T has two poles, and the search steps over them.
TEST(DiscreteOrbits, TauMapIsInfiniteWhereTheStepLandsOnZero) {
  EXPECT_EQ(tau_map(Discretisation::kForwardEuler, 0.5, 1.0),
            std::numeric_limits<double>::infinity());
  double lo = 1.0, hi = 5.0;  // g(1) > 0 > g at its minimum, near tau = 2.5
  double below = 1.0;
  for (double tau = 1.0; tau < 5.0; tau += 1e-3)
    below = std::min(below, unit_step(Discretisation::kRk4, 0.1, tau));
  EXPECT_LT(below, -0.04);
  EXPECT_GT(below, -0.05);
  for (double tau = 1.0; tau < 5.0; tau += 1e-3) {
    if (unit_step(Discretisation::kRk4, 0.1, tau) < 0.0) {
      hi = tau;
      break;
    }
    lo = tau;
  }
  for (int i = 0; i < 100; ++i) {
    const double mid = 0.5 * (lo + hi);
    (unit_step(Discretisation::kRk4, 0.1, mid) > 0.0 ? lo : hi) = mid;
  }
  EXPECT_GT(tau_map(Discretisation::kRk4, 0.1, lo), 1e12);
}

// The generic finder on the logistic map f(x) = r x (1 - x) at r = 3.83, inside the period-3
// window: fixed points 0 and 1 - 1/r (repelling: f' = r, 2 - r), the 2-cycle
// x = (r + 1 +- sqrt((r + 1)(r - 3))) / (2r) (repelling), two 3-cycles born together in a
// saddle-node (one attracting, one repelling), and period-4 cycles (all repelling: the 3-cycle
// is the only attractor). Each cycle is reported once, not once per point or per multiple of
// its period.
TEST(PeriodicOrbits, LogisticMapCyclesAtR383) {
  const double r = 3.83;
  auto f = [r](double x) { return r * x * (1.0 - x); };
  OrbitSearch search;
  search.lo = 0.0;
  search.hi = 1.0;
  search.log_grid = false;
  search.grid_points = 20001;
  search.max_period = 4;
  const std::vector<PeriodicOrbit> orbits = periodic_orbits(f, search);
  std::vector<const PeriodicOrbit*> by_period[5];
  for (const PeriodicOrbit& o : orbits) {
    ASSERT_GE(o.period, 1);
    ASSERT_LE(o.period, 4);
    by_period[o.period].push_back(&o);
    // Each point maps to the next and the last back to the first.
    for (int k = 0; k < o.period; ++k) {
      EXPECT_NEAR(f(o.points[static_cast<std::size_t>(k)]),
                  o.points[static_cast<std::size_t>((k + 1) % o.period)], 1e-9);
    }
  }
  ASSERT_EQ(by_period[1].size(), 2u);
  EXPECT_NEAR(by_period[1][0]->points[0], 0.0, 1e-12);
  EXPECT_NEAR(by_period[1][1]->points[0], 1.0 - 1.0 / r, 1e-12);
  EXPECT_NEAR(by_period[1][0]->multiplier, r, 1e-6);
  EXPECT_NEAR(by_period[1][1]->multiplier, 2.0 - r, 1e-6);
  ASSERT_EQ(by_period[2].size(), 1u);
  EXPECT_NEAR(by_period[2][0]->points[0], (r + 1 - std::sqrt((r + 1) * (r - 3))) / (2 * r), 1e-10);
  EXPECT_NEAR(by_period[2][0]->points[1], (r + 1 + std::sqrt((r + 1) * (r - 3))) / (2 * r), 1e-10);
  // Multiplier of the 2-cycle: -r^2 + 2r + 4.
  EXPECT_NEAR(by_period[2][0]->multiplier, -r * r + 2 * r + 4, 1e-6);
  ASSERT_EQ(by_period[3].size(), 2u);
  EXPECT_NE(by_period[3][0]->attracting, by_period[3][1]->attracting);
  EXPECT_FALSE(by_period[4].empty());
  int attracting = 0;
  for (const PeriodicOrbit& o : orbits) attracting += o.attracting ? 1 : 0;
  EXPECT_EQ(attracting, 1);

  // Stability against iteration: the attracting 3-cycle is where x = 0.3 ends up; a start 1e-9
  // off a repelling cycle leaves it.
  const PeriodicOrbit& stable = by_period[3][0]->attracting ? *by_period[3][0] : *by_period[3][1];
  const PeriodicOrbit& unstable = by_period[3][0]->attracting ? *by_period[3][1] : *by_period[3][0];
  double x = 0.3;
  for (int k = 0; k < 3000; ++k) x = f(x);
  double distance = 1.0;
  for (double p : stable.points) distance = std::min(distance, std::fabs(x - p));
  EXPECT_LT(distance, 1e-12);
  for (const PeriodicOrbit* o : {&unstable, by_period[2][0], by_period[1][1]}) {
    double y = o->points[0] + 1e-9;
    double farthest = 0.0;
    for (int k = 0; k < 300; ++k) {
      y = f(y);
      double d = 1.0;
      for (double p : o->points) d = std::min(d, std::fabs(y - p));
      farthest = std::max(farthest, d);
    }
    EXPECT_GT(farthest, 1e-3) << "period " << o->period;
  }
}

// Stability in e, against the scalar schemes stepped directly: RK4's false equilibrium and
// Euler's +-lambda are reached from starts 30% off and from far away (10 times); the amplitude
// is the orbit's (Ts c / tau)^(1/(1-a)) to rounding.
TEST(DiscreteOrbits, AttractingOrbitsAreReachedByTheScalarSchemes) {
  const double c = 51.84, ts = 0.01;
  for (auto d : {Discretisation::kForwardEuler, Discretisation::kRk4}) {
    for (double a : kAlphas) {
      const std::vector<DiscreteOrbit> orbits = scalar_orbits(d, c, a, ts);
      ASSERT_EQ(orbits.size(), 1u);
      const double amplitude = orbits[0].max_amplitude;
      for (double start : {0.7, 1.3, 10.0, -0.7}) {
        double e = start * amplitude;
        for (int k = 0; k < 2000; ++k) e = scalar_step(d, c, a, ts, e);
        EXPECT_NEAR(std::fabs(e), amplitude, 1e-9 * amplitude)
            << to_string(d) << " a = " << a << " start " << start;
        const double next = scalar_step(d, c, a, ts, e);
        EXPECT_NEAR(next, orbits[0].false_equilibrium ? e : -e, 1e-9 * amplitude);
      }
    }
  }
}

// The paper's corrector (c2 = 51.84) at Ts = 10 ms: RK4's false equilibrium of the velocity term
// is at |e2| = 0.0738 m/s; the full 2-D discrete corrector with constant measurements settles on
// xh2 - y2 = 0.0704 m/s, constant to rounding (a peak-to-peak sees 1e-17). The position term
// takes the 4.6% difference: it adds c1 sig(e1, rho) (rho = 0.053, nearly a relay) to the
// velocity term, so the balance sits at a smaller |e2|.
TEST(DiscreteOrbits, Rk4FalseEquilibriumOfThePaperCorrectorAtTenMilliseconds) {
  const std::vector<DiscreteOrbit> orbits = corrector_orbits(kPaper, Discretisation::kRk4, 0.01);
  ASSERT_EQ(orbits.size(), 1u);
  EXPECT_NEAR(SignalCorrector(kPaper).c2(), 51.84, 1e-12);
  EXPECT_NEAR(orbits[0].max_amplitude, 0.07379, 1e-5);
  const SignalCorrector corrector(kPaper);
  for (const double y1 : {0.0, 3.0}) {
    CorrectorState s{y1, 2.0};
    for (int k = 0; k < 4000; ++k) corrector.step(s, y1, 0.0, 0.01, Discretisation::kRk4);
    const double e2 = s.x2;
    EXPECT_NEAR(std::fabs(e2), 0.0704, 5e-4) << y1;
    EXPECT_NEAR(std::fabs(e2) / orbits[0].max_amplitude, 0.954, 0.005);
    corrector.step(s, y1, 0.0, 0.01, Discretisation::kRk4);
    EXPECT_NEAR(s.x2, e2, 1e-12) << "a false equilibrium: xh2 stays put";
  }
}

// What the false equilibrium does to the position estimate: with a constant GPS reading 10 m off
// (y1 = 0, xh1 = 10, y2 = xh2 = 0) the RK4 corrector at 10 ms pulls xh1 toward it at 0.054 m/s
// (measured, mean over 40 s), about 1e13 times the continuous pull (c1 |e1|^rho / c2)^(1/alpha_c)
// = 5.2e-15 m/s: xh1 moves by Ts times the mean of the RK4 stage velocities, which overshoot
// within the step at the equilibrium. The semi-implicit corrector moves it by less than 1e-6 m.
TEST(DiscreteOrbits, Rk4PullsTheEstimateTowardTheGps) {
  const SignalCorrector corrector(kPaper);
  const double continuous = std::pow(corrector.c1() * std::pow(10.0, kPaper.rho()) / corrector.c2(),
                                     1.0 / kPaper.alpha_c);
  EXPECT_GT(continuous, 1e-15);
  EXPECT_LT(continuous, 1e-14);
  CorrectorState rk4{10.0, 0.0}, semi{10.0, 0.0};
  for (int k = 0; k < 4000; ++k) {
    corrector.step(rk4, 0.0, 0.0, 0.01, Discretisation::kRk4);
    corrector.step(semi, 0.0, 0.0, 0.01, Discretisation::kSemiImplicit);
  }
  const double pull = (10.0 - rk4.x1) / 40.0;
  EXPECT_GT(pull, 0.045);
  EXPECT_LT(pull, 0.06);
  EXPECT_GT(pull / continuous, 1e12);
  EXPECT_LT(std::fabs(semi.x1 - 10.0), 1e-6);
}

// The orbit prediction against the chatter band the discrete corrector measures (2 max|e2|), over
// alpha_c and Ts. Measured band / (2 max_amplitude): forward Euler 0.970, 0.977, 0.983, 0.988,
// 0.989 (alpha_c = 0.1 .. 0.9); RK4 0.954, 1.105, 1.182, 1.113, 1.024, the same at every Ts
// (homogeneity). The difference is the position term's: the corrector's settled velocity error
// moves xh1 a little (RK4's stages average to a small drift, 1.5 cm over the 40 s at alpha_c =
// 0.5), and c1 sig(e1, rho) then shifts the balance, most where rho = alpha_c/(2 - alpha_c) is
// mid-range. Bounds: 4% for Euler, 20% for RK4.
TEST(DiscreteOrbits, PredictionAgainstTheDiscreteCorrectorBand) {
  const double rk4_ratio[] = {0.954, 1.105, 1.182, 1.113, 1.024};
  for (std::size_t i = 0; i < std::size(kAlphas); ++i) {
    const CorrectorParams p{1.0, 30.0, kAlphas[i], 1 / 1.2};
    for (auto d : {Discretisation::kForwardEuler, Discretisation::kRk4}) {
      double first = 0.0;
      for (double ts : {0.005, 0.01, 0.02}) {
        const ChatterBand band = corrector_chatter(p, d, ts);
        ASSERT_TRUE(band.orbit_band.has_value());
        const double ratio = band.simulated / *band.orbit_band;
        if (d == Discretisation::kForwardEuler) {
          EXPECT_NEAR(ratio, 1.0, 0.04) << kAlphas[i] << " " << ts;
          EXPECT_EQ(band.orbit_period, 2);
          EXPECT_FALSE(band.orbit_false_equilibrium);
        } else {
          EXPECT_NEAR(ratio, rk4_ratio[i], 0.005) << kAlphas[i] << " " << ts;
          EXPECT_NEAR(ratio, 1.0, 0.2);
          EXPECT_EQ(band.orbit_period, 1);
          EXPECT_TRUE(band.orbit_false_equilibrium);
        }
        if (first == 0.0) first = ratio;
        EXPECT_NEAR(ratio, first, 1e-3 * first) << "homogeneity: " << kAlphas[i] << " " << ts;
      }
    }
  }
}

// The rule: RK4 at 10 ms fails corrector.chatter on its false equilibrium (2 x 0.0704 m/s against
// chatter_max = 0.01), forward Euler fails on its period-2 orbit, semi-implicit passes; the
// equation names the orbit.
TEST(DiscreteOrbits, ChatterRuleFailsOnTheFalseEquilibrium) {
  const ChannelEstimators paper{kPaper, {20.0, 4.0, 0.6, 1 / 1.1}};
  auto rule = [&](Discretisation d) {
    for (const Rule& r : check_channel(paper, Channel::kX, d, 0.01, DesignTolerances{}, {})) {
      if (r.id == "corrector.chatter") return r;
    }
    throw std::runtime_error("no corrector.chatter");
  };
  const Rule rk4 = rule(Discretisation::kRk4);
  EXPECT_FALSE(rk4.passed);
  EXPECT_NEAR(rk4.value, 0.1409, 5e-4);
  EXPECT_NE(rk4.equation.find("false equilibrium"), std::string::npos) << rk4.equation;
  EXPECT_NE(rk4.equation.find("0.147"), std::string::npos) << rk4.equation;
  const Rule euler = rule(Discretisation::kForwardEuler);
  EXPECT_FALSE(euler.passed);
  EXPECT_NE(euler.equation.find("period-2 orbit"), std::string::npos) << euler.equation;
  const Rule semi = rule(Discretisation::kSemiImplicit);
  EXPECT_TRUE(semi.passed) << semi.value;
  EXPECT_NE(semi.equation.find("no attracting orbit"), std::string::npos) << semi.equation;
}

}  // namespace
}  // namespace decotune::analysis

namespace decotune::cli {
namespace {

// The same through the CLI on the shipped paper preset with its discretisation switched to rk4:
// `check` fails corrector.chatter, the semi-implicit original passes it, and `analyze --json`
// lists the orbit under discrete.corrector_orbits.
TEST(CliDiscreteOrbits, PaperPresetWithRk4FailsTheChatterRule) {
  const test_support::TempDir dir;
  std::string text =
      test_support::read_all(std::string(DECOTUNE_SOURCE_DIR) + "/presets/paper.yaml");
  const std::string from = "discretisation: semi-implicit";
  const auto at = text.find(from);
  ASSERT_NE(at, std::string::npos);
  text.replace(at, from.size(), "discretisation: rk4");
  const auto rk4 = dir.write("paper-rk4.yaml", text);

  auto chatter = [](const test_support::CliRun& run) {
    const auto doc = nlohmann::json::parse(run.out);
    for (const auto& r : doc["rules"]) {
      if (r["id"] == "corrector.chatter") return r;
    }
    return nlohmann::json();
  };
  const test_support::CliRun bad =
      test_support::run_cli({"check", "--preset", rk4.string(), "--json"});
  const auto bad_rule = chatter(bad);
  ASSERT_FALSE(bad_rule.is_null()) << bad.out << bad.err;
  EXPECT_FALSE(bad_rule["passed"].get<bool>());
  EXPECT_NEAR(bad_rule["value"].get<double>(), 0.1409, 5e-4);
  const test_support::CliRun good = test_support::run_cli({"check", "--preset", "paper", "--json"});
  const auto good_rule = chatter(good);
  ASSERT_FALSE(good_rule.is_null()) << good.out << good.err;
  EXPECT_TRUE(good_rule["passed"].get<bool>());

  const test_support::CliRun analyze =
      test_support::run_cli({"analyze", "--preset", rk4.string(), "--json"});
  ASSERT_EQ(analyze.code, kExitOk) << analyze.err;
  const auto orbits = nlohmann::json::parse(analyze.out)["discrete"]["corrector_orbits"];
  ASSERT_EQ(orbits.size(), 1u);
  EXPECT_EQ(orbits[0]["period"], 1);
  EXPECT_TRUE(orbits[0]["attracting"].get<bool>());
  EXPECT_TRUE(orbits[0]["false_equilibrium"].get<bool>());
  EXPECT_NEAR(orbits[0]["max_amplitude"].get<double>(), 0.07379, 1e-5);
  EXPECT_NEAR(orbits[0]["tau"][0].get<double>(), 5.4133, 1e-4);
  const test_support::CliRun semi =
      test_support::run_cli({"analyze", "--preset", "paper", "--json"});
  ASSERT_EQ(semi.code, kExitOk) << semi.err;
  EXPECT_TRUE(nlohmann::json::parse(semi.out)["discrete"]["corrector_orbits"].empty());
}

}  // namespace
}  // namespace decotune::cli
