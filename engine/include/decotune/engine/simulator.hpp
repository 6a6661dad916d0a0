#pragma once
// The multi-rate, deterministic simulator: the plant is integrated by RK4 at its fixed step,
// each sensor samples at its own rate (zero-order hold between samples), and the estimators run
// as the discrete-time algorithm at the flight code's period Ts. A run owns its random streams,
// so its result depends on the seed alone.

#include <cstddef>
#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "decotune/engine/metrics.hpp"
#include "decotune/engine/scenario.hpp"

namespace decotune {

/// One row of a trace, taken at an estimator sample time before the estimators step.
struct TraceSample {
  double t;         ///< (s)
  double x1;        ///< true position (m)
  double x2;        ///< true velocity (m/s)
  double sigma;     ///< true uncertainty (m/s^2)
  double h;         ///< known input (m/s^2)
  double d;         ///< large measurement error at the last position sample (m)
  double y1;        ///< held position reading (m)
  double y2;        ///< held velocity reading (m/s)
  double xh1, xh2;  ///< corrector estimates (m, m/s)
  double xh3, xh4;  ///< observer estimates (m/s, m/s^2)
  /// The Kalman baseline's position and velocity estimates (m, m/s); NaN when it does not run.
  double kf1, kf2;
};

using TraceCallback = std::function<void(const TraceSample&)>;

struct SimulationOptions {
  std::uint64_t seed{1};
  std::optional<double> duration_s;  ///< overrides the scenario's duration when set
  int trace_decimation{1};           ///< pass every n-th estimator sample to `trace` (n >= 1)
  TraceCallback trace;               ///< optional; the trace is streamed, never stored
};

enum class SimulationStatus {
  kCompleted,
  kDiverged,  ///< a state became non-finite or exceeded 1e12; `message` says when and where
  kLost,      ///< a flight's vehicle tumbled (|roll| or |pitch| past pi/2); `message` says when
};
/// "completed", "diverged", "lost".
std::string_view to_string(SimulationStatus s) noexcept;

/// Where a run diverged: the run stops at the first step whose result is out of range, takes no
/// further step and adds nothing of that result to the metrics.
struct Divergence {
  std::int64_t step{0};  ///< the estimator (control) step that diverged, counted from 1
  double t_s{0.0};       ///< the time that step was taken at (s)
  /// The estimates the step produced and the true state at t_s, by name ("xh1", "x1"; a flight's
  /// "x", "theta", "z.xh2"), in the order the message lists them.
  std::vector<std::pair<std::string, double>> state;
};

struct SimulationResult {
  SimulationStatus status{SimulationStatus::kCompleted};
  std::string message;
  std::optional<Divergence> divergence;  ///< set when status is kDiverged
  double end_time_s{0.0};
  std::int64_t estimator_steps{0};
  Metrics metrics;
};

/// Runs `estimators` (the scenario's channel of the set, discretised as the set says) on the
/// open-loop double integrator of `scenario`.
/// Throws std::invalid_argument when the scenario or the parameters cannot be simulated
/// (non-positive periods or durations, invalid estimator parameters); the message names the field.
SimulationResult simulate(const DoubleIntegratorScenario& scenario, const EstimatorSet& estimators,
                          const SimulationOptions& options = {});

/// Checks that the scenario can be simulated; on failure writes the reason to *why.
bool is_valid(const DoubleIntegratorScenario& scenario, std::string* why);

/// At most this many plant steps plus sensor and estimator samples in one run (a few minutes
/// of one core); a longer run is refused rather than left to run for days.
inline constexpr double kMaxSimulationEvents = 2e9;
/// At most this many terms (each sine of a random component counts) in h and sigma together.
inline constexpr std::size_t kMaxSignalTerms = 16384;

/// Plant steps plus sensor and estimator samples a run of `duration_s` takes.
double simulation_events(const DoubleIntegratorScenario& scenario, double sample_period_s,
                         double duration_s);

}  // namespace decotune
