#pragma once
// Reading the text of a preset or scenario file.

#include <cstddef>
#include <filesystem>
#include <optional>
#include <string>

namespace decotune::presets::detail {

/// Files larger than this are refused: no preset or scenario comes near it.
inline constexpr std::size_t kMaxFileBytes = std::size_t{16} << 20;

struct TextFile {
  std::optional<std::string> text;  ///< the contents, or nullopt when the file cannot be used
  std::string problem;              ///< why not, phrased to follow "got": "a directory", ...
};

/// The whole contents of the file at `path`, or why it cannot be read. Never throws except
/// std::bad_alloc.
TextFile read_text_file(const std::filesystem::path& path);

}  // namespace decotune::presets::detail
