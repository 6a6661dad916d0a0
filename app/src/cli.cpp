#include "cli.hpp"

#include <CLI/CLI.hpp>
#include <string>

#include "commands.hpp"
#include "decotune/presets/presets.hpp"

#ifndef DECOTUNE_VERSION
#define DECOTUNE_VERSION "0.0.0"
#endif

namespace decotune::cli {

int run(int argc, const char* const* argv, std::ostream& out, std::ostream& err) {
  CLI::App app{
      "decotune: design, analysis and tuning of the decoupled signal corrector and uncertainty\n"
      "observer (X. Wang, \"Signal corrector and decoupling estimations for UAV control\")."};
  app.set_version_flag("--version", std::string("decotune ") + DECOTUNE_VERSION);
  app.require_subcommand(1);

  SimulateArgs sim;
  CLI::App* simulate_cmd = app.add_subcommand(
      "simulate",
      "Simulate a preset's estimators on a scenario (one channel on the double integrator, or "
      "the closed-loop quadrotor flight) and report error metrics");
  simulate_cmd->add_option("--preset", sim.preset, "Built-in preset name or preset file")
      ->capture_default_str();
  simulate_cmd->add_option("--scenario", sim.scenario,
                           "Built-in scenario (step, gps-large-error: double integrator; "
                           "paper-flight, paper-uncertainty: quadrotor) or scenario file; "
                           "default: the preset's scenario");
  simulate_cmd->add_option("--seed", sim.seed, "Seed of every random process of the run")
      ->capture_default_str();
  simulate_cmd->add_option("--duration", sim.duration_s,
                           "Simulated time (s); default: the scenario's");
  simulate_cmd->add_option("--out", sim.out_dir,
                           "Folder for trace.csv (one row per estimator sample or control step, "
                           "units in the header), metrics.json and, for a flight, "
                           "position_error.svg and uncertainty_x.svg, _y, _z");
  simulate_cmd
      ->add_option("--decimation", sim.decimation,
                   "Write every n-th estimator sample (control step) to the trace")
      ->capture_default_str();
  simulate_cmd->add_option("--discretisation", sim.discretisation,
                           "Override: forward-euler, rk4 or semi-implicit");
  simulate_cmd->add_option("--sample-period", sim.sample_period_s,
                           "Override the estimators' sample period Ts (s)");
  simulate_cmd->add_option("--channel", sim.channel,
                           "Override the channel whose parameters run: x, y, z, psi, theta, phi "
                           "(double-integrator scenarios only, of the scenario channel's kind: "
                           "x, y, z for a scenario in m, psi, theta, phi for one in rad)");
  simulate_cmd->add_flag("--json", sim.json, "Print one JSON document on stdout");

  DfArgs df;
  CLI::App* df_cmd = app.add_subcommand(
      "df", "Describing function of sig(x, alpha) = |x|^alpha sign(x) at an amplitude");
  df_cmd->add_option("--alpha", df.alpha, "Exponent alpha in [0, 1]")->required();
  df_cmd->add_option("--amplitude", df.amplitude, "Input amplitude A > 0")->required();
  df_cmd->add_flag("--json", df.json, "Print one JSON document on stdout");

  AnalyzeArgs analyze;
  CLI::App* analyze_cmd = app.add_subcommand(
      "analyze",
      "Quasi-linear corrector and observer of a channel: natural frequency, damping, "
      "bandwidths, Bode, maps, discrete-time chatter");
  analyze_cmd->add_option("--preset", analyze.preset, "Built-in preset name or preset file")
      ->capture_default_str();
  analyze_cmd->add_option("--amplitude", analyze.amplitude,
                          "Error amplitude: A_c1 (m) for the corrector, A_o (m/s) for the "
                          "observer; default: the preset's tolerances");
  analyze_cmd->add_option("--channel", analyze.channel,
                          "x, y, z, psi, theta or phi, of the scenario channel's kind (default: "
                          "the scenario's channel)");
  analyze_cmd->add_option("--scenario", analyze.scenario,
                          "Double-integrator scenario (built-in name or file) whose sensors and "
                          "errors the rules and --verify use; default: the preset's");
  analyze_cmd->add_flag("--verify", analyze.verify,
                        "Measure every prediction on the discrete estimator simulated (the "
                        "scenario's noise on 3 seeds, sine tests, chatter) and print it beside");
  analyze_cmd->add_flag("--json", analyze.json,
                        "Print one JSON document (with Bode arrays and maps) on stdout");

  CheckArgs check;
  CLI::App* check_cmd = app.add_subcommand(
      "check", "Check a parameter set against the paper's rules and the discrete-time rules");
  check_cmd->add_option("--preset", check.preset, "Built-in preset name or preset file")
      ->capture_default_str();
  check_cmd->add_option("--scenario", check.scenario,
                        "Scenario whose error bounds and noise the rules use; default: the "
                        "preset's");
  check_cmd->add_option("--target", check.target,
                        "Flight computer whose worst-case step time (the proved bound times "
                        "the measured cost of each operation) must fit 80 % of Ts "
                        "(firmware.step_time): atmega2560, cortex-m4f or host");
  check_cmd->add_flag("--fast-pow", check.fast_pow,
                      "With --target: the firmware as `export --fast-pow` writes it, with "
                      "deco_fast_powf's measured cost instead of powf's (docs/firmware.md 2.2)");
  check_cmd->add_flag("--strict", check.strict, "Exit 1 when any rule fails, warnings included");
  check_cmd->add_flag("--json", check.json, "Print one JSON document on stdout");

  TuneArgs tune;
  CLI::App* tune_cmd = app.add_subcommand(
      "tune",
      "Tune a preset's corrector and observer (and, on a flight, its control gains) over "
      "Monte-Carlo runs of a scenario, under the rules of check; writes the tuned preset and a "
      "report");
  tune_cmd->add_option("--preset", tune.preset, "Built-in preset name or preset file")
      ->capture_default_str();
  tune_cmd->add_option("--scenario", tune.scenario,
                       "Built-in scenario or scenario file; default: the preset's");
  tune_cmd->add_option("--algorithm", tune.algorithm,
                       "cobyla, bobyqa, sbplx, nelder-mead, direct-l, crs2, isres, esch, mlsl or "
                       "auglag; default: the preset's tuning.optimizer.algorithm");
  tune_cmd->add_option("--max-evals", tune.max_evaluations,
                       "Evaluations per optimisation (each sub-problem in decoupled tuning); "
                       "default: the preset's");
  tune_cmd->add_option("--seeds", tune.seeds,
                       "Monte-Carlo runs per evaluation (training seeds); default: the preset's");
  tune_cmd->add_option("--threads", tune.threads, "Threads for the seeds; default: all cores");
  tune_cmd->add_option("--out", tune.out_dir,
                       "Folder for tuned.yaml (the tuned preset), report.json, report.md, "
                       "params.json, cost_history.svg and the firmware header "
                       "decotune_params.h with decotune_estimators.h/.c");
  tune_cmd->add_flag("--json", tune.json, "Print one JSON document on stdout");

  BatchArgs batch;
  CLI::App* batch_cmd = app.add_subcommand(
      "batch",
      "Run a slice of a list of tuning jobs (the product of the presets, scenarios, algorithms "
      "and base seeds of a jobs file), one result file per job; see docs/cluster.md");
  batch_cmd->add_option("--jobs", batch.jobs, "The jobs file (YAML)")->required();
  batch_cmd
      ->add_option("--shard", batch.shard,
                   "K/N: run the K-th of N slices, the jobs j with j mod N = K - 1 (1 <= K <= N; "
                   "K = $SLURM_ARRAY_TASK_ID with --array=1-N)")
      ->capture_default_str();
  batch_cmd->add_option(
      "--out", batch.out_dir,
      "Folder for job-<id>.json (the tune report and the job) and "
      "job-<id>-tuned.yaml; a job whose result is there is skipped (required unless "
      "--list)");
  batch_cmd->add_option("--threads", batch.threads,
                        "Threads for the seeds of a job; default: all cores");
  batch_cmd->add_flag("--force", batch.force, "Run jobs whose result is already there again");
  batch_cmd->add_flag("--list", batch.list, "Print the slice's jobs and run nothing");
  batch_cmd->add_flag("--json", batch.json, "Print one JSON document on stdout");

  MergeArgs merge;
  CLI::App* merge_cmd = app.add_subcommand(
      "merge",
      "Rank the job results of decotune batch folders by validation cost (then training cost, "
      "then job id)");
  merge_cmd->add_option("dirs", merge.dirs, "Folders of job-<id>.json results")->required();
  merge_cmd->add_option("--out", merge.out,
                        "File for the ranking as JSON (written whole or not at all)");
  merge_cmd->add_flag("--json", merge.json, "Print the ranking as one JSON document on stdout");

  ExportArgs exp;
  CLI::App* export_cmd = app.add_subcommand(
      "export",
      "Export a preset's estimators for flight code: a C header (with the reference C99 "
      "implementation decotune_estimators.h/.c beside it), JSON, a PX4 .params or an ArduPilot "
      ".param file, a PX4 module or an ArduPilot library declaring the parameters; see "
      "docs/firmware.md");
  export_cmd->add_option("--preset", exp.preset, "Built-in preset name or preset file")
      ->capture_default_str();
  export_cmd
      ->add_option("--format", exp.format,
                   "c-header, json, px4-params, ardupilot-param, px4-module or ardupilot-library")
      ->required();
  export_cmd
      ->add_option("--out", exp.out,
                   "The file to write (written atomically); the folder for px4-module and "
                   "ardupilot-library")
      ->required();
  export_cmd->add_option("--vehicle-id", exp.vehicle_id,
                         "px4-params: the MAVLink system id of the vehicle, 1..255 (default 1)");
  export_cmd->add_flag("--fast-pow", exp.fast_pow,
                       "c-header, px4-module, ardupilot-library: the estimators' powers by "
                       "deco_fast_powf instead of powf (docs/firmware.md section 2.2)");
  export_cmd->add_flag("--force", exp.force,
                       "Export a set that fails error-severity rules of check, recording them "
                       "in the file");

  PlotArgs plot;
  CLI::App* plot_cmd = app.add_subcommand(
      "plot",
      "Render the workbench's figures (time response, errors, uncertainty, Bode, natural "
      "frequency and damping against amplitude, describing function, chatter) to PNG or PDF "
      "without a display; see docs/gui.md");
  plot_cmd->add_option("--preset", plot.preset, "Built-in preset name or preset file")
      ->capture_default_str();
  plot_cmd->add_option("--scenario", plot.scenario,
                       "Double-integrator scenario (step, gps-large-error or a scenario file); "
                       "default: the preset's");
  plot_cmd->add_option("--compare", plot.compare,
                       "A second preset drawn dashed over every figure, on the same scenario, "
                       "seed and amplitudes");
  plot_cmd
      ->add_option("--figure", plot.figure,
                   "all, or one of time-response, estimate-errors, uncertainty, bode-magnitude, "
                   "bode-phase, natural-frequency, damping, describing-function-corrector, "
                   "describing-function-observer, chatter")
      ->capture_default_str();
  plot_cmd->add_option("--format", plot.format,
                       "png or pdf; default: pdf when --out ends in .pdf, else png");
  plot_cmd
      ->add_option("--out", plot.out,
                   "The file for one figure; for --figure all, the folder that gets "
                   "<figure>.png or .pdf for every figure (written whole or not at all)")
      ->required();
  plot_cmd->add_option("--seed", plot.seed, "Seed of every random process of the simulation")
      ->capture_default_str();
  plot_cmd->add_option(
      "--corrector-amplitude", plot.corrector_amplitude,
      "A_c1 (m, or rad on an angle) of the corrector's quasi-linear model in the Bode and "
      "describing-function plots; default: the preset's tolerances");
  plot_cmd->add_option(
      "--observer-amplitude", plot.observer_amplitude,
      "A_o (m/s, or rad/s) of the observer's quasi-linear model; default: the preset's "
      "tolerances");
  plot_cmd->add_option("--width", plot.width, "Width in pixels (png) or points (pdf)")
      ->capture_default_str();
  plot_cmd->add_option("--height", plot.height, "Height in pixels (png) or points (pdf)")
      ->capture_default_str();

  try {
    app.parse(argc, argv);
  } catch (const CLI::ConversionError& e) {
    // CLI11 says only "Could not convert: --duration = long": say what the flag expects, as
    // every other refusal does, naming the flag and the value.
    const std::string what = e.what();
    const std::string head = "Could not convert: ";
    const std::size_t eq = what.find(" = ");
    if (what.rfind(head, 0) != 0 || eq == std::string::npos) {
      return app.exit(e, out, err) == 0 ? kExitOk : kExitBadInput;
    }
    const std::string flag = what.substr(head.size(), eq - head.size());
    std::string type;
    for (const CLI::App* sub : app.get_subcommands()) {
      if (const CLI::Option* o = sub->get_option_no_throw(flag)) type = o->get_type_name();
    }
    const std::string expected = type == "FLOAT"  ? "a number"
                                 : type == "INT"  ? "an integer"
                                 : type == "UINT" ? "an integer >= 0"
                                                  : "a value of the flag's type";
    err << "decotune: " << flag << ": expected " << expected << ", got '" << what.substr(eq + 3)
        << "'\n";
    return kExitBadInput;
  } catch (const CLI::ParseError& e) {
    const int code = app.exit(e, out, err);
    return code == 0 ? kExitOk : kExitBadInput;
  }

  try {
    if (simulate_cmd->parsed()) return run_simulate(sim, out, err);
    if (df_cmd->parsed()) return run_df(df, out);
    if (analyze_cmd->parsed()) return run_analyze(analyze, out);
    if (check_cmd->parsed()) return run_check(check, out);
    if (tune_cmd->parsed()) return run_tune(tune, out, err);
    if (batch_cmd->parsed()) return run_batch(batch, out, err);
    if (merge_cmd->parsed()) return run_merge(merge, out, err);
    if (export_cmd->parsed()) return run_export(exp, out, err);
    if (plot_cmd->parsed()) return run_plot(plot, out, err);
  } catch (const presets::PresetError& e) {
    err << "decotune: " << e.what() << '\n';
    return kExitBadInput;
  } catch (const UsageError& e) {
    err << "decotune: " << e.what() << '\n';
    return kExitBadInput;
  } catch (const std::invalid_argument& e) {
    err << "decotune: " << e.what() << '\n';
    return kExitBadInput;
  } catch (const std::exception& e) {
    // Output that cannot be written, and anything else the input provoked.
    err << "decotune: " << e.what() << '\n';
    return kExitBadInput;
  }
  return kExitBadInput;
}

}  // namespace decotune::cli
