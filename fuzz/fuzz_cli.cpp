// libFuzzer target: the command line's argument handling, in process.
//
// The input is split into argv words at NUL and newline bytes; the first word is the
// subcommand. Only commands that finish quickly and write nowhere but a scratch folder run:
// df, analyze, check, simulate (its --duration capped, a tiny --sample-period raised) and
// export (--out forced under the scratch folder). Everything else is left to the tests.
//
// Findings: an exit code other than 0, 1 and 2, a crash, a sanitizer report, a hang (libFuzzer's
// -timeout), or an exception escaping decotune::cli::run.
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <filesystem>
#include <sstream>
#include <string>
#include <string_view>
#include <system_error>
#include <vector>

#include "cli.hpp"

namespace {

namespace fs = std::filesystem;

/// The longest simulated time (s) a fuzzed `simulate` may ask for, and the shortest Ts (s).
constexpr double kMaxDurationS = 2.0;
constexpr double kMinSamplePeriodS = 1e-3;

fs::path& scratch() {
  static fs::path dir;
  return dir;
}

bool is_one_of(std::string_view word, std::initializer_list<std::string_view> words) {
  for (std::string_view w : words) {
    if (word == w) return true;
  }
  return false;
}

/// The number `word` spells, when it is a plain decimal number (digits, sign, point,
/// exponent) and nothing else; `ok` is false otherwise.
double plain_number(const std::string& word, bool& ok) {
  ok = !word.empty() && word.find_first_not_of("0123456789+-.eE") == std::string::npos;
  if (!ok) return 0;
  char* end = nullptr;
  const double v = std::strtod(word.c_str(), &end);
  ok = end == word.c_str() + word.size();
  return v;
}

bool has_digit(const std::string& word) {
  return word.find_first_of("0123456789") != std::string::npos;
}

/// A path the command may write: relative, without "..", under the scratch folder.
std::string confined(const std::string& word) {
  fs::path p;
  for (const auto& part : fs::path(word).relative_path()) {
    if (part == ".." || part == ".") continue;
    p /= part;
  }
  return (scratch() / "out" / p).string();
}

/// A path the command may read: anything but devices and kernel files (a read of /dev/stdin
/// or /proc/kmsg would block); those become a file that does not exist.
std::string readable(const std::string& word) {
  for (std::string_view root : {"/dev", "/proc", "/sys", "/run"}) {
    if (word.rfind(root, 0) == 0) return (scratch() / "missing.yaml").string();
  }
  return word;
}

/// argv for `decotune <words>`, or empty when the command is not one the fuzzer may run.
std::vector<std::string> sanitised(std::vector<std::string> words) {
  if (words.empty() || !is_one_of(words[0], {"df", "analyze", "check", "simulate", "export"})) {
    return {};
  }
  // --name=value as two words, so the value is seen whichever way it is written.
  std::vector<std::string> split;
  for (std::string& w : words) {
    const auto eq = w.find('=');
    if (w.rfind("--", 0) == 0 && eq != std::string::npos) {
      split.push_back(w.substr(0, eq));
      split.push_back(w.substr(eq + 1));
    } else {
      split.push_back(std::move(w));
    }
  }
  const bool simulate = split[0] == "simulate";
  bool has_duration = false;
  std::vector<std::string> argv{"decotune"};
  for (std::size_t i = 0; i < split.size(); ++i) {
    const std::string& w = split[i];
    // Another subcommand later on the line: never one that can run long or write elsewhere.
    if (i > 0 && is_one_of(w, {"tune", "batch", "merge", "plot"})) continue;
    argv.push_back(w);
    if (i + 1 >= split.size()) break;
    std::string value = split[i + 1];
    bool numeric = false;
    const double v = plain_number(value, numeric);
    if (w == "--out") {
      value = confined(value);
    } else if (w == "--preset" || w == "--scenario") {
      value = readable(value);
    } else if (simulate && w == "--duration") {
      has_duration = true;
      if (numeric ? v > kMaxDurationS : has_digit(value)) value = "1";
    } else if (simulate && w == "--sample-period") {
      if (numeric ? v > 0 && v < kMinSamplePeriodS : has_digit(value)) value = "0.01";
    } else {
      continue;
    }
    argv.push_back(value);
    ++i;
  }
  if (simulate && !has_duration) {
    argv.push_back("--duration");
    argv.push_back("1");
  }
  return argv;
}

}  // namespace

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  std::error_code ec;
  scratch() = fs::temp_directory_path(ec) / "decotune-fuzz-cli";
  fs::create_directories(scratch(), ec);
  // Relative paths in the input resolve under the scratch folder.
  fs::current_path(scratch(), ec);
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  std::vector<std::string> words(1);
  for (std::size_t i = 0; i < size; ++i) {
    const char c = static_cast<char>(data[i]);
    if (c == '\0' || c == '\n') {
      words.emplace_back();
    } else {
      words.back().push_back(c);
    }
  }
  const std::vector<std::string> args = sanitised(std::move(words));
  if (args.empty()) return -1;  // not a command the fuzzer runs: keep it out of the corpus

  std::vector<const char*> argv;
  for (const std::string& a : args) argv.push_back(a.c_str());
  std::ostringstream out, err;
  int code = -1;
  try {
    code = decotune::cli::run(static_cast<int>(argv.size()), argv.data(), out, err);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "fuzz_cli: exception escaped cli::run: %s\n", e.what());
    std::abort();
  }
  if (code != 0 && code != 1 && code != 2) {
    std::fprintf(stderr, "fuzz_cli: exit code %d\n%s", code, err.str().c_str());
    std::abort();
  }
  std::error_code ec;
  fs::remove_all(scratch() / "out", ec);
  return 0;
}
