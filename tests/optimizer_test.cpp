// The NLopt wrapper: every algorithm on problems with known minima, the constraint handling
// (native and by AUGLAG wrapping), failed evaluations, the budget, stopping, multi-start and
// determinism. The tolerances of the stochastic and global algorithms come from runs over seeds
// 1..50 (said at each test); every test runs with a fixed seed, so the numbers are reproducible.
#include "decotune/tuning/optimizer.hpp"

#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <functional>
#include <new>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

namespace decotune::tuning {
namespace {

constexpr Algorithm kAllAlgorithms[] = {
    Algorithm::kCobyla,  Algorithm::kBobyqa, Algorithm::kSbplx, Algorithm::kNelderMead,
    Algorithm::kDirectL, Algorithm::kCrs2,   Algorithm::kIsres, Algorithm::kEsch,
    Algorithm::kMlsl,    Algorithm::kAuglag,
};
constexpr Termination kAllTerminations[] = {
    Termination::kConverged, Termination::kMaxEvaluations,  Termination::kMaxTime,
    Termination::kStopped,   Termination::kRoundoffLimited, Termination::kFailure,
};

// (x - 0.3)^2 + (y + 0.7)^2 on [-2, 2]^2: minimum 0 at (0.3, -0.7).
OptimizationProblem shifted_quadratic() {
  return {.lower = {-2.0, -2.0},
          .upper = {2.0, 2.0},
          .start = {-1.0, 1.5},
          .evaluate = [](std::span<const double> x) {
            return Evaluation{.cost = std::pow(x[0] - 0.3, 2) + std::pow(x[1] + 0.7, 2)};
          }};
}

// Rosenbrock's valley on [-2, 2]^2: minimum 0 at (1, 1).
OptimizationProblem rosenbrock() {
  return {.lower = {-2.0, -2.0},
          .upper = {2.0, 2.0},
          .start = {-1.0, 1.5},
          .evaluate = [](std::span<const double> x) {
            return Evaluation{.cost = std::pow(1.0 - x[0], 2) +
                                      100.0 * std::pow(x[1] - x[0] * x[0], 2)};
          }};
}

// (x - 1)^2 + (y - 1)^2 subject to x + y <= 1: minimum 0.5 at (0.5, 0.5), on the constraint.
OptimizationProblem constrained_quadratic() {
  return {.lower = {-2.0, -2.0},
          .upper = {2.0, 2.0},
          .start = {-1.0, 1.5},
          .constraint_count = 1,
          .evaluate = [](std::span<const double> x) {
            return Evaluation{.cost = std::pow(x[0] - 1.0, 2) + std::pow(x[1] - 1.0, 2),
                              .constraints = {x[0] + x[1] - 1.0}};
          }};
}

double distance(const std::vector<double>& x, double x0, double x1) {
  return std::hypot(x[0] - x0, x[1] - x1);
}

// What every Summary must satisfy, whatever happened: finite numbers, x in the box, a history
// entry per evaluation, and final_cost the history's last entry.
void expect_well_formed(const Summary& s, const OptimizationProblem& p) {
  ASSERT_EQ(s.x.size(), p.lower.size());
  for (std::size_t i = 0; i < s.x.size(); ++i) {
    EXPECT_TRUE(std::isfinite(s.x[i]));
    EXPECT_GE(s.x[i], p.lower[i]);
    EXPECT_LE(s.x[i], p.upper[i]);
  }
  EXPECT_TRUE(std::isfinite(s.initial_cost));
  EXPECT_TRUE(std::isfinite(s.final_cost));
  EXPECT_EQ(s.constraints_at_x.size(), p.constraint_count);
  for (double g : s.constraints_at_x) EXPECT_TRUE(std::isfinite(g));
  ASSERT_EQ(s.history.size(), static_cast<std::size_t>(s.evaluations));
  for (double h : s.history) EXPECT_TRUE(std::isfinite(h));
  if (!s.history.empty()) {
    EXPECT_EQ(s.history.front(), s.initial_cost);
    EXPECT_EQ(s.history.back(), s.final_cost);
  }
  EXPECT_GE(s.elapsed_s, 0.0);
}

TEST(OptimizerNames, RoundTripEveryAlgorithm) {
  for (Algorithm a : kAllAlgorithms) {
    const std::string_view name = to_string(a);
    ASSERT_FALSE(name.empty());
    EXPECT_EQ(parse_algorithm(name), a) << name;
  }
  EXPECT_EQ(parse_algorithm("sbplx"), Algorithm::kSbplx);
  EXPECT_EQ(parse_algorithm("nelder-mead"), Algorithm::kNelderMead);
  EXPECT_FALSE(parse_algorithm("SBPLX").has_value());
  EXPECT_FALSE(parse_algorithm("").has_value());
  EXPECT_FALSE(parse_algorithm("lbfgs").has_value());
}

// The header has no parse function for Termination: the names are distinct and non-empty.
TEST(OptimizerNames, EveryTerminationHasItsOwnName) {
  std::vector<std::string_view> names;
  for (Termination t : kAllTerminations) {
    const std::string_view name = to_string(t);
    ASSERT_FALSE(name.empty());
    for (std::string_view other : names) EXPECT_NE(name, other);
    names.push_back(name);
  }
  EXPECT_EQ(to_string(Termination::kConverged), "converged");
}

TEST(OptimizerNames, ConstraintAndGlobalFlags) {
  for (Algorithm a : kAllAlgorithms) {
    const bool constraints =
        a == Algorithm::kCobyla || a == Algorithm::kIsres || a == Algorithm::kAuglag;
    const bool global = a == Algorithm::kDirectL || a == Algorithm::kCrs2 ||
                        a == Algorithm::kIsres || a == Algorithm::kEsch || a == Algorithm::kMlsl;
    EXPECT_EQ(handles_constraints(a), constraints) << to_string(a);
    EXPECT_EQ(is_global(a), global) << to_string(a);
  }
}

// Default options (300 evaluations, ftol_rel = xtol_rel = 1e-6). Measured: bobyqa 1e-16 after
// about 30 evaluations; the others 1e-8 or better in under 250.
TEST(OptimizerLocal, EveryLocalAlgorithmFindsTheShiftedQuadraticMinimum) {
  for (Algorithm a : {Algorithm::kCobyla, Algorithm::kBobyqa, Algorithm::kSbplx,
                      Algorithm::kNelderMead, Algorithm::kAuglag}) {
    SCOPED_TRACE(std::string(to_string(a)));
    const OptimizationProblem p = shifted_quadratic();
    const Summary s = minimize(p, {.algorithm = a});
    expect_well_formed(s, p);
    EXPECT_EQ(s.termination, Termination::kConverged) << s.message;
    EXPECT_LE(s.evaluations, 300);
    EXPECT_LT(distance(s.x, 0.3, -0.7), 1e-4);
    EXPECT_LT(s.final_cost, 1e-8);
    EXPECT_TRUE(s.feasible);
    EXPECT_FALSE(s.wrapped_in_auglag);
    EXPECT_EQ(s.algorithm, a);
    for (std::size_t k = 1; k < s.history.size(); ++k) EXPECT_LE(s.history[k], s.history[k - 1]);
  }
}

// 2000 evaluations, seed 1. The tolerances are about twice the worst distance to the minimum over
// seeds 1..50 (measured): direct-l and mlsl do not depend on the seed (3e-14 and 7e-8); crs2
// worst 1.5e-3 (3.5e-7 at seed 1); isres worst 4.4e-2 (8.6e-3); esch worst 0.10 (7.4e-2): ESCH
// asks for many points more than once, so it gets fewer distinct evaluations than the budget.
TEST(OptimizerGlobal, GlobalAlgorithmsFindTheShiftedQuadraticMinimum) {
  const struct {
    Algorithm algorithm;
    double tolerance;
  } cases[] = {{Algorithm::kDirectL, 1e-6},
               {Algorithm::kCrs2, 3e-3},
               {Algorithm::kIsres, 0.1},
               {Algorithm::kEsch, 0.2},
               {Algorithm::kMlsl, 1e-6}};
  for (const auto& c : cases) {
    SCOPED_TRACE(std::string(to_string(c.algorithm)));
    const OptimizationProblem p = shifted_quadratic();
    const Summary s = minimize(p, {.algorithm = c.algorithm, .max_evaluations = 2000});
    expect_well_formed(s, p);
    EXPECT_LE(s.evaluations, 2000);
    EXPECT_LT(distance(s.x, 0.3, -0.7), c.tolerance);
  }
}

// Rosenbrock's valley for the two seed-independent ones, 2000 evaluations. Measured: direct-l
// 4.7e-7, mlsl 2.0e-7 (crs2, isres and esch miss the bottom of the valley for some seeds).
TEST(OptimizerGlobal, DirectAndMlslFindTheRosenbrockMinimum) {
  for (Algorithm a : {Algorithm::kDirectL, Algorithm::kMlsl}) {
    SCOPED_TRACE(std::string(to_string(a)));
    const OptimizationProblem p = rosenbrock();
    const Summary s = minimize(p, {.algorithm = a, .max_evaluations = 2000});
    expect_well_formed(s, p);
    EXPECT_LT(distance(s.x, 1.0, 1.0), 1e-5);
  }
}

// Along the constraint the cost rises by 2 d^2 at a distance d from (0.5, 0.5), so a relative
// cost tolerance of 1e-10 leaves d of a few 1e-6. Measured with ftol_rel = xtol_rel = 1e-10:
// cobyla 4.7e-6 (57 evaluations), sbplx in auglag 3.9e-6, bobyqa in auglag 2.7e-6 (890).
TEST(OptimizerConstraints, LocalAlgorithmsMeetTheConstraintAtTheOptimum) {
  for (Algorithm a : {Algorithm::kCobyla, Algorithm::kSbplx, Algorithm::kBobyqa}) {
    SCOPED_TRACE(std::string(to_string(a)));
    const OptimizationProblem p = constrained_quadratic();
    const Summary s = minimize(
        p, {.algorithm = a, .max_evaluations = 3000, .ftol_rel = 1e-10, .xtol_rel = 1e-10});
    expect_well_formed(s, p);
    EXPECT_EQ(s.wrapped_in_auglag, a != Algorithm::kCobyla);
    EXPECT_TRUE(s.feasible);
    EXPECT_LE(s.constraints_at_x[0], 1e-6);
    EXPECT_LT(distance(s.x, 0.5, 0.5), 1e-4);
    EXPECT_NEAR(s.final_cost, 0.5, 1e-6);
    if (s.wrapped_in_auglag) {
      EXPECT_NE(s.brief_report().find(std::string(to_string(a)) + " in auglag: "),
                std::string::npos)
          << s.brief_report();
    }
  }
}

// ISRES, 6000 evaluations: worst distance over seeds 1..50 measured 3.5e-2 (1.3e-2 at seed 1).
TEST(OptimizerConstraints, IsresMeetsTheConstraintNearTheOptimum) {
  const OptimizationProblem p = constrained_quadratic();
  const Summary s = minimize(p, {.algorithm = Algorithm::kIsres, .max_evaluations = 6000});
  expect_well_formed(s, p);
  EXPECT_FALSE(s.wrapped_in_auglag);
  EXPECT_TRUE(s.feasible);
  EXPECT_LE(s.constraints_at_x[0], 1e-6);
  EXPECT_LT(distance(s.x, 0.5, 0.5), 0.07);
}

// The cost and the constraint come from one evaluation: the user's evaluate runs once per
// point, never twice in a row at the same point, however often NLopt asks.
TEST(OptimizerConstraints, EvaluatesEachPointOnce) {
  for (Algorithm a : {Algorithm::kCobyla, Algorithm::kSbplx, Algorithm::kIsres}) {
    SCOPED_TRACE(std::string(to_string(a)));
    OptimizationProblem p = constrained_quadratic();
    std::vector<std::vector<double>> points;
    auto inner = p.evaluate;
    p.evaluate = [&](std::span<const double> x) {
      points.emplace_back(x.begin(), x.end());
      return inner(x);
    };
    const Summary s = minimize(p, {.algorithm = a, .max_evaluations = 500});
    EXPECT_EQ(static_cast<std::size_t>(s.evaluations), points.size());
    for (std::size_t k = 1; k < points.size(); ++k) EXPECT_NE(points[k], points[k - 1]) << k;
  }
}

// NaN in the upper half (y > 0), an exception in the corner x, y < -1.5: the search still finds
// (0.3, -0.7) and the Summary holds no NaN; the message counts the failures. (From this start
// the local algorithms step into the NaN half once or twice; DIRECT-L and CRS2 sample the whole
// box, the corner too.)
TEST(OptimizerFailures, NanAndExceptionsCostThePenaltyAndTheOptimumIsFound) {
  int throws = 0;
  for (Algorithm a : {Algorithm::kCobyla, Algorithm::kBobyqa, Algorithm::kSbplx,
                      Algorithm::kNelderMead, Algorithm::kDirectL, Algorithm::kCrs2}) {
    SCOPED_TRACE(std::string(to_string(a)));
    OptimizationProblem p = shifted_quadratic();
    p.start = {1.5, -0.2};
    int failures = 0;
    p.evaluate = [&](std::span<const double> x) {
      if (x[1] > 0.0) {
        ++failures;
        return Evaluation{.cost = std::nan("")};
      }
      if (x[0] < -1.5 && x[1] < -1.5) {
        ++failures;
        ++throws;
        throw std::runtime_error("simulation diverged");
      }
      return Evaluation{.cost = std::pow(x[0] - 0.3, 2) + std::pow(x[1] + 0.7, 2)};
    };
    const Summary s = minimize(p, {.algorithm = a, .max_evaluations = 1000});
    expect_well_formed(s, p);
    EXPECT_LT(distance(s.x, 0.3, -0.7), 1e-3);
    EXPECT_GT(failures, 0) << "the search never left the valid region: the test proves nothing";
    EXPECT_NE(s.message.find(std::to_string(failures) + " failed evaluation"), std::string::npos)
        << s.message;
    for (double h : s.history) EXPECT_LE(h, OptimizerOptions{}.penalty);
  }
  EXPECT_GT(throws, 0);
}

// A NaN constraint is a violated constraint: the optimum on the valid side is still found.
TEST(OptimizerFailures, NanConstraintsCountAsViolated) {
  for (Algorithm a : {Algorithm::kCobyla, Algorithm::kSbplx}) {
    SCOPED_TRACE(std::string(to_string(a)));
    OptimizationProblem p = constrained_quadratic();
    p.evaluate = [](std::span<const double> x) {
      const double g = x[0] > 1.5 ? std::nan("") : x[0] + x[1] - 1.0;
      return Evaluation{.cost = std::pow(x[0] - 1.0, 2) + std::pow(x[1] - 1.0, 2),
                        .constraints = {g}};
    };
    const Summary s = minimize(
        p, {.algorithm = a, .max_evaluations = 3000, .ftol_rel = 1e-10, .xtol_rel = 1e-10});
    expect_well_formed(s, p);
    EXPECT_TRUE(s.feasible);
    EXPECT_LT(distance(s.x, 0.5, 0.5), 1e-4);
  }
}

TEST(OptimizerFailures, EveryEvaluationFailingStillGivesASummary) {
  OptimizationProblem p = constrained_quadratic();
  p.evaluate = [](std::span<const double>) -> Evaluation {
    throw std::runtime_error("no licence");
  };
  const Summary s = minimize(p, {.max_evaluations = 50, .penalty = 1e3});
  expect_well_formed(s, p);
  EXPECT_FALSE(s.feasible);
  EXPECT_EQ(s.final_cost, 1e3);
  EXPECT_EQ(s.x, p.start);  // every point is as bad as the first: the first is kept
  EXPECT_NE(s.message.find("no licence"), std::string::npos) << s.message;
  EXPECT_NE(s.brief_report().find("infeasible"), std::string::npos) << s.brief_report();
}

// A wrong number of constraint values is found at evaluation time: a failed evaluation, named.
TEST(OptimizerFailures, WrongConstraintCountIsAFailedEvaluation) {
  OptimizationProblem p = shifted_quadratic();
  p.constraint_count = 2;
  const Summary s = minimize(p, {.algorithm = Algorithm::kCobyla, .max_evaluations = 20});
  expect_well_formed(s, p);
  EXPECT_EQ(s.final_cost, OptimizerOptions{}.penalty);
  EXPECT_NE(s.message.find("constraint_count"), std::string::npos) << s.message;
}

// COBYLA on a cost of order 1e300 gives up at once with NLopt's roundoff_limited exception; the
// best point so far is returned.
TEST(OptimizerFailures, RoundoffLimitedReturnsTheBestPoint) {
  OptimizationProblem p = shifted_quadratic();
  auto inner = p.evaluate;
  p.evaluate = [inner](std::span<const double> x) {
    return Evaluation{.cost = 1e300 * inner(x).cost};
  };
  const Summary s = minimize(p, {.algorithm = Algorithm::kCobyla});
  expect_well_formed(s, p);
  EXPECT_EQ(s.termination, Termination::kRoundoffLimited) << s.message;
  EXPECT_LE(s.final_cost, s.initial_cost);
  EXPECT_NE(s.brief_report().find("roundoff-limited"), std::string::npos);
}

// NLopt refuses Nelder-Mead in a box narrower than its starting simplex: kFailure with NLopt's
// text, and the start point as the answer.
TEST(OptimizerFailures, NloptErrorsBecomeAFailureWithTheMessage) {
  OptimizationProblem p = shifted_quadratic();
  p.lower = {1.0, 1.0};
  p.upper = {1.0 + 1e-13, 1.0 + 1e-13};
  p.start = {1.0, 1.0};
  const Summary s = minimize(p, {.algorithm = Algorithm::kNelderMead});
  expect_well_formed(s, p);
  EXPECT_EQ(s.termination, Termination::kFailure);
  EXPECT_NE(s.message.find("NLopt"), std::string::npos) << s.message;
  EXPECT_EQ(s.evaluations, 1);
}

// Stopping after the 10th evaluation, whatever the algorithm: exactly 10 evaluations (CRS2 keeps
// asking for its initial population after the stop request; those points are not evaluated).
TEST(OptimizerStop, ProgressReturningFalseStopsAtOnce) {
  for (bool constrained : {false, true}) {
    for (Algorithm a : kAllAlgorithms) {
      SCOPED_TRACE(std::string(to_string(a)) + (constrained ? " constrained" : ""));
      const OptimizationProblem p = constrained ? constrained_quadratic() : shifted_quadratic();
      int calls = 0;
      double best = INFINITY;
      const Summary s = minimize(p, {.algorithm = a, .progress = [&](const Progress& progress) {
                                       ++calls;
                                       EXPECT_EQ(progress.evaluations, calls);
                                       if (!constrained) {
                                         EXPECT_LE(progress.best_cost, progress.last_cost);
                                       }
                                       best = progress.best_cost;
                                       return progress.evaluations < 10;
                                     }});
      expect_well_formed(s, p);
      EXPECT_EQ(s.termination, Termination::kStopped) << s.message;
      EXPECT_EQ(s.evaluations, 10);
      EXPECT_EQ(calls, 10);
      EXPECT_EQ(s.final_cost, best);
    }
  }
}

TEST(OptimizerStop, AThrowingProgressCallbackIsAFailure) {
  const OptimizationProblem p = shifted_quadratic();
  const Summary s = minimize(p, {.progress = [](const Progress& progress) -> bool {
                               if (progress.evaluations == 5) throw std::runtime_error("gui");
                               return true;
                             }});
  expect_well_formed(s, p);
  EXPECT_EQ(s.termination, Termination::kFailure);
  EXPECT_EQ(s.evaluations, 5);
  EXPECT_NE(s.message.find("gui"), std::string::npos) << s.message;
}

// What the progress callback throws, std::exception or not, ends the search as a failure whose
// message says so; the best point so far is kept.
TEST(OptimizerStop, ANonStandardThrowFromProgressIsAFailure) {
  const OptimizationProblem p = shifted_quadratic();
  const Summary s = minimize(p, {.progress = [](const Progress& progress) -> bool {
                               if (progress.evaluations == 7) throw 42;
                               return true;
                             }});
  expect_well_formed(s, p);
  EXPECT_EQ(s.termination, Termination::kFailure);
  EXPECT_EQ(s.evaluations, 7);
  EXPECT_LE(s.final_cost, s.initial_cost);
  EXPECT_NE(s.message.find("non-standard exception"), std::string::npos) << s.message;
}

// Whatever evaluate throws (a non-std type, std::bad_alloc from a simulation too big for the
// machine, an error from a library) is one failed evaluation at the penalty, named in the
// message; the search goes on and finds the optimum elsewhere.
TEST(OptimizerFailures, AnyExceptionFromEvaluateIsAFailedEvaluation) {
  const std::vector<std::pair<std::string, std::function<void()>>> throws = {
      {"non-standard exception", [] { throw 7; }},
      {"std::bad_alloc", [] { throw std::bad_alloc(); }},
      {"out of range", [] { throw std::out_of_range("out of range"); }},
  };
  for (const auto& entry : throws) {
    SCOPED_TRACE(entry.first);
    const std::function<void()>& thrower = entry.second;  // clang 14 captures no bindings
    OptimizationProblem p = shifted_quadratic();
    int failures = 0;
    p.evaluate = [&](std::span<const double> x) {
      if (x[0] > 1.0) {
        ++failures;
        thrower();
      }
      return Evaluation{.cost = std::pow(x[0] - 0.3, 2) + std::pow(x[1] + 0.7, 2)};
    };
    // DIRECT-L samples the whole box, the failing part too.
    const Summary s = minimize(p, {.algorithm = Algorithm::kDirectL, .max_evaluations = 1000});
    expect_well_formed(s, p);
    EXPECT_GT(failures, 0);
    EXPECT_LT(distance(s.x, 0.3, -0.7), 1e-3);
    EXPECT_NE(s.message.find(": evaluate threw"), std::string::npos) << s.message;
    EXPECT_NE(s.message.find(std::to_string(failures) + " failed evaluation"), std::string::npos)
        << s.message;
  }
}

// The budget is a hard limit for every algorithm, with and without constraints and restarts.
TEST(OptimizerBudget, MaxEvaluationsIsNeverExceeded) {
  for (int starts : {1, 3}) {
    for (bool constrained : {false, true}) {
      for (Algorithm a : kAllAlgorithms) {
        SCOPED_TRACE(std::string(to_string(a)) + " starts " + std::to_string(starts) +
                     (constrained ? " constrained" : ""));
        OptimizationProblem p = constrained ? constrained_quadratic() : rosenbrock();
        int calls = 0;
        auto inner = p.evaluate;
        p.evaluate = [&](std::span<const double> x) {
          ++calls;
          return inner(x);
        };
        const Summary s = minimize(p, {.algorithm = a, .max_evaluations = 37, .starts = starts});
        expect_well_formed(s, p);
        EXPECT_LE(s.evaluations, 37);
        EXPECT_EQ(calls, s.evaluations);
        if (s.termination != Termination::kConverged) {
          EXPECT_EQ(s.termination, Termination::kMaxEvaluations) << s.message;
          // The budget is used in full (NLopt also counts the requests the cache answers: the
          // start point, and in AUGLAG's subproblems more, so only the simple case is exact).
          if (starts == 1 && !constrained) {
            EXPECT_EQ(s.evaluations, 37);
          }
        }
      }
    }
  }
  const Summary one = minimize(shifted_quadratic(), {.max_evaluations = 1});
  EXPECT_EQ(one.evaluations, 1);
  EXPECT_EQ(one.termination, Termination::kMaxEvaluations);
}

TEST(OptimizerBudget, MaxTimeStopsASlowSearch) {
  OptimizationProblem p = rosenbrock();
  auto inner = p.evaluate;
  p.evaluate = [inner](std::span<const double> x) {
    const auto until = std::chrono::steady_clock::now() + std::chrono::microseconds(500);
    while (std::chrono::steady_clock::now() < until) {
    }
    return inner(x);
  };
  const Summary s = minimize(
      p, {.algorithm = Algorithm::kDirectL, .max_evaluations = 100000, .max_time_s = 0.03});
  expect_well_formed(s, p);
  EXPECT_EQ(s.termination, Termination::kMaxTime) << s.message;
  EXPECT_LT(s.evaluations, 100);
  EXPECT_LT(s.elapsed_s, 0.5);
}

// (x^2 - 1)^2 + 0.3 x + (y - 0.2)^2: the global minimum near x = -1.036 (cost -0.305), a local
// one near x = 0.960 (cost 0.294). From (1.5, 0.5) one start stays in the wrong basin; with
// seed 1 a random start lands in the right one (seed 5 draws all three in the wrong basin, as
// one seed in eight should).
TEST(OptimizerMultiStart, ExtraStartsFindTheGlobalMinimum) {
  const OptimizationProblem p{
      .lower = {-2.0, -2.0},
      .upper = {2.0, 2.0},
      .start = {1.5, 0.5},
      .evaluate = [](std::span<const double> x) {
        const double a = x[0] * x[0] - 1.0;
        return Evaluation{.cost = a * a + 0.3 * x[0] + std::pow(x[1] - 0.2, 2)};
      }};
  const Summary single = minimize(p, {.max_evaluations = 1000});
  expect_well_formed(single, p);
  EXPECT_NEAR(single.x[0], 0.960, 1e-3);
  const Summary multi = minimize(p, {.max_evaluations = 1000, .starts = 4, .seed = 1});
  expect_well_formed(multi, p);
  EXPECT_NEAR(multi.x[0], -1.0356, 1e-3);
  EXPECT_NEAR(multi.x[1], 0.2, 1e-3);
  EXPECT_LT(multi.final_cost, -0.3);
  EXPECT_GT(multi.evaluations, single.evaluations);
  EXPECT_LE(multi.evaluations, 1000);
}

TEST(OptimizerDeterminism, TheSameInputsGiveTheSameSummary) {
  const OptimizerOptions cases[] = {
      {.algorithm = Algorithm::kCrs2, .max_evaluations = 500, .seed = 7},
      {.algorithm = Algorithm::kIsres, .max_evaluations = 500, .seed = 7},
      {.algorithm = Algorithm::kEsch, .max_evaluations = 500, .seed = 7},
      {.algorithm = Algorithm::kSbplx, .max_evaluations = 500, .starts = 3, .seed = 7},
  };
  for (const OptimizerOptions& o : cases) {
    SCOPED_TRACE(std::string(to_string(o.algorithm)));
    const OptimizationProblem p = constrained_quadratic();
    const Summary a = minimize(p, o);
    const Summary b = minimize(p, o);
    EXPECT_EQ(a.termination, b.termination);
    EXPECT_EQ(a.message, b.message);
    EXPECT_EQ(a.evaluations, b.evaluations);
    EXPECT_EQ(a.x, b.x);
    EXPECT_EQ(a.history, b.history);
    EXPECT_EQ(a.constraints_at_x, b.constraints_at_x);
    EXPECT_EQ(a.initial_cost, b.initial_cost);
    EXPECT_EQ(a.final_cost, b.final_cost);
  }
  // A different seed gives a different stochastic search.
  const Summary seed1 =
      minimize(shifted_quadratic(), {.algorithm = Algorithm::kCrs2, .max_evaluations = 200});
  const Summary seed2 = minimize(
      shifted_quadratic(), {.algorithm = Algorithm::kCrs2, .max_evaluations = 200, .seed = 2});
  EXPECT_NE(seed1.x, seed2.x);
}

// The best point by the rule of the header, recomputed from every evaluation: the cheapest
// feasible one (g <= 1e-9), or while none is feasible the least violating. From an infeasible
// start the cheaper infeasible points never displace the first feasible one.
TEST(OptimizerSummary, HistoryFollowsTheBestFeasiblePoint) {
  for (Algorithm a : {Algorithm::kCobyla, Algorithm::kSbplx, Algorithm::kIsres}) {
    SCOPED_TRACE(std::string(to_string(a)));
    OptimizationProblem p = constrained_quadratic();
    p.start = {2.0, 2.0};
    std::vector<Evaluation> seen;
    auto inner = p.evaluate;
    p.evaluate = [&](std::span<const double> x) {
      seen.push_back(inner(x));
      return seen.back();
    };
    const Summary s = minimize(p, {.algorithm = a, .max_evaluations = 400});
    expect_well_formed(s, p);
    ASSERT_EQ(seen.size(), s.history.size());
    bool any_feasible = false;
    double best_cost = 0.0, best_violation = INFINITY;
    for (std::size_t k = 0; k < seen.size(); ++k) {
      const double g = seen[k].constraints[0];
      const bool feasible = g <= 1e-9;
      const double violation = std::max(g, 0.0);
      if (feasible && (!any_feasible || seen[k].cost < best_cost)) {
        best_cost = seen[k].cost;
      } else if (!feasible && !any_feasible &&
                 (violation < best_violation ||
                  (violation == best_violation && seen[k].cost < best_cost))) {
        best_cost = seen[k].cost;
        best_violation = violation;
      }
      any_feasible = any_feasible || feasible;
      EXPECT_EQ(s.history[k], best_cost) << k;
    }
    EXPECT_TRUE(any_feasible);
    EXPECT_TRUE(s.feasible);
    EXPECT_EQ(s.final_cost, best_cost);
    EXPECT_LE(s.constraints_at_x[0], 1e-9);
  }
}

TEST(OptimizerSummary, StartIsClampedAndTheReportIsOneLine) {
  OptimizationProblem p = shifted_quadratic();
  p.start = {5.0, -9.0};  // clamped to (2, -2): cost 1.7^2 + 1.3^2 = 4.58
  const Summary s = minimize(p, {});
  expect_well_formed(s, p);
  EXPECT_DOUBLE_EQ(s.initial_cost, 1.7 * 1.7 + 1.3 * 1.3);
  const std::string report = s.brief_report();
  EXPECT_EQ(report.rfind("sbplx: converged after " + std::to_string(s.evaluations) +
                             " evaluations, cost 4.58 -> ",
                         0),
            0u)
      << report;
  EXPECT_EQ(report.find('\n'), std::string::npos);
  EXPECT_NE(report.find(" s)"), std::string::npos) << report;
}

TEST(OptimizerValidation, InvalidOptionsNameTheField) {
  const struct {
    OptimizerOptions options;
    const char* field;
  } cases[] = {
      {{.max_evaluations = 0}, "max_evaluations"},
      {{.max_time_s = -1.0}, "max_time_s"},
      {{.max_time_s = INFINITY}, "max_time_s"},
      {{.ftol_rel = -1e-6}, "ftol_rel"},
      {{.xtol_rel = std::nan("")}, "xtol_rel"},
      {{.starts = 0}, "starts"},
      {{.penalty = INFINITY}, "penalty"},
      {{.local_algorithm = Algorithm::kDirectL}, "local_algorithm"},
      {{.local_algorithm = Algorithm::kAuglag}, "local_algorithm"},
      {{.algorithm = static_cast<Algorithm>(99)}, "algorithm"},
  };
  for (const auto& c : cases) {
    SCOPED_TRACE(c.field);
    std::string why;
    EXPECT_FALSE(c.options.is_valid(&why));
    EXPECT_NE(why.find(c.field), std::string::npos) << why;
    EXPECT_FALSE(c.options.is_valid());
    try {
      (void)minimize(shifted_quadratic(), c.options);
      ADD_FAILURE() << "no exception";
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find(c.field), std::string::npos) << e.what();
    }
  }
  EXPECT_TRUE(OptimizerOptions{}.is_valid());
}

TEST(OptimizerValidation, IllFormedProblemsNameTheField) {
  const auto with = [](auto change) {
    OptimizationProblem p = shifted_quadratic();
    change(p);
    return p;
  };
  const struct {
    OptimizationProblem problem;
    const char* field;
  } cases[] = {
      {with([](auto& p) { p.lower = p.upper = p.start = {}; }), "lower"},
      {with([](auto& p) { p.upper = {2.0}; }), "upper"},
      {with([](auto& p) {
         p.start = {0.0, 0.0, 0.0};
       }),
       "start"},
      {with([](auto& p) { p.lower[1] = -INFINITY; }), "lower[1]"},
      {with([](auto& p) { p.upper[0] = std::nan(""); }), "upper[0]"},
      {with([](auto& p) { p.lower[0] = 2.0; }), "lower[0]"},
      {with([](auto& p) { p.start[1] = std::nan(""); }), "start[1]"},
      {with([](auto& p) { p.evaluate = nullptr; }), "evaluate"},
  };
  for (const auto& c : cases) {
    SCOPED_TRACE(c.field);
    try {
      (void)minimize(c.problem, {});
      ADD_FAILURE() << "no exception";
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find(c.field), std::string::npos) << e.what();
    }
  }
}

}  // namespace
}  // namespace decotune::tuning
