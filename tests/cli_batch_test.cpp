// `decotune batch` and `decotune merge`: the shard arithmetic, two shards run by GNU parallel
// merging to the unsharded run, a job's result equal to `decotune tune`'s, restarts that skip
// finished jobs, SIGTERM and SIGINT keeping the stopped job's best set as a partial result, and
// bad jobs files, shards and result folders (exit 2, naming the field).
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <set>
#include <string>
#include <thread>
#include <vector>

#include "cli.hpp"
#include "cli_support.hpp"
#include "decotune/presets/presets.hpp"
#include "out_folder.hpp"

namespace decotune::cli {
namespace {

namespace fs = std::filesystem;
using test_support::CliRun;
using test_support::read_all;
using test_support::run_cli;
using test_support::signal_cli_when;
using test_support::TempDir;

/// A file of the folder, as a command-line argument.
std::string path_of(const TempDir& dir, const std::string& name) {
  return (dir.path() / name).string();
}

nlohmann::json read_json(const fs::path& path) { return nlohmann::json::parse(read_all(path)); }

nlohmann::json without_timing(nlohmann::json doc) {
  doc.erase("elapsed_s");
  return doc;
}

// The paper's set (k2 = `k2`) on gps-large-error shortened to 15 s, 15 evaluations per
// sub-problem, 2 training and 2 validation seeds: a job of a few tenths of a second.
std::string short_preset(const std::string& name, int k2 = 30, int max_evaluations = 15) {
  return "name: " + name +
         "\n"
         "estimators:\n"
         "  sample_period_s: 0.01\n"
         "  discretisation: semi-implicit\n"
         "  corrector: {k1: 1, k2: " +
         std::to_string(k2) +
         ", alpha_c: 0.1, inv_eps_c: 1.2}\n"
         "  observer: {k3: 20, k4: 4, alpha_o: 0.6, inv_eps_o: 1.1}\n"
         "scenario: {base: gps-large-error, duration_s: 15, settle_after_s: 5}\n"
         "tuning:\n"
         "  seeds: {training: 2, validation: 2, base: 1}\n"
         "  optimizer: {max_evaluations: " +
         std::to_string(max_evaluations) + "}\n";
}

// 2 presets x their own scenario x 2 seed sets = 4 jobs; the preset paths are relative to the
// jobs file's folder.
fs::path small_job_list(const TempDir& dir) {
  (void)dir.write("a.yaml", short_preset("short-a"));
  (void)dir.write("b.yaml", short_preset("short-b", 20));
  return dir.write("jobs.yaml", "presets: [a.yaml, b.yaml]\nseed_sets: [1, 2]\n");
}

int shell(const std::string& command) {
  const int s = std::system(command.c_str());
  return WIFEXITED(s) ? WEXITSTATUS(s) : -1;
}

TEST(CliBatchShards, EveryJobIsInExactlyOneShard) {
  TempDir dir;
  // 1 preset x 2 algorithms x 7 seeds = 14 jobs; --list runs none of them.
  const fs::path jobs = dir.write(
      "jobs.yaml",
      "presets: [paper]\nalgorithms: [sbplx, cobyla]\nseed_sets: [1, 2, 3, 4, 5, 6, 7]\n");
  for (int n = 1; n <= 5; ++n) {
    std::multiset<int> seen;
    for (int k = 1; k <= n; ++k) {
      const std::string shard = std::to_string(k) + "/" + std::to_string(n);
      const CliRun r =
          run_cli({"batch", "--jobs", jobs.string(), "--shard", shard, "--list", "--json"});
      ASSERT_EQ(r.code, kExitOk) << r.err;
      const auto doc = nlohmann::json::parse(r.out);
      EXPECT_EQ(doc["count"], 14);
      for (const auto& job : doc["jobs"]) {
        const int id = job["id"].get<int>();
        EXPECT_EQ(id % n + 1, k) << shard;
        EXPECT_FALSE(job["done"].get<bool>());
        seen.insert(id);
      }
    }
    std::multiset<int> all;
    for (int id = 0; id < 14; ++id) all.insert(id);
    EXPECT_EQ(seen, all) << n << " shards";
  }
  // Preset-major order: algorithm, then seed, vary fastest.
  const auto doc =
      nlohmann::json::parse(run_cli({"batch", "--jobs", jobs.string(), "--list", "--json"}).out);
  EXPECT_EQ(doc["jobs"][0]["algorithm"], "sbplx");
  EXPECT_EQ(doc["jobs"][1]["base_seed"], 2);
  EXPECT_EQ(doc["jobs"][7]["algorithm"], "cobyla");
  EXPECT_EQ(doc["jobs"][7]["base_seed"], 1);
  EXPECT_EQ(doc["jobs"][7]["scenario"], "gps-large-error");  // the preset's own
}

TEST(CliBatch, AJobsResultIsTheTuneDocumentOfTheJob) {
  TempDir dir;
  const fs::path jobs = small_job_list(dir);
  const CliRun r = run_cli(
      {"batch", "--jobs", jobs.string(), "--shard", "1/4", "--out", path_of(dir, "out"), "--json"});
  ASSERT_EQ(r.code, kExitOk) << r.err;
  const auto summary = nlohmann::json::parse(r.out);
  EXPECT_EQ(summary["ran"], nlohmann::json::array({0}));
  EXPECT_NE(r.err.find("decotune batch: job 0"), std::string::npos) << r.err;  // progress
  EXPECT_NE(r.err.find("evaluations, best cost"), std::string::npos) << r.err;
  ASSERT_TRUE(fs::exists(dir.path() / "out" / "job-0-tuned.yaml"));
  EXPECT_FALSE(fs::exists(dir.path() / "out" / "job-1.json"));

  nlohmann::json result = read_json(dir.path() / "out" / "job-0.json");
  const nlohmann::json job = result["job"];
  EXPECT_EQ(job["id"], 0);
  EXPECT_EQ(job["count"], 4);
  EXPECT_EQ(job["preset"], "a.yaml");
  EXPECT_EQ(job["scenario"], "gps-large-error");
  EXPECT_EQ(job["algorithm"], "sbplx");
  EXPECT_EQ(job["base_seed"], 1);
  EXPECT_TRUE(job["job_list"].is_string());
  // Job 0 is preset a with its own seed and algorithm: what `decotune tune` gives.
  const CliRun tune = run_cli({"tune", "--preset", path_of(dir, "a.yaml"), "--json"});
  result.erase("job");
  EXPECT_EQ(without_timing(result), without_timing(nlohmann::json::parse(tune.out)));
}

TEST(CliBatch, TwoShardsByGnuParallelMergeToTheUnshardedRun) {
  if (shell("command -v parallel >/dev/null 2>&1") != 0) {
    GTEST_SKIP() << "GNU parallel is not installed (scripts/setup.sh installs it)";
  }
  TempDir dir;
  const fs::path jobs = small_job_list(dir);
  const CliRun all = run_cli({"batch", "--jobs", jobs.string(), "--out", path_of(dir, "all")});
  ASSERT_EQ(all.code, kExitOk) << all.err;
  EXPECT_NE(all.out.find("of 4 jobs: 4 run, 0 already done"), std::string::npos) << all.out;

  // Two processes at once, one thread each (the unsharded run used every core).
  const std::string cli = DECOTUNE_CLI;
  ASSERT_EQ(shell("cd / && parallel --will-cite -j2 " + cli + " batch --jobs " + jobs.string() +
                  " --shard {}/2 --threads 1 --out " + path_of(dir, "sharded") + " ::: 1 2 >" +
                  path_of(dir, "parallel.log") + " 2>&1"),
            0)
      << read_all(dir.path() / "parallel.log");

  for (int id = 0; id < 4; ++id) {
    const std::string name = "job-" + std::to_string(id);
    EXPECT_EQ(without_timing(read_json(dir.path() / "all" / (name + ".json"))),
              without_timing(read_json(dir.path() / "sharded" / (name + ".json"))))
        << name;
    EXPECT_EQ(read_all(dir.path() / "all" / (name + "-tuned.yaml")),
              read_all(dir.path() / "sharded" / (name + "-tuned.yaml")))
        << name;
  }
  const CliRun m1 = run_cli({"merge", path_of(dir, "all"), "--out", path_of(dir, "all.json")});
  const CliRun m2 =
      run_cli({"merge", path_of(dir, "sharded"), "--out", path_of(dir, "sharded.json")});
  ASSERT_EQ(m1.code, kExitOk) << m1.err;
  ASSERT_EQ(m2.code, kExitOk) << m2.err;
  // The ranking holds no timing: the files are equal byte for byte.
  EXPECT_EQ(read_all(dir.path() / "all.json"), read_all(dir.path() / "sharded.json"));
  EXPECT_EQ(m1.out.substr(0, m1.out.find("  written:")),
            m2.out.substr(0, m2.out.find("  written:")));

  const auto merged = read_json(dir.path() / "all.json");
  ASSERT_EQ(merged["jobs"].size(), 4U);
  EXPECT_EQ(merged["count"], 4);
  EXPECT_TRUE(merged["missing"].empty());
  std::set<int> ids;
  double previous = 0.0;
  for (std::size_t i = 0; i < 4; ++i) {
    const auto& j = merged["jobs"][i];
    EXPECT_EQ(j["rank"], i + 1);
    for (const char* key :
         {"preset", "scenario", "algorithm", "base_seed", "initial_cost", "final_cost",
          "validation_final_cost", "termination", "constraints_satisfied", "params"}) {
      EXPECT_TRUE(j.contains(key)) << key;
    }
    const double v = j["validation_final_cost"].get<double>();
    EXPECT_GE(v, previous);  // ranked by validation cost
    previous = v;
    ids.insert(j["id"].get<int>());
    const auto job = read_json(dir.path() / "all" / ("job-" + j["id"].dump() + ".json"));
    EXPECT_EQ(j["params"], job["params"]);
    EXPECT_EQ(v, job["validation"]["final_cost"].get<double>());
  }
  EXPECT_EQ(ids, (std::set<int>{0, 1, 2, 3}));

  // The two folders together: the same jobs twice, with equal results, merge to the same.
  const CliRun both = run_cli({"merge", path_of(dir, "all"), path_of(dir, "sharded"), "--json"});
  ASSERT_EQ(both.code, kExitOk) << both.err;
  EXPECT_EQ(nlohmann::json::parse(both.out), merged);
}

TEST(CliBatch, ARestartSkipsTheJobsWithAResult) {
  TempDir dir;
  const fs::path jobs = small_job_list(dir);
  const std::string out = path_of(dir, "out");
  ASSERT_EQ(run_cli({"batch", "--jobs", jobs.string(), "--shard", "1/2", "--out", out}).code,
            kExitOk);
  const std::string job0 = read_all(dir.path() / "out" / "job-0.json");

  const CliRun rest = run_cli({"batch", "--jobs", jobs.string(), "--out", out, "--json"});
  ASSERT_EQ(rest.code, kExitOk) << rest.err;
  const auto summary = nlohmann::json::parse(rest.out);
  EXPECT_EQ(summary["skipped"], nlohmann::json::array({0, 2}));
  EXPECT_EQ(summary["ran"], nlohmann::json::array({1, 3}));
  EXPECT_NE(rest.err.find("job 0: skipped"), std::string::npos) << rest.err;
  EXPECT_EQ(read_all(dir.path() / "out" / "job-0.json"), job0);  // untouched, timing included

  // Everything there: nothing runs; --force runs the shard again.
  const auto again = nlohmann::json::parse(
      run_cli({"batch", "--jobs", jobs.string(), "--out", out, "--json"}).out);
  EXPECT_TRUE(again["ran"].empty());
  const auto forced = nlohmann::json::parse(run_cli({"batch", "--jobs", jobs.string(), "--shard",
                                                     "2/2", "--out", out, "--force", "--json"})
                                                .out);
  EXPECT_EQ(forced["ran"], nlohmann::json::array({1, 3}));

  // A folder holding the results of another job list is refused, not skipped.
  const fs::path other = dir.write("other.yaml", "presets: [b.yaml]\n");
  const CliRun refused = run_cli({"batch", "--jobs", other.string(), "--out", out});
  EXPECT_EQ(refused.code, kExitBadInput);
  EXPECT_NE(refused.err.find("job-0.json: expected the result of job 0"), std::string::npos)
      << refused.err;
  // and merge refuses to mix two lists' results.
  const CliRun other_run =
      run_cli({"batch", "--jobs", other.string(), "--out", path_of(dir, "other")});
  ASSERT_EQ(other_run.code, kExitOk) << other_run.err;
  const CliRun mixed = run_cli({"merge", out, path_of(dir, "other")});
  EXPECT_EQ(mixed.code, kExitBadInput);
  EXPECT_NE(mixed.err.find("job.job_list"), std::string::npos) << mixed.err;
}

// SIGTERM (a batch system's time limit) or SIGINT (Ctrl-C) during a job's search: the finished
// job keeps its result, the stopped one gets no result but its best set so far, complete, as
// job-<id>-partial.json and job-<id>-partial-tuned.yaml; merge does not rank it and names it.
void expect_signal_keeps_the_stopped_jobs_best_set(int sig) {
  SCOPED_TRACE(sig == SIGINT ? "SIGINT" : "SIGTERM");
  TempDir dir;
  (void)dir.write("a.yaml", short_preset("short-a"));
  (void)dir.write("slow.yaml", short_preset("slow", 30, 100000));
  const fs::path jobs = dir.write("jobs.yaml", "presets: [a.yaml, slow.yaml]\n");
  const std::string out = path_of(dir, "out"), err_file = path_of(dir, "stderr.txt");
  // Stopped once the slow job's search is under way.
  const int status =
      signal_cli_when({"batch", "--jobs", jobs.string(), "--out", out}, "/dev/null", err_file,
                      "job 1: corrector", std::chrono::milliseconds(200), sig);
  ASSERT_NE(status, -1);
  ASSERT_TRUE(WIFEXITED(status)) << "killed by the signal instead of stopping: " << status;
  EXPECT_EQ(WEXITSTATUS(status), kExitNegative) << read_all(err_file);
  const fs::path o = dir.path() / "out";
  EXPECT_TRUE(fs::exists(o / "job-0.json"));
  EXPECT_FALSE(fs::exists(o / "job-0-partial.json"));
  EXPECT_FALSE(fs::exists(o / "job-1.json"));
  EXPECT_FALSE(fs::exists(o / "job-1-tuned.yaml"));
  EXPECT_NE(read_all(err_file).find("no result written, the best set so far is in"),
            std::string::npos)
      << read_all(err_file);
  const auto partial = read_json(o / "job-1-partial.json");
  EXPECT_EQ(partial["stopped"], true);
  EXPECT_EQ(partial["termination"], "stopped");
  EXPECT_EQ(partial["job"]["id"], 1);
  EXPECT_LE(partial["final_cost"].get<double>(), partial["initial_cost"].get<double>());
  const presets::Preset best = presets::load_preset((o / "job-1-partial-tuned.yaml").string());
  EXPECT_EQ(best.name, "slow-tuned");
  for (const auto& entry : fs::directory_iterator(o)) {  // no temporary left behind
    EXPECT_EQ(entry.path().filename().string().find(".tmp"), std::string::npos) << entry.path();
  }

  // merge ranks what is there and says what is missing (exit 1), the partial job among them.
  const CliRun m = run_cli({"merge", out, "--out", path_of(dir, "ranking.json")});
  EXPECT_EQ(m.code, kExitNegative) << m.err;
  EXPECT_NE(m.out.find("partial: 1 of them stopped with a best set so far"), std::string::npos)
      << m.out;
  const auto ranking = read_json(dir.path() / "ranking.json");
  EXPECT_EQ(ranking["jobs"].size(), 1U);
  EXPECT_EQ(ranking["missing"], nlohmann::json::array({1}));
  EXPECT_EQ(ranking["partial"], nlohmann::json::array({1}));
}

TEST(CliBatch, SigtermKeepsTheStoppedJobsBestSetAsPartial) {
  expect_signal_keeps_the_stopped_jobs_best_set(SIGTERM);
}

TEST(CliBatch, SigintKeepsTheStoppedJobsBestSetAsPartial) {
  expect_signal_keeps_the_stopped_jobs_best_set(SIGINT);
}

// A job that gets its result supersedes the best set of an earlier, stopped run of it.
TEST(CliBatch, AResultRemovesTheJobsPartialFiles) {
  TempDir dir;
  (void)dir.write("a.yaml", short_preset("short-a"));
  const fs::path jobs = dir.write("jobs.yaml", "presets: [a.yaml]\n");
  const fs::path o = dir.path() / "out";
  fs::create_directories(o);
  (void)dir.write("out/job-0-partial.json", "{\"stopped\": true}\n");
  (void)dir.write("out/job-0-partial-tuned.yaml", "name: stale\n");
  const CliRun only_partial = run_cli({"merge", o.string()});
  EXPECT_EQ(only_partial.code, kExitNegative);
  EXPECT_NE(only_partial.err.find("no job results (job-<id>.json) in " + o.string() +
                                  "; 1 jobs stopped with a best set so far"),
            std::string::npos)
      << only_partial.err;
  const CliRun r = run_cli({"batch", "--jobs", jobs.string(), "--out", o.string()});
  ASSERT_EQ(r.code, kExitOk) << r.err;
  EXPECT_TRUE(fs::exists(o / "job-0.json"));
  EXPECT_FALSE(fs::exists(o / "job-0-partial.json"));
  EXPECT_FALSE(fs::exists(o / "job-0-partial-tuned.yaml"));
  const auto ranking = nlohmann::json::parse(run_cli({"merge", o.string(), "--json"}).out);
  EXPECT_TRUE(ranking["partial"].empty());
}

TEST(CliBatchInput, BadJobsFilesAndShardsExitTwoNamingTheField) {
  TempDir dir;
  (void)dir.write("a.yaml", short_preset("short-a"));
  const fs::path out = dir.path() / "out";
  auto refused = [&](const std::string& jobs_text, const std::string& expected,
                     const std::string& shard = "1/1") {
    const fs::path jobs = dir.write("jobs.yaml", jobs_text);
    const CliRun r =
        run_cli({"batch", "--jobs", jobs.string(), "--shard", shard, "--out", out.string()});
    EXPECT_EQ(r.code, kExitBadInput) << jobs_text;
    EXPECT_NE(r.err.find(expected), std::string::npos) << r.err;
    EXPECT_FALSE(fs::exists(out)) << jobs_text;  // nothing made for a bad input
  };
  refused("presets: [a.yaml]\nseed_set: [1]\n",
          "jobs.yaml:2:1: seed_set: expected one of the keys of a jobs file");
  refused("presets: [a.yaml]\nseed_set: [1]\n", "(did you mean 'seed_sets'?)");
  refused("presets: []\n", "jobs.yaml:1:10: presets: expected a non-empty list of presets");
  refused("seed_sets: [1]\n", "presets: expected a non-empty list");
  refused("presets: [a.yaml, missing.yaml]\n",
          "jobs.yaml:1:19: presets[1]: expected a built-in "
          "preset name (paper) or a preset file, got "
          "'missing.yaml', no such file");
  refused("presets: [a.yaml]\nseed_sets: [1, -2]\n", "seed_sets[1]: expected a base seed");
  refused("presets: [a.yaml]\nalgorithms: [sbplex]\n",
          "algorithms[0]: expected one of the "
          "algorithms");
  refused("presets: [a.yaml]\nscenarios: [stepp]\n", "(did you mean 'step'?)");
  refused("presets: [a.yaml]\nmax_evaluations: 0\n", "max_evaluations: expected an integer >= 1");
  refused("presets: [a.yaml\n", "jobs.yaml:2:1: expected well-formed YAML");
  refused("presets: [a.yaml]\n", "--shard: expected K/N", "0/2");
  refused("presets: [a.yaml]\n", "--shard: expected K/N", "3/2");
  refused("presets: [a.yaml]\n", "got '1-2'", "1-2");
  // A bad preset in the list is reported in its own file.
  (void)dir.write("bad.yaml", "name: bad\nestimators: {corrector: {k1: x}}\n");
  refused("presets: [a.yaml, bad.yaml]\n", "bad.yaml:2:");

  const CliRun no_file =
      run_cli({"batch", "--jobs", path_of(dir, "none.yaml"), "--out", out.string()});
  EXPECT_EQ(no_file.code, kExitBadInput);
  EXPECT_NE(no_file.err.find("none.yaml: --jobs: expected a readable jobs file"), std::string::npos)
      << no_file.err;
  EXPECT_EQ(run_cli({"batch", "--jobs", path_of(dir, "jobs.yaml")}).code,
            kExitBadInput);  // no --out
}

// A job that tune refuses stops the slice (exit 2, the job named); the --out folder the run
// made for it is removed again, since it holds nothing.
TEST(CliBatchInput, AJobTuneRefusesLeavesNoFolderBehind) {
  TempDir dir;
  (void)dir.write("gain.yaml",
                  short_preset("gain") + "  parameters:\n    - {name: kp1, lower: 1, upper: 2}\n");
  const fs::path jobs = dir.write("jobs.yaml", "presets: [gain.yaml]\n");
  const fs::path out = dir.path() / "new" / "out";
  const CliRun r = run_cli({"batch", "--jobs", jobs.string(), "--out", out.string()});
  EXPECT_EQ(r.code, kExitBadInput) << r.err;
  EXPECT_NE(r.err.find("job 0 ("), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("is a control gain"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(dir.path() / "new"));
}

// Shards started together by `parallel` may each find --out missing and make it: the one that
// fails removes the folders it made only while they are empty, never another shard's results.
TEST(CliBatchInput, AFailingShardRemovesOnlyAnEmptyFolder) {
  TempDir dir;
  const fs::path out = dir.path() / "new" / "out";
  {
    const OutFolder mine(out.string(), OutFolder::OnFailure::kRemoveIfEmpty);
    (void)dir.write("new/out/job-1.json", "{}\n");  // another shard's result
  }
  EXPECT_TRUE(fs::exists(out / "job-1.json"));
  fs::remove(out / "job-1.json");
  { const OutFolder mine(out.string(), OutFolder::OnFailure::kRemoveIfEmpty); }
  EXPECT_TRUE(fs::exists(out));  // not made by this one
  fs::remove_all(dir.path() / "new");
  {
    const OutFolder mine(out.string(), OutFolder::OnFailure::kRemoveIfEmpty);
    EXPECT_TRUE(fs::is_directory(out));
  }
  EXPECT_FALSE(fs::exists(dir.path() / "new"));  // both levels it made, empty, are gone
}

TEST(CliBatchMerge, AnEmptyFolderExitsOneAndWritesNothing) {
  TempDir dir;
  fs::create_directories(dir.path() / "empty");
  (void)dir.write("empty/job-notes.json", "{}");  // not a job-<id>.json name
  const CliRun r = run_cli({"merge", path_of(dir, "empty"), "--out", path_of(dir, "ranking.json")});
  EXPECT_EQ(r.code, kExitNegative);
  EXPECT_NE(r.err.find("no job results"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(dir.path() / "ranking.json"));

  const CliRun missing = run_cli({"merge", path_of(dir, "nowhere")});
  EXPECT_EQ(missing.code, kExitBadInput);
  EXPECT_NE(missing.err.find("nowhere: expected a folder of decotune batch results"),
            std::string::npos)
      << missing.err;
  EXPECT_EQ(run_cli({"merge"}).code, kExitBadInput);  // no folder
}

TEST(CliBatchMerge, ConflictingOrMalformedResultsAreRefused) {
  TempDir dir;
  const fs::path jobs = small_job_list(dir);
  ASSERT_EQ(
      run_cli({"batch", "--jobs", jobs.string(), "--shard", "1/4", "--out", path_of(dir, "a")})
          .code,
      kExitOk);
  fs::create_directories(dir.path() / "b");
  nlohmann::json doc = read_json(dir.path() / "a" / "job-0.json");
  doc["elapsed_s"] = 123.0;  // timing alone: the same result
  (void)dir.write("b/job-0.json", doc.dump());
  EXPECT_EQ(run_cli({"merge", path_of(dir, "a"), path_of(dir, "b")}).code,
            kExitNegative);  // 3 missing
  doc["final_cost"] = 1.0;
  (void)dir.write("b/job-0.json", doc.dump());
  const CliRun conflict = run_cli({"merge", path_of(dir, "a"), path_of(dir, "b")});
  EXPECT_EQ(conflict.code, kExitBadInput);
  EXPECT_NE(conflict.err.find("hold different results"), std::string::npos) << conflict.err;

  (void)dir.write("b/job-0.json", "{\"job\": {}}");
  const CliRun malformed = run_cli({"merge", path_of(dir, "b")});
  EXPECT_EQ(malformed.code, kExitBadInput);
  EXPECT_NE(malformed.err.find("job-0.json: job.preset: expected a string"), std::string::npos)
      << malformed.err;
  (void)dir.write("b/job-0.json", "not json");
  EXPECT_EQ(run_cli({"merge", path_of(dir, "b")}).code, kExitBadInput);
  fs::remove(dir.path() / "b" / "job-0.json");
  doc = read_json(dir.path() / "a" / "job-0.json");
  (void)dir.write("b/job-2.json", doc.dump());  // job 0's result under another id
  const CliRun renamed = run_cli({"merge", path_of(dir, "b")});
  EXPECT_EQ(renamed.code, kExitBadInput);
  EXPECT_NE(renamed.err.find("job-2.json: job.id: expected 2"), std::string::npos) << renamed.err;
}

}  // namespace
}  // namespace decotune::cli
