// The `decotune` command line: pinned JSON fields, exit codes 0/1/2, messages that name the
// file and field, and outputs that are complete or absent.
#include "cli.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "cli_support.hpp"

namespace decotune::cli {
namespace {

namespace fs = std::filesystem;

using test_support::CliRun;
using test_support::files_in;
using test_support::run_cli;
using test_support::TempDir;

TEST(Cli, HelpAndVersionExitZero) {
  const CliRun help = run_cli({"--help"});
  EXPECT_EQ(help.code, kExitOk);
  EXPECT_NE(help.out.find("simulate"), std::string::npos);
  const CliRun version = run_cli({"--version"});
  EXPECT_EQ(version.code, kExitOk);
  EXPECT_NE(version.out.find("decotune "), std::string::npos);
  EXPECT_EQ(run_cli({"simulate", "--help"}).code, kExitOk);
}

TEST(Cli, NoCommandOrUnknownFlagIsUsageError) {
  EXPECT_EQ(run_cli({}).code, kExitBadInput);
  const CliRun r = run_cli({"simulate", "--presett", "paper"});
  EXPECT_EQ(r.code, kExitBadInput);
  EXPECT_NE(r.err.find("--presett"), std::string::npos) << r.err;
}

TEST(Cli, SimulateJsonIsOneDocumentWithThePinnedFields) {
  const CliRun r = run_cli({"simulate", "--preset", "paper", "--scenario", "step", "--json"});
  ASSERT_EQ(r.code, kExitOk) << r.err;
  const auto doc = nlohmann::json::parse(r.out);  // throws if stdout holds anything else
  for (const char* key : {"position_error_rms", "position_error_max", "uncertainty_error_rms",
                          "velocity_error_rms", "measurement_error_rms"}) {
    ASSERT_TRUE(doc["metrics"].contains(key)) << key;
    EXPECT_TRUE(doc["metrics"][key].is_number()) << key;
  }
  EXPECT_EQ(doc["scenario"], "step");
  EXPECT_EQ(doc["status"], "completed");
  EXPECT_EQ(doc["seed"], 1);
}

TEST(Cli, SimulateIsDeterministicForASeed) {
  const auto a = run_cli(
      {"simulate", "--scenario", "gps-large-error", "--seed", "7", "--duration", "20", "--json"});
  const auto b = run_cli(
      {"simulate", "--scenario", "gps-large-error", "--seed", "7", "--duration", "20", "--json"});
  const auto c = run_cli(
      {"simulate", "--scenario", "gps-large-error", "--seed", "8", "--duration", "20", "--json"});
  ASSERT_EQ(a.code, kExitOk) << a.err;
  EXPECT_EQ(a.out, b.out);
  EXPECT_NE(a.out, c.out);
}

TEST(Cli, SimulateOutWritesTraceWithUnitsAndMetrics) {
  TempDir dir;
  const fs::path out = dir.path() / "run";
  const CliRun r = run_cli({"simulate", "--scenario", "step", "--duration", "2", "--decimation",
                            "10", "--out", out.string()});
  ASSERT_EQ(r.code, kExitOk) << r.err;
  EXPECT_EQ(files_in(out), (std::vector<std::string>{"metrics.json", "trace.csv"}));
  std::ifstream csv(out / "trace.csv");
  std::string header;
  std::getline(csv, header);
  EXPECT_EQ(header,
            "t_s,x1_m,x2_m_per_s,sigma_m_per_s2,h_m_per_s2,d_m,y1_m,y2_m_per_s,xh1_m,"
            "xh2_m_per_s,xh3_m_per_s,xh4_m_per_s2");
  int rows = 0;
  for (std::string line; std::getline(csv, line);) ++rows;
  EXPECT_EQ(rows, 21);  // 2 s at Ts = 10 ms is 201 samples; every 10th
  const auto metrics = nlohmann::json::parse(std::ifstream(out / "metrics.json"));
  EXPECT_TRUE(metrics["metrics"]["position_error_rms"].is_number());
}

// A scenario on an attitude channel is in rad: its trace says so, with its own channel or another
// attitude channel's parameters. An attitude channel on a scenario in m is refused (exit 2, one
// line naming --channel), never run on metres relabelled rad.
TEST(Cli, AttitudeChannelTraceIsInRadians) {
  TempDir dir;
  std::ifstream step_file(fs::path(DECOTUNE_SOURCE_DIR) / "presets/scenarios/step.yaml");
  std::string step((std::istreambuf_iterator<char>(step_file)), std::istreambuf_iterator<char>());
  const std::size_t at = step.find("channel: x");
  ASSERT_NE(at, std::string::npos);
  const fs::path theta = dir.write("theta.yaml", step.replace(at, 10, "channel: theta"));
  for (const std::vector<std::string>& channel :
       {std::vector<std::string>{}, std::vector<std::string>{"--channel", "phi"}}) {
    const fs::path out = dir.path() / ("out" + std::to_string(channel.size()));
    std::vector<std::string> args{"simulate", "--scenario", theta.string(), "--duration", "1.1",
                                  "--out",    out.string()};
    args.insert(args.end(), channel.begin(), channel.end());
    const CliRun r = run_cli(args);
    ASSERT_EQ(r.code, kExitOk) << r.err;
    EXPECT_NE(r.out.find(channel.empty() ? "channel theta" : "channel phi"), std::string::npos)
        << r.out;
    std::ifstream csv(out / "trace.csv");
    std::string header;
    std::getline(csv, header);
    EXPECT_EQ(header.rfind("t_s,x1_rad,x2_rad_per_s", 0), 0u) << header;
  }
  const CliRun refused = run_cli({"simulate", "--scenario", "step", "--duration", "1.1",
                                  "--channel", "theta", "--out", (dir.path() / "m").string()});
  EXPECT_EQ(refused.code, kExitBadInput);
  EXPECT_EQ(refused.err.rfind("decotune: --channel: expected x, y or z with the scenario 'step'", 0),
            0u)
      << refused.err;
  EXPECT_EQ(std::count(refused.err.begin(), refused.err.end(), '\n'), 1) << refused.err;
  EXPECT_FALSE(fs::exists(dir.path() / "m"));
}

TEST(Cli, MissingPresetFileIsBadInputNamingTheFile) {
  const CliRun r = run_cli({"simulate", "--preset", "/nonexistent/p.yaml"});
  EXPECT_EQ(r.code, kExitBadInput);
  EXPECT_NE(r.err.find("/nonexistent/p.yaml"), std::string::npos) << r.err;
  EXPECT_TRUE(r.out.empty());
}

TEST(Cli, BadPresetFieldIsBadInputWithFileLineFieldAndSuggestion) {
  TempDir dir;
  const fs::path p = dir.write("bad.yaml",
                               "name: bad\n"
                               "estimators:\n"
                               "  corrector: {k11: 1, k2: 30, alpha_c: 0.1, eps_c: 0.8}\n"
                               "  observer: {k3: 20, k4: 4, alpha_o: 0.6, eps_o: 0.9}\n");
  const CliRun r =
      run_cli({"simulate", "--preset", p.string(), "--out", (dir.path() / "o").string()});
  EXPECT_EQ(r.code, kExitBadInput);
  EXPECT_NE(r.err.find(p.string() + ":3:"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("k11"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("did you mean 'k1'"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(dir.path() / "o")) << "nothing may be written for bad input";
}

// Every kind of bad preset reaches the user as exit code 2 with the loader's message (file,
// line, field, expectation) on stderr and nothing on stdout. The loader's own tests
// (presets_test.cpp) check the wording of each message in detail.
TEST(Cli, EveryKindOfBadPresetExitsTwoWithItsMessage) {
  const std::string good =
      "name: t\n"
      "estimators:\n"
      "  sample_period_s: 0.01\n"
      "  corrector: {k1: 1, k2: 30, alpha_c: 0.1, eps_c: 0.8}\n"
      "  observer: {k3: 20, k4: 4, alpha_o: 0.6, eps_o: 0.9}\n";
  auto with = [&](const std::string& from, const std::string& to) {
    std::string text = good;
    text.replace(text.find(from), from.size(), to);
    return text;
  };
  struct Case {
    const char* kind;
    std::string text;
    std::string in_message;
  };
  const Case cases[] = {
      {"malformed YAML", "name: [1, 2\n", "expected well-formed YAML"},
      {"empty file", "", "got an empty document"},
      {"binary", std::string("\x00\xff\xfe\x01junk", 8), "expected well-formed YAML"},
      {"wrong root type", "- 1\n- 2\n", "expected a map of preset fields"},
      {"wrong type", with("k1: 1", "k1: abc"), "estimators.corrector.k1: expected a finite number"},
      {"NaN", with("k2: 30", "k2: .nan"), "estimators.corrector.k2"},
      {"Inf", with("0.01", ".inf"), "estimators.sample_period_s"},
      {"out of range", with("k1: 1", "k1: 1e400"), "within the range of a double"},
      {"negative period", with("0.01", "-0.01"), "expected a finite number > 0, got '-0.01'"},
      {"zero duration", good + "scenario: {base: step, duration_s: 0}\n", "scenario.duration_s"},
      {"eps <= 0", with("eps_c: 0.8", "eps_c: 0"), "estimators.corrector.eps_c"},
      {"unknown key", with("k1: 1", "k11: 1"), "(did you mean 'k1'?)"},
      {"unknown name", good + "  discretisation: rk5\n", "(did you mean 'rk4'?)"},
      {"deep nesting", "name: " + std::string(3000, '[') + std::string(3000, ']') + "\n",
       "nested at most 64 levels deep"},
  };
  TempDir dir;
  for (const Case& c : cases) {
    SCOPED_TRACE(c.kind);
    const fs::path p = dir.write("bad.yaml", c.text);
    const CliRun r = run_cli({"simulate", "--preset", p.string(), "--json"});
    EXPECT_EQ(r.code, kExitBadInput);
    EXPECT_TRUE(r.out.empty()) << r.out;
    EXPECT_EQ(r.err.rfind("decotune: " + p.string() + ":", 0), 0u) << r.err;
    EXPECT_NE(r.err.find(c.in_message), std::string::npos) << r.err;
  }
}

// A run that ends before the metrics window opens would report no error at all: refused.
TEST(Cli, RunShorterThanTheSettlingWindowIsBadInput) {
  const CliRun r = run_cli({"simulate", "--scenario", "gps-large-error", "--duration", "5"});
  EXPECT_EQ(r.code, kExitBadInput);
  EXPECT_NE(r.err.find("settle_after_s"), std::string::npos) << r.err;
  EXPECT_TRUE(r.out.empty());
}

TEST(Cli, RunsBeyondTheWorkBudgetAreBadInput) {
  for (const auto& flags :
       std::vector<std::vector<std::string>>{{"--duration", "1e9"}, {"--sample-period", "1e-9"}}) {
    std::vector<std::string> args{"simulate", "--scenario", "gps-large-error"};
    args.insert(args.end(), flags.begin(), flags.end());
    const CliRun r = run_cli(args);
    EXPECT_EQ(r.code, kExitBadInput) << flags[0];
    EXPECT_NE(r.err.find("at most"), std::string::npos) << r.err;
  }
}

TEST(Cli, UnknownScenarioIsBadInput) {
  const CliRun r = run_cli({"simulate", "--scenario", "gps-large-eror"});
  EXPECT_EQ(r.code, kExitBadInput);
  EXPECT_NE(r.err.find("gps-large-eror"), std::string::npos) << r.err;
}

TEST(Cli, BadNumbersAreBadInputNamingTheFlag) {
  for (const char* v : {"nan", "-1", "0", "inf"}) {
    const CliRun r = run_cli({"simulate", "--duration", v});
    EXPECT_EQ(r.code, kExitBadInput) << v;
    EXPECT_NE(r.err.find("--duration"), std::string::npos) << r.err;
  }
  for (const char* seed : {"abc", "-1", "18446744073709551616", "1e23", "1.5", ""}) {
    const CliRun r = run_cli({"simulate", "--seed", seed});
    EXPECT_EQ(r.code, kExitBadInput) << seed;
    EXPECT_NE(r.err.find("--seed"), std::string::npos) << r.err;
  }
  EXPECT_EQ(run_cli({"simulate", "--sample-period", "-0.01"}).code, kExitBadInput);
  EXPECT_EQ(run_cli({"simulate", "--discretisation", "euler"}).code, kExitBadInput);
  EXPECT_EQ(run_cli({"simulate", "--channel", "w"}).code, kExitBadInput);
}

TEST(Cli, OutThatIsAFileIsBadInputAndLeavesItUntouched) {
  TempDir dir;
  const fs::path file = dir.write("taken", "keep me\n");
  const CliRun r = run_cli({"simulate", "--scenario", "step", "--out", file.string()});
  EXPECT_EQ(r.code, kExitBadInput);
  EXPECT_NE(r.err.find(file.string()), std::string::npos) << r.err;
  std::ifstream in(file);
  std::string content((std::istreambuf_iterator<char>(in)), {});
  EXPECT_EQ(content, "keep me\n");
  EXPECT_EQ(files_in(dir.path()), (std::vector<std::string>{"taken"}));
}

// A set the engine can simulate but that is unstable at its Ts: the command ran, its verdict
// is negative (exit 1), and the message says when and where the run diverged.
TEST(Cli, DivergingRunExitsOneWithTheStateInTheMessage) {
  TempDir dir;
  const fs::path p = dir.write("unstable.yaml",
                               "name: unstable\n"
                               "estimators:\n"
                               "  sample_period_s: 0.5\n"
                               "  discretisation: forward-euler\n"
                               "  corrector: {k1: 1, k2: 30, alpha_c: 0.1, eps_c: 0.8}\n"
                               "  observer: {k3: 2000, k4: 400, alpha_o: 1, eps_o: 0.01}\n"
                               "scenario: {base: step}\n");
  const CliRun r = run_cli({"simulate", "--preset", p.string(), "--json"});
  EXPECT_EQ(r.code, kExitNegative) << r.err;
  EXPECT_NE(r.err.find("diverged at t = "), std::string::npos) << r.err;
  const auto doc = nlohmann::json::parse(r.out);
  EXPECT_EQ(doc["status"], "diverged");
  // Where: the step, its time and the state, as numbers (null for a non-finite value).
  const auto& at = doc["diverged_at"];
  ASSERT_TRUE(at.is_object()) << r.out;
  EXPECT_GT(at["step"].get<int>(), 0);
  EXPECT_NEAR(at["t_s"].get<double>(), 0.5 * (at["step"].get<int>() - 1), 1e-9);
  EXPECT_EQ(at["state"].size(), 6U);
  for (const char* name : {"xh1", "xh2", "xh3", "xh4", "x1", "x2"}) {
    EXPECT_TRUE(at["state"].contains(name)) << name;
  }
  EXPECT_NE(r.err.find("estimator step " + at["step"].dump()), std::string::npos) << r.err;
}

// The real binary returns the same codes to the shell.
TEST(Cli, BinaryExitCodesReachTheShell) {
  const std::string cli = DECOTUNE_CLI;
  auto status = [](const std::string& cmd) {
    const int s = std::system((cmd + " >/dev/null 2>&1").c_str());
    return WIFEXITED(s) ? WEXITSTATUS(s) : -1;
  };
  EXPECT_EQ(status(cli + " --version"), 0);
  EXPECT_EQ(status(cli + " simulate --scenario step --duration 2"), 0);
  EXPECT_EQ(status(cli + " simulate --preset /nonexistent.yaml"), 2);
}

}  // namespace
}  // namespace decotune::cli
