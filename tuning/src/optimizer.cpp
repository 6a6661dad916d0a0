#include "decotune/tuning/optimizer.hpp"

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <exception>
#include <new>
#include <nlopt.hpp>
#include <stdexcept>
#include <utility>

#include "decotune/engine/number_format.hpp"
#include "decotune/engine/random.hpp"

namespace decotune::tuning {
namespace {

using Clock = std::chrono::steady_clock;

struct AlgorithmInfo {
  Algorithm algorithm;
  std::string_view name;
  nlopt::algorithm nlopt;
  bool handles_constraints;
  bool global;
};

constexpr std::array<AlgorithmInfo, 10> kAlgorithms{{
    {Algorithm::kCobyla, "cobyla", nlopt::LN_COBYLA, true, false},
    {Algorithm::kBobyqa, "bobyqa", nlopt::LN_BOBYQA, false, false},
    {Algorithm::kSbplx, "sbplx", nlopt::LN_SBPLX, false, false},
    {Algorithm::kNelderMead, "nelder-mead", nlopt::LN_NELDERMEAD, false, false},
    {Algorithm::kDirectL, "direct-l", nlopt::GN_DIRECT_L, false, true},
    {Algorithm::kCrs2, "crs2", nlopt::GN_CRS2_LM, false, true},
    {Algorithm::kIsres, "isres", nlopt::GN_ISRES, true, true},
    {Algorithm::kEsch, "esch", nlopt::GN_ESCH, false, true},
    // MLSL takes constraints only when its local optimiser does; AUGLAG around it is simpler.
    {Algorithm::kMlsl, "mlsl", nlopt::G_MLSL_LDS, false, true},
    {Algorithm::kAuglag, "auglag", nlopt::AUGLAG, true, false},
}};

const AlgorithmInfo* find_info(Algorithm a) noexcept {
  for (const auto& info : kAlgorithms) {
    if (info.algorithm == a) return &info;
  }
  return nullptr;
}

std::string format_double(double v) {
  char buf[32];
  decotune::c_snprintf(buf, sizeof buf, "%.3g", v);
  return buf;
}

std::string nlopt_code(nlopt::result r) {
  const char* s = nlopt_result_to_string(static_cast<nlopt_result>(r));
  return s != nullptr ? std::string(s) : "NLopt result " + std::to_string(static_cast<int>(r));
}

/// One evaluated point, with the feasibility verdict the best-point rule needs.
struct Point {
  std::vector<double> x;
  Evaluation evaluation;
  bool feasible{true};
  double violation{0.0};  ///< sum of the positive constraint values
};

/// Whether `a` is better than `b`: a feasible point beats an infeasible one; two feasible points
/// compare by cost, two infeasible ones by total violation (then cost). Ties keep the older point.
bool better(const Point& a, const Point& b) {
  if (a.feasible != b.feasible) return a.feasible;
  if (a.feasible) return a.evaluation.cost < b.evaluation.cost;
  if (a.violation != b.violation) return a.violation < b.violation;
  return a.evaluation.cost < b.evaluation.cost;
}

/// The state of one minimize() call, shared by every start: the evaluation cache, the counters,
/// the best point. NLopt's callbacks reach it through their `data` pointer.
class Run {
 public:
  Run(const OptimizationProblem& problem, const OptimizerOptions& options, Clock::time_point t0)
      : problem_(problem),
        options_(options),
        t0_(t0),
        failed_violation_(std::max(1.0, std::abs(options.penalty))),
        refused_(failed()) {}

  /// The evaluation at x: the cached one when x is the last point evaluated, a fresh call of the
  /// user's evaluate otherwise. Once the run must end (budget, time, stop request) a new point is
  /// not evaluated: NLopt is told to stop and gets a penalty value that is never recorded. Nor is
  /// a point with a non-finite coordinate.
  const Evaluation& at(const double* x) {
    const std::size_t n = problem_.lower.size();
    if (cache_valid_ && std::equal(x, x + n, cache_x_.begin())) return cache_;
    if (!std::all_of(x, x + n, [](double v) { return std::isfinite(v); })) {
      // COBYLA with both tolerances off ends up asking for NaN coordinates: never passed on.
      ++nonfinite_points_;
      return refused();
    }
    if (halted()) {
      if (opt_ != nullptr) opt_->force_stop();
      return refused();
    }
    evaluate(std::span<const double>(x, n));
    return cache_;
  }

  /// Evaluates x (inside the box), records it and calls the progress callback.
  void evaluate(std::span<const double> x) {
    Point p;
    p.x.assign(x.begin(), x.end());
    p.evaluation = guarded_evaluate(x);
    for (double g : p.evaluation.constraints) {
      if (g > kFeasibilitySlack) p.feasible = false;
      if (g > 0.0) p.violation += g;
    }
    ++evaluations_;
    const double last_cost = p.evaluation.cost;
    cache_x_ = p.x;
    cache_ = p.evaluation;
    cache_valid_ = true;
    if (!best_ || better(p, *best_)) best_ = std::move(p);
    history_.push_back(best_->evaluation.cost);

    if (options_.max_time_s > 0.0 && elapsed_s() >= options_.max_time_s) time_exhausted_ = true;
    if (options_.progress) {
      const Progress progress{.evaluations = evaluations_,
                              .best_cost = best_->evaluation.cost,
                              .last_cost = last_cost,
                              .elapsed_s = elapsed_s(),
                              .best_x = best_->x};
      bool go_on = false;
      try {
        go_on = options_.progress(progress);
      } catch (const std::exception& e) {
        progress_error_ = std::string("the progress callback threw: ") + e.what();
      } catch (...) {
        progress_error_ = "the progress callback threw a non-standard exception";
      }
      if (!go_on) {
        stop_requested_ = true;
        if (opt_ != nullptr) opt_->force_stop();
      }
    }
  }

  // NLopt's callbacks. The user's exceptions are caught in evaluate(); anything else (bad_alloc)
  // NLopt's C++ layer turns into a forced stop and rethrows from optimize().
  static double objective(unsigned /*n*/, const double* x, double* /*grad*/, void* data) {
    return static_cast<Run*>(data)->at(x).cost;
  }
  static void constraints(unsigned m, double* result, unsigned /*n*/, const double* x,
                          double* /*grad*/, void* data) {
    const Evaluation& e = static_cast<Run*>(data)->at(x);
    std::copy_n(e.constraints.begin(), m, result);
  }

  void set_opt(nlopt::opt* opt) noexcept { opt_ = opt; }

  [[nodiscard]] bool halted() const noexcept {
    return stop_requested_ || budget_exhausted() || time_exhausted_;
  }
  [[nodiscard]] bool budget_exhausted() const noexcept {
    return evaluations_ >= options_.max_evaluations;
  }
  [[nodiscard]] bool time_exhausted() const noexcept { return time_exhausted_; }
  [[nodiscard]] bool stop_requested() const noexcept { return stop_requested_; }
  [[nodiscard]] const std::string& progress_error() const noexcept { return progress_error_; }
  [[nodiscard]] int evaluations() const noexcept { return evaluations_; }
  [[nodiscard]] int failed_evaluations() const noexcept { return failed_evaluations_; }
  [[nodiscard]] const std::string& first_failure() const noexcept { return first_failure_; }
  [[nodiscard]] int nonfinite_points() const noexcept { return nonfinite_points_; }
  [[nodiscard]] const Point& best() const { return *best_; }
  [[nodiscard]] std::vector<double> take_history() { return std::move(history_); }

  /// Wall time since minimize() began (s).
  [[nodiscard]] double elapsed_s() const {
    return std::chrono::duration<double>(Clock::now() - t0_).count();
  }
  [[nodiscard]] double remaining_time_s() const { return options_.max_time_s - elapsed_s(); }
  void mark_time_exhausted() noexcept { time_exhausted_ = true; }

 private:
  /// The user's evaluate, made safe: an exception, a non-finite value or a wrong number of
  /// constraint values gives the penalty cost and every constraint violated.
  Evaluation guarded_evaluate(std::span<const double> x) {
    std::string failure;
    try {
      Evaluation e = problem_.evaluate(x);
      if (e.constraints.size() != problem_.constraint_count) {
        failure = "evaluate returned " + std::to_string(e.constraints.size()) +
                  " constraint values, OptimizationProblem.constraint_count is " +
                  std::to_string(problem_.constraint_count);
      } else if (!std::isfinite(e.cost)) {
        failure = "evaluate returned a non-finite cost (" + format_double(e.cost) + ")";
      } else {
        for (std::size_t i = 0; i < e.constraints.size() && failure.empty(); ++i) {
          if (!std::isfinite(e.constraints[i])) {
            failure = "evaluate returned a non-finite constraint value (g[" + std::to_string(i) +
                      "] = " + format_double(e.constraints[i]) + ")";
          }
        }
      }
      if (failure.empty()) return e;
    } catch (const std::exception& ex) {
      failure = std::string("evaluate threw: ") + ex.what();
    } catch (...) {
      failure = "evaluate threw a non-standard exception";
    }
    if (failed_evaluations_++ == 0) {
      first_failure_ = "evaluation " + std::to_string(evaluations_ + 1) + ": " + failure;
    }
    return failed();
  }

  [[nodiscard]] Evaluation failed() const {
    return Evaluation{
        .cost = options_.penalty,
        .constraints = std::vector<double>(problem_.constraint_count, failed_violation_)};
  }
  /// What NLopt gets for a point that is not evaluated (never recorded as a point).
  const Evaluation& refused() const noexcept { return refused_; }

  const OptimizationProblem& problem_;
  const OptimizerOptions& options_;
  Clock::time_point t0_;
  double failed_violation_;   ///< the value of every constraint at a failed evaluation
  nlopt::opt* opt_{nullptr};  ///< the optimiser of the current start, for force_stop()

  std::vector<double> cache_x_;
  Evaluation cache_;
  bool cache_valid_{false};
  Evaluation refused_;

  int evaluations_{0};
  int failed_evaluations_{0};
  int nonfinite_points_{0};  ///< points with a NaN or infinite coordinate NLopt asked for
  std::string first_failure_;
  bool stop_requested_{false};
  bool time_exhausted_{false};
  std::string progress_error_;
  std::optional<Point> best_;
  std::vector<double> history_;
};

void check_problem(const OptimizationProblem& p) {
  auto fail = [](const std::string& what) {
    throw std::invalid_argument("minimize: OptimizationProblem." + what);
  };
  const std::size_t n = p.lower.size();
  if (n == 0) fail("lower is empty: the problem needs at least one variable");
  if (p.upper.size() != n) {
    fail("upper has " + std::to_string(p.upper.size()) + " values, lower has " + std::to_string(n));
  }
  if (p.start.size() != n) {
    fail("start has " + std::to_string(p.start.size()) + " values, lower has " + std::to_string(n));
  }
  for (std::size_t i = 0; i < n; ++i) {
    std::string index(1, '[');  // (not "[" + ...: GCC 12 warns falsely about that, -Wrestrict)
    index += std::to_string(i);
    index += ']';
    if (!std::isfinite(p.lower[i])) fail("lower" + index + " is not finite");
    if (!std::isfinite(p.upper[i])) fail("upper" + index + " is not finite");
    if (!(p.lower[i] < p.upper[i])) {
      fail("lower" + index + " = " + format_double(p.lower[i]) + " is not below upper" + index +
           " = " + format_double(p.upper[i]));
    }
    if (!std::isfinite(p.start[i])) fail("start" + index + " is not finite");
  }
  if (!p.evaluate) fail("evaluate is empty");
}

/// An NLopt optimiser for `a` with the run's tolerances and bounds; MLSL and AUGLAG get their
/// local optimiser (which gets the tolerances too).
nlopt::opt make_opt(Algorithm a, Algorithm local, const OptimizationProblem& problem,
                    const OptimizerOptions& options) {
  const auto n = static_cast<unsigned>(problem.lower.size());
  nlopt::opt opt(find_info(a)->nlopt, n);
  opt.set_lower_bounds(problem.lower);
  opt.set_upper_bounds(problem.upper);
  opt.set_ftol_rel(options.ftol_rel);
  opt.set_xtol_rel(options.xtol_rel);
  if (a == Algorithm::kMlsl || a == Algorithm::kAuglag) {
    opt.set_local_optimizer(make_opt(local, options.local_algorithm, problem, options));
  }
  return opt;
}

Termination from_result(nlopt::result r) {
  switch (r) {
    case nlopt::MAXEVAL_REACHED:
      return Termination::kMaxEvaluations;
    case nlopt::MAXTIME_REACHED:
      return Termination::kMaxTime;
    default:  // SUCCESS, STOPVAL_REACHED, FTOL_REACHED, XTOL_REACHED
      return Termination::kConverged;
  }
}

struct StartResult {
  Termination termination{Termination::kFailure};
  std::string message;
};

/// Points the run's force_stop() at `opt` while it optimises.
class CurrentOpt {
 public:
  CurrentOpt(Run& run, nlopt::opt& opt) noexcept : run_(run) { run_.set_opt(&opt); }
  ~CurrentOpt() { run_.set_opt(nullptr); }
  CurrentOpt(const CurrentOpt&) = delete;
  CurrentOpt& operator=(const CurrentOpt&) = delete;

 private:
  Run& run_;
};

/// Runs one start from x0 with what remains of the budget.
StartResult run_start(Run& run, std::vector<double> x0, bool first_start, std::uint64_t srand_seed,
                      const OptimizationProblem& problem, const OptimizerOptions& options,
                      Algorithm algorithm, bool wrap) {
  try {
    nlopt::opt opt = wrap ? make_opt(Algorithm::kAuglag, algorithm, problem, options)
                          : make_opt(algorithm, options.local_algorithm, problem, options);
    // NLopt counts every objective call, the ones the cache answers too (the start point, which
    // the first start has already evaluated, AUGLAG's repeated points, ESCH's revisits), so its
    // own limit would stop a search short of the budget. The wrapper counts the real evaluations
    // and force-stops at exactly max_evaluations; NLopt's limit is only a backstop, ten times the
    // remainder, against an algorithm that would ask for cached points forever.
    const int remaining = options.max_evaluations - run.evaluations();
    opt.set_maxeval(10 * remaining + (first_start ? 1 : 0));
    if (options.max_time_s > 0.0) opt.set_maxtime(run.remaining_time_s());
    opt.set_min_objective(&Run::objective, &run);
    if (problem.constraint_count > 0) {
      opt.add_inequality_mconstraint(&Run::constraints, &run,
                                     std::vector<double>(problem.constraint_count, 0.0));
    }
    // NLopt's random generator (CRS2, ISRES, ESCH, MLSL, and any algorithm's random choices) is
    // its own global state (thread-local in builds with thread-local storage, as Debian's 2.7.1
    // is): seeding it before each start makes the run depend on `seed` alone, provided no other
    // minimisation uses NLopt concurrently. Seeded for every algorithm: it costs nothing.
    nlopt::srand(static_cast<unsigned long>(srand_seed));
    const CurrentOpt current(run, opt);
    double f = 0.0;
    const nlopt::result r = opt.optimize(x0, f);
    return {from_result(r), nlopt_code(r)};
  } catch (const nlopt::roundoff_limited&) {
    return {Termination::kRoundoffLimited, "ROUNDOFF_LIMITED"};
  } catch (const nlopt::forced_stop&) {
    if (!run.progress_error().empty()) return {Termination::kFailure, run.progress_error()};
    if (run.stop_requested()) return {Termination::kStopped, "stopped by the progress callback"};
    if (run.budget_exhausted()) return {Termination::kMaxEvaluations, "max_evaluations used"};
    if (run.time_exhausted()) return {Termination::kMaxTime, "max_time_s used"};
    return {Termination::kFailure, "FORCED_STOP"};
  } catch (const std::invalid_argument& e) {
    return {Termination::kFailure, std::string("NLopt: invalid argument: ") + e.what()};
  } catch (const std::bad_alloc&) {
    return {Termination::kFailure, "NLopt: out of memory"};
  } catch (const std::exception& e) {
    return {Termination::kFailure, std::string("NLopt: ") + e.what()};
  }
}

}  // namespace

std::string_view to_string(Algorithm a) noexcept {
  const AlgorithmInfo* info = find_info(a);
  return info != nullptr ? info->name : std::string_view("unknown");
}

std::optional<Algorithm> parse_algorithm(std::string_view name) noexcept {
  for (const auto& info : kAlgorithms) {
    if (info.name == name) return info.algorithm;
  }
  return std::nullopt;
}

bool handles_constraints(Algorithm a) noexcept {
  const AlgorithmInfo* info = find_info(a);
  return info != nullptr && info->handles_constraints;
}

bool is_local(Algorithm a) noexcept {
  const AlgorithmInfo* info = find_info(a);
  return info != nullptr && !info->global && a != Algorithm::kAuglag;
}

bool is_global(Algorithm a) noexcept {
  const AlgorithmInfo* info = find_info(a);
  return info != nullptr && info->global;
}

std::string_view to_string(Termination t) noexcept {
  switch (t) {
    case Termination::kConverged:
      return "converged";
    case Termination::kMaxEvaluations:
      return "max-evaluations";
    case Termination::kMaxTime:
      return "max-time";
    case Termination::kStopped:
      return "stopped";
    case Termination::kRoundoffLimited:
      return "roundoff-limited";
    case Termination::kFailure:
      return "failure";
  }
  return "unknown";
}

bool OptimizerOptions::is_valid(std::string* why) const {
  auto fail = [why](const std::string& reason) {
    if (why != nullptr) *why = "OptimizerOptions." + reason;
    return false;
  };
  if (find_info(algorithm) == nullptr) return fail("algorithm is not a known algorithm");
  if (!is_local(local_algorithm)) {
    return fail(
        "local_algorithm must be a local algorithm (cobyla, bobyqa, sbplx, nelder-mead), "
        "not " +
        std::string(to_string(local_algorithm)));
  }
  if (max_evaluations < 1) {
    return fail("max_evaluations must be >= 1 (is " + std::to_string(max_evaluations) + ")");
  }
  if (!(std::isfinite(max_time_s) && max_time_s >= 0.0)) {
    return fail("max_time_s must be finite and >= 0 (is " + format_double(max_time_s) + ")");
  }
  if (!(std::isfinite(ftol_rel) && ftol_rel >= 0.0)) {
    return fail("ftol_rel must be finite and >= 0 (is " + format_double(ftol_rel) + ")");
  }
  if (!(std::isfinite(xtol_rel) && xtol_rel >= 0.0)) {
    return fail("xtol_rel must be finite and >= 0 (is " + format_double(xtol_rel) + ")");
  }
  if (starts < 1) return fail("starts must be >= 1 (is " + std::to_string(starts) + ")");
  if (!std::isfinite(penalty)) return fail("penalty must be finite");
  return true;
}

std::string Summary::brief_report() const {
  std::string line(to_string(algorithm));
  if (wrapped_in_auglag) line += " in auglag";
  line += ": ";
  switch (termination) {
    case Termination::kConverged:
      line += "converged";
      break;
    case Termination::kMaxEvaluations:
      line += "stopped at max_evaluations";
      break;
    case Termination::kMaxTime:
      line += "stopped at max_time_s";
      break;
    case Termination::kStopped:
      line += "stopped on request";
      break;
    case Termination::kRoundoffLimited:
      line += "roundoff-limited";
      break;
    case Termination::kFailure:
      line += "failed (" + message + ")";
      break;
  }
  char buf[160];
  decotune::c_snprintf(buf, sizeof buf, " after %d evaluations, cost %s -> %s%s (%s s)",
                       evaluations, format_double(initial_cost).c_str(),
                       format_double(final_cost).c_str(), feasible ? "" : ", infeasible",
                       elapsed_s >= 100.0 ? std::to_string(std::lround(elapsed_s)).c_str()
                                          : format_double(elapsed_s).c_str());
  return line + buf;
}

Summary minimize(const OptimizationProblem& problem, const OptimizerOptions& options) {
  const Clock::time_point t0 = Clock::now();
  if (std::string why; !options.is_valid(&why)) throw std::invalid_argument("minimize: " + why);
  check_problem(problem);

  const std::size_t n = problem.lower.size();
  const bool wrap = problem.constraint_count > 0 && !handles_constraints(options.algorithm);
  Summary summary;
  summary.algorithm = options.algorithm;
  summary.wrapped_in_auglag = wrap;

  std::vector<double> start(n);
  for (std::size_t i = 0; i < n; ++i) {
    start[i] = std::clamp(problem.start[i], problem.lower[i], problem.upper[i]);
  }

  Run run(problem, options, t0);
  run.evaluate(start);
  summary.initial_cost = run.best().evaluation.cost;

  // The extra starts, uniform in the box. A generator of its own, apart from NLopt's.
  Rng rng(options.seed);
  StartResult result{Termination::kConverged, "the start point is the only evaluation"};
  for (int k = 0; k < options.starts; ++k) {
    std::vector<double> x0 = start;
    if (k > 0) {
      for (std::size_t i = 0; i < n; ++i) {
        x0[i] = problem.lower[i] + rng.uniform() * (problem.upper[i] - problem.lower[i]);
      }
    }
    if (!run.progress_error().empty()) {
      result = {Termination::kFailure, run.progress_error()};
      break;
    }
    if (run.stop_requested()) {
      result = {Termination::kStopped, "stopped by the progress callback"};
      break;
    }
    if (run.budget_exhausted()) {
      result = {Termination::kMaxEvaluations, "max_evaluations used"};
      break;
    }
    if (options.max_time_s > 0.0 && run.remaining_time_s() <= 0.0) run.mark_time_exhausted();
    if (run.time_exhausted()) {
      result = {Termination::kMaxTime, "max_time_s used"};
      break;
    }
    result = run_start(run, std::move(x0), k == 0,
                       splitmix64(options.seed) + static_cast<std::uint64_t>(k), problem, options,
                       options.algorithm, wrap);
    if (options.starts > 1) {
      result.message = "start " + std::to_string(k + 1) + " of " + std::to_string(options.starts) +
                       ": " + result.message;
    }
    const bool budget_left = !run.halted();
    if (result.termination == Termination::kFailure ||
        result.termination == Termination::kStopped ||
        result.termination == Termination::kMaxTime ||
        (result.termination == Termination::kMaxEvaluations && !budget_left)) {
      break;
    }
  }

  const Point& best = run.best();
  summary.termination = result.termination;
  summary.message = std::move(result.message);
  if (run.failed_evaluations() > 0) {
    summary.message += "; " + std::to_string(run.failed_evaluations()) +
                       " failed evaluation(s), the first at " + run.first_failure();
  }
  if (run.nonfinite_points() > 0) {
    summary.message += "; NLopt asked for " + std::to_string(run.nonfinite_points()) +
                       " point(s) with a non-finite coordinate (not evaluated)";
  }
  summary.evaluations = run.evaluations();
  summary.x = best.x;
  summary.final_cost = best.evaluation.cost;
  summary.constraints_at_x = best.evaluation.constraints;
  summary.feasible = best.feasible;
  summary.history = run.take_history();
  summary.elapsed_s = run.elapsed_s();
  return summary;
}

}  // namespace decotune::tuning
