#pragma once
// The `decotune` command line. Exit codes (DESIGN.md section 3): 0 success, 1 the command ran
// and its verdict is negative, 2 bad input or usage (a message on `err` naming the file, the
// field and what was expected).

#include <ostream>

namespace decotune::cli {

inline constexpr int kExitOk = 0;
inline constexpr int kExitNegative = 1;
inline constexpr int kExitBadInput = 2;

/// Runs the command line `argv[0..argc)`, writing results to `out` and messages to `err`.
int run(int argc, const char* const* argv, std::ostream& out, std::ostream& err);

}  // namespace decotune::cli
