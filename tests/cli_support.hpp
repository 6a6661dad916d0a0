#pragma once
// Running the command line in process, for the CLI tests.

#include <sstream>
#include <string>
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

}  // namespace decotune::cli::test_support
