#pragma once
// What the subcommands of the command line share: their argument structs, their entry points,
// and the checks of flag values.

#include <cstdint>
#include <optional>
#include <ostream>
#include <stdexcept>
#include <string>
#include <vector>

#include "decotune/engine/parameters.hpp"
#include "decotune/engine/scenario.hpp"
#include "decotune/tuning/tune.hpp"

namespace decotune::cli {

/// `tune` and `batch` refuse a --threads above what tune() runs (tuning::kMaxThreads) rather
/// than cap it silently.
using tuning::kMaxThreads;

/// Bad input found by the command line itself (not by a loader): reported with exit code 2.
struct UsageError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

/// A number as a message shows it: shortest of fixed and exponent form, 6 digits ("10", "1e+09").
std::string text(double v);

/// Throws UsageError "<flag>: expected <what>, got <v>" unless v is unset or finite and > 0.
void require_positive(const std::optional<double>& v, const char* flag, const char* what);
/// `text` as an unsigned 64-bit integer; throws UsageError naming `flag` for anything else
/// (signs, fractions, exponents, values beyond 2^64 - 1).
std::uint64_t parse_seed(const std::string& text, const char* flag);
/// The channel named `name`; throws UsageError naming `flag` for anything else.
Channel parse_channel_flag(const std::string& name, const char* flag);
/// The channel named `name` for a run on `scenario`: of the scenario's own kind (is_angular),
/// since its error bound, noise and trajectory are in its channel's unit (m or rad); throws
/// UsageError naming `flag` otherwise, saying what to give instead (a scenario file of the
/// channel's kind, and the quadrotor flight when `flight_too`).
Channel scenario_channel_flag(const std::string& name, const char* flag,
                              const DoubleIntegratorScenario& scenario, bool flight_too);

struct SimulateArgs {
  std::string preset{"paper"};
  std::string scenario;
  std::string seed{"1"};  ///< parsed as an unsigned 64-bit integer
  std::optional<double> duration_s;
  std::string out_dir;
  bool json{false};
  std::string discretisation;
  std::optional<double> sample_period_s;
  std::string channel;
  int decimation{1};
};

int run_simulate(const SimulateArgs& args, std::ostream& out, std::ostream& err);

struct DfArgs {
  std::optional<double> alpha;
  std::optional<double> amplitude;
  bool json{false};
};
int run_df(const DfArgs& args, std::ostream& out);

struct AnalyzeArgs {
  std::string preset{"paper"};
  std::optional<double> amplitude;  ///< A_c1 for the corrector and A_o for the observer
  std::string channel;              ///< empty: the scenario's own channel
  std::string scenario;             ///< default: the preset's
  bool verify{false};  ///< measure every prediction on the nonlinear discrete estimator
  bool json{false};
};
int run_analyze(const AnalyzeArgs& args, std::ostream& out);

struct CheckArgs {
  std::string preset{"paper"};
  std::string scenario;  ///< default: the preset's
  std::string target;    ///< flight computer for firmware.step_time: "" (none), "atmega2560",
                         ///< "cortex-m4f" or "host"
  bool fast_pow{false};  ///< the target's costs with deco_fast_powf (an export with --fast-pow)
  bool strict{false};
  bool json{false};
};
int run_check(const CheckArgs& args, std::ostream& out);

struct TuneArgs {
  std::string preset{"paper"};
  std::string scenario;   ///< default: the preset's
  std::string algorithm;  ///< default: the preset's tuning.optimizer.algorithm
  std::optional<int> max_evaluations;
  std::optional<int> seeds;    ///< training seeds; default: the preset's
  std::optional<int> threads;  ///< default: all cores
  std::string out_dir;
  bool json{false};
};
int run_tune(const TuneArgs& args, std::ostream& out, std::ostream& err);

struct BatchArgs {
  std::string jobs;          ///< the jobs file
  std::string shard{"1/1"};  ///< K/N: the jobs j with j mod N = K - 1
  std::string out_dir;
  std::optional<int> threads;  ///< default: all cores
  bool force{false};           ///< run jobs whose result exists again
  bool list{false};            ///< print the shard's jobs, run nothing
  bool json{false};
};
int run_batch(const BatchArgs& args, std::ostream& out, std::ostream& err);

struct MergeArgs {
  std::vector<std::string> dirs;
  std::string out;  ///< the ranking as JSON; none: printed only
  bool json{false};
};
int run_merge(const MergeArgs& args, std::ostream& out, std::ostream& err);

struct ExportArgs {
  std::string preset{"paper"};
  std::string format;  ///< c-header, json, px4-params or ardupilot-param
  std::string out;     ///< the file; c-header writes decotune_estimators.h and .c beside it
  bool force{false};   ///< export a set that fails error-severity rules (recorded in the file)
  std::optional<std::string> vehicle_id;  ///< --vehicle-id as given: px4-params only, 1..255
  /// --fast-pow: the C code with deco_fast_powf (c-header, px4-module, ardupilot-library only)
  bool fast_pow{false};
};
int run_export(const ExportArgs& args, std::ostream& out, std::ostream& err);

struct PlotArgs {
  std::string preset{"paper"};
  std::string scenario;       ///< default: the preset's; double-integrator scenarios only
  std::string compare;        ///< a second preset overlaid dashed on every figure; none: ""
  std::string figure{"all"};  ///< one of workbench::figure_ids(), or "all"
  std::string format;         ///< png or pdf; default: pdf for an --out ending in .pdf, else png
  std::string out;            ///< the file for one figure; the folder for "all" (<id>.png/.pdf)
  std::string seed{"1"};      ///< parsed as an unsigned 64-bit integer
  /// Amplitudes of the quasi-linear models of the Bode plots: A_c1 (m or rad) and A_o (m/s or
  /// rad/s); default: the preset's tolerances.
  std::optional<double> corrector_amplitude;
  std::optional<double> observer_amplitude;
  int width{1000};  ///< pixels (png) or points (pdf)
  int height{600};
};
/// Implemented in app/qt/src/cmd_plot.cpp (it draws with Qt).
int run_plot(const PlotArgs& args, std::ostream& out, std::ostream& err);

}  // namespace decotune::cli
