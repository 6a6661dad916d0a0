#pragma once
// Shared by the engine's is_valid() checks.
#include <string>
#include <utility>

namespace decotune::detail {

/// Writes `text` to *why when why is given; returns false, so a check reads
/// `if (bad) return fail(why, "field must be ...");`.
inline bool fail(std::string* why, std::string text) {
  if (why) *why = std::move(text);
  return false;
}

}  // namespace decotune::detail
