// The bounded semi-implicit step (docs/theory.md section 4.2.1): solve_bounded() against closed
// forms and its proved evaluation bound, the engine's steps against their exact roots, and the
// exported C steps over millions of random and adversarial states, built as the firmware is built
// (C99, GNU C with FMA contraction, -O0 to -O3), with their powf calls counted.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <limits>
#include <map>
#include <random>
#include <sstream>
#include <string>
#include <variant>
#include <vector>

#include "cli_support.hpp"
#include "decotune/engine/bounded_root.hpp"
#include "decotune/engine/estimators.hpp"
#include "decotune/engine/simulator.hpp"
#include "decotune/engine/uncertain.hpp"
#include "decotune/presets/presets.hpp"

namespace decotune {
namespace {

namespace fs = std::filesystem;
using cli::test_support::read_all;
using cli::test_support::run_cli;
using cli::test_support::TempDir;

constexpr double kEps = std::numeric_limits<double>::epsilon();

RootPoint evaluate_with(double t, double g, double slope, double noise) {
  return {t, g, slope, noise, t, 1.0};
}

// G(t) = t - c + k sig(t - s, a): a fractional kink of any steepness at s, slope >= 1.
struct KinkedLine {
  double c, k, s, a;
  void operator()(double t, RootPoint* e) const {
    const double d = t - s;
    const double p = std::pow(std::fabs(d), a);
    const double slope =
        d == 0.0 ? std::numeric_limits<double>::infinity() : 1.0 + k * a * p / std::fabs(d);
    *e = evaluate_with(t, t - c + k * std::copysign(p, d), slope,
                       std::fabs(t) + std::fabs(c) + k * p);
  }
};

TEST(BoundedRoot, ALinearFunctionIsSolvedByItsFirstNewtonStep) {
  // G(t) = t - 0.3: slope 1, so the narrowing G' >= 1 gives puts the bracket on the root.
  auto g = [](double t, RootPoint* e) { *e = evaluate_with(t, t - 0.3, 1.0, std::fabs(t) + 0.3); };
  RootPoint e;
  g(2.0, &e);
  const int n = solve_bounded(-5.0, 2.0, e, g, [](double t) { return t; });
  EXPECT_LE(n, 1);
  EXPECT_NEAR(e.t, 0.3, 4 * kEps);
}

TEST(BoundedRoot, AJumpTakesAtMostThePlannedEvaluationsAndLandsOnIt) {
  // G jumps from -1 to +1 at t = 1/3 (a = 0): no point has a small residual, so the bracket
  // must shrink to the stop width, which the plan guarantees within its bound.
  auto g = [](double t, RootPoint* e) {
    const double d = t - 1.0 / 3.0;
    *e = evaluate_with(t, d + (d < 0.0 ? -1.0 : 1.0), d == 0.0 ? INFINITY : 1.0, 2.0);
  };
  for (const double start : {-4.0, 0.0, 0.33, 0.34, 1.0, 7.5}) {
    RootPoint e;
    g(start, &e);
    const int n = solve_bounded(-4.0, 7.5, e, g, [](double t) { return t; });
    EXPECT_LE(n, kMaxRootHalvings + 1) << start;
    // Within the stop width 8 eps S (S <= 7.5 after the first point) plus rounding.
    EXPECT_NEAR(e.t, 1.0 / 3.0, 11 * kEps * 7.5) << start;
  }
}

TEST(BoundedRoot, NeverExceedsTheBoundOnKinksOfAnySteepness) {
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  int worst = 0;
  double worst_error = 0.0;
  for (int i = 0; i < 20000; ++i) {
    const KinkedLine g{10 * u(rng), std::pow(10.0, 6 * u(rng)), 10 * u(rng),
                       0.5 * (1.0 + u(rng)) * 0.999};
    // The exact root by bisection in long double on the same function.
    long double lo = -100.0L, hi = 100.0L;
    for (int k = 0; k < 200; ++k) {
      const long double m = 0.5L * (lo + hi);
      const long double d = m - g.s;
      const long double f =
          m - g.c + g.k * std::copysign(std::pow(std::fabs(d), (long double)g.a), d);
      (f < 0 ? lo : hi) = m;
    }
    const double root = static_cast<double>(0.5L * (lo + hi));
    RootPoint e;
    const double start = 50 * u(rng);
    g(start, &e);
    const double first_g = e.g;
    const int n = solve_bounded(-100.0, 100.0, e, g, [](double t) { return t; });
    worst = std::max(worst, n);
    // The guarantee (theory.md 4.2.1): within the stop width 8 eps S (plus 3 ulp of rounding) or,
    // where the residual stopped it, within 2 |G| <= 2 eps (G's noise) of the root.
    RootPoint at_result;
    g(e.t, &at_result);
    const double scale = std::max(std::fabs(start), std::fabs(start - first_g));
    const double allowed = 11.0 * kEps * scale + 2.0 * kEps * at_result.noise;
    worst_error = std::max(worst_error, std::fabs(e.t - root) / allowed);
  }
  EXPECT_LE(worst, kMaxRootHalvings + 1);
  EXPECT_LE(worst_error, 1.0);
  std::printf(
      "[ kinked lines ] 20000 roots: at most %d evaluations after the first (bound %d), "
      "error at most %.3f of the guarantee\n",
      worst, kMaxRootHalvings + 1, worst_error);
}

// ---------------------------------------------------------------------------------------------
// The engine's semi-implicit steps against the exact roots of their equations.

long double sigl(long double x, long double a) {
  if (x == 0.0L) return 0.0L;
  return std::copysign(std::pow(std::fabs(x), a), x);
}

TEST(BoundedRoot, EngineCorrectorStepSolvesItsEquationOverAdversarialStates) {
  const presets::Preset paper = presets::load_preset("paper");
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  double worst = 0.0;
  for (const double alpha : {0.05, 0.1, 0.5, 0.9}) {
    CorrectorParams p = paper.estimators[Channel::kX].corrector;
    p.alpha_c = alpha;
    const SignalCorrector c(p);
    const double ts = 0.01;
    for (int i = 0; i < 5000; ++i) {
      const double y1 = 20 * u(rng), y2 = 10 * u(rng);
      double x1 = y1 + 20 * u(rng) * std::pow(10.0, -8 * std::fabs(u(rng)));
      double x2 = y2 + 10 * u(rng) * std::pow(10.0, -8 * std::fabs(u(rng)));
      if (i % 3 == 1) x1 = y1 - ts * y2 + 1e-9 * u(rng);  // the position term's kink
      if (i % 3 == 2) x2 = y2 + 1e-12 * u(rng);           // the velocity term's kink
      CorrectorState s{x1, x2};
      c.step_semi_implicit(s, y1, y2, ts);
      // F(z) = z + b + ts c1 sig(e1(z), rho) + ts c2 sig(z, alpha), bisected in long double.
      const long double e0 = (long double)x1 - y1 + (long double)ts * y2, b = (long double)y2 - x2;
      auto f = [&](long double z) {
        return z + b + ts * c.c1() * sigl(e0 + ts * z, c.rho()) + ts * c.c2() * sigl(z, alpha);
      };
      long double lo = -1e6L, hi = 1e6L;
      for (int k = 0; k < 300; ++k) {
        const long double m = 0.5L * (lo + hi);
        (f(m) < 0 ? lo : hi) = m;
      }
      const long double z = 0.5L * (lo + hi);
      const long double z_start = (long double)x2 - y2;
      const double t_star = std::pow(alpha * ts * c.c2(), 1.0 / (1.0 - alpha)) / alpha;
      const long double scale =
          std::fabs(z_start) + std::fabs(f(z_start)) + t_star + std::fabs((long double)y2);
      worst = std::max(worst, static_cast<double>(std::fabs((s.x2 - y2) - z) / (kEps * scale)));
    }
  }
  // The solve is within 8 eps S of the root plus rounding (theory.md 4.2.1); y2 + z adds half an
  // ulp of the sum.
  EXPECT_LE(worst, 12.0);
  std::printf("[ engine corrector ] 20000 adversarial steps: root error at most %.2f eps S\n",
              worst);
}

// ---------------------------------------------------------------------------------------------
// The exported C steps (tests/firmware_stress/solver_stress.c).

struct Family {
  unsigned long steps = 0, corrector_max = 0, observer_max = 0;
  double corrector_mean = 0, observer_mean = 0, error_max = 0, observer_error_max = 0;
};

std::map<std::string, Family> parse_families(const std::string& text) {
  std::map<std::string, Family> out;
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);) {
    std::istringstream l(line);
    std::string tag, name, key;
    if (!(l >> tag >> name) || tag != "family") continue;
    Family f;
    while (l >> key) {
      if (key == "steps") l >> f.steps;
      if (key == "corrector_max") l >> f.corrector_max;
      if (key == "corrector_mean") l >> f.corrector_mean;
      if (key == "observer_max") l >> f.observer_max;
      if (key == "observer_mean") l >> f.observer_mean;
      if (key == "error_max") l >> f.error_max;
      if (key == "observer_error_max") l >> f.observer_error_max;
    }
    out[name] = f;
  }
  return out;
}

// Proved bounds (theory.md 4.2.1): the corrector's solve evaluates G at most DECO_HALVINGS_MAX + 2
// = 23 times (two powf each) and computes one aux (one powf), plus z* where dt is not the
// exported Ts; the observer's at most 22 times (one powf each: its bracket [0, |r|] is half
// as wide relative to S) and one aux.
constexpr unsigned long kCorrectorBound = 2 * 23 + 1;
constexpr unsigned long kCorrectorBoundOtherDt = kCorrectorBound + 1;
constexpr unsigned long kObserverBound = 22 + 1;

class FirmwareSolver : public ::testing::Test {
 protected:
  void SetUp() override {
    if (!cli::test_support::have_tool("gcc")) GTEST_SKIP() << "gcc not found";
    const auto r = run_cli(
        {"export", "--format", "c-header", "--out", (dir_.path() / "decotune_params.h").string()});
    ASSERT_EQ(r.code, 0) << r.err;
    dir_.write("count.h", "float counted_powf(float x, float a);\n");
  }
  /// Builds the driver with the firmware under `flags`; false (with a failure) if it did not.
  /// Builds the driver with the firmware under `flags`; false (with a failure) if it did not.
  /// Both are compiled alike, so that the driver's exact roots are of the float equation the
  /// firmware solves (contraction fuses the same expressions in both).
  bool build(const std::string& flags, const std::string& exe) {
    const std::string src =
        std::string(DECOTUNE_SOURCE_DIR) + "/tests/firmware_stress/solver_stress.c";
    const std::string cmd =
        "cd '" + dir_.path().string() + "' && gcc " + flags +
        " -Wall -Wextra -Werror -DDECO_POWF=counted_powf -include count.h -I. '" + src +
        "' decotune_estimators.c -lm -o " + exe + " > build.log 2>&1";
    const bool ok = std::system(cmd.c_str()) == 0;
    if (!ok) ADD_FAILURE() << flags << "\n" << read_all(dir_.path() / "build.log");
    return ok;
  }
  std::map<std::string, Family> run(const std::string& exe, const std::string& args) {
    const std::string cmd =
        "cd '" + dir_.path().string() + "' && ./" + exe + " " + args + " > out.txt";
    EXPECT_EQ(std::system(cmd.c_str()), 0) << cmd;
    return parse_families(read_all(dir_.path() / "out.txt"));
  }
  static void expect_within_bounds(const std::map<std::string, Family>& families,
                                   const std::string& build, bool check_roots = true) {
    ASSERT_FALSE(families.empty()) << build;
    for (const auto& [name, f] : families) {
      const bool other_dt = name.find("-dt-") != std::string::npos;
      EXPECT_LE(f.corrector_max, other_dt ? kCorrectorBoundOtherDt : kCorrectorBound)
          << build << " " << name;
      EXPECT_LE(f.observer_max, kObserverBound) << build << " " << name;
      // Every root within the stop width 8 FLT_EPSILON S of the exact root of the same float
      // equation, plus rounding (11 in all, theory.md 4.2.1).
      if (!check_roots) continue;
      EXPECT_LE(f.error_max, 11.0) << build << " " << name;
      EXPECT_LE(f.observer_error_max, 11.0) << build << " " << name;
    }
  }
  TempDir dir_;
};

TEST_F(FirmwareSolver, MillionsOfAdversarialStatesStayWithinTheProvedBound) {
  ASSERT_TRUE(build("-std=c99 -pedantic -O2", "stress"));
  // 1e6 states of the paper set, 5e5 at dt = Ts/2 and 2 Ts, 24 other exponent and eps sets of
  // 1.25e5 each: 4.5 million in all.
  const auto families = run("stress", "random 1000000");
  ASSERT_EQ(families.size(), 28u);
  expect_within_bounds(families, "c99 -O2");
  unsigned long total = 0;
  for (const auto& [name, f] : families) total += f.steps;
  EXPECT_GE(total, 4000000ul);
  // The state that once took 404 powf and returned xh2 = -0.00620 for -0.000158.
  EXPECT_LE(families.at("paper-issue-state").corrector_max, 30ul);
  for (const auto& [name, f] : families) {
    std::printf(
        "[ %s ] %lu states: powf per step corrector mean %.2f max %lu (bound %lu), "
        "observer mean %.2f max %lu (bound %lu); root error at most %.2f FLT_EPSILON S (observer "
        "%.2f FLT_EPSILON |r|)\n",
        name.c_str(), f.steps, f.corrector_mean, f.corrector_max,
        name.find("-dt-") != std::string::npos ? kCorrectorBoundOtherDt : kCorrectorBound,
        f.observer_mean, f.observer_max, kObserverBound, f.error_max, f.observer_error_max);
  }
}

TEST_F(FirmwareSolver, FmaContractionAndOptimisationLevelsKeepTheBoundAndTheCost) {
  ASSERT_TRUE(build("-std=c99 -pedantic -O2", "plain"));
  const auto plain = run("plain", "random 100000");
  std::vector<std::pair<std::string, std::string>> builds = {
      {"-std=c99 -O0", "o0"}, {"-std=gnu11 -O3", "o3"}, {"-std=gnu11 -Os", "os"}};
  // FMA contraction, GNU C's default where the chip has FMA (x86 with -mfma here).
  const bool fma = read_all("/proc/cpuinfo").find(" fma") != std::string::npos;
  if (fma) builds.push_back({"-std=gnu11 -O2 -mfma -ffp-contract=fast", "fma"});
  // PX4 builds its modules with -funsafe-math-optimizations. Reassociation changes the float
  // equation itself (the rounding of e1(0) = xh1 - y1 + Ts y2, which near the position term's
  // kink moves the root by far more than the solve's precision) differently in the driver's
  // exact roots than in the step, so there only the bounds and the cost are held.
  builds.push_back({"-std=gnu11 -O2 -funsafe-math-optimizations", "unsafe"});
  for (const auto& [flags, exe] : builds) {
    ASSERT_TRUE(build(flags, exe));
    const auto families = run(exe, "random 100000");
    expect_within_bounds(families, flags, exe != "unsafe");
    for (const auto& [name, f] : families) {
      // The mean cost under another contraction or optimisation: at most 1.5 times.
      EXPECT_LE(f.corrector_mean, 1.5 * plain.at(name).corrector_mean) << flags << " " << name;
      EXPECT_LE(f.observer_mean, 1.5 * plain.at(name).observer_mean) << flags << " " << name;
    }
    const Family& p = families.at("paper");
    std::printf(
        "[ %s ] paper set: powf per step corrector mean %.3f (plain %.3f) max %lu, "
        "observer mean %.3f (plain %.3f) max %lu\n",
        flags.c_str(), p.corrector_mean, plain.at("paper").corrector_mean, p.corrector_max,
        p.observer_mean, plain.at("paper").observer_mean, p.observer_max);
  }
  if (!fma) GTEST_SKIP() << "this CPU has no FMA: the contracted build was not run";
}

TEST_F(FirmwareSolver, RealisticInputsCostFewPowfAndJumpsEveryOtherStepStayBounded) {
  // gps-large-error's held measurements (100 Hz) for the paper set, as the simulator feeds them,
  // at the scenario's nominal values (the inputs docs/theory.md 4.2.1's counts were measured on).
  const presets::Preset paper = presets::load_preset("paper");
  const auto scenario =
      nominal(std::get<DoubleIntegratorScenario>(presets::load_scenario("gps-large-error")));
  SimulationOptions options;
  options.duration_s = 60.0;
  std::ofstream f(dir_.path() / "inputs.txt");
  options.trace = [&](const TraceSample& s) {
    char line[128];
    std::snprintf(line, sizeof line, "%.9g %.9g %.9g\n",
                  static_cast<double>(static_cast<float>(s.y1)),
                  static_cast<double>(static_cast<float>(s.y2)),
                  static_cast<double>(static_cast<float>(s.h)));
    f << line;
  };
  ASSERT_EQ(simulate(scenario, paper.estimators, options).status, SimulationStatus::kCompleted);
  f.close();
  ASSERT_TRUE(build("-std=c99 -pedantic -O2", "stress"));
  const auto families = run("stress", "trace inputs.txt");
  // The float states against the engine's double ones along the jumps: the solve's precision
  // follows the step's own scale, not the |xh1 - y1| / Ts = 1000 m/s end of its bracket.
  {
    const std::string cmd =
        "cd '" + dir_.path().string() + "' && ./stress track inputs.txt > track.txt";
    ASSERT_EQ(std::system(cmd.c_str()), 0);
    std::ifstream in(dir_.path() / "inputs.txt"), out(dir_.path() / "track.txt");
    const SignalCorrector c(paper.estimators[Channel::kX].corrector);
    const UncertaintyObserver o(paper.estimators[Channel::kX].observer);
    const double ts = static_cast<double>(static_cast<float>(paper.estimators.sample_period_s));
    CorrectorState cs;
    ObserverState os;
    double y1, y2, h, f1, f2, f3, f4, dev[4] = {0, 0, 0, 0}, scale[4] = {0, 0, 0, 0};
    std::size_t i = 0;
    while (in >> y1 >> y2 >> h) {
      if (i++ & 1u) y1 = static_cast<double>(static_cast<float>(y1) + 10.0f);
      c.step(cs, y1, y2, ts, Discretisation::kSemiImplicit);
      o.step(os, y2, h, ts, Discretisation::kSemiImplicit);
      ASSERT_TRUE(out >> f1 >> f2 >> f3 >> f4);
      const double d[4] = {cs.x1, cs.x2, os.x3, os.x4}, fl[4] = {f1, f2, f3, f4};
      for (int k = 0; k < 4; ++k) {
        dev[k] = std::max(dev[k], std::fabs(fl[k] - d[k]));
        scale[k] = std::max(scale[k], std::fabs(d[k]));
      }
    }
    EXPECT_GE(i, 6000u);
    // The bound of ExportFirmware.CStepsFollowTheEnginesDoublePrecisionEstimators: 1e-5 of
    // (1 + the largest value); the solve before this one missed it by 17 times here.
    for (int k = 0; k < 4; ++k) EXPECT_LE(dev[k], 1e-5 * (1.0 + scale[k])) << "estimate " << k;
    std::printf(
        "[ jump every other step ] max |float - double| xh1 %.3g m (of %.3g), xh2 %.3g m/s "
        "(of %.3g), xh3 %.3g m/s, xh4 %.3g m/s^2\n",
        dev[0], scale[0], dev[1], scale[1], dev[2], dev[3]);
  }
  ASSERT_EQ(families.size(), 2u);
  expect_within_bounds(families, "trace");
  const Family& t = families.at("paper-trace");
  EXPECT_GE(t.steps, 6000ul);
  // Measured 5.63 powf per corrector step (10 at most) and 3.00 per observer step (5 at most);
  // the Newton-with-bisection solver before it took 9.66 (56) and 4.00 (6).
  EXPECT_LE(t.corrector_mean, 7.0);
  EXPECT_LE(t.observer_mean, 3.5);
  EXPECT_LE(t.corrector_max, 16ul);
  for (const auto& [name, fam] : families) {
    std::printf(
        "[ %s ] %lu steps: powf per step corrector mean %.2f max %lu, observer mean %.2f "
        "max %lu; root error at most %.2f FLT_EPSILON S\n",
        name.c_str(), fam.steps, fam.corrector_mean, fam.corrector_max, fam.observer_mean,
        fam.observer_max, fam.error_max);
  }
}

}  // namespace
}  // namespace decotune
