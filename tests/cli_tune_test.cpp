// `decotune tune`: the pinned JSON fields, the output folder, bad flags (exit 2), thread-count
// invariance, and a SIGTERM that stops the search and keeps the best set so far.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <random>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "cli.hpp"
#include "cli_support.hpp"
#include "decotune/presets/presets.hpp"

namespace decotune::cli {
namespace {

namespace fs = std::filesystem;
using test_support::CliRun;
using test_support::read_all;
using test_support::run_cli;
using test_support::signal_cli_when;
using test_support::TempDir;

// The paper's set on gps-large-error shortened to 20 s, with a small tuning budget: a tuning
// run of a second or two. The start is known (x1 = 0, not drawn in +-0.5 m): the estimators
// start from zero, and in 20 s the corrector's weak pull toward a GPS 10-20 m off removes
// nothing of an unknown start, so with it the 3 seeds' cost is each seed's start offset and a
// tuned set cannot beat the paper's on the held-out seeds.
std::string short_preset(int max_evaluations = 40) {
  return "name: short\n"
         "estimators:\n"
         "  sample_period_s: 0.01\n"
         "  discretisation: semi-implicit\n"
         "  corrector: {k1: 1, k2: 30, alpha_c: 0.1, inv_eps_c: 1.2}\n"
         "  observer: {k3: 20, k4: 4, alpha_o: 0.6, inv_eps_o: 1.1}\n"
         "scenario: {base: gps-large-error, duration_s: 20, settle_after_s: 5,\n"
         "           initial_state: {x1_m: 0}}\n"
         "tuning:\n"
         "  seeds: {training: 3, validation: 3, base: 1}\n"
         "  optimizer: {max_evaluations: " +
         std::to_string(max_evaluations) + "}\n";
}

nlohmann::json without_timing(nlohmann::json doc) {
  doc.erase("elapsed_s");
  return doc;
}

TEST(CliTune, JsonHasThePinnedFieldsAndTheCostFalls) {
  TempDir dir;
  const fs::path preset = dir.write("short.yaml", short_preset());
  const CliRun r = run_cli({"tune", "--preset", preset.string(), "--json"});
  const auto doc = nlohmann::json::parse(r.out);  // throws if stdout holds anything else
  for (const char* key : {"initial_cost", "final_cost", "evaluations", "termination", "params"}) {
    ASSERT_TRUE(doc.contains(key)) << key;
  }
  EXPECT_LT(doc["final_cost"].get<double>(), doc["initial_cost"].get<double>());
  // At most 40 for the corrector and 40 for the observer (NLopt may stop a few short: it counts
  // the points the wrapper answers from its cache).
  EXPECT_LE(doc["evaluations"].get<int>(), 80);
  EXPECT_GT(doc["evaluations"].get<int>(), 60);
  EXPECT_EQ(doc["termination"], "max-evaluations");
  EXPECT_TRUE(doc["decoupled"].get<bool>());
  for (const char* p : {"k1", "k2", "k3", "k4", "alpha_c", "alpha_o", "eps_c", "eps_o"}) {
    EXPECT_TRUE(doc["params"][p].is_number()) << p;
  }
  EXPECT_TRUE(doc["validation"]["final_cost"].is_number());
  // Exit 0 exactly when the tuned set meets every constraint.
  EXPECT_EQ(r.code, doc["constraints"]["satisfied"].get<bool>() ? kExitOk : kExitNegative) << r.err;
  EXPECT_NE(r.err.find("evaluations, best cost"), std::string::npos) << r.err;  // progress
}

TEST(CliTune, OutWritesAPresetEveryCommandLoads) {
  TempDir dir;
  const fs::path preset = dir.write("short.yaml", short_preset());
  const fs::path out = dir.path() / "out";
  const CliRun r = run_cli({"tune", "--preset", preset.string(), "--out", out.string()});
  ASSERT_TRUE(r.code == kExitOk || r.code == kExitNegative) << r.err;
  for (const char* file :
       {"tuned.yaml", "report.json", "report.md", "params.json", "cost_history.svg",
        "sensitivity.svg", "decotune_params.h", "decotune_estimators.h", "decotune_estimators.c"}) {
    EXPECT_TRUE(fs::exists(out / file)) << file;
  }
  const presets::Preset tuned = presets::load_preset((out / "tuned.yaml").string());
  EXPECT_EQ(tuned.name, "short-tuned");
  const auto report = nlohmann::json::parse(read_all(out / "report.json"));
  const auto params = nlohmann::json::parse(read_all(out / "params.json"))["params"];
  EXPECT_EQ(params, report["params"]);
  EXPECT_EQ(params["k1"].get<double>(), tuned.estimators[Channel::kX].corrector.k1);
  EXPECT_EQ(params["k4"].get<double>(), tuned.estimators[Channel::kPsi].observer.k4);
  // The tuned preset runs, and check agrees with the tuning's verdict on the rules. The paper's
  // set fails two warnings (observer.no_oscillation and observer.filtering; corrector.filtering
  // passes at its operating point, docs/theory.md 7a); the tuned set
  // meets every rule, so check --strict passes, and it beats the paper's set on the held-out
  // seeds too.
  EXPECT_EQ(run_cli({"simulate", "--preset", (out / "tuned.yaml").string()}).code, kExitOk);
  EXPECT_EQ(r.code, kExitOk) << r.err;
  EXPECT_EQ(report["constraints"]["violated_before"].size(), 2u);
  EXPECT_TRUE(report["constraints"]["satisfied"].get<bool>());
  const CliRun check = run_cli({"check", "--preset", (out / "tuned.yaml").string(), "--strict"});
  EXPECT_EQ(check.code, kExitOk) << check.out;
  EXPECT_EQ(run_cli({"check", "--preset", preset.string(), "--strict"}).code, kExitNegative);
  EXPECT_LT(report["validation"]["final_cost"].get<double>(),
            report["validation"]["initial_cost"].get<double>());
  // The firmware header is the tuned set's.
  const std::string header = read_all(out / "decotune_params.h");
  EXPECT_NE(header.find("short-tuned"), std::string::npos);
  EXPECT_NE(header.find("tuning: cost "), std::string::npos);
  EXPECT_NE(header.find("every constraint met"), std::string::npos);
  const std::string md = read_all(out / "report.md");
  EXPECT_NE(md.find("## Before and after"), std::string::npos);
  EXPECT_NE(md.find("validation after"), std::string::npos);
  // Bounds, spread and sensitivity.
  ASSERT_TRUE(report["bounds"].is_array());
  for (const auto& f : report["bounds"]) {
    EXPECT_TRUE(f["bound"] == "lower" || f["bound"] == "upper") << f;
    EXPECT_EQ(f["value"], report["params"][f["param"].get<std::string>()]) << f;
    EXPECT_NE(r.err.find(f["param"].get<std::string>() + " = "), std::string::npos) << r.err;
  }
  EXPECT_NE(md.find("| on a bound |"), std::string::npos);
  EXPECT_NE(md.find("## Spread over the seeds"), std::string::npos);
  for (const char* set : {"training", "validation"}) {
    for (const char* when : {"before", "after"}) {
      const auto& s = report["spread"][set][when];
      for (const char* m : {"cost", "position_rms", "uncertainty_rms", "control_effort"}) {
        for (const char* k : {"mean", "std", "worst", "p90"}) {
          EXPECT_TRUE(s[m][k].is_number()) << set << " " << when << " " << m << " " << k;
        }
        EXPECT_LE(s[m]["mean"].get<double>(), s[m]["worst"].get<double>());
        EXPECT_LE(s[m]["p90"].get<double>(), s[m]["worst"].get<double>());
      }
    }
  }
  EXPECT_NEAR(report["spread"]["validation"]["after"]["cost"]["mean"].get<double>(),
              report["validation"]["final_cost"].get<double>(), 1e-12);
  EXPECT_NEAR(report["spread"]["training"]["before"]["cost"]["mean"].get<double>(),
              report["initial_cost"].get<double>(), 1e-12);
  const auto& sens = report["sensitivity"];
  ASSERT_EQ(sens.size(), 4u * report["params"].size());
  for (const auto& row : sens) {
    EXPECT_TRUE(row["cost"].is_number()) << row;
    EXPECT_TRUE(row["metrics"]["position_rms"].is_number()) << row;
    const double f = row["factor"].get<double>();
    EXPECT_TRUE(f == 0.5 || f == 0.9 || f == 1.1 || f == 1.5) << row;
  }
  EXPECT_NE(md.find("## Local sensitivity"), std::string::npos);
  EXPECT_NE(md.find("![tornado plot of the cost](sensitivity.svg)"), std::string::npos);
  const std::string svg = read_all(out / "sensitivity.svg");
  EXPECT_EQ(svg.rfind("<svg", 0), 0u);
  EXPECT_TRUE(svg.ends_with("</svg>\n"));
  std::size_t bars = 0;
  for (std::size_t at = svg.find("class=\"bar-inner\""); at != std::string::npos;
       at = svg.find("class=\"bar-inner\"", at + 1)) {
    ++bars;
  }
  EXPECT_EQ(bars, report["params"].size());
  for (const auto& e : fs::directory_iterator(out)) {
    EXPECT_NE(e.path().filename().string().front(), '.') << "temporary file left behind";
  }
}

TEST(CliTune, AnOpenLoopTuneIsComparedOnTheFlightAndSaysWhereItIsWorse) {
  TempDir dir;
  const fs::path preset = dir.write("short.yaml", short_preset(15));
  const CliRun r = run_cli({"tune", "--preset", preset.string(), "--json"});
  ASSERT_LE(r.code, 1) << r.err;
  const auto doc = nlohmann::json::parse(r.out);
  // The scenario tuned on, then the default validation scenario: the closed-loop flight.
  const nlohmann::json& scenarios = doc.at("scenarios");
  ASSERT_EQ(scenarios.size(), 2u) << scenarios.dump(2);
  EXPECT_EQ(scenarios[0].at("name"), "gps-large-error");
  EXPECT_EQ(scenarios[0].at("role"), "training");
  EXPECT_EQ(scenarios[0].at("flight"), false);
  // The one tuned on is the run's own validation.
  EXPECT_EQ(scenarios[0].at("before"), doc.at("metrics").at("validation_before"));
  EXPECT_EQ(scenarios[0].at("after"), doc.at("metrics").at("validation_after"));
  EXPECT_EQ(scenarios[1].at("name"), "paper-flight");
  EXPECT_EQ(scenarios[1].at("role"), "validation");
  EXPECT_EQ(scenarios[1].at("flight"), true);
  for (const char* key : {"cost", "position_rms", "tracking_rms", "diverged_runs"}) {
    EXPECT_TRUE(scenarios[1].at("before").contains(key)) << key;
    EXPECT_TRUE(scenarios[1].at("after").contains(key)) << key;
  }
  // Every worsening is in the document and said on stderr, the exit status unchanged.
  const nlohmann::json& worse = doc.at("worse");
  ASSERT_TRUE(worse.is_array());
  for (const nlohmann::json& w : worse) {
    const std::string line = "decotune tune: the tuned set is worse than the start on " +
                             w.at("scenario").get<std::string>() + ": " +
                             w.at("metric").get<std::string>() + " ";
    EXPECT_NE(r.err.find(line), std::string::npos) << line << "\n" << r.err;
    EXPECT_GT(w.at("after").get<double>(), w.at("before").get<double>());
  }
  EXPECT_EQ(r.code, doc.at("constraints").at("satisfied").get<bool>() ? 0 : 1);

  // None asked for: none compared.
  const fs::path none = dir.write("none.yaml", short_preset(3) + "  scenarios: {validation: []}\n");
  const CliRun n = run_cli({"tune", "--preset", none.string(), "--json"});
  ASSERT_LE(n.code, 1) << n.err;
  EXPECT_EQ(nlohmann::json::parse(n.out).at("scenarios").size(), 1u);
}

TEST(CliTune, AScenarioListEntryTheScenarioCannotHoldExitsTwo) {
  TempDir dir;
  const fs::path preset =
      dir.write("bad.yaml", short_preset(3) +
                                "  scenarios:\n    validation:\n"
                                "      - {scenario: paper-flight, set: {vehicle.mass: 2}}\n");
  const CliRun r = run_cli({"tune", "--preset", preset.string()});
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find(preset.string() + ":"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("tuning.scenarios.validation[0].set.vehicle.mass: expected the field path"),
            std::string::npos)
      << r.err;
  EXPECT_TRUE(r.out.empty());
}

TEST(CliTune, TheResultDoesNotDependOnTheThreadCount) {
  TempDir dir;
  const fs::path preset = dir.write("short.yaml", short_preset(20));
  const CliRun one = run_cli({"tune", "--preset", preset.string(), "--threads", "1", "--json"});
  const CliRun two = run_cli({"tune", "--preset", preset.string(), "--threads", "2", "--json"});
  EXPECT_EQ(without_timing(nlohmann::json::parse(one.out)),
            without_timing(nlohmann::json::parse(two.out)));
}

TEST(CliTune, BadFlagsExitTwoNamingTheFlag) {
  const std::vector<std::pair<std::vector<std::string>, std::string>> cases{
      {{"--algorithm", "bobyq"}, "--algorithm: expected cobyla, bobyqa"},
      {{"--max-evals", "0"}, "--max-evals: expected an integer >= 1"},
      {{"--seeds", "0"}, "--seeds: expected an integer >= 1"},
      {{"--threads", "-1"}, "--threads: expected an integer >= 1"},
      {{"--scenario", "gps-large-eror"}, "did you mean 'gps-large-error'"},
  };
  for (const auto& [flags, message] : cases) {
    std::vector<std::string> args{"tune", "--preset", "paper"};
    args.insert(args.end(), flags.begin(), flags.end());
    const CliRun r = run_cli(args);
    EXPECT_EQ(r.code, kExitBadInput) << flags.front();
    EXPECT_NE(r.err.find(message), std::string::npos) << r.err;
    EXPECT_TRUE(r.out.empty());
  }
}

// The real program, stopped by SIGTERM (a batch system's time limit) or SIGINT (Ctrl-C) in the
// middle of a search that would take minutes: it exits 1 with termination "stopped" and writes
// the best set found so far, complete: every file of the folder, the tuned preset loadable.
void expect_signal_keeps_the_best_set_so_far(int sig) {
  SCOPED_TRACE(sig == SIGINT ? "SIGINT" : "SIGTERM");
  TempDir dir;
  const fs::path preset = dir.write("long.yaml", short_preset(100000));
  const fs::path out = dir.path() / "out";
  const fs::path err_file = dir.path() / "stderr.txt";
  const fs::path out_file = dir.path() / "stdout.txt";
  // Stopped once the search is under way (its first progress line).
  const int status = signal_cli_when(
      {"tune", "--preset", preset.string(), "--out", out.string(), "--json"}, out_file, err_file,
      "evaluations, best cost", std::chrono::milliseconds(300), sig);
  ASSERT_NE(status, -1);
  ASSERT_TRUE(WIFEXITED(status)) << "killed by the signal instead of stopping: " << status;
  EXPECT_EQ(WEXITSTATUS(status), kExitNegative);
  const auto doc = nlohmann::json::parse(read_all(out_file));
  EXPECT_EQ(doc["termination"], "stopped");
  EXPECT_LT(doc["evaluations"].get<int>(), 200000);
  EXPECT_LE(doc["final_cost"].get<double>(), doc["initial_cost"].get<double>());
  const presets::Preset tuned = presets::load_preset((out / "tuned.yaml").string());
  EXPECT_EQ(tuned.name, "short-tuned");
  EXPECT_EQ(nlohmann::json::parse(read_all(out / "report.json")), doc);
  for (const char* file : {"params.json", "report.md", "cost_history.svg", "decotune_params.h"}) {
    EXPECT_TRUE(fs::is_regular_file(out / file)) << file;
  }
}

TEST(CliTune, SigtermStopsTheSearchAndKeepsTheBestSetSoFar) {
  expect_signal_keeps_the_best_set_so_far(SIGTERM);
}

TEST(CliTune, SigintStopsTheSearchAndKeepsTheBestSetSoFar) {
  expect_signal_keeps_the_best_set_so_far(SIGINT);
}

}  // namespace
}  // namespace decotune::cli
