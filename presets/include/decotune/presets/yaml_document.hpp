#pragma once
// The presets library's guarded reading of a YAML file, for the program's other YAML inputs (the
// jobs files of `decotune batch`): the same size limit, nesting limit and wording as a preset.
// This header includes yaml-cpp; a target that includes it links yaml-cpp itself.

#include <yaml-cpp/yaml.h>

#include <filesystem>
#include <optional>
#include <string>
#include <string_view>

namespace decotune::presets {

struct YamlText {
  std::optional<std::string> text;  ///< the file's contents, or nullopt when it cannot be used
  std::string problem;  ///< why not, phrased to follow "got": "a directory", "a file larger ..."
};

/// The contents of the YAML file at `path` (at most 16 MiB, as a preset), or why it cannot be
/// read. Never throws except std::bad_alloc.
YamlText read_yaml_text(const std::filesystem::path& path);

/// `text` as exactly one YAML document (an empty text gives a null node), with nesting deeper
/// than a preset may have refused before yaml-cpp recurses into it. Throws PresetError naming
/// `source`, the line and the column for every problem; never lets a yaml-cpp exception out.
YAML::Node parse_yaml_document(std::string_view text, const std::string& source);

/// A key or scalar as a message shows it: control bytes and bytes that are not well-formed
/// UTF-8 escaped as \xNN, shortened to about 60 bytes ("..." appended).
std::string printable(std::string_view text);

}  // namespace decotune::presets
