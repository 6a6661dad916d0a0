// decotune tune: the tuning run of a preset's `tuning:` section on a scenario, its progress on
// stderr, and its outputs: the tuned preset, report.json, report.md, params.json and the cost
// history plot. Ctrl-C or SIGTERM stops the search cleanly; the best set so far is written.
#include <filesystem>
#include <nlohmann/json.hpp>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "cli.hpp"
#include "commands.hpp"
#include "decotune/presets/presets.hpp"
#include "decotune/tuning/tune.hpp"
#include "export.hpp"
#include "out_folder.hpp"
#include "tune_job.hpp"

namespace decotune::cli {

namespace fs = std::filesystem;
using tuning::Part;

namespace {

/// " k1 = 0.5 k2 = 30 ...": the tuned free parameters, as the summary prints them.
std::string parameters_line(const tuning::TuningSpec& spec, const tuning::TuneResult& result) {
  std::string line;
  const nlohmann::json params = parameters_json(spec, result.tuned);
  for (auto it = params.begin(); it != params.end(); ++it) {
    line += " " + it.key() + " = " + it.value().dump();
  }
  return line;
}

}  // namespace

int run_tune(const TuneArgs& args, std::ostream& out, std::ostream& err) {
  tuning::TuneOptions options;
  if (!args.algorithm.empty()) {
    options.algorithm = tuning::parse_algorithm(args.algorithm);
    if (!options.algorithm) {
      throw UsageError(
          "--algorithm: expected cobyla, bobyqa, sbplx, nelder-mead, direct-l, "
          "crs2, isres, esch, mlsl or auglag, got '" +
          args.algorithm + "'");
    }
  }
  if (args.max_evaluations && *args.max_evaluations < 1) {
    throw UsageError("--max-evals: expected an integer >= 1, got " +
                     std::to_string(*args.max_evaluations));
  }
  // The preset's limit (every seed is held in memory and run at every evaluation).
  if (args.seeds && (*args.seeds < 1 || *args.seeds > presets::kMaxSeedCount)) {
    throw UsageError("--seeds: expected an integer >= 1 and at most " +
                     std::to_string(presets::kMaxSeedCount) + ", got " +
                     std::to_string(*args.seeds));
  }
  // tune() runs at most kMaxThreads threads whatever it is asked; asking for more is a mistake
  // better reported than silently capped.
  if (args.threads && (*args.threads < 1 || *args.threads > kMaxThreads)) {
    throw UsageError("--threads: expected an integer >= 1 and at most " +
                     std::to_string(kMaxThreads) + ", got " + std::to_string(*args.threads));
  }
  options.max_evaluations = args.max_evaluations;
  options.training_seeds = args.seeds;
  options.threads = args.threads.value_or(0);
  options.sensitivity = true;

  const presets::Preset preset = presets::load_preset(args.preset);
  const presets::Scenario scenario =
      args.scenario.empty() ? preset.scenario : presets::load_scenario(args.scenario);
  const std::string scenario_name = presets::scenario_name(scenario);
  tuning::TuningSpec spec = preset.tuning;
  if (options.algorithm) spec.algorithm = *options.algorithm;
  if (options.max_evaluations) spec.max_evaluations = *options.max_evaluations;
  if (options.training_seeds) spec.training_seeds = *options.training_seeds;

  // The output folder is made before the run, so a bad --out is found before minutes of work.
  std::optional<OutFolder> folder;
  if (!args.out_dir.empty()) folder.emplace(args.out_dir);

  ProgressReporter reporter(err, is_terminal(err), spec.max_evaluations);
  options.progress = [&reporter](Part part, const tuning::Progress& p) {
    return reporter(part, p);
  };
  const TuneJob job{preset, scenario, spec};
  // Alive until the outputs are written: a signal during the writes is then noted, not fatal,
  // and the folder is complete.
  const StopOnSignals stop_on_signals;
  const TuneJobResult r = [&] {
    try {
      return run_tune_job(job, options);
    } catch (const std::invalid_argument& e) {
      // tune() refuses a problem it cannot run in its own terms ("scenario: duration_s /
      // sample_period_s and the seeds ask for ..."): say which file the field is in, the
      // scenario's (--scenario, or the preset with its scenario section) or the preset's.
      const std::string what = e.what();
      const bool scenario_field = what.starts_with("scenario:");
      throw UsageError((scenario_field && !args.scenario.empty() ? args.scenario : args.preset) +
                       ": " + what);
    }
  }();
  reporter.finish();
  const tuning::TuneResult& result = r.result;
  const std::vector<std::string>& after = r.violated_after;
  const nlohmann::json& doc = r.document;

  if (folder) {
    const fs::path& dir = folder->path();
    std::vector<ExportFile> files = {
        {dir / "tuned.yaml", presets::to_yaml(r.tuned)},
        {dir / "report.json", doc.dump(2) + "\n"},
        {dir / "params.json", params_json_text(job, r)},
        {dir / "report.md", markdown_report(job, r)},
        {dir / "cost_history.svg", cost_history_svg(r)},
    };
    if (!result.sensitivity.empty())
      files.push_back({dir / "sensitivity.svg", sensitivity_svg(job, r)});
    // The firmware header of the tuned set, with the reference implementation beside it, as
    // `decotune export --format c-header` writes them (docs/firmware.md).
    std::string tuning_line =
        "cost " + text(result.initial_cost) + " -> " + text(result.final_cost) +
        " on the training seeds, " + text(result.initial_validation_cost) + " -> " +
        text(result.final_validation_cost) + " on the validation seeds; " +
        (after.empty()
             ? std::string("every constraint met")
             : std::to_string(after.size()) + " constraints violated, first " + after.front());
    ExportProvenance provenance = export_provenance(r.tuned, args.preset);
    provenance.scenario = scenario_name;  // the scenario tuned on, which --scenario may name
    provenance.tuning = std::move(tuning_line);
    for (ExportFile& f : export_files(r.tuned.estimators, provenance, ExportFormat::kCHeader,
                                      dir / "decotune_params.h")) {
      files.push_back(std::move(f));
    }
    try {
      write_all_or_none(files);
    } catch (const std::exception&) {
      // The run may have taken hours: its result is not lost with the folder.
      err << "decotune tune: " << dir.string()
          << " not written; the tuned parameters:" << parameters_line(spec, result) << "\n";
      throw;
    }
    folder->keep();
  }

  if (args.json) {
    out << doc.dump(2) << '\n';
  } else {
    out << "decotune tune: preset '" << preset.name << "', scenario '" << scenario_name << "', "
        << spec.training_seeds << " training and " << spec.validation_seeds
        << " validation seeds\n";
    for (const auto& s : result.sub_problems) {
      out << "  " << to_string(s.part) << ": " << s.summary.brief_report() << "\n";
      if (s.held_out.checked) out << "    held out: " << s.held_out.reason << "\n";
    }
    out << "  cost (training)   " << text(result.initial_cost) << " -> " << text(result.final_cost)
        << "\n";
    out << "  cost (validation) " << text(result.initial_validation_cost) << " -> "
        << text(result.final_validation_cost) << "\n";
    for (const tuning::ScenarioOutcome& o : result.scenarios) {
      out << "  on " << o.name << " (" << (o.training ? "training" : "validation") << "): ";
      if (!o.skipped.empty()) {
        out << "skipped, " << o.skipped << "\n";
        continue;
      }
      out << "cost " << text(o.before.cost) << " -> " << text(o.after.cost) << "\n";
    }
    out << "  tuned:" << parameters_line(spec, result) << "\n  constraints: "
        << (after.empty()
                ? std::string("all satisfied")
                : std::to_string(after.size()) + " violated (first: " + after.front() + ")")
        << "\n";
    if (r.stopped) out << "  stopped before the search finished: the best set so far is kept\n";
    if (folder)
      out << "  written: " << (folder->path() / "tuned.yaml").string() << " and the report\n";
  }
  // After the result lines: the parameters the bounds decided rather than the problem.
  out.flush();
  err << bound_flag_lines(job, r) << worse_lines(r, "decotune tune");
  return r.negative() ? kExitNegative : kExitOk;
}

}  // namespace decotune::cli
