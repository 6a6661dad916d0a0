#pragma once
// What the CLI tests share: running the command line in process, a scratch folder, and the real
// binary stopped by a signal.

#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <random>
#include <regex>
#include <sstream>
#include <string>
#include <system_error>
#include <thread>
#include <vector>

#include "cli.hpp"

namespace decotune::cli::test_support {

struct CliRun {
  int code;
  std::string out, err;
};

/// decotune `args...`: exit code, stdout and stderr.
inline CliRun run_cli(std::vector<std::string> args) {
  args.insert(args.begin(), "decotune");
  std::vector<const char*> argv;
  for (const auto& a : args) argv.push_back(a.c_str());
  std::ostringstream out, err;
  const int code = run(static_cast<int>(argv.size()), argv.data(), out, err);
  return {code, out.str(), err.str()};
}

/// A fresh folder under the system's temporary folder, named after the running test (and a
/// random number, so parallel test processes do not meet), removed with everything in it.
class TempDir {
 public:
  TempDir()
      : path_(std::filesystem::temp_directory_path() /
              ("decotune-test-" + std::to_string(std::random_device{}()) + "-" + test_name())) {
    std::filesystem::remove_all(path_);
    std::filesystem::create_directories(path_);
  }
  ~TempDir() {
    std::error_code ignored;
    std::filesystem::remove_all(path_, ignored);
  }
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;
  [[nodiscard]] const std::filesystem::path& path() const { return path_; }
  /// Writes `text` to a file of the folder and returns its path.
  std::filesystem::path write(const std::string& name, const std::string& text) const {
    std::ofstream(path_ / name) << text;
    return path_ / name;
  }

 private:
  /// The running test's name as one path component: a parameterised test's name holds a '/'
  /// ("Exits.../Row"), which would make a folder inside a folder that is never removed.
  static std::string test_name() {
    std::string name = ::testing::UnitTest::GetInstance()->current_test_info()->name();
    for (char& c : name) {
      if (c == '/') c = '_';
    }
    return name;
  }

  std::filesystem::path path_;
};

/// The names of the entries of a folder, sorted.
inline std::vector<std::string> files_in(const std::filesystem::path& dir) {
  std::vector<std::string> names;
  for (const auto& e : std::filesystem::directory_iterator(dir)) {
    names.push_back(e.path().filename().string());
  }
  std::sort(names.begin(), names.end());
  return names;
}

/// A whole file.
inline std::string read_all(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

/// Whether `compiler` runs (`compiler --version` exits 0).
inline bool have(const char* compiler) {
  return std::system((std::string(compiler) + " --version > /dev/null 2>&1").c_str()) == 0;
}

/// Whether `tool` is on the PATH.
inline bool have_tool(const std::string& tool) {
  return std::system(("command -v " + tool + " > /dev/null 2>&1").c_str()) == 0;
}

/// Runs `command` in `dir`, its output to `dir`/`log`; true when it exits 0 (a failure is
/// reported with the command and its log).
inline bool run_in(const std::filesystem::path& dir, const std::string& command,
                   const std::string& log = "log.txt") {
  const std::string full = "cd '" + dir.string() + "' && (" + command + ") > " + log + " 2>&1";
  const bool ok = std::system(full.c_str()) == 0;
  if (!ok) ADD_FAILURE() << command << "\n" << read_all(dir / log);
  return ok;
}

/// simavr's UART console as lines: its colour codes removed, and the '.' it prints for each
/// '\r' or '\n' the program sends.
inline std::vector<std::string> simavr_console_lines(const std::string& text) {
  const std::string plain = std::regex_replace(text, std::regex("\x1b\\[[0-9;]*m"), "");
  std::vector<std::string> lines;
  std::istringstream in(plain);
  for (std::string line; std::getline(in, line);) {
    while (!line.empty() && line.back() == '.') line.pop_back();
    lines.push_back(line);
  }
  return lines;
}

/// The lines of `text`, without their newlines.
inline std::vector<std::string> lines_of(const std::string& text) {
  std::vector<std::string> lines;
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);) lines.push_back(line);
  return lines;
}

/// The real binary (DECOTUNE_CLI) run with `args` in a child, its stdout to `out_file` and its
/// stderr to `err_file`, sent `sig` once stderr shows `under_way` (and `settle` later, so the
/// search has a best set): the child's wait status, or -1 when it could not be started or
/// waited for. The tests of a signal stopping a long search.
inline int signal_cli_when(const std::vector<std::string>& args,
                           const std::filesystem::path& out_file,
                           const std::filesystem::path& err_file, const std::string& under_way,
                           std::chrono::milliseconds settle, int sig) {
  std::vector<std::string> words{DECOTUNE_CLI};
  words.insert(words.end(), args.begin(), args.end());
  std::vector<char*> argv;
  for (std::string& w : words) argv.push_back(w.data());
  argv.push_back(nullptr);
  const pid_t pid = fork();
  if (pid < 0) return -1;
  if (pid == 0) {
    if (!std::freopen(err_file.c_str(), "w", stderr) ||
        !std::freopen(out_file.c_str(), "w", stdout)) {
      _exit(127);
    }
    execv(argv[0], argv.data());
    _exit(127);
  }
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(60);
  while (read_all(err_file).find(under_way) == std::string::npos &&
         std::chrono::steady_clock::now() < deadline) {
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  std::this_thread::sleep_for(settle);
  if (kill(pid, sig) != 0) return -1;
  int status = 0;
  return waitpid(pid, &status, 0) == pid ? status : -1;
}

}  // namespace decotune::cli::test_support
