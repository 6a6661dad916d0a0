// The bad-input table: every kind of bad input (empty, binary, malformed, truncated and too
// deeply nested files, wrong root types, wrong types, unknown keys, NaN, Inf and out-of-range
// numbers, zero or negative periods and durations, absurd sizes, missing files, folders given as
// files, unwritable and full output locations, unknown names) given to every command that takes
// files and flags. Each row runs the real `decotune` binary in a child process (so a crash, a
// stack overflow or an uncaught exception shows as what it is, and the memory of a row is
// bounded) and must end with exit code 2, a message naming the file, the field and the
// expectation, nothing on stdout and nothing written.
#include <fcntl.h>
#include <gtest/gtest.h>
#include <poll.h>
#include <pwd.h>
#include <signal.h>
#include <sys/resource.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <optional>
#include <sstream>
#include <string>
#include <thread>
#include <utility>
#include <vector>

#include "cli.hpp"
#include "cli_support.hpp"
#include "decotune/presets/presets.hpp"

namespace decotune::cli {
namespace {

namespace fs = std::filesystem;
using test_support::read_all;
using test_support::TempDir;

// ---------------------------------------------------------------------------------------------
// Running the binary.

#if defined(__SANITIZE_ADDRESS__)
constexpr bool kAddressSanitizer = true;
#elif defined(__has_feature)
#if __has_feature(address_sanitizer)
constexpr bool kAddressSanitizer = true;
#else
constexpr bool kAddressSanitizer = false;
#endif
#else
constexpr bool kAddressSanitizer = false;
#endif

/// Address space each child may use: far above what any row needs (the loader and the commands
/// stop bad input before any large allocation), far below what an unbounded allocation reaches.
/// AddressSanitizer reserves terabytes of shadow memory up front, so it runs without the limit.
constexpr rlim_t kAddressSpaceLimit = rlim_t{2} << 30;

struct ChildRun {
  bool exited{false};  ///< ended by exit(), not by a signal or the timeout
  int code{-1};        ///< the exit code when exited
  int signal{0};       ///< the signal that ended it, else 0
  bool timed_out{false};
  std::string out, err;
};

/// Limits a row puts on its child besides the address space.
struct ChildLimits {
  std::optional<rlim_t> file_size;  ///< RLIMIT_FSIZE: a disk that is full after this many bytes
  /// Run as this user and group (nobody, for root, whom permission bits do not stop).
  std::optional<std::pair<uid_t, gid_t>> user;
};

/// Whether `user` can run the binary and read folder `cwd`: a clone under a folder closed to
/// others (a home folder of mode 0700) lets root run the tests but not nobody.
bool can_run_as(std::pair<uid_t, gid_t> user, const fs::path& cwd) {
  const pid_t pid = ::fork();
  if (pid == 0) {
    if (::setgid(user.second) != 0 || ::setuid(user.first) != 0) ::_exit(1);
    ::_exit(::access(DECOTUNE_CLI, X_OK) == 0 && ::access(cwd.c_str(), R_OK | X_OK) == 0 ? 0 : 1);
  }
  int status = 0;
  return pid > 0 && ::waitpid(pid, &status, 0) == pid && WIFEXITED(status) &&
         WEXITSTATUS(status) == 0;
}

/// `decotune args...` in folder `cwd`, with its stdout and stderr, ended after `timeout`.
ChildRun run_binary(const std::vector<std::string>& args, const fs::path& cwd,
                    const ChildLimits& limits, std::chrono::seconds timeout) {
  // Pipes, not files: a file-size limit (the full disk of a row) must not cut the messages.
  int out_pipe[2], err_pipe[2];
  if (::pipe(out_pipe) != 0 || ::pipe(err_pipe) != 0) {
    ADD_FAILURE() << "pipe() failed";
    return {};
  }
  std::vector<std::string> words{DECOTUNE_CLI};
  words.insert(words.end(), args.begin(), args.end());
  std::vector<char*> argv;
  for (std::string& w : words) argv.push_back(w.data());
  argv.push_back(nullptr);

  const pid_t pid = ::fork();
  if (pid == 0) {
    // The child: only async-signal-safe calls until exec.
    ::dup2(out_pipe[1], STDOUT_FILENO);
    ::dup2(err_pipe[1], STDERR_FILENO);
    for (const int fd : {out_pipe[0], out_pipe[1], err_pipe[0], err_pipe[1]}) ::close(fd);
    if (::chdir(cwd.c_str()) != 0) ::_exit(126);
    if (!kAddressSanitizer) {
      const rlimit as{kAddressSpaceLimit, kAddressSpaceLimit};
      ::setrlimit(RLIMIT_AS, &as);
    }
    if (limits.file_size) {
      // A full disk: writes beyond the limit fail with EFBIG instead of killing the process.
      ::signal(SIGXFSZ, SIG_IGN);
      const rlimit fsize{*limits.file_size, *limits.file_size};
      ::setrlimit(RLIMIT_FSIZE, &fsize);
    }
    if (limits.user) {
      if (::setgid(limits.user->second) != 0 || ::setuid(limits.user->first) != 0) ::_exit(125);
    }
    ::execv(argv[0], argv.data());
    ::_exit(127);
  }
  ::close(out_pipe[1]);
  ::close(err_pipe[1]);
  ChildRun run;
  if (pid < 0) {
    ADD_FAILURE() << "fork() failed";
    ::close(out_pipe[0]);
    ::close(err_pipe[0]);
    return run;
  }
  // Both pipes are drained as the child writes (a full pipe would stall it) until both close.
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  pollfd fds[2] = {{out_pipe[0], POLLIN, 0}, {err_pipe[0], POLLIN, 0}};
  std::string* texts[2] = {&run.out, &run.err};
  int open_pipes = 2;
  while (open_pipes > 0) {
    const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(
        deadline - std::chrono::steady_clock::now());
    if (left.count() <= 0) {
      ::kill(pid, SIGKILL);
      run.timed_out = true;
      break;
    }
    if (::poll(fds, 2, static_cast<int>(left.count())) < 0 && errno != EINTR) break;
    for (int i = 0; i < 2; ++i) {
      if (fds[i].fd < 0 || fds[i].revents == 0) continue;
      char buffer[4096];
      const ssize_t n = ::read(fds[i].fd, buffer, sizeof buffer);
      if (n > 0) {
        texts[i]->append(buffer, static_cast<std::size_t>(n));
      } else if (n == 0 || errno != EINTR) {
        ::close(fds[i].fd);
        fds[i].fd = -1;
        --open_pipes;
      }
    }
  }
  for (const pollfd& f : fds) {
    if (f.fd >= 0) ::close(f.fd);
  }
  int status = 0;
  ::waitpid(pid, &status, 0);
  run.exited = !run.timed_out && WIFEXITED(status);
  run.code = run.exited ? WEXITSTATUS(status) : -1;
  run.signal = !run.timed_out && WIFSIGNALED(status) ? WTERMSIG(status) : 0;
  return run;
}

// ---------------------------------------------------------------------------------------------
// The rows.

/// "@" in a file name, an argument or an expected substring stands for the row's scratch
/// folder (an absolute path).
constexpr char kDir = '@';

std::string expand(const std::string& text, const fs::path& dir) {
  std::string out;
  for (const char c : text) {
    if (c == kDir) {
      out += dir.string();
    } else {
      out += c;
    }
  }
  return out;
}

/// Something to do in the scratch folder before the run that files cannot say.
enum class Setup {
  kNone,
  kReadOnlyFolder,  ///< @/ro: a folder with mode 0500 (as root, whom that does not stop, the
                    ///< command runs as nobody)
  kJobResult,       ///< @/results: what `decotune batch` writes for the jobs file @/jobs.yaml
};

struct Row {
  std::string name;  ///< the test's name
  /// Files to write first, by name under the folder: a name ending in '/' is a folder.
  std::vector<std::pair<std::string, std::string>> files;
  std::vector<std::string> args;  ///< after `decotune`
  std::vector<std::string>
      expected;                     ///< substrings of stderr: the file, the field, the expectation
  std::vector<std::string> absent;  ///< paths that must not exist afterwards
  Setup setup{Setup::kNone};
  ChildLimits limits{};
};

void PrintTo(const Row& row, std::ostream* os) { *os << row.name; }

/// Stands for a 17 MiB preset in a row's files; made only when the row runs, since the rows are
/// built when the test program starts, for every test of the suite.
const std::string kLargerThan16MiB = "\x01larger than 16 MiB";

/// Stands for 2000 nested block maps, "a:\n a:\n  a:\n..." (one space more each level: 2 MB),
/// made only when the row runs, for the same reason.
const std::string kDeepBlockMaps =
    "\x01"
    "deep block maps";

/// The bytes a row's file holds: `bytes`, or the large file it stands for.
std::string file_bytes(const std::string& bytes) {
  if (bytes == kLargerThan16MiB) {
    return "name: t\n# " + std::string(std::size_t{17} << 20, 'x') + "\n";
  }
  if (bytes == kDeepBlockMaps) {
    std::string out;
    for (std::size_t i = 0; i < 2000; ++i) out += std::string(i, ' ') + "a:\n";
    return out;
  }
  return bytes;
}

/// Every entry under `dir` with its contents ("<folder>" for a folder), so a row can show that
/// nothing was added, removed or changed, temporary files included.
std::map<std::string, std::string> snapshot(const fs::path& dir) {
  std::map<std::string, std::string> entries;
  std::error_code ec;
  for (auto it =
           fs::recursive_directory_iterator(dir, fs::directory_options::skip_permission_denied, ec);
       !ec && it != fs::recursive_directory_iterator(); it.increment(ec)) {
    const std::string name = fs::relative(it->path(), dir).string();
    entries[name] = it->is_directory() ? std::string("<folder>") : read_all(it->path());
  }
  return entries;
}

/// Output of a crash, a sanitizer or an exception that escaped to the C++ runtime.
const char* const kCrashText[] = {"terminate called", "what():",        "Aborted",
                                  "Segmentation",     "core dumped",    "AddressSanitizer",
                                  "runtime error:",   "stack-overflow", "#0 0x",
                                  "std::bad_alloc",   "Stack trace"};

class BadInputTable : public ::testing::TestWithParam<Row> {};

TEST_P(BadInputTable, ExitsTwoNamingFileFieldAndExpectationAndWritesNothing) {
  const Row& row = GetParam();
  const TempDir dir;
  for (const auto& [name, bytes] : row.files) {
    const fs::path path = dir.path() / expand(name, dir.path());
    if (!name.empty() && name.back() == '/') {
      fs::create_directories(path);
    } else {
      fs::create_directories(path.parent_path());
      std::ofstream(path, std::ios::binary) << file_bytes(bytes);
    }
  }
  if (row.setup == Setup::kReadOnlyFolder) {
    const fs::path ro = dir.path() / "ro";
    fs::create_directories(ro);
    fs::permissions(ro, fs::perms::owner_read | fs::perms::owner_exec);
  }
  ChildLimits limits = row.limits;
  if (row.setup == Setup::kReadOnlyFolder && ::access((dir.path() / "ro").c_str(), W_OK) == 0) {
    // Root writes through permission bits, so the command runs as nobody (for whom mode 0500
    // of a folder owned by root means no access at all); the scratch folder is readable to
    // all. Without such a user the rows under a regular file and in /proc stand for it.
    const passwd* nobody = ::getpwnam("nobody");
    if (nobody == nullptr) {
      fs::permissions(dir.path() / "ro", fs::perms::owner_all);
      GTEST_SKIP() << "mode 0500 does not stop root, and there is no user nobody";
    }
    limits.user = std::pair{nobody->pw_uid, nobody->pw_gid};
    if (!can_run_as(*limits.user, dir.path())) {
      fs::permissions(dir.path() / "ro", fs::perms::owner_all);
      GTEST_SKIP() << "mode 0500 does not stop root, and nobody cannot run " << DECOTUNE_CLI
                   << " from here (a folder above it is closed to others)";
    }
  }
  if (row.setup == Setup::kJobResult) {
    const ChildRun batch = run_binary({"batch", "--jobs", (dir.path() / "jobs.yaml").string(),
                                       "--out", (dir.path() / "results").string()},
                                      dir.path(), {}, std::chrono::seconds(120));
    ASSERT_EQ(batch.code, kExitOk) << batch.err;
  }
  std::vector<std::string> args;
  for (const std::string& a : row.args) args.push_back(expand(a, dir.path()));

  const auto before = snapshot(dir.path());
  const ChildRun r = run_binary(args, dir.path(), limits, std::chrono::seconds(120));
  const auto after = snapshot(dir.path());
  if (row.setup == Setup::kReadOnlyFolder) {
    fs::permissions(dir.path() / "ro", fs::perms::owner_all);
  }

  // DECOTUNE_BAD_INPUT_LOG=FILE appends what each row printed (docs/reliability.md quotes it).
  if (const char* log = std::getenv("DECOTUNE_BAD_INPUT_LOG")) {
    std::ofstream(log, std::ios::app) << "== " << row.name << " (exit " << r.code << ")\n" << r.err;
  }
  EXPECT_FALSE(r.timed_out) << "did not end within 120 s";
  EXPECT_EQ(r.signal, 0) << "ended by signal " << r.signal << "\nstderr: " << r.err;
  EXPECT_TRUE(r.exited);
  EXPECT_EQ(r.code, kExitBadInput) << "stderr: " << r.err << "\nstdout: " << r.out;
  for (const std::string& e : row.expected) {
    EXPECT_NE(r.err.find(expand(e, dir.path())), std::string::npos)
        << "stderr lacks '" << expand(e, dir.path()) << "':\n"
        << r.err;
  }
  for (const char* crash : kCrashText) {
    EXPECT_EQ(r.err.find(crash), std::string::npos) << "stderr: " << r.err;
  }
  // A result on stdout for bad input would be read by scripts as one.
  EXPECT_EQ(r.out, "") << "stdout of a refused command";
  // One refusal, not a flood of them (progress lines of tune and batch aside).
  std::size_t refusals = 0;
  for (std::size_t at = 0; (at = r.err.find("decotune: ", at)) != std::string::npos; ++at) {
    if (at == 0 || r.err[at - 1] == '\n') ++refusals;
  }
  EXPECT_EQ(refusals, 1U) << "one line 'decotune: <file or flag>: ...' expected:\n" << r.err;
  for (const std::string& a : row.absent) {
    EXPECT_FALSE(fs::exists(expand(a, dir.path()))) << expand(a, dir.path());
  }
  EXPECT_EQ(before, after) << "the scratch folder changed: something was written or left behind";
}

// ---------------------------------------------------------------------------------------------
// The files the rows are made of.

std::string source_file(const std::string& relative) {
  return read_all(fs::path(DECOTUNE_SOURCE_DIR) / relative);
}

/// A preset every command accepts and runs quickly: the paper's set on a 3 s step scenario,
/// with a tuning budget of 2 evaluations on 1 seed (BadInputBaseline runs it).
const std::string kGoodPreset =
    "name: t\n"
    "estimators:\n"
    "  sample_period_s: 0.01\n"
    "  discretisation: semi-implicit\n"
    "  corrector: {k1: 1, k2: 30, alpha_c: 0.1, inv_eps_c: 1.2}\n"
    "  observer: {k3: 20, k4: 4, alpha_o: 0.6, inv_eps_o: 1.1}\n"
    "scenario: {base: step, duration_s: 3}\n"
    "tuning:\n"
    "  seeds: {training: 1, validation: 1, base: 1}\n"
    "  optimizer: {algorithm: sbplx, max_evaluations: 2}\n";

/// A double-integrator scenario file every command accepts.
const std::string kGoodScenario =
    "base: step\n"
    "name: s\n"
    "duration_s: 3\n";

/// `text` with its first `from` replaced by `to`.
std::string with(std::string text, const std::string& from, const std::string& to) {
  const std::size_t at = text.find(from);
  if (at == std::string::npos) throw std::logic_error("no '" + from + "' in the text");
  text.replace(at, from.size(), to);
  return text;
}

/// The first bytes of `text`, up to (not including) the first `marker` after `after`.
std::string cut_at(const std::string& text, const std::string& marker) {
  const std::size_t at = text.find(marker);
  if (at == std::string::npos) throw std::logic_error("no '" + marker + "' in the text");
  return text.substr(0, at);
}

/// 64 bytes of noise with NULs and invalid UTF-8, the same every run.
std::string binary_bytes() {
  std::string bytes;
  unsigned state = 12345;
  for (int i = 0; i < 64; ++i) {
    state = state * 1103515245U + 12345U;
    bytes.push_back(static_cast<char>((state >> 16) & 0xFF));
  }
  bytes[0] = '\0';
  bytes[10] = '\0';
  bytes[20] = static_cast<char>(0xFF);
  return bytes;
}

std::string repeat(const std::string& s, int n) {
  std::string out;
  out.reserve(s.size() * static_cast<std::size_t>(n));
  for (int i = 0; i < n; ++i) out += s;
  return out;
}

constexpr int kDeep = 10000;

/// A bad preset, scenario or jobs file: its name in the row, its bytes, what the message says.
struct BadFile {
  std::string kind;
  std::string bytes;
  std::vector<std::string> expected;  ///< besides the file's path
};

std::vector<BadFile> bad_presets() {
  const std::string paper = source_file("presets/paper.yaml");
  return {
      {"Empty", "", {":1:1: expected a map of preset fields", "got an empty document"}},
      // yaml-cpp reads the bytes as one plain scalar: a root of the wrong type.
      {"Binary", binary_bytes(), {":1:1: expected a map of preset fields", "got '"}},
      {"Malformed", "name: [1, 2\n", {"expected well-formed YAML, got a syntax error"}},
      // The shipped preset cut in the middle of a flow map of its tuning section.
      {"TruncatedInAFlowMap",
       cut_at(paper, "upper: 1000, scale: log}\n    - {name: k2"),
       {"expected well-formed YAML, got a syntax error"}},
      // ... and in the middle of a word.
      {"TruncatedInAWord",
       cut_at(paper, "icit\n\n  # Signal corrector"),
       {"estimators.discretisation: expected a discretisation", "got 'semi-impl'"}},
      {"RootIsAList", "- 1\n- 2\n", {":1:1: expected a map of preset fields", "got a list"}},
      {"RootIsAScalar",
       "just text\n",
       {":1:1: expected a map of preset fields", "got 'just text'"}},
      {"DeepFlowLists",
       "name: " + repeat("[", kDeep) + repeat("]", kDeep) + "\n",
       {"expected YAML nested at most 64 levels deep"}},
      {"DeepFlowListsUnclosed",
       repeat("[", kDeep),
       {"expected YAML nested at most 64 levels deep"}},
      {"DeepFlowMaps",
       repeat("{a: ", kDeep) + "1" + repeat("}", kDeep) + "\n",
       {"expected YAML nested at most 64 levels deep"}},
      {"DeepBlockLists",
       repeat("- ", kDeep) + "x\n",
       {"expected YAML nested at most 64 levels deep"}},
      {"DeepBlockMaps", kDeepBlockMaps, {"expected YAML nested at most 64 levels deep"}},
      {"LargerThan16MiB",
       kLargerThan16MiB,
       {"expected a built-in preset name (paper) or a readable YAML file",
        "got a file larger than 16 MiB"}},
      {"TwoBillionSeeds",
       with(kGoodPreset, "training: 1,", "training: 2000000000,"),
       {"tuning.seeds.training: expected an integer in [1, 100000], got '2000000000'"}},
      {"WrongTypeNumber",
       with(kGoodPreset, "k1: 1", "k1: abc"),
       {"estimators.corrector.k1: expected a finite number >= 0, got 'abc'"}},
      {"WrongTypeQuotedNumber",
       with(kGoodPreset, "k2: 30", "k2: \"30\""),
       {"estimators.corrector.k2: expected a finite number >= 0, got '30' (a quoted string)"}},
      {"WrongTypeMapForNumber",
       with(kGoodPreset, "sample_period_s: 0.01", "sample_period_s: {a: 1}"),
       {"estimators.sample_period_s: expected a finite number > 0, got a map"}},
      {"WrongTypeScalarForMap",
       with(kGoodPreset, "corrector: {k1: 1, k2: 30, alpha_c: 0.1, inv_eps_c: 1.2}",
            "corrector: 5"),
       {"estimators.corrector: expected a map of corrector parameters", "got '5'"}},
      {"WrongTypeListForName",
       with(kGoodPreset, "name: t", "name: [t]"),
       {"name: expected a string, got a list"}},
      {"WrongTypeBoolean",
       with(kGoodPreset, "seeds:", "decoupled: yes\n  seeds:"),
       {"tuning.decoupled: expected true or false, got 'yes'"}},
      {"UnknownTopLevelKey", kGoodPreset + "colour: red\n", {"colour: expected one of the"}},
      {"UnknownNestedKey",
       with(kGoodPreset, "k1: 1", "k11: 1"),
       {"estimators.corrector.k11: expected one of the", "(did you mean 'k1'?)"}},
      {"UnknownScenarioKey",
       with(kGoodPreset, "duration_s: 3", "duration: 3"),
       {"scenario.duration: expected one of the", "(did you mean 'duration_s'?)"}},
      {"NaN",
       with(kGoodPreset, "k2: 30", "k2: .nan"),
       {"estimators.corrector.k2: expected a finite number >= 0, got '.nan'"}},
      {"Inf",
       with(kGoodPreset, "sample_period_s: 0.01", "sample_period_s: .inf"),
       {"estimators.sample_period_s: expected a finite number > 0, got '.inf'"}},
      {"NegativeInf",
       with(kGoodPreset, "k3: 20", "k3: -.inf"),
       {"estimators.observer.k3: expected a finite number >= 0, got '-.inf'"}},
      {"OutOfRange1e400",
       with(kGoodPreset, "k1: 1", "k1: 1e400"),
       {"estimators.corrector.k1: expected a finite number >= 0 within the range of a double, "
        "got '1e400'"}},
      {"OutOfRangeAlpha",
       with(kGoodPreset, "alpha_c: 0.1", "alpha_c: 1.5"),
       {"estimators.corrector.alpha_c"}},
      {"ZeroSamplePeriod",
       with(kGoodPreset, "sample_period_s: 0.01", "sample_period_s: 0"),
       {"estimators.sample_period_s: expected a finite number > 0, got '0'"}},
      {"NegativeSamplePeriod",
       with(kGoodPreset, "sample_period_s: 0.01", "sample_period_s: -0.01"),
       {"estimators.sample_period_s: expected a finite number > 0, got '-0.01'"}},
      {"ZeroDuration",
       with(kGoodPreset, "duration_s: 3", "duration_s: 0"),
       {"scenario.duration_s: expected a finite number > 0, got '0'"}},
      {"NegativeDuration",
       with(kGoodPreset, "duration_s: 3", "duration_s: -5"),
       {"scenario.duration_s: expected a finite number > 0, got '-5'"}},
      {"ZeroPlantStep",
       with(kGoodPreset, "duration_s: 3", "duration_s: 3, plant_step_s: 0"),
       {"scenario.plant_step_s: expected a finite number > 0, got '0'"}},
      {"NegativeSensorRate",
       with(kGoodPreset, "duration_s: 3", "duration_s: 3, position_sensor: {rate_hz: -10}"),
       {"scenario.position_sensor.rate_hz: expected a finite number > 0, got '-10'"}},
      {"ZeroEvaluations",
       with(kGoodPreset, "max_evaluations: 2", "max_evaluations: 0"),
       {"tuning.optimizer.max_evaluations: expected an integer >= 1, got '0'"}},
      {"UnknownAlgorithm",
       with(kGoodPreset, "algorithm: sbplx", "algorithm: sbplex"),
       {"tuning.optimizer.algorithm", "(did you mean 'sbplx'?)"}},
      {"UnknownDiscretisation",
       with(kGoodPreset, "semi-implicit", "rk5"),
       {"estimators.discretisation: expected a discretisation", "(did you mean 'rk4'?)"}},
      {"UnknownChannel",
       with(kGoodPreset, "scenario: {", "estimators_x: 1\nscenario: {"),
       {"estimators_x: expected one of the"}},
      {"UnknownScenarioBase",
       with(kGoodPreset, "base: step", "base: stepp"),
       {"scenario.base: expected a built-in scenario name", "(did you mean 'step'?)"}},
  };
}

/// A double-integrator scenario file every command accepts: the shipped step scenario, 3 s.
std::string good_scenario() {
  return with(source_file("presets/scenarios/step.yaml"), "duration_s: 20", "duration_s: 3");
}

std::vector<BadFile> bad_scenarios() {
  const std::string good = good_scenario();
  const std::string fields = "expected a map of scenario fields";
  return {
      {"Empty", "", {":1:1: " + fields, "got an empty document"}},
      {"Binary", binary_bytes(), {":1:1: " + fields, "got '"}},
      {"Malformed",
       "plant: double-integrator\nuncertainty: [{type: step\n",
       {"expected well-formed YAML, got a syntax error"}},
      // Cut in a flow map (a cut between two fields can leave a file that is whole and valid).
      {"Truncated", cut_at(good, "e: -1.5}"), {"expected well-formed YAML, got a syntax error"}},
      {"RootIsAList", "- plant: double-integrator\n", {":1:1: " + fields, "got a list"}},
      {"RootIsAScalar", "42\n", {":1:1: " + fields, "got '42'"}},
      {"DeepFlowLists",
       "uncertainty: " + repeat("[", kDeep) + repeat("]", kDeep) + "\n",
       {"expected YAML nested at most 64 levels deep"}},
      {"DeepFlowMaps",
       repeat("{a: ", kDeep) + "1" + repeat("}", kDeep) + "\n",
       {"expected YAML nested at most 64 levels deep"}},
      {"WrongTypeNumber",
       with(good, "duration_s: 3", "duration_s: abc"),
       {"duration_s: expected a finite number > 0, got 'abc'"}},
      {"WrongTypeMapForList",
       with(good, "known_input: []", "known_input: {a: 1}"),
       {"known_input: expected a list"}},
      {"UnknownKey",
       with(good, "duration_s: 3", "duraton_s: 3"),
       {"duraton_s: expected one of the fields of a double-integrator scenario",
        "(did you mean 'duration_s'?)"}},
      {"UnknownNestedKey",
       with(good, "rate_hz: 100", "rate_hertz: 100"),
       {"position_sensor.rate_hertz: expected one of the", "(did you mean 'rate_hz'?)"}},
      {"NaN",
       with(good, "duration_s: 3", "duration_s: .nan"),
       {"duration_s: expected a finite number > 0, got '.nan'"}},
      {"Inf",
       with(good, "std: 0.01", "std: .inf"),
       {"position_sensor.noise.std: expected a finite number >= 0, got '.inf'"}},
      {"OutOfRange1e400",
       with(good, "duration_s: 3", "duration_s: 1e400"),
       {"duration_s: expected a finite number > 0 within the range of a double, got '1e400'"}},
      {"ZeroDuration",
       with(good, "duration_s: 3", "duration_s: 0"),
       {"duration_s: expected a finite number > 0, got '0'"}},
      {"NegativePlantStep",
       with(good, "plant_step_s: 0.001", "plant_step_s: -0.001"),
       {"plant_step_s: expected a finite number > 0, got '-0.001'"}},
      {"ZeroSensorRate",
       with(good, "rate_hz: 100", "rate_hz: 0"),
       {"position_sensor.rate_hz: expected a finite number > 0, got '0'"}},
      {"UnknownPlant",
       with(good, "plant: double-integrator", "plant: helicopter"),
       {"plant: expected a plant type (double-integrator, quadrotor), got 'helicopter'"}},
      {"UnknownChannel", with(good, "channel: x", "channel: w"), {"channel: expected a channel"}},
      {"UnknownSignalType",
       with(good, "type: step, time_s: 2", "type: stp, time_s: 2"),
       {"uncertainty[0].type", "(did you mean 'step'?)"}},
      // Distributions of uncertain numbers.
      {"UnknownDistribution",
       with(good, "x1_m: 0", "x1_m: {uniformm: [0, 1]}"),
       {":15:",
        "initial_state.x1_m.uniformm: expected one of the keys of a distribution (uniform, "
        "normal, log-uniform, choice, nominal)",
        "(did you mean 'uniform'?)"}},
      {"DistributionBoundsInWrongOrder",
       with(good, "x1_m: 0", "x1_m: {uniform: [1, -1]}"),
       {":15:",
        "initial_state.x1_m.uniform[1]: expected an upper bound >= the lower bound ('1'), "
        "got '-1'"}},
      {"DistributionNegativeStd",
       with(good, "x1_m: 0", "x1_m: {normal: {mean: 0, std: -0.1}}"),
       {":15:", "initial_state.x1_m.normal.std: expected a finite number >= 0, got '-0.1'"}},
      {"DistributionLogUniformNotPositive",
       with(good, "std: 0.01", "std: {log-uniform: [0, 0.1]}"),
       {":28:",
        "position_sensor.noise.std.log-uniform[0]: expected a finite number > 0 (a "
        "log-uniform bound), got '0'"}},
      {"DistributionOutsideRange",
       with(good, "std: 0.01", "std: {uniform: [-0.01, 0.01]}"),
       {":28:",
        "position_sensor.noise.std.uniform[0]: expected a lower bound within the field's "
        "range (a finite number >= 0), got '-0.01'"}},
      {"DistributionNormalUnbounded",
       with(good, "std: 0.01", "std: {normal: {mean: 0.01, std: 0.002}}"),
       {":28:",
        "position_sensor.noise.std.normal.min: expected a truncation min within the field's "
        "range (a finite number >= 0)",
        "got no value (the field is required)"}},
      {"DistributionEmptyChoice",
       with(good, "x1_m: 0", "x1_m: {choice: []}"),
       {":15:",
        "initial_state.x1_m.choice: expected a non-empty list of values to choose from, "
        "got an empty list"}},
      {"DistributionTwoKinds",
       with(good, "x1_m: 0", "x1_m: {uniform: [0, 1], choice: [1]}"),
       {":15:",
        "initial_state.x1_m: expected a finite number or a distribution (uniform, normal, "
        "log-uniform, choice): a map with exactly one of them, and optionally a nominal"}},
      {"DistributionOnlyANominal",
       with(good, "x1_m: 0", "x1_m: {nominal: 0}"),
       {":15:",
        "initial_state.x1_m: expected a finite number or a distribution (uniform, normal, "
        "log-uniform, choice): a map with exactly one of them, and optionally a nominal"}},
      {"DistributionNominalOutsideSupport",
       with(good, "x1_m: 0", "x1_m: {uniform: [-1, 1], nominal: 2}"),
       {":15:",
        "initial_state.x1_m.nominal: expected a nominal value within the distribution's "
        "support [-1, 1], got '2'"}},
      {"DistributionNominalOutsideTruncation",
       with(good, "std: 0.01",
            "std: {normal: {mean: 0.01, std: 0.002, min: 0, max: 0.02}, nominal: 0.03}"),
       {":28:",
        "position_sensor.noise.std.nominal: expected a nominal value within the distribution's "
        "support [0, 0.02], got '0.03'"}},
      {"DistributionNominalNotAChoice",
       with(good, "std: 0.01", "std: {choice: [0.005, 0.01, 0.02], nominal: 0.015}"),
       {":28:",
        "position_sensor.noise.std.nominal: expected a nominal value that is one of the choices "
        "(0.005, 0.01, 0.02), got '0.015'"}},
      {"DistributionOfAKnownNumber",
       with(good, "duration_s: 3", "duration_s: {uniform: [2, 3]}"),
       {"duration_s: expected a finite number > 0, got a map"}},
  };
}

/// A jobs file of `decotune batch` every check accepts (BadInputBaseline lists it).
const std::string kGoodJobs = "presets: [p.yaml]\nscenarios: [step]\nseed_sets: [1]\n";

std::vector<BadFile> bad_jobs() {
  return {
      {"Empty", "", {"presets: expected a non-empty list of presets"}},
      {"Binary", binary_bytes(), {":1:1: expected a map of the keys of a jobs file"}},
      {"Malformed", "presets: [p.yaml\n", {"expected well-formed YAML"}},
      {"Truncated", cut_at(kGoodJobs, "yaml]\nscenarios"), {"expected well-formed YAML"}},
      {"RootIsAList", "- p.yaml\n", {"expected a map of the keys of a jobs file"}},
      {"RootIsAScalar", "p.yaml\n", {"expected a map of the keys of a jobs file"}},
      // Read by the preset loader's guarded parser: refused before yaml-cpp recurses.
      {"DeepFlowLists",
       "presets: " + repeat("[", kDeep) + repeat("]", kDeep) + "\n",
       {":1:", "expected YAML nested at most 64 levels deep, got deeper nesting"}},
      {"DeepFlowMaps",
       "presets: " + repeat("{a: ", kDeep) + "1" + repeat("}", kDeep) + "\n",
       {":1:", "expected YAML nested at most 64 levels deep, got deeper nesting"}},
      {"DeepBlockLists",
       "presets:\n" + repeat("- ", kDeep) + "x\n",
       {"expected YAML nested at most 64 levels deep, got deeper nesting"}},
      {"WrongTypePresets", "presets: p.yaml\n", {"presets: expected a non-empty list of presets"}},
      {"WrongTypeSeed",
       with(kGoodJobs, "seed_sets: [1]", "seed_sets: [one]"),
       {"seed_sets[0]: expected a base seed"}},
      {"UnknownKey",
       kGoodJobs + "shards: 4\n",
       {"shards: expected one of the keys of a jobs file"}},
      {"NaN", kGoodJobs + "max_evaluations: .nan\n", {"max_evaluations: expected an integer >= 1"}},
      {"Inf", kGoodJobs + "max_evaluations: .inf\n", {"max_evaluations: expected an integer >= 1"}},
      {"OutOfRange1e400",
       kGoodJobs + "max_evaluations: 1e400\n",
       {"max_evaluations: expected an integer >= 1"}},
      {"NegativeSeed",
       with(kGoodJobs, "seed_sets: [1]", "seed_sets: [-1]"),
       {"seed_sets[0]: expected a base seed"}},
      {"ZeroEvaluations",
       kGoodJobs + "max_evaluations: 0\n",
       {"max_evaluations: expected an integer >= 1"}},
      {"TwoBillionSeeds",
       kGoodJobs + "training_seeds: 2000000000\n",
       {"training_seeds: expected an integer in [1, 100000], got '2000000000'"}},
      {"InvalidUtf8Key",
       kGoodJobs + "\xff\xfe: 1\n",
       {"expected one of the keys of a jobs file", "got '\\xFF\\xFE'"}},
      {"MissingPreset",
       with(kGoodJobs, "p.yaml", "missing.yaml"),
       {"presets[0]: expected a built-in preset name", "'missing.yaml', no such file"}},
      {"FolderAsPreset",
       with(kGoodJobs, "p.yaml", "sub"),
       {"presets[0]: expected a built-in preset name", "'sub', a directory"}},
      {"UnknownScenario",
       with(kGoodJobs, "[step]", "[stepp]"),
       {"scenarios[0]", "(did you mean 'step'?)"}},
      {"UnknownAlgorithm",
       kGoodJobs + "algorithms: [sbplex]\n",
       {"algorithms[0]: expected one of the algorithms"}},
      {"BadPresetInside",
       with(kGoodJobs, "p.yaml", "bad.yaml"),
       {"@/bad.yaml:", "estimators.corrector.k1: expected a finite number >= 0, got 'x'"}},
  };
}

/// Every command that loads a preset, with the flags that make it run (its outputs in @/out*).
struct PresetCommand {
  std::string name;
  std::vector<std::string> args;  ///< --preset FILE is added
  std::vector<std::string> outputs;
};

std::vector<PresetCommand> preset_commands() {
  return {
      {"Check", {"check", "--json"}, {}},
      {"Analyze", {"analyze", "--json"}, {}},
      {"Simulate", {"simulate", "--json", "--out", "@/out"}, {"@/out"}},
      {"Tune", {"tune", "--json", "--max-evals", "2", "--seeds", "1", "--out", "@/out"}, {"@/out"}},
      {"ExportCHeader", {"export", "--format", "c-header", "--out", "@/out/p.h"}, {"@/out"}},
      {"ExportJson", {"export", "--format", "json", "--out", "@/out.json"}, {"@/out.json"}},
      {"ExportPx4",
       {"export", "--format", "px4-params", "--out", "@/out.params"},
       {"@/out.params"}},
      {"ExportArduPilot",
       {"export", "--format", "ardupilot-param", "--out", "@/out.param"},
       {"@/out.param"}},
      {"Plot", {"plot", "--out", "@/out"}, {"@/out"}},
  };
}

/// Every command that loads a scenario file.
std::vector<PresetCommand> scenario_commands() {
  return {
      {"Check", {"check", "--json"}, {}},
      {"Analyze", {"analyze", "--json"}, {}},
      {"Simulate", {"simulate", "--json", "--out", "@/out"}, {"@/out"}},
      {"Tune", {"tune", "--preset", "@/p.yaml", "--max-evals", "2", "--out", "@/out"}, {"@/out"}},
      {"Plot", {"plot", "--figure", "damping", "--out", "@/out.png"}, {"@/out.png"}},
  };
}

std::vector<std::string> concat(std::vector<std::string> a, const std::vector<std::string>& b) {
  a.insert(a.end(), b.begin(), b.end());
  return a;
}

std::vector<Row> file_rows() {
  std::vector<Row> rows;
  for (const BadFile& f : bad_presets()) {
    for (const PresetCommand& c : preset_commands()) {
      rows.push_back({"Preset" + f.kind + "_" + c.name,
                      {{"bad.yaml", f.bytes}},
                      concat(c.args, {"--preset", "@/bad.yaml"}),
                      concat({"decotune: @/bad.yaml:"}, f.expected),
                      c.outputs});
    }
  }
  for (const BadFile& f : bad_scenarios()) {
    for (const PresetCommand& c : scenario_commands()) {
      rows.push_back({"Scenario" + f.kind + "_" + c.name,
                      {{"bad.yaml", f.bytes}, {"p.yaml", kGoodPreset}},
                      concat(c.args, {"--scenario", "@/bad.yaml"}),
                      concat({"decotune: @/bad.yaml:"}, f.expected),
                      c.outputs});
    }
  }
  for (const BadFile& f : bad_jobs()) {
    rows.push_back(
        {"Jobs" + f.kind,
         {{"jobs.yaml", f.bytes},
          {"p.yaml", kGoodPreset},
          {"sub/", ""},
          {"bad.yaml", with(kGoodPreset, "k1: 1", "k1: x")}},
         {"batch", "--jobs", "@/jobs.yaml", "--out", "@/out"},
         // The jobs file is named, or the file of the jobs file that is bad.
         f.expected.front().starts_with("@/") ? f.expected : concat({"@/jobs.yaml"}, f.expected),
         {"@/out"}});
  }
  return rows;
}

// Rows of the flags and the paths: missing files, folders as files, unknown names, bad numbers,
// absurd sizes, unwritable and full output locations.
std::vector<Row> flag_rows() {
  const std::vector<std::pair<std::string, std::string>> preset{
      {"p.yaml", kGoodPreset},
      {"s.yaml", good_scenario()},
      {"psi.yaml", with(good_scenario(), "channel: x", "channel: psi")},
      {"dir/", ""},
      {"file.txt", "a file\n"}};
  auto row = [&](std::string name, std::vector<std::string> args, std::vector<std::string> expected,
                 std::vector<std::string> absent = {}) {
    return Row{std::move(name), preset, std::move(args), std::move(expected), std::move(absent)};
  };
  std::vector<Row> rows = {
      // Missing files and folders given as files.
      row("MissingPreset_Simulate", {"simulate", "--preset", "@/none.yaml", "--out", "@/out"},
          {"@/none.yaml", "expected a built-in preset name (paper) or a readable YAML file",
           "No such file or directory"},
          {"@/out"}),
      row("MissingPreset_Check", {"check", "--preset", "@/none.yaml"}, {"@/none.yaml"}),
      row("MissingScenario_Simulate", {"simulate", "--scenario", "@/none.yaml"},
          {"@/none.yaml", "expected a built-in scenario name"}),
      row("FolderAsPreset_Simulate", {"simulate", "--preset", "@/dir", "--out", "@/out"},
          {"@/dir", "got a directory"}, {"@/out"}),
      row("FolderAsPreset_Export",
          {"export", "--preset", "@/dir", "--format", "json", "--out", "@/o.json"},
          {"@/dir", "got a directory"}, {"@/o.json"}),
      row("FolderAsScenario_Check", {"check", "--scenario", "@/dir"}, {"@/dir", "got a directory"}),
      row("FolderAsScenario_Tune",
          {"tune", "--preset", "@/p.yaml", "--scenario", "@/dir", "--out", "@/out"},
          {"@/dir", "got a directory"}, {"@/out"}),
      row("FolderAsJobs", {"batch", "--jobs", "@/dir", "--out", "@/out"},
          {"@/dir: --jobs: expected a readable jobs file (YAML), got a directory"}, {"@/out"}),
      row("MissingJobs", {"batch", "--jobs", "@/none.yaml", "--out", "@/out"},
          {"@/none.yaml: --jobs: expected a readable jobs file (YAML), got a file that cannot be "
           "opened (No such file or directory)"},
          {"@/out"}),
      row("FileAsMergeFolder", {"merge", "@/file.txt"},
          {"@/file.txt: expected a folder of decotune batch results", "got a file"}),
      row("MissingMergeFolder", {"merge", "@/none", "--out", "@/ranking.json"},
          {"@/none: expected a folder of decotune batch results", "got no such folder"},
          {"@/ranking.json"}),

      // Unknown names.
      row("UnknownPresetName", {"simulate", "--preset", "papr"},
          {"papr", "(did you mean 'paper'?)"}),
      row("UnknownScenarioName_Simulate", {"simulate", "--scenario", "gps-large-eror"},
          {"gps-large-eror", "(did you mean 'gps-large-error'?)"}),
      row("UnknownScenarioName_Check", {"check", "--scenario", "stepp"}, {"stepp"}),
      row("UnknownScenarioName_Tune", {"tune", "--preset", "@/p.yaml", "--scenario", "stepp"},
          {"stepp"}),
      row("UnknownScenarioName_Plot", {"plot", "--scenario", "stepp", "--out", "@/out"}, {"stepp"},
          {"@/out"}),
      row("QuadrotorScenario_Check", {"check", "--scenario", "paper-flight"},
          {"--scenario: expected a double-integrator scenario"}),
      row("QuadrotorScenario_AnalyzeVerify", {"analyze", "--verify", "--scenario", "paper-flight"},
          {"--scenario: expected a double-integrator scenario"}),
      row("UnknownScenarioName_Analyze", {"analyze", "--scenario", "stepp"}, {"stepp"}),
      row("FolderAsScenario_Analyze", {"analyze", "--scenario", "@/dir"},
          {"@/dir", "got a directory"}),
      row("QuadrotorScenario_Plot", {"plot", "--scenario", "paper-flight", "--out", "@/out"},
          {"--scenario"}, {"@/out"}),
      row("UnknownChannel_Simulate", {"simulate", "--channel", "w"},
          {"--channel: expected x, y, z, psi, theta or phi, got 'w'"}),
      row("ChannelOnAFlight_Simulate", {"simulate", "--scenario", "paper-flight", "--channel", "x"},
          {"--channel: expected no --channel with the quadrotor scenario"}),
      // A double-integrator scenario's bound, noise and trajectory are in its channel's unit:
      // an attitude channel on a scenario in m, or a position channel on one in rad, is refused.
      row("AttitudeChannelOnMetres_Simulate", {"simulate", "--channel", "psi"},
          {"decotune: --channel: expected x, y or z with the scenario 'gps-large-error' (its "
           "channel is x: its error bound, noise and trajectory are in m), got 'psi', an attitude "
           "channel in rad; for psi give --scenario a file whose channel: is psi, theta or phi, or "
           "fly the quadrotor scenario paper-flight"}),
      row("AttitudeChannelOnMetres_SimulateOut",
          {"simulate", "--scenario", "@/s.yaml", "--channel", "theta", "--out", "@/out"},
          {"--channel: expected x, y or z with the scenario 'step'", "got 'theta'"}, {"@/out"}),
      row("PositionChannelOnRadians_Simulate",
          {"simulate", "--scenario", "@/psi.yaml", "--channel", "z", "--json"},
          {"--channel: expected psi, theta or phi with the scenario 'step' (its channel is psi: "
           "its error bound, noise and trajectory are in rad), got 'z', a position channel in m; "
           "for z give --scenario a file whose channel: is x, y or z, or fly the quadrotor "
           "scenario paper-flight"}),
      // analyze reads the scenario's operating point and noise for the channel it analyses.
      row("AttitudeChannelOnMetres_Analyze", {"analyze", "--channel", "theta", "--json"},
          {"decotune: --channel: expected x, y or z with the scenario 'gps-large-error' (its "
           "channel is x: its error bound, noise and trajectory are in m), got 'theta', an "
           "attitude channel in rad; for theta give --scenario a file whose channel: is psi, "
           "theta or phi\n"}),
      row("PositionChannelOnRadians_Analyze",
          {"analyze", "--scenario", "@/psi.yaml", "--channel", "y", "--verify"},
          {"--channel: expected psi, theta or phi with the scenario 'step'", "got 'y'"}),
      row("UnknownChannel_Analyze", {"analyze", "--channel", "w"},
          {"--channel: expected x, y, z, psi, theta or phi, got 'w'"}),
      row("UnknownAlgorithm_Tune", {"tune", "--preset", "@/p.yaml", "--algorithm", "sbplex"},
          {"--algorithm: expected cobyla, bobyqa, sbplx", "got 'sbplex'"}),
      row("UnknownDiscretisation_Simulate", {"simulate", "--discretisation", "euler"},
          {"--discretisation: expected forward-euler, rk4 or semi-implicit, got 'euler'"}),
      row("UnknownFormat_Export", {"export", "--format", "xml", "--out", "@/o.xml"},
          {"--format: expected c-header, json, px4-params, ardupilot-param, px4-module or "
           "ardupilot-library, got 'xml'"},
          {"@/o.xml"}),
      // --vehicle-id: a MAVLink system id, for the px4-params file only.
      row("VehicleIdZero_Export",
          {"export", "--format", "px4-params", "--out", "@/o.params", "--vehicle-id", "0"},
          {"decotune: --vehicle-id: expected a MAVLink system id, an integer in [1, 255], got "
           "'0'\n"},
          {"@/o.params"}),
      row("VehicleId256_Export",
          {"export", "--format", "px4-params", "--out", "@/o.params", "--vehicle-id", "256"},
          {"--vehicle-id: expected a MAVLink system id, an integer in [1, 255], got '256'"},
          {"@/o.params"}),
      row("VehicleIdNegative_Export",
          {"export", "--format", "px4-params", "--out", "@/o.params", "--vehicle-id=-1"},
          {"--vehicle-id: expected a MAVLink system id, an integer in [1, 255], got '-1'"},
          {"@/o.params"}),
      row("VehicleIdFraction_Export",
          {"export", "--format", "px4-params", "--out", "@/o.params", "--vehicle-id", "1.5"},
          {"--vehicle-id: expected a MAVLink system id, an integer in [1, 255], got '1.5'"},
          {"@/o.params"}),
      row("VehicleIdWord_Export",
          {"export", "--format", "px4-params", "--out", "@/o.params", "--vehicle-id", "one"},
          {"--vehicle-id: expected a MAVLink system id, an integer in [1, 255], got 'one'"},
          {"@/o.params"}),
      row("VehicleIdHuge_Export",
          {"export", "--format", "px4-params", "--out", "@/o.params", "--vehicle-id",
           "99999999999999999999999"},
          {"--vehicle-id: expected a MAVLink system id, an integer in [1, 255], got "
           "'99999999999999999999999'"},
          {"@/o.params"}),
      row("VehicleIdLeadingSpace_Export",
          {"export", "--format", "px4-params", "--out", "@/o.params", "--vehicle-id", " 7"},
          {"--vehicle-id: expected a MAVLink system id, an integer in [1, 255], got ' 7'"},
          {"@/o.params"}),
      row("VehicleIdOnAParamFile_Export",
          {"export", "--format", "ardupilot-param", "--out", "@/o.param", "--vehicle-id", "2"},
          {"decotune: --vehicle-id: expected no --vehicle-id with --format ardupilot-param (only "
           "a px4-params file names the vehicle), got '2'"},
          {"@/o.param"}),
      row("VehicleIdOnAModule_Export",
          {"export", "--format", "px4-module", "--out", "@/m", "--vehicle-id", "2"},
          {"--vehicle-id: expected no --vehicle-id with --format px4-module"}, {"@/m"}),
      // --fast-pow: for the formats that write the C code (c-header, px4-module,
      // ardupilot-library) only.
      row("FastPowOnJson_Export", {"export", "--format", "json", "--out", "@/o.json", "--fast-pow"},
          {"decotune: --fast-pow: expected no --fast-pow with --format json (it writes no C code; "
           "c-header, px4-module and ardupilot-library do)\n"},
          {"@/o.json"}),
      row("FastPowOnPx4Params_Export",
          {"export", "--format", "px4-params", "--out", "@/o.params", "--fast-pow"},
          {"--fast-pow: expected no --fast-pow with --format px4-params (it writes no C code"},
          {"@/o.params"}),
      row("FastPowOnArduPilotParam_Export",
          {"export", "--fast-pow", "--format", "ardupilot-param", "--out", "@/o.param"},
          {"--fast-pow: expected no --fast-pow with --format ardupilot-param (it writes no C code"},
          {"@/o.param"}),
      row("FastPowOnJsonWithVehicleId_Export",
          {"export", "--format", "json", "--out", "@/o.json", "--fast-pow", "--vehicle-id", "3"},
          {"--vehicle-id: expected no --vehicle-id with --format json"}, {"@/o.json"}),
      row("OutIsAFile_ExportPx4Module", {"export", "--format", "px4-module", "--out", "@/file.txt"},
          {"--out: expected a folder, got the file '@/file.txt'"}),
      row("OutIsAFile_ExportArduPilotLibrary",
          {"export", "--format", "ardupilot-library", "--out", "@/file.txt"},
          {"--out: expected a folder, got the file '@/file.txt'"}),
      row("UnknownFormat_Plot",
          {"plot", "--figure", "damping", "--format", "svg", "--out", "@/o.svg"},
          {"--format: expected png or pdf, got 'svg'"}, {"@/o.svg"}),
      row("UnknownFigure_Plot", {"plot", "--figure", "bode", "--out", "@/o.png"},
          {"--figure: expected all or one of"}, {"@/o.png"}),
      row("UnknownTarget_Check", {"check", "--target", "avr"},
          {"--target: expected one of atmega2560, cortex-m4f, host, got 'avr'"}),
      row("FastPowWithoutTarget_Check", {"check", "--fast-pow"},
          {"--fast-pow: expected --target with it"}),

      // Bad numbers on the command line.
      row("NaNDuration", {"simulate", "--duration", "nan"}, {"--duration: expected a finite"}),
      row("InfDuration", {"simulate", "--duration", "inf"}, {"--duration: expected a finite"}),
      row("Duration1e400", {"simulate", "--duration", "1e400"}, {"--duration"}),
      row("ZeroDuration", {"simulate", "--duration", "0"},
          {"--duration: expected a finite number of seconds > 0, got 0"}),
      row("NegativeDuration", {"simulate", "--duration", "-5"},
          {"--duration: expected a finite number of seconds > 0, got -5"}),
      row("TextDuration", {"simulate", "--duration", "long"},
          {"decotune: --duration: expected a number, got 'long'"}),
      row("ZeroSamplePeriod", {"simulate", "--sample-period", "0"},
          {"--sample-period: expected a finite number of seconds > 0, got 0"}),
      row("NegativeSamplePeriod", {"simulate", "--sample-period", "-0.01"},
          {"--sample-period: expected a finite number of seconds > 0, got -0.01"}),
      row("NaNSamplePeriod", {"simulate", "--sample-period", "nan"}, {"--sample-period"}),
      row("NegativeSeed", {"simulate", "--seed", "-1"}, {"--seed: expected an integer in [0,"}),
      row("ZeroDecimation", {"simulate", "--decimation", "0"},
          {"--decimation: expected an integer >= 1, got 0"}),
      row("NaNAlpha_Df", {"df", "--alpha", "nan", "--amplitude", "1"},
          {"--alpha: expected a number in [0, 1], got nan"}),
      row("AlphaAboveOne_Df", {"df", "--alpha", "1.5", "--amplitude", "1"},
          {"--alpha: expected a number in [0, 1], got 1.5"}),
      row("ZeroAmplitude_Df", {"df", "--alpha", "0.5", "--amplitude", "0"},
          {"--amplitude: expected a finite number > 0, got 0"}),
      row("InfAmplitude_Df", {"df", "--alpha", "0.5", "--amplitude", "inf"}, {"--amplitude"}),
      row("Amplitude1e400_Df", {"df", "--alpha", "0.5", "--amplitude", "1e400"}, {"--amplitude"}),
      row("TextAlpha_Df", {"df", "--alpha", "half", "--amplitude", "1"},
          {"decotune: --alpha: expected a number, got 'half'"}),
      row("NegativeAmplitude_Analyze", {"analyze", "--amplitude", "-1"},
          {"--amplitude: expected a finite amplitude > 0, got -1"}),
      row("NaNAmplitude_Analyze", {"analyze", "--amplitude", "nan"}, {"--amplitude"}),
      row("ZeroEvaluations_Tune", {"tune", "--preset", "@/p.yaml", "--max-evals", "0"},
          {"--max-evals: expected an integer >= 1, got 0"}),
      row("ZeroSeeds_Tune", {"tune", "--preset", "@/p.yaml", "--seeds", "0"},
          {"--seeds: expected an integer >= 1", "got 0"}),
      row("NegativeThreads_Tune", {"tune", "--preset", "@/p.yaml", "--threads", "-2"},
          {"--threads: expected an integer >= 1", "got -2"}),
      row("HugeEvaluations_Tune", {"tune", "--preset", "@/p.yaml", "--max-evals", "1e400"},
          {"decotune: --max-evals: expected an integer, got '1e400'"}),
      row("TwoBillionSeeds_Tune", {"tune", "--preset", "@/p.yaml", "--seeds", "2000000000"},
          {"--seeds: expected an integer >= 1 and at most 100000, got 2000000000"}),
      row("HundredThousandThreads_Tune", {"tune", "--preset", "@/p.yaml", "--threads", "100000"},
          {"--threads: expected an integer >= 1 and at most 256, got 100000"}),
      row("TextWidth_Plot", {"plot", "--width", "wide", "--out", "@/out"},
          {"decotune: --width: expected an integer, got 'wide'"}, {"@/out"}),
      row("FractionalDecimation", {"simulate", "--decimation", "2.5"},
          {"decotune: --decimation: expected an integer, got '2.5'"}),
      row("ZeroWidth_Plot", {"plot", "--width", "0", "--out", "@/out"}, {"--width"}, {"@/out"}),
      row("HugeHeight_Plot", {"plot", "--height", "1000000000", "--out", "@/out"}, {"--height"},
          {"@/out"}),
      row("BadShard_Batch", {"batch", "--jobs", "@/jobs.yaml", "--shard", "0/2", "--out", "@/out"},
          {"--shard: expected K/N"}, {"@/out"}),

      // Absurd sizes: refused before any work, naming the flag and the limit.
      row("Duration1e9_DoubleIntegrator",
          {"simulate", "--scenario", "gps-large-error", "--duration", "1e9", "--out", "@/out"},
          {"--duration: expected at most 1.7316e+06 s (decotune simulates at most 2e+09 plant "
           "steps and samples a run; the double-integrator scenario 'gps-large-error'",
           "got 1e+09 s"},
          {"@/out"}),
      row("Duration1e9_Quadrotor",
          {"simulate", "--scenario", "paper-flight", "--duration", "1e9", "--out", "@/out"},
          {"--duration: expected at most 1.47601e+06 s", "quadrotor scenario 'paper-flight'",
           "got 1e+09 s"},
          {"@/out"}),
      row("TinySamplePeriod_DoubleIntegrator",
          {"simulate", "--scenario", "step", "--sample-period", "1e-12"},
          {"--sample-period: expected at least", "got 1e-12 s"}),
      row("TinySamplePeriod_Quadrotor",
          {"simulate", "--scenario", "paper-flight", "--sample-period", "1e-12"},
          {"--sample-period: expected at least", "got 1e-12 s"}),
      row("HugeScenarioDuration_Simulate",
          {"simulate", "--scenario", "@/long.yaml", "--out", "@/out"},
          {"@/long.yaml: duration_s: expected at most 1.53846e+06 s", "got 1e+09 s"}, {"@/out"}),
      row("HugePresetDuration_Simulate", {"simulate", "--preset", "@/long-preset.yaml"},
          {"@/long-preset.yaml: scenario.duration_s: expected at most", "got 1e+09 s"}),
      row("HugeScenarioDuration_Tune",
          {"tune", "--preset", "@/p.yaml", "--scenario", "@/long.yaml", "--out", "@/out"},
          {"@/long.yaml: scenario: duration_s / sample_period_s and the seeds ask for",
           "at most 2e7"},
          {"@/out"}),
      row("HugeScenarioDuration_Plot", {"plot", "--scenario", "@/long.yaml", "--out", "@/out"},
          {"on --scenario @/long.yaml: sample_period_s", "the workbench computes at most 1e+07"},
          {"@/out"}),

      // Unwritable output locations: under a regular file, and in /proc.
      row("OutUnderAFile_Simulate", {"simulate", "--out", "@/file.txt/out"},
          {"@/file.txt/out: --out: expected a folder that can be created or written"}),
      row("OutUnderAFile_Flight",
          {"simulate", "--scenario", "paper-flight", "--duration", "31", "--out", "@/file.txt/out"},
          {"@/file.txt/out: --out: expected a folder that can be created or written"}),
      row("OutUnderAFile_Tune", {"tune", "--preset", "@/p.yaml", "--out", "@/file.txt/out"},
          {"@/file.txt/out: --out: expected a folder"}),
      row("OutUnderAFile_Batch", {"batch", "--jobs", "@/jobs.yaml", "--out", "@/file.txt/out"},
          {"@/file.txt/out: --out: expected a folder"}),
      row("OutUnderAFile_Merge", {"merge", "@/results", "--out", "@/file.txt/ranking.json"},
          {"@/file.txt/ranking.json"}),
      row("OutUnderAFile_Plot", {"plot", "--out", "@/file.txt/out"}, {"--out"}),
      row("OutIsAFile_Simulate", {"simulate", "--out", "@/file.txt"},
          {"@/file.txt: --out: expected a folder"}),
      row("OutIsAFolder_Export", {"export", "--format", "json", "--out", "@/dir"},
          {"--out: expected a file name, got the folder '@/dir'"}),
      row("OutInProc_Simulate", {"simulate", "--out", "/proc/decotune-bad-input/out"},
          {"/proc/decotune-bad-input/out: --out: expected a folder that can be created"}),
      row("OutInProc_Tune",
          {"tune", "--preset", "@/p.yaml", "--out", "/proc/decotune-bad-input/out"},
          {"/proc/decotune-bad-input/out: --out: expected a folder"}),
      row("OutInProc_Plot", {"plot", "--out", "/proc/decotune-bad-input/out"}, {"--out"}),
      row("OutInProc_Merge", {"merge", "@/results", "--out", "/proc/decotune-bad-input.json"},
          {"/proc/decotune-bad-input.json"}),
      row("OutIsAFolder_Merge", {"merge", "@/results", "--out", "@/dir"}, {"@/dir"}),
  };
  for (Row& r : rows) {
    if (r.name.ends_with("_Merge")) r.setup = Setup::kJobResult;
  }
  // Result files merge cannot read.
  const std::vector<std::pair<std::string, std::string>> bad_results = {
      {"Empty", ""},
      {"Binary", binary_bytes()},
      {"Truncated", "{\"job\": {\"preset\": \"p.yaml\", \"scen"},
      {"RootIsAList", "[1, 2]"},
      {"DeepLists", repeat("[", kDeep) + repeat("]", kDeep)},
      {"DeepObjects", repeat("{\"a\": ", kDeep) + "1" + repeat("}", kDeep)},
      {"NaN", "{\"job\": NaN}"},
  };
  for (const auto& [kind, bytes] : bad_results) {
    Row r = row("MergeResult" + kind, {"merge", "@/results", "--out", "@/ranking.json"},
                {"@/results/job-0.json: "}, {"@/ranking.json"});
    r.files.emplace_back("results/job-0.json", bytes);
    rows.push_back(r);
  }
  for (const std::string format :
       {"c-header", "json", "px4-params", "ardupilot-param", "px4-module", "ardupilot-library"}) {
    rows.push_back(row("OutUnderAFile_Export_" + format,
                       {"export", "--format", format, "--out", "@/file.txt/out"},
                       {"@/file.txt", "--out"}));
    rows.push_back(row("OutInProc_Export_" + format,
                       {"export", "--format", format, "--out", "/proc/decotune-bad-input/out"},
                       {"/proc/decotune-bad-input", "--out"}));
  }
  // A folder of mode 0500 (where permissions stop writes).
  Row ro = row(
      "OutInReadOnlyFolder_Simulate", {"simulate", "--out", "@/ro/out"},
      {"@/ro/out: --out: expected a folder that can be created or written", "Permission denied"});
  ro.setup = Setup::kReadOnlyFolder;
  rows.push_back(ro);
  Row ro_export = row("OutInReadOnlyFolder_Export",
                      {"export", "--format", "json", "--out", "@/ro/p.json"}, {"@/ro/p.json"});
  ro_export.setup = Setup::kReadOnlyFolder;
  rows.push_back(ro_export);

  // A full disk: every write beyond 64 KiB fails (RLIMIT_FSIZE, SIGXFSZ ignored). The traces
  // are larger, so the run must fail as it writes them and leave no half-written file or
  // temporary file behind.
  const ChildLimits full{rlim_t{64} << 10};
  auto full_row = [&](std::string name, std::vector<std::string> args,
                      std::vector<std::string> expected, std::vector<std::string> absent) {
    Row r = row(std::move(name), std::move(args), std::move(expected), std::move(absent));
    r.limits = full;
    return r;
  };
  rows.push_back(full_row("FullDisk_Simulate", {"simulate", "--scenario", "step", "--out", "@/out"},
                          {"cannot write '@/out/trace.csv'", "File too large"}, {"@/out"}));
  rows.push_back(
      full_row("FullDisk_Flight",
               {"simulate", "--scenario", "paper-flight", "--duration", "31", "--out", "@/out"},
               {"cannot write '@/out/", "File too large"}, {"@/out"}));
  rows.push_back(
      full_row("FullDisk_FlightIntoAnExistingFolder",
               {"simulate", "--scenario", "paper-flight", "--duration", "31", "--out", "@/dir"},
               {"cannot write '@/dir/", "File too large"}, {"@/dir/trace.csv"}));

  const ChildLimits full_at_8k{rlim_t{8} << 10};
  const ChildLimits full_at_16k{rlim_t{16} << 10};
  const ChildLimits full_at_0{rlim_t{0}};
  auto limited = [&](Row r, const ChildLimits& l) {
    r.limits = l;
    return r;
  };
  const ChildLimits full_at_25k{rlim_t{25} << 10};
  // tuned.yaml and the reports fit in 25 KiB (report.json, with its sensitivity rows and spread,
  // is about 23 KB), decotune_estimators.c (27 KB) does not: the files put in place before it
  // must go again.
  rows.push_back(limited(row("FullDisk_Tune", {"tune", "--preset", "@/p.yaml", "--out", "@/out"},
                             {"cannot write '@/out/", "File too large",
                              "@/out not written; the tuned parameters: alpha_c = "},
                             {"@/out"}),
                         full_at_8k));
  rows.push_back(limited(
      row("FullDisk_TuneIntoAnExistingFolder", {"tune", "--preset", "@/p.yaml", "--out", "@/dir"},
          {"cannot write '@/dir/decotune_estimators.c': File too large"}, {"@/dir/tuned.yaml"}),
      full_at_25k));
  rows.push_back(limited(row("FullDisk_ExportCHeaderIntoAnExistingFolder",
                             {"export", "--format", "c-header", "--out", "@/dir/p.h"},
                             {"cannot write '@/dir/decotune_estimators.c': File too large"},
                             {"@/dir/decotune_estimators.h"}),
                         full_at_8k));
  for (const std::string format :
       {"c-header", "json", "px4-params", "ardupilot-param", "px4-module", "ardupilot-library"}) {
    rows.push_back(limited(
        row("FullDisk_Export_" + format, {"export", "--format", format, "--out", "@/new/p.out"},
            {"cannot write '@/new/", "File too large"}, {"@/new"}),
        full_at_0));
  }
  rows.push_back(limited(row("FullDisk_Plot", {"plot", "--out", "@/out"},
                             {"--out: cannot write '@/out/", "File too large"}, {"@/out"}),
                         full_at_16k));
  rows.push_back(limited(row("FullDisk_PlotIntoAnExistingFolder", {"plot", "--out", "@/dir"},
                             {"--out: cannot write '@/dir/", "File too large"}, {}),
                         full_at_16k));
  rows.push_back(limited(
      row("FullDisk_PlotOneFigure", {"plot", "--figure", "bode-magnitude", "--out", "@/fig.png"},
          {"@/fig.png", "File too large"}, {"@/fig.png"}),
      full_at_16k));
  // A job's first file cannot be written: nothing of it is left in the existing folder (a new
  // one would be removed again, empty).
  rows.push_back(
      limited(row("FullDisk_BatchIntoAnExistingFolder",
                  {"batch", "--jobs", "@/jobs.yaml", "--out", "@/dir"},
                  {"cannot write '@/dir/job-0-tuned.yaml': File too large"}, {"@/dir/job-0.json"}),
              full_at_0));
  rows.push_back(
      limited(row("FullDisk_BatchIntoANewFolder",
                  {"batch", "--jobs", "@/jobs.yaml", "--out", "@/new/results"},
                  {"cannot write '@/new/results/job-0-tuned.yaml': File too large"}, {"@/new"}),
              full_at_0));
  Row merge_full = row("FullDisk_Merge", {"merge", "@/results", "--out", "@/ranking.json"},
                       {"@/ranking.json", "File too large"}, {"@/ranking.json"});
  merge_full.setup = Setup::kJobResult;
  rows.push_back(limited(merge_full, full_at_0));

  // The files every flag row may use besides the good preset and scenario: a 1e9 s scenario,
  // a preset with a 1e9 s scenario section, and a jobs file.
  for (Row& r : rows) {
    r.files.emplace_back("long.yaml", with(good_scenario(), "duration_s: 3", "duration_s: 1e9"));
    r.files.emplace_back("long-preset.yaml", with(kGoodPreset, "duration_s: 3", "duration_s: 1e9"));
    r.files.emplace_back("jobs.yaml", kGoodJobs);
  }
  // Gtest names may hold letters, digits and underscores only.
  for (Row& r : rows) {
    for (char& c : r.name) {
      if (c == '-') c = '_';
    }
  }
  return rows;
}

std::vector<Row> all_rows() {
  std::vector<Row> rows = file_rows();
  const std::vector<Row> flags = flag_rows();
  rows.insert(rows.end(), flags.begin(), flags.end());
  return rows;
}

INSTANTIATE_TEST_SUITE_P(BadInput, BadInputTable, ::testing::ValuesIn(all_rows()),
                         [](const ::testing::TestParamInfo<Row>& row) { return row.param.name; });

// The files the rows spoil are good to begin with: each command accepts them, so a row's
// refusal comes from what the row changed.
TEST(BadInputBaseline, TheUnspoiltFilesAreAccepted) {
  const TempDir dir;
  const fs::path preset = dir.write("p.yaml", kGoodPreset);
  const fs::path scenario = dir.write("s.yaml", good_scenario());
  (void)dir.write("jobs.yaml", kGoodJobs);
  for (const PresetCommand& c : preset_commands()) {
    SCOPED_TRACE(c.name);
    std::vector<std::string> args;
    for (const std::string& a : concat(c.args, {"--preset", preset.string()})) {
      args.push_back(expand(a, dir.path()));
    }
    const ChildRun r = run_binary(args, dir.path(), {}, std::chrono::seconds(120));
    // tune's verdict may be negative (its constraints unmet in 2 evaluations): it ran.
    EXPECT_TRUE(r.code == kExitOk || (c.name == "Tune" && r.code == kExitNegative)) << r.err;
    fs::remove_all(dir.path() / "out");
  }
  for (const PresetCommand& c : scenario_commands()) {
    SCOPED_TRACE("scenario " + c.name);
    std::vector<std::string> args;
    for (const std::string& a : concat(c.args, {"--scenario", scenario.string()})) {
      args.push_back(expand(a, dir.path()));
    }
    const ChildRun r = run_binary(args, dir.path(), {}, std::chrono::seconds(120));
    EXPECT_TRUE(r.code == kExitOk || (c.name == "Tune" && r.code == kExitNegative)) << r.err;
    fs::remove_all(dir.path() / "out");
    fs::remove(dir.path() / "out.png");
  }
  const ChildRun list =
      run_binary({"batch", "--jobs", (dir.path() / "jobs.yaml").string(), "--list"}, dir.path(), {},
                 std::chrono::seconds(60));
  EXPECT_EQ(list.code, kExitOk) << list.err;
}

// ---------------------------------------------------------------------------------------------
// The fixes the table led to, each tested on its own.

// A full disk used to read "cannot write '...': Input/output error": by commit() errno no longer
// held the failed write's reason. The first failed write's errno is kept and reported.
TEST(BadInputFullDisk, AtomicFileReportsTheWriteErrorAndLeavesNothing) {
  const TempDir dir;
  rlimit saved{};
  ASSERT_EQ(::getrlimit(RLIMIT_FSIZE, &saved), 0);
  // This process, for the moment of the write: a disk full after 4 KiB.
  const auto old_handler = ::signal(SIGXFSZ, SIG_IGN);
  rlimit small = saved;
  small.rlim_cur = 4096;
  ASSERT_EQ(::setrlimit(RLIMIT_FSIZE, &small), 0);
  std::string message;
  try {
    presets::write_file_atomic(dir.path() / "big.txt", std::string(1 << 20, 'x'));
  } catch (const std::runtime_error& e) {
    message = e.what();
  }
  ::setrlimit(RLIMIT_FSIZE, &saved);
  ::signal(SIGXFSZ, old_handler);
  EXPECT_NE(message.find("cannot write '" + (dir.path() / "big.txt").string() + "'"),
            std::string::npos)
      << message;
  EXPECT_NE(message.find(std::strerror(EFBIG)), std::string::npos) << message;
  EXPECT_TRUE(test_support::files_in(dir.path()).empty()) << "a temporary file was left";
}

/// The largest resident set of `decotune args...` (KiB), which must exit 0.
long peak_rss_kib(const std::vector<std::string>& args, const fs::path& cwd) {
  std::vector<std::string> words{DECOTUNE_CLI};
  words.insert(words.end(), args.begin(), args.end());
  std::vector<char*> argv;
  for (std::string& w : words) argv.push_back(w.data());
  argv.push_back(nullptr);
  const pid_t pid = ::fork();
  if (pid == 0) {
    const int null = ::open("/dev/null", O_WRONLY);
    ::dup2(null, STDOUT_FILENO);
    ::dup2(null, STDERR_FILENO);
    if (::chdir(cwd.c_str()) != 0) ::_exit(126);
    ::execv(argv[0], argv.data());
    ::_exit(127);
  }
  int status = 0;
  rusage usage{};
  if (pid < 0 || ::wait4(pid, &status, 0, &usage) != pid) return -1;
  if (!WIFEXITED(status) || WEXITSTATUS(status) != 0) return -1;
  return usage.ru_maxrss;
}

// A flight with --out kept every traced sample of its plots in memory: about 16 MB per 1000 s
// of flight, 20 GB at the longest flight the work budget allows. The plots now hold at most
// 20000 points a curve, so a long flight needs no more memory than a short one.
TEST(BadInputFlightPlots, ALongFlightNeedsNoMoreMemoryThanAShortOne) {
  if (kAddressSanitizer) GTEST_SKIP() << "AddressSanitizer's own memory hides the difference";
  const TempDir dir;
  auto rss = [&](const char* duration, const char* out) {
    return peak_rss_kib({"simulate", "--scenario", "paper-flight", "--duration", duration, "--out",
                         (dir.path() / out).string()},
                        dir.path());
  };
  const long short_run = rss("240", "short");  // 24000 control steps: just past the 20000
  const long long_run = rss("1200", "long");   // 5 times as many
  ASSERT_GT(short_run, 0);
  ASSERT_GT(long_run, 0);
  // Before: 14 MB more for the long run. Now: the same, within the allocator's noise.
  EXPECT_LT(long_run - short_run, 3 * 1024) << short_run << " KiB vs " << long_run << " KiB";
  // The plots are still whole documents, with the curves' labels.
  const std::string svg = read_all(dir.path() / "long" / "position_error.svg");
  EXPECT_TRUE(svg.ends_with("</svg>\n"));
  EXPECT_NE(svg.find("GPS |y1 - p|"), std::string::npos);
}

}  // namespace
}  // namespace decotune::cli
