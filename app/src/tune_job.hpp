#pragma once
// One tuning job, as `decotune tune` and `decotune batch` run it: a preset, a scenario and the
// effective TuningSpec in; the tuning result, the tuned preset, the JSON document (report.json,
// `tune --json`) and the report texts out. Also what both commands share around a run: the
// progress reporter on stderr and the SIGINT/SIGTERM stop.

#include <chrono>
#include <functional>
#include <nlohmann/json.hpp>
#include <ostream>
#include <string>
#include <vector>

#include "decotune/presets/presets.hpp"
#include "decotune/tuning/tune.hpp"

namespace decotune::cli {

/// Whether SIGINT or SIGTERM arrived while a StopOnSignals was alive (cleared when one is made).
bool stop_requested() noexcept;

/// Installs the stop handlers for its lifetime and restores the previous ones after.
class StopOnSignals {
 public:
  StopOnSignals();
  StopOnSignals(const StopOnSignals&) = delete;
  StopOnSignals& operator=(const StopOnSignals&) = delete;
  ~StopOnSignals();

 private:
  void (*previous_int_)(int);
  void (*previous_term_)(int);
};

/// "4.2 s", "3 min 07 s".
std::string format_seconds(double s);

/// Whether `err` is std::cerr on a terminal (progress is then a bar redrawn in place).
bool is_terminal(const std::ostream& err);

/// Progress on stderr: a bar redrawn in place on a terminal, a plain line every few seconds
/// otherwise (logs, cluster jobs), "<label>: <part>: 3/15 evaluations, best cost ...", and how
/// each part ended. Asks the run to stop once stop_requested().
class ProgressReporter {
 public:
  ProgressReporter(std::ostream& err, bool terminal, int budget,
                   std::string label = "decotune tune");

  bool operator()(tuning::Part part, const tuning::Progress& p);
  /// Prints how the last part ended (once), and ends the bar's line.
  void finish();

 private:
  void print(const tuning::Progress& p);

  std::ostream& err_;
  bool terminal_;
  int budget_;
  std::string label_;
  tuning::Part part_{tuning::Part::kAll};
  tuning::Progress last_progress_{};
  int printed_{0};  // evaluations of the last line printed
  bool seen_{false};
  bool drawn_{false};
  std::chrono::steady_clock::time_point last_{};
};

/// What a tuning job runs: `spec` is the preset's tuning section with any overrides applied.
struct TuneJob {
  presets::Preset preset;
  presets::Scenario scenario;
  tuning::TuningSpec spec;
};

/// What it gives.
struct TuneJobResult {
  tuning::TuneResult result;
  std::string scenario_name;
  presets::Preset tuned;  ///< the preset with the tuned set and the job's scenario
  std::vector<std::string> violated_before;  ///< constraint ids, on the training seeds
  std::vector<std::string> violated_after;
  bool stopped{false};  ///< the search was stopped (the best set so far is in `tuned`)
  std::vector<tuning::BoundFlag> bounds;  ///< the tuned parameters on (within 1 % of) a bound
  /// report.json: {"preset", "scenario", "initial_cost", "final_cost", "validation",
  /// "evaluations", "termination", "decoupled", "params", "initial_params", "training_seeds",
  /// "elapsed_s", "constraints", "metrics", "sub_problems", "bounds", "spread", "sensitivity",
  /// "scenarios", "worse"}.
  /// Only elapsed_s depends on timing.
  nlohmann::json document;

  /// Exit 1: stopped, or a constraint fails after tuning.
  [[nodiscard]] bool negative() const noexcept { return stopped || !violated_after.empty(); }
};

/// Runs the job with `options` (threads and progress; any spec overrides in it must already be
/// in job.spec). Throws std::invalid_argument for an invalid spec or scenario.
TuneJobResult run_tune_job(const TuneJob& job, const tuning::TuneOptions& options);

/// params.json: {"preset": the tuned preset's name, "params"}.
std::string params_json_text(const TuneJob& job, const TuneJobResult& r);
/// report.md.
std::string markdown_report(const TuneJob& job, const TuneJobResult& r);
/// cost_history.svg.
std::string cost_history_svg(const TuneJobResult& r);
/// sensitivity.svg: the tornado plot of the local sensitivity (the cost at -10 %/+10 % and
/// -50 %/+50 % of each parameter, widest first, around the tuned validation cost).
std::string sensitivity_svg(const TuneJob& job, const TuneJobResult& r);
/// The stderr lines of the parameters on a bound: "tune: k1 = 0.01 is on its lower bound 0.01
/// (log scale): widen the range: ...", one per flag.
std::string bound_flag_lines(const TuneJob& job, const TuneJobResult& r);

/// The stderr lines of a run's worsenings: "<label>: the tuned set is worse than the start on
/// paper-flight: tracking_rms 0.0741 -> 0.103 (+39 %)", one per worsening.
std::string worse_lines(const TuneJobResult& r, std::string_view label);

/// The name of a free parameter in params.json, the report and the workbench: "k1" when tied,
/// "x.k1" for a channel's own, "kp1" for a control gain.
std::string parameter_name(const tuning::FreeParameter& p);

/// {"k1": value, ...}: the free parameters of `spec` in `c`.
nlohmann::json parameters_json(const tuning::TuningSpec& spec, const tuning::Candidate& c);

}  // namespace decotune::cli
