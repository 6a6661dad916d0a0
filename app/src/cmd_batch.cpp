// decotune batch and decotune merge: a list of tuning jobs (the Cartesian product of presets,
// scenarios, algorithms and base seeds of a jobs file) run in slices on a cluster, one result
// file per job, and the ranking of the results of every slice.
//
// A job's result depends on the job alone (preset, scenario, algorithm, base seed, overrides),
// never on the slice, the order the jobs ran in or the thread count: merging the slices'
// folders gives the same ranking as one unsliced run.
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <charconv>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <initializer_list>
#include <limits>
#include <map>
#include <nlohmann/json.hpp>
#include <optional>
#include <set>
#include <sstream>
#include <string>
#include <string_view>
#include <system_error>
#include <tuple>
#include <utility>
#include <vector>

#include "cli.hpp"
#include "commands.hpp"
#include "decotune/presets/presets.hpp"
#include "decotune/presets/yaml_document.hpp"
#include "decotune/tuning/tune.hpp"
#include "export.hpp"
#include "json_output.hpp"
#include "out_folder.hpp"
#include "tune_job.hpp"

namespace decotune::cli {

namespace {

namespace fs = std::filesystem;
using tuning::Part;

// ---------------------------------------------------------------------------------------------
// The jobs file.

/// A jobs file's problems, as PresetError words them: "<file>:<line>:<col>: <field>: expected
/// <what>, got <value>".
class JobsReader {
 public:
  explicit JobsReader(std::string file) : file_(std::move(file)) {}

  [[nodiscard]] const std::string& file() const noexcept { return file_; }

  [[noreturn]] void fail(const YAML::Node& at, const std::string& field,
                         const std::string& expectation, const std::string& got,
                         const std::string& suggestion = {}) const {
    fail(mark_of(at), field, expectation, got, suggestion);
  }
  [[noreturn]] void fail(const YAML::Mark& m, const std::string& field,
                         const std::string& expectation, const std::string& got,
                         const std::string& suggestion = {}) const {
    std::string message = "expected " + expectation;
    if (!got.empty()) message += ", got " + got;
    if (!suggestion.empty()) message += " (did you mean '" + suggestion + "'?)";
    const bool known = !m.is_null() && m.line >= 0;
    throw presets::PresetError(file_, known ? m.line + 1 : 0, known ? m.column + 1 : 0, field,
                               message);
  }

  static YAML::Mark mark_of(const YAML::Node& n) {
    return n.IsDefined() ? n.Mark() : YAML::Mark::null_mark();
  }

  /// How a value reads in a message.
  static std::string describe(const YAML::Node& n) {
    if (!n.IsDefined() || n.IsNull()) return "no value";
    if (n.IsSequence()) return n.size() == 0 ? "an empty list" : "a list";
    if (n.IsMap()) return "a map";
    std::string s = "'" + presets::printable(n.Scalar()) + "'";
    if (n.Tag() == "!") s += " (a quoted string)";
    return s;
  }

  /// The scalar elements of a non-empty list at `field`; `value` is the node, `key` its key
  /// (where a missing value is reported).
  std::vector<std::pair<std::string, YAML::Node>> names(const YAML::Node& key,
                                                        const YAML::Node& value,
                                                        const std::string& field,
                                                        const std::string& what) const {
    const std::string expectation = "a non-empty list of " + what;
    if (!value.IsDefined() || value.IsNull()) fail(key, field, expectation, "no value");
    if (!value.IsSequence() || value.size() == 0) fail(value, field, expectation, describe(value));
    std::vector<std::pair<std::string, YAML::Node>> out;
    std::size_t index = 0;
    for (const YAML::Node& element : value) {
      const std::string at = field + "[" + std::to_string(index) + "]";
      const YAML::Node& where = element.IsNull() ? value : element;
      if (!element.IsScalar() || element.Scalar().empty()) {
        fail(where, at, "one of " + what, describe(element));
      }
      for (std::size_t j = 0; j < out.size(); ++j) {
        if (out[j].first == element.Scalar()) {
          fail(element, at, "each entry at most once",
               describe(element) + " again (first at " + field + "[" + std::to_string(j) + "])");
        }
      }
      out.emplace_back(element.Scalar(), element);
      ++index;
    }
    return out;
  }

  /// An unquoted decimal integer in [lo, hi].
  std::uint64_t integer(const YAML::Node& key, const YAML::Node& value, const std::string& field,
                        std::uint64_t lo, std::uint64_t hi, const std::string& expectation) const {
    if (!value.IsDefined() || value.IsNull()) fail(key, field, expectation, "no value");
    if (!value.IsScalar() || value.Tag() != "?") fail(value, field, expectation, describe(value));
    const std::string& s = value.Scalar();
    std::uint64_t v = 0;
    const auto [end, ec] = std::from_chars(s.data(), s.data() + s.size(), v);
    if (s.empty() || ec != std::errc() || end != s.data() + s.size() || v < lo || v > hi) {
      fail(value, field, expectation, describe(value));
    }
    return v;
  }

 private:
  std::string file_;
};

/// One job of the list.
struct BatchJob {
  int id{0};
  std::size_t preset{0};                ///< index into JobList::presets
  std::optional<std::size_t> scenario;  ///< index into JobList::scenarios; none: the preset's
  tuning::TuningSpec spec;              ///< the preset's, with the job's algorithm and seed
  nlohmann::json descriptor;            ///< the "job" object of its result file
};

struct JobList {
  std::string file;
  std::vector<std::string> preset_entries;  ///< as the jobs file writes them
  std::vector<presets::Preset> presets;
  std::vector<std::string> scenario_entries;
  std::vector<presets::Scenario> scenarios;
  std::vector<BatchJob> jobs;
  std::string fingerprint;  ///< of the whole list: results of different lists do not merge
};

constexpr std::string_view kJobsKeys[] = {"presets",         "scenarios",       "algorithms",
                                          "seed_sets",       "max_evaluations", "training_seeds",
                                          "validation_seeds"};

std::string join(const std::vector<std::string>& names) {
  std::string out;
  for (const auto& n : names) out += (out.empty() ? "" : ", ") + n;
  return out;
}

/// A built-in name is taken as such; anything else is a file, relative to the jobs file.
std::optional<fs::path> resolve_file(const std::string& entry,
                                     const std::vector<std::string>& builtins,
                                     const fs::path& folder) {
  if (std::find(builtins.begin(), builtins.end(), entry) != builtins.end()) return std::nullopt;
  fs::path p(entry);
  if (p.is_relative()) p = folder / p;
  return p;
}

/// "" when `path` is a regular file, otherwise why not (to follow "got 'x', ").
std::string file_problem(const fs::path& path) {
  std::error_code ec;
  const fs::file_status st = fs::status(path, ec);
  if (ec || !fs::exists(st)) return "no such file";
  if (fs::is_directory(st)) return "a directory";
  if (!fs::is_regular_file(st)) return "not a regular file";
  return {};
}

/// FNV-1a, 64 bits, as 16 hex digits.
std::string fingerprint(std::string_view text) {
  std::uint64_t h = 14695981039346656037ULL;
  for (const char c : text) {
    h ^= static_cast<unsigned char>(c);
    h *= 1099511628211ULL;
  }
  char buffer[20];
  std::snprintf(buffer, sizeof buffer, "%016llx", static_cast<unsigned long long>(h));
  return buffer;
}

JobList read_job_list(const std::string& path) {
  JobList list;
  list.file = path;
  const JobsReader reader(path);

  // Read and parsed as a preset is: at most 16 MiB, nesting refused before yaml-cpp recurses.
  const presets::YamlText jobs_text = presets::read_yaml_text(path);
  if (!jobs_text.text) {
    throw presets::PresetError(path, 0, 0, "--jobs",
                               "expected a readable jobs file (YAML), got " + jobs_text.problem);
  }
  const YAML::Node root = presets::parse_yaml_document(*jobs_text.text, path);
  std::vector<std::string> allowed(std::begin(kJobsKeys), std::end(kJobsKeys));
  const std::string keys_text = "the keys of a jobs file (" + join(allowed) + ")";
  if (!root.IsNull() && !root.IsMap()) {
    reader.fail(root, "", "a map of " + keys_text, JobsReader::describe(root));
  }

  std::map<std::string, std::pair<YAML::Node, YAML::Node>> entries;  // key: (key node, value)
  if (root.IsMap()) {
    for (auto it = root.begin(); it != root.end(); ++it) {
      const YAML::Node key = it->first;
      if (!key.IsScalar()) reader.fail(key, "", "a key that is a name", JobsReader::describe(key));
      const std::string& name = key.Scalar();
      if (std::find(allowed.begin(), allowed.end(), name) == allowed.end()) {
        reader.fail(key, presets::printable(name), "one of " + keys_text,
                    "'" + presets::printable(name) + "'", presets::did_you_mean(name, allowed));
      }
      if (entries.count(name) != 0) {
        reader.fail(key, name, "each key at most once",
                    "'" + name + "' again (first at line " +
                        std::to_string(entries[name].first.Mark().line + 1) + ")");
      }
      entries[name] = {key, it->second};
    }
  }
  auto find = [&entries](const std::string& k) -> const std::pair<YAML::Node, YAML::Node>* {
    const auto it = entries.find(k);
    return it == entries.end() ? nullptr : &it->second;
  };
  const fs::path folder = fs::path(path).parent_path();

  // presets (required)
  const std::vector<std::string> builtin_presets = presets::builtin_preset_names();
  const std::string preset_what =
      "presets (a built-in name: " + join(builtin_presets) + "; or a preset file)";
  const auto* presets_entry = find("presets");
  if (presets_entry == nullptr) {
    reader.fail(root.IsMap() ? root : YAML::Node(), "presets", "a non-empty list of " + preset_what,
                "no value (the field is required)");
  }
  for (const auto& [name, node] :
       reader.names(presets_entry->first, presets_entry->second, "presets", preset_what)) {
    const std::optional<fs::path> file = resolve_file(name, builtin_presets, folder);
    if (file) {
      const std::string problem = file_problem(*file);
      if (!problem.empty()) {
        const std::size_t i = list.preset_entries.size();
        reader.fail(node, "presets[" + std::to_string(i) + "]",
                    "a built-in preset name (" + join(builtin_presets) + ") or a preset file",
                    JobsReader::describe(node) + ", " + problem +
                        (file->string() == name ? "" : " (" + file->string() + ")"),
                    presets::did_you_mean(name, builtin_presets));
      }
    }
    list.preset_entries.push_back(name);
    list.presets.push_back(presets::load_preset(file ? file->string() : name));
  }

  // scenarios (optional: each preset's own)
  if (const auto* e = find("scenarios")) {
    const std::vector<std::string> builtin_scenarios = presets::builtin_scenario_names();
    const std::string what =
        "scenarios (a built-in name: " + join(builtin_scenarios) + "; or a scenario file)";
    for (const auto& [name, node] : reader.names(e->first, e->second, "scenarios", what)) {
      const std::optional<fs::path> file = resolve_file(name, builtin_scenarios, folder);
      if (file) {
        const std::string problem = file_problem(*file);
        if (!problem.empty()) {
          const std::size_t i = list.scenario_entries.size();
          reader.fail(
              node, "scenarios[" + std::to_string(i) + "]",
              "a built-in scenario name (" + join(builtin_scenarios) + ") or a scenario file",
              JobsReader::describe(node) + ", " + problem +
                  (file->string() == name ? "" : " (" + file->string() + ")"),
              presets::did_you_mean(name, builtin_scenarios));
        }
      }
      list.scenario_entries.push_back(name);
      list.scenarios.push_back(presets::load_scenario(file ? file->string() : name));
    }
  }

  // algorithms (optional: each preset's own)
  std::vector<tuning::Algorithm> algorithms;
  if (const auto* e = find("algorithms")) {
    std::vector<std::string> names;
    for (int a = 0; a <= static_cast<int>(tuning::Algorithm::kAuglag); ++a) {
      names.emplace_back(to_string(static_cast<tuning::Algorithm>(a)));
    }
    const std::string what = "algorithms (" + join(names) + ")";
    std::size_t i = 0;
    for (const auto& [name, node] : reader.names(e->first, e->second, "algorithms", what)) {
      const std::optional<tuning::Algorithm> a = tuning::parse_algorithm(name);
      if (!a) {
        reader.fail(node, "algorithms[" + std::to_string(i) + "]", "one of the " + what,
                    JobsReader::describe(node), presets::did_you_mean(name, names));
      }
      algorithms.push_back(*a);
      ++i;
    }
  }

  // seed_sets (optional: each preset's own base seed)
  std::vector<std::uint64_t> seeds;
  if (const auto* e = find("seed_sets")) {
    const std::string what = "base seeds (integers in [0, 2^64 - 1])";
    const auto entries_list = reader.names(e->first, e->second, "seed_sets", what);
    for (std::size_t i = 0; i < entries_list.size(); ++i) {
      seeds.push_back(reader.integer(
          e->first, entries_list[i].second, "seed_sets[" + std::to_string(i) + "]", 0,
          std::numeric_limits<std::uint64_t>::max(), "a base seed: an integer in [0, 2^64 - 1]"));
    }
  }

  // overrides
  constexpr auto kIntMax = static_cast<std::uint64_t>(std::numeric_limits<int>::max());
  std::optional<int> max_evaluations, training_seeds, validation_seeds;
  auto read_int = [&](const char* key, std::uint64_t lo, std::uint64_t hi,
                      std::optional<int>& into) {
    if (const auto* e = find(key)) {
      into =
          static_cast<int>(reader.integer(e->first, e->second, key, lo, hi,
                                          hi == kIntMax ? "an integer >= " + std::to_string(lo)
                                                        : "an integer in [" + std::to_string(lo) +
                                                              ", " + std::to_string(hi) + "]"));
    }
  };
  read_int("max_evaluations", 1, kIntMax, max_evaluations);
  // At most as many seeds as a preset may ask for (each costs memory before the first run).
  constexpr auto kMaxSeeds = static_cast<std::uint64_t>(presets::kMaxSeedCount);
  read_int("training_seeds", 1, kMaxSeeds, training_seeds);
  read_int("validation_seeds", 0, kMaxSeeds, validation_seeds);

  // The product, preset-major.
  const std::size_t scenario_count = list.scenarios.empty() ? 1 : list.scenarios.size();
  for (std::size_t p = 0; p < list.presets.size(); ++p) {
    const presets::Preset& preset = list.presets[p];
    const std::vector<tuning::Algorithm> algos =
        algorithms.empty() ? std::vector<tuning::Algorithm>{preset.tuning.algorithm} : algorithms;
    const std::vector<std::uint64_t> bases =
        seeds.empty() ? std::vector<std::uint64_t>{preset.tuning.base_seed} : seeds;
    for (std::size_t s = 0; s < scenario_count; ++s) {
      for (const tuning::Algorithm a : algos) {
        for (const std::uint64_t base : bases) {
          BatchJob job;
          job.id = static_cast<int>(list.jobs.size());
          job.preset = p;
          if (!list.scenarios.empty()) job.scenario = s;
          job.spec = preset.tuning;
          job.spec.algorithm = a;
          job.spec.base_seed = base;
          if (max_evaluations) job.spec.max_evaluations = *max_evaluations;
          if (training_seeds) job.spec.training_seeds = *training_seeds;
          if (validation_seeds) job.spec.validation_seeds = *validation_seeds;
          job.descriptor = {
              {"id", job.id},
              {"preset", list.preset_entries[p]},
              {"scenario",
               job.scenario ? list.scenario_entries[s] : presets::scenario_name(preset.scenario)},
              {"algorithm", to_string(a)},
              {"base_seed", base},
              {"max_evaluations", job.spec.max_evaluations},
              {"training_seeds", job.spec.training_seeds},
              {"validation_seeds", job.spec.validation_seeds},
          };
          list.jobs.push_back(std::move(job));
        }
      }
    }
  }
  nlohmann::json all = nlohmann::json::array();
  for (const BatchJob& j : list.jobs) all.push_back(j.descriptor);
  list.fingerprint = fingerprint(all.dump());
  for (BatchJob& j : list.jobs) {
    j.descriptor["count"] = list.jobs.size();
    j.descriptor["job_list"] = list.fingerprint;
  }
  return list;
}

/// `text` as K/N with 1 <= K <= N.
std::pair<int, int> parse_shard(const std::string& text) {
  const std::string expectation =
      "--shard: expected K/N, the K-th of N slices with 1 <= K <= N (such as 2/8), got '" + text +
      "'";
  const std::size_t slash = text.find('/');
  if (slash == std::string::npos) throw UsageError(expectation);
  auto number = [&](std::string_view s) {
    int v = 0;
    const auto [end, ec] = std::from_chars(s.data(), s.data() + s.size(), v);
    if (s.empty() || s.front() == '-' || ec != std::errc() || end != s.data() + s.size()) {
      throw UsageError(expectation);
    }
    return v;
  };
  const int k = number(std::string_view(text).substr(0, slash));
  const int n = number(std::string_view(text).substr(slash + 1));
  if (k < 1 || n < 1 || k > n) throw UsageError(expectation);
  return {k, n};
}

/// "preset 'paper', scenario 'gps-large-error', sbplx, base seed 1".
std::string describe_job(const BatchJob& job) {
  const nlohmann::json& d = job.descriptor;
  return "preset '" + d["preset"].get<std::string>() + "', scenario '" +
         d["scenario"].get<std::string>() + "', " + d["algorithm"].get<std::string>() +
         ", base seed " + std::to_string(d["base_seed"].get<std::uint64_t>());
}

std::string read_text(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

/// The parsed JSON at `path`; std::nullopt when it is not JSON.
std::optional<nlohmann::json> read_json(const fs::path& path) {
  nlohmann::json doc = nlohmann::json::parse(read_text(path), nullptr, false);
  if (doc.is_discarded()) return std::nullopt;
  return doc;
}

fs::path result_path(const fs::path& dir, int id) {
  return dir / ("job-" + std::to_string(id) + ".json");
}
fs::path tuned_path(const fs::path& dir, int id) {
  return dir / ("job-" + std::to_string(id) + "-tuned.yaml");
}
// A job stopped by a signal: its best set so far, not a result (merge does not rank it, and the
// same command runs the job again and removes them once it has its result).
fs::path partial_path(const fs::path& dir, int id) {
  return dir / ("job-" + std::to_string(id) + "-partial.json");
}
fs::path partial_tuned_path(const fs::path& dir, int id) {
  return dir / ("job-" + std::to_string(id) + "-partial-tuned.yaml");
}
/// Removes a job's best set so far, which its result supersedes.
void remove_partial(const fs::path& dir, int id) {
  std::error_code ignored;
  fs::remove(partial_path(dir, id), ignored);
  fs::remove(partial_tuned_path(dir, id), ignored);
}

// ---------------------------------------------------------------------------------------------
// Merging.

/// A document without what depends on timing.
nlohmann::json without_timing(nlohmann::json doc) {
  if (doc.is_object()) doc.erase("elapsed_s");
  return doc;
}

struct JobResult {
  fs::path file;
  nlohmann::json doc;
  int id{0};
};

[[noreturn]] void bad_result(const fs::path& file, const std::string& field,
                             const std::string& expectation) {
  throw UsageError(file.string() + ": " + (field.empty() ? std::string() : field + ": ") +
                   "expected " + expectation);
}

/// doc[a][b]... as a number or null (NaN stays null), checked.
double cost_at(const JobResult& r, std::initializer_list<const char*> path) {
  const nlohmann::json* at = &r.doc;
  std::string field;
  for (const char* key : path) {
    if (!field.empty()) field += '.';
    field += key;
    if (!at->is_object() || !at->contains(key)) {
      bad_result(r.file, field, "a number or null, got no value");
    }
    at = &(*at)[key];
  }
  if (at->is_null()) return std::numeric_limits<double>::quiet_NaN();
  if (!at->is_number()) bad_result(r.file, field, "a number or null, got " + at->dump());
  return at->get<double>();
}

/// Checks a result file's fields merge reads.
JobResult check_result(const fs::path& file, nlohmann::json doc, int id_from_name) {
  JobResult r{file, std::move(doc), id_from_name};
  if (!r.doc.is_object()) bad_result(file, "", "a JSON object (a decotune batch job result)");
  if (!r.doc.contains("job") || !r.doc["job"].is_object()) {
    bad_result(file, "job", "a map of the job (id, preset, ...), as decotune batch writes it");
  }
  const nlohmann::json& job = r.doc["job"];
  for (const char* key : {"preset", "scenario", "algorithm", "job_list"}) {
    if (!job.contains(key) || !job[key].is_string()) {
      bad_result(file, std::string("job.") + key, "a string");
    }
  }
  for (const char* key : {"id", "base_seed", "count"}) {
    if (!job.contains(key) || !job[key].is_number_unsigned()) {
      bad_result(file, std::string("job.") + key, "an unsigned integer");
    }
  }
  if (job["id"].get<std::uint64_t>() != static_cast<std::uint64_t>(id_from_name)) {
    bad_result(file, "job.id",
               std::to_string(id_from_name) + " (the file's name), got " + job["id"].dump());
  }
  if (job["id"].get<std::uint64_t>() >= job["count"].get<std::uint64_t>()) {
    bad_result(file, "job.id", "an id below job.count, got " + job["id"].dump());
  }
  (void)cost_at(r, {"initial_cost"});
  (void)cost_at(r, {"final_cost"});
  (void)cost_at(r, {"validation", "final_cost"});
  if (!r.doc.contains("termination") || !r.doc["termination"].is_string()) {
    bad_result(file, "termination", "a string");
  }
  if (!r.doc.contains("params") || !r.doc["params"].is_object()) {
    bad_result(file, "params", "a map of the tuned parameters");
  }
  if (!r.doc.contains("constraints") || !r.doc["constraints"].is_object() ||
      !r.doc["constraints"].contains("satisfied") ||
      !r.doc["constraints"]["satisfied"].is_boolean()) {
    bad_result(file, "constraints.satisfied", "true or false");
  }
  return r;
}

/// The id of a "job-<id><suffix>" name ("job-3.json", "job-3-partial.json"), or -1.
int id_of(const std::string& name, std::string_view suffix = ".json") {
  constexpr std::string_view prefix = "job-";
  if (name.size() <= prefix.size() + suffix.size() || !name.starts_with(prefix) ||
      !name.ends_with(suffix)) {
    return -1;
  }
  const std::string_view digits =
      std::string_view(name).substr(prefix.size(), name.size() - prefix.size() - suffix.size());
  int id = 0;
  const auto [end, ec] = std::from_chars(digits.data(), digits.data() + digits.size(), id);
  if (ec != std::errc() || end != digits.data() + digits.size() || digits.front() == '+' ||
      (digits.size() > 1 && digits.front() == '0') || id < 0) {
    return -1;
  }
  return id;
}

}  // namespace

int run_batch(const BatchArgs& args, std::ostream& out, std::ostream& err) {
  const auto [shard, shards] = parse_shard(args.shard);
  if (args.threads && (*args.threads < 1 || *args.threads > kMaxThreads)) {
    throw UsageError("--threads: expected an integer >= 1 and at most " +
                     std::to_string(kMaxThreads) + ", got " + std::to_string(*args.threads));
  }
  if (args.out_dir.empty() && !args.list) {
    throw UsageError("--out: expected the folder for the job results (required unless --list)");
  }
  const JobList list = read_job_list(args.jobs);

  std::vector<const BatchJob*> mine;
  for (const BatchJob& job : list.jobs) {
    if (job.id % shards + 1 == shard) mine.push_back(&job);
  }
  const std::string shard_text = std::to_string(shard) + "/" + std::to_string(shards);
  const fs::path dir(args.out_dir);

  if (args.list) {
    auto done = [&dir, &args](int id) {
      return !args.out_dir.empty() && fs::exists(result_path(dir, id));
    };
    nlohmann::json jobs = nlohmann::json::array();
    for (const BatchJob* job : mine) {
      nlohmann::json d = job->descriptor;
      d["done"] = done(job->id);
      jobs.push_back(d);
    }
    if (args.json) {
      out << nlohmann::json{{"shard", shard_text}, {"count", list.jobs.size()}, {"jobs", jobs}}
                 .dump(2)
          << '\n';
    } else {
      out << "decotune batch: shard " << shard_text << " of " << list.jobs.size()
          << " jobs: " << mine.size() << " jobs\n";
      for (const BatchJob* job : mine) {
        out << "  job " << job->id << ": " << describe_job(*job) << (done(job->id) ? ": done" : "")
            << "\n";
      }
    }
    return kExitOk;
  }

  // A folder this run makes is removed again if the run fails before it holds a file, and only
  // if it is empty: another shard may be writing into it (parallel ... --shard {}/N --out DIR).
  OutFolder folder(args.out_dir, OutFolder::OnFailure::kRemoveIfEmpty);

  // Results already there: skipped, unless --force; one of another job is refused.
  std::vector<bool> skip(mine.size(), false);
  for (std::size_t i = 0; i < mine.size(); ++i) {
    const fs::path file = result_path(dir, mine[i]->id);
    if (args.force || !fs::exists(file)) continue;
    const std::optional<nlohmann::json> doc = read_json(file);
    if (!doc || !doc->is_object() || !doc->contains("job") ||
        (*doc)["job"] != mine[i]->descriptor) {
      throw UsageError(
          file.string() + ": expected the result of job " + std::to_string(mine[i]->id) + " of " +
          args.jobs + " (" + describe_job(*mine[i]) + "), got " +
          (doc ? "the result of another job or jobs file" : "a file that is not JSON") +
          "; use another --out, or --force to replace it");
    }
    skip[i] = true;
  }

  const int threads = args.threads.value_or(0);
  const bool terminal = is_terminal(err);
  nlohmann::json ran = nlohmann::json::array(), skipped = nlohmann::json::array();
  bool stopped = false;
  int unsatisfied = 0;
  std::size_t left = 0;
  {
    const StopOnSignals stop_on_signals;
    for (std::size_t i = 0; i < mine.size(); ++i) {
      const BatchJob& job = *mine[i];
      const std::string label = "decotune batch: job " + std::to_string(job.id);
      if (skip[i]) {
        remove_partial(dir, job.id);  // of a stopped --force rerun: the result stands
        err << label << ": skipped, " << result_path(dir, job.id).string() << " exists\n";
        skipped.push_back(job.id);
        continue;
      }
      if (stop_requested()) {
        stopped = true;
        left = mine.size() - i;
        break;
      }
      err << label << " (" << i + 1 << " of " << mine.size() << " in shard " << shard_text
          << "): " << describe_job(job) << "\n";
      err.flush();
      const presets::Preset& preset = list.presets[job.preset];
      const TuneJob tune_job{preset, job.scenario ? list.scenarios[*job.scenario] : preset.scenario,
                             job.spec};
      ProgressReporter reporter(err, terminal, job.spec.max_evaluations, label);
      tuning::TuneOptions options;
      options.threads = threads;
      options.sensitivity = true;  // the job's document is the one `decotune tune` writes
      options.progress = [&reporter](Part part, const tuning::Progress& p) {
        return reporter(part, p);
      };
      TuneJobResult r;
      try {
        r = run_tune_job(tune_job, options);
      } catch (const std::invalid_argument& e) {
        throw UsageError("job " + std::to_string(job.id) + " (" + describe_job(job) +
                         "): " + e.what());
      }
      reporter.finish();
      nlohmann::json doc = r.document;
      doc["job"] = job.descriptor;
      if (r.stopped) {
        // The best set so far, kept beside the results but not as one: the job is run again.
        doc["stopped"] = true;
        write_all_or_none({{partial_tuned_path(dir, job.id), presets::to_yaml(r.tuned)},
                           {partial_path(dir, job.id), doc.dump(2) + "\n"}});
        folder.keep();
        err << label << ": stopped before the search finished (" << r.result.evaluations
            << " evaluations, cost " << text(r.result.initial_cost) << " -> "
            << text(r.result.final_cost) << "); no result written, the best set so far is in "
            << partial_tuned_path(dir, job.id).string() << "\n";
        stopped = true;
        left = mine.size() - i;
        break;
      }
      // The tuned preset first: a result file means the job is complete.
      write_all_or_none({{tuned_path(dir, job.id), presets::to_yaml(r.tuned)},
                         {result_path(dir, job.id), doc.dump(2) + "\n"}});
      folder.keep();
      remove_partial(dir, job.id);
      const tuning::TuneResult& t = r.result;
      err << label << ": done in " << format_seconds(t.elapsed_s) << ", cost "
          << text(t.initial_cost) << " -> " << text(t.final_cost) << " (validation "
          << text(t.final_validation_cost) << "), constraints "
          << (r.violated_after.empty() ? std::string("satisfied")
                                       : std::to_string(r.violated_after.size()) + " violated")
          << "\n"
          << worse_lines(r, label);
      err.flush();
      if (!r.violated_after.empty()) ++unsatisfied;
      ran.push_back(job.id);
    }
  }

  folder.keep();

  if (args.json) {
    out << nlohmann::json{{"shard", shard_text}, {"count", list.jobs.size()}, {"ran", ran},
                          {"skipped", skipped},  {"stopped", stopped},        {"left", left},
                          {"out", dir.string()}}
               .dump(2)
        << '\n';
  } else {
    out << "decotune batch: shard " << shard_text << " of " << list.jobs.size()
        << " jobs: " << ran.size() << " run, " << skipped.size() << " already done";
    if (unsatisfied > 0) out << "; " << unsatisfied << " with a constraint violated";
    out << "\n";
    if (stopped) {
      out << "  stopped: " << left << " jobs left without a result; the same command resumes\n";
    }
    out << "  results: " << (dir / "job-<id>.json").string() << " and job-<id>-tuned.yaml\n";
  }
  return stopped ? kExitNegative : kExitOk;
}

int run_merge(const MergeArgs& args, std::ostream& out, std::ostream& err) {
  std::map<int, JobResult> results;
  std::set<int> partial_ids;  // jobs stopped by a signal, with a best set so far
  for (const std::string& d : args.dirs) {
    const fs::path dir(d);
    std::error_code ec;
    if (!fs::is_directory(dir, ec)) {
      throw UsageError(d + ": expected a folder of decotune batch results (job-<id>.json), got " +
                       (fs::exists(dir, ec) ? "a file" : "no such folder"));
    }
    std::vector<std::pair<int, fs::path>> files;
    for (const auto& entry : fs::directory_iterator(dir)) {
      if (!entry.is_regular_file()) continue;
      const std::string name = entry.path().filename().string();
      if (const int id = id_of(name); id >= 0) files.emplace_back(id, entry.path());
      if (const int id = id_of(name, "-partial.json"); id >= 0) partial_ids.insert(id);
    }
    std::sort(files.begin(), files.end());
    for (const auto& [id, file] : files) {
      std::optional<nlohmann::json> doc = read_json(file);
      if (!doc) {
        bad_result(file, "",
                   "a JSON document (a decotune batch job result), got text that is not JSON");
      }
      JobResult r = check_result(file, std::move(*doc), id);
      if (!results.empty()) {
        const JobResult& first = results.begin()->second;
        if (r.doc["job"]["job_list"] != first.doc["job"]["job_list"]) {
          bad_result(file, "job.job_list",
                     first.doc["job"]["job_list"].dump() + " like " + first.file.string() +
                         ", got " + r.doc["job"]["job_list"].dump() +
                         " (results of another jobs file)");
        }
      }
      const auto it = results.find(id);
      if (it != results.end()) {
        if (without_timing(it->second.doc) != without_timing(r.doc)) {
          throw UsageError("job " + std::to_string(id) + ": " + it->second.file.string() + " and " +
                           file.string() +
                           " hold different results; expected one result per job (merge one of "
                           "the folders, or remove one file)");
        }
        continue;
      }
      results.emplace(id, std::move(r));
    }
  }

  std::vector<const JobResult*> ranked;
  for (const auto& [id, r] : results) ranked.push_back(&r);
  auto key = [](const JobResult* r) {
    const double inf = std::numeric_limits<double>::infinity();
    const double v = cost_at(*r, {"validation", "final_cost"});
    const double t = cost_at(*r, {"final_cost"});
    return std::tuple(std::isnan(v) ? inf : v, std::isnan(t) ? inf : t, r->id);
  };
  std::stable_sort(ranked.begin(), ranked.end(),
                   [&key](const JobResult* a, const JobResult* b) { return key(a) < key(b); });

  const std::uint64_t count =
      results.empty() ? 0 : results.begin()->second.doc["job"]["count"].get<std::uint64_t>();
  nlohmann::json missing = nlohmann::json::array(), partial = nlohmann::json::array();
  for (std::uint64_t id = 0; id < count; ++id) {
    if (results.count(static_cast<int>(id)) == 0) missing.push_back(id);
  }
  for (int id : partial_ids) {
    if (results.count(id) == 0) partial.push_back(id);
  }
  nlohmann::json jobs = nlohmann::json::array();
  int rank = 0;
  for (const JobResult* r : ranked) {
    const nlohmann::json& job = r->doc["job"];
    jobs.push_back(
        {{"rank", ++rank},
         {"id", r->id},
         {"preset", job["preset"]},
         {"scenario", job["scenario"]},
         {"algorithm", job["algorithm"]},
         {"base_seed", job["base_seed"]},
         {"initial_cost", json_number(cost_at(*r, {"initial_cost"}))},
         {"final_cost", json_number(cost_at(*r, {"final_cost"}))},
         {"validation_final_cost", json_number(cost_at(*r, {"validation", "final_cost"}))},
         {"termination", r->doc["termination"]},
         {"constraints_satisfied", r->doc["constraints"]["satisfied"]},
         {"params", r->doc["params"]}});
  }
  nlohmann::json merged = {
      {"job_list",
       results.empty() ? nlohmann::json() : results.begin()->second.doc["job"]["job_list"]},
      {"count", count},
      {"missing", missing},
      {"partial", partial},
      {"jobs", jobs}};

  if (results.empty()) {
    err << "decotune merge: no job results (job-<id>.json) in " << join(args.dirs);
    if (!partial.empty()) {
      err << "; " << partial.size() << " jobs stopped with a best set so far "
          << "(job-<id>-partial-tuned.yaml), not ranked";
    }
    err << (args.out.empty() ? "" : "; " + args.out + " not written") << "\n";
    if (args.json) out << merged.dump(2) << '\n';
    return kExitNegative;
  }
  if (!args.out.empty()) presets::write_file_atomic(args.out, merged.dump(2) + "\n");

  if (args.json) {
    out << merged.dump(2) << '\n';
  } else {
    std::vector<std::vector<std::string>> rows = {{"rank", "job", "preset", "scenario", "algorithm",
                                                   "base seed", "training cost", "validation",
                                                   "constraints", "termination"}};
    for (const nlohmann::json& j : jobs) {
      const auto cost = [](const nlohmann::json& v) {
        return v.is_null() ? std::string("-") : text(v.get<double>());
      };
      rows.push_back({std::to_string(j["rank"].get<int>()), std::to_string(j["id"].get<int>()),
                      j["preset"].get<std::string>(), j["scenario"].get<std::string>(),
                      j["algorithm"].get<std::string>(),
                      std::to_string(j["base_seed"].get<std::uint64_t>()),
                      cost(j["initial_cost"]) + " -> " + cost(j["final_cost"]),
                      cost(j["validation_final_cost"]),
                      j["constraints_satisfied"].get<bool>() ? "satisfied" : "violated",
                      j["termination"].get<std::string>()});
    }
    std::vector<std::size_t> width(rows.front().size(), 0);
    for (const auto& row : rows) {
      for (std::size_t c = 0; c < row.size(); ++c) width[c] = std::max(width[c], row[c].size());
    }
    out << "decotune merge: " << results.size() << " of " << count
        << " jobs, ranked by validation cost (then training cost)\n";
    for (const auto& row : rows) {
      std::string line = " ";
      for (std::size_t c = 0; c < row.size(); ++c) {
        const bool right = c < 2 || c == 5;  // rank, job, base seed
        const std::string pad(width[c] - row[c].size(), ' ');
        line += "  " + (right ? pad + row[c] : row[c] + (c + 1 < row.size() ? pad : ""));
      }
      out << line << "\n";
    }
    const auto listed = [](const nlohmann::json& ids) {
      std::string s;
      for (const auto& id : ids) s += (s.empty() ? "" : ", ") + id.dump();
      return s;
    };
    if (!missing.empty()) {
      out << "  missing: " << missing.size() << " jobs without a result (" << listed(missing)
          << ")\n";
    }
    if (!partial.empty()) {
      out << "  partial: " << partial.size() << " of them stopped with a best set so far, "
          << "job-<id>-partial-tuned.yaml, not ranked (" << listed(partial) << ")\n";
    }
    if (!args.out.empty()) out << "  written: " << args.out << "\n";
  }
  if (!missing.empty()) {
    err << "decotune merge: " << missing.size() << " of " << count << " jobs have no result yet\n";
    return kExitNegative;
  }
  return kExitOk;
}

}  // namespace decotune::cli
