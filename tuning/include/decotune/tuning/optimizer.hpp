#pragma once
// The optimiser: NLopt behind one Options struct in and one Summary out (the Ceres style), so no
// NLopt type reaches a caller. It minimises a cost over a box, with inequality constraints
// g_i(x) <= 0, and never lets a failed evaluation (NaN, Inf, an exception) poison the search: such
// a point costs `penalty`.

#include <cstdint>
#include <functional>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

namespace decotune::tuning {

/// The NLopt algorithms offered. Local derivative-free: COBYLA (handles constraints itself),
/// BOBYQA, SBPLX, Nelder-Mead. Global: DIRECT-L, CRS2, ISRES (handles constraints itself), ESCH,
/// MLSL (runs `local_algorithm` from low-discrepancy starting points). AUGLAG: the augmented
/// Lagrangian around `local_algorithm`. An algorithm that cannot take constraints is wrapped in
/// AUGLAG automatically when the problem has some.
enum class Algorithm {
  kCobyla,
  kBobyqa,
  kSbplx,
  kNelderMead,
  kDirectL,
  kCrs2,
  kIsres,
  kEsch,
  kMlsl,
  kAuglag,
};

/// "cobyla", "bobyqa", "sbplx", "nelder-mead", "direct-l", "crs2", "isres", "esch", "mlsl",
/// "auglag".
std::string_view to_string(Algorithm a) noexcept;
std::optional<Algorithm> parse_algorithm(std::string_view name) noexcept;
/// Whether NLopt's version of the algorithm accepts inequality constraints itself.
bool handles_constraints(Algorithm a) noexcept;
/// Whether it is a global algorithm (needs finite bounds, ignores the start point's locality).
bool is_global(Algorithm a) noexcept;
/// Whether it is a local algorithm, one MLSL or AUGLAG can run inside: cobyla, bobyqa, sbplx,
/// nelder-mead.
bool is_local(Algorithm a) noexcept;

/// A constraint value counts as satisfied up to this slack (g_i <= 1e-9), so a point that NLopt
/// leaves on the boundary with a rounding error is still feasible.
inline constexpr double kFeasibilitySlack = 1e-9;

/// Why the optimiser stopped.
enum class Termination {
  kConverged,        ///< ftol_rel or xtol_rel (or NLopt's stopval) reached
  kMaxEvaluations,   ///< max_evaluations used
  kMaxTime,          ///< max_time_s used
  kStopped,          ///< the progress callback asked to stop (Ctrl-C, SIGTERM, a GUI button)
  kRoundoffLimited,  ///< NLopt's roundoff_limited: the best point so far is returned
  kFailure,          ///< any other NLopt failure; `message` says which
};
std::string_view to_string(Termination t) noexcept;

/// What the progress callback sees after each evaluation.
struct Progress {
  int evaluations{0};
  double best_cost{0.0};  ///< the best feasible cost so far (the best cost when none is feasible)
  double last_cost{0.0};
  double elapsed_s{0.0};
  /// The point best_cost is of, in the optimiser's variables.
  std::vector<double> best_x;
  /// Filled by tune() only (empty from minimize()): the value of each of the spec's free
  /// parameters, in spec.parameters order and in its own unit (not its log), in the run's best
  /// set so far: the current search's best point, the results of the searches before it, the
  /// start for the rest. What a live parameter trace draws.
  std::vector<double> parameters;
};

struct OptimizerOptions {
  Algorithm algorithm{Algorithm::kSbplx};
  /// The local optimiser of MLSL and AUGLAG (and of the automatic AUGLAG wrapping).
  Algorithm local_algorithm{Algorithm::kSbplx};
  int max_evaluations{300};  ///< >= 1; the total over all starts
  double max_time_s{0.0};    ///< wall time; 0 = no limit
  double ftol_rel{1e-6};     ///< relative change of the cost that counts as converged; 0 = off
  double xtol_rel{1e-6};     ///< relative change of x (in the scaled variables); 0 = off
  /// Multi-start: the first start is the given point; starts - 1 more are drawn uniformly in the
  /// box from `seed`. The evaluation budget is shared.
  int starts{1};
  std::uint64_t seed{1};     ///< for the stochastic algorithms and the extra starts
  double penalty{1e6};       ///< cost of an evaluation that fails or gives a non-finite value
  /// Called after each evaluation; returning false stops the run (Termination::kStopped).
  std::function<bool(const Progress&)> progress;

  /// Every value in range (max_evaluations >= 1, starts >= 1, tolerances and time >= 0 and
  /// finite, penalty finite); local_algorithm must be a local one. On failure writes the reason
  /// (naming the field) to *why.
  [[nodiscard]] bool is_valid(std::string* why = nullptr) const;
};

/// One evaluation: the cost and the constraint values g_i (feasible when every g_i <= 0).
struct Evaluation {
  double cost{0.0};
  std::vector<double> constraints;
};

/// The problem in the optimiser's variables (the caller does any scaling: log scale, [0, 1]).
struct OptimizationProblem {
  std::vector<double> lower;  ///< finite
  std::vector<double> upper;  ///< finite, > lower
  std::vector<double> start;  ///< inside the box (clamped into it if not)
  std::size_t constraint_count{0};
  /// Evaluates a point; called once per point whatever the algorithm asks for (the wrapper keeps
  /// the last evaluation for the constraint callbacks). May throw: the point then costs the
  /// penalty and every constraint counts as violated.
  std::function<Evaluation(std::span<const double> x)> evaluate;
};

struct Summary {
  Termination termination{Termination::kFailure};
  std::string message;  ///< NLopt's return code or the exception text, for the report
  Algorithm algorithm{Algorithm::kSbplx};
  bool wrapped_in_auglag{false};
  int evaluations{0};
  double initial_cost{0.0};     ///< at `start`
  double final_cost{0.0};       ///< at `x`
  std::vector<double> x;        ///< the best point found: feasible if any evaluated point was
  std::vector<double> constraints_at_x;
  bool feasible{false};         ///< every constraint <= 0 at x
  double elapsed_s{0.0};
  std::vector<double> history;  ///< the best cost after each evaluation

  /// One line: algorithm, termination, evaluations, initial and final cost, time.
  [[nodiscard]] std::string brief_report() const;
};

/// Minimises problem.evaluate over the box. Never throws for a valid problem: NLopt's exceptions
/// become the termination and message. Throws std::invalid_argument for invalid options or an
/// ill-formed problem (sizes, bounds), naming the field. The stochastic algorithms draw from
/// NLopt's random generator, which is NLopt's global state (seeded from `seed` before each
/// start): for a run to depend on its seed alone, two minimisations must not run concurrently in
/// one process.
Summary minimize(const OptimizationProblem& problem, const OptimizerOptions& options);

}  // namespace decotune::tuning
