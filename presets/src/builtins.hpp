#pragma once
// Lookup of the preset and scenario files compiled into the library.

#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace decotune::presets::detail {

inline constexpr std::string_view kPresetKind = "preset";
inline constexpr std::string_view kScenarioKind = "scenario";
/// Built-in files are named "builtin:<name>" in messages.
inline constexpr std::string_view kBuiltinPrefix = "builtin:";

/// The text of the built-in file of `kind` called `name`, if there is one.
std::optional<std::string_view> builtin_text(std::string_view kind, std::string_view name) noexcept;
/// The names of the built-in files of `kind`, sorted.
std::vector<std::string> builtin_names(std::string_view kind);

}  // namespace decotune::presets::detail
