// The public face of the presets library's guarded YAML reading (yaml_document.hpp).
#include "decotune/presets/yaml_document.hpp"

#include <utility>

#include "text_file.hpp"
#include "yaml_reader.hpp"

namespace decotune::presets {

YamlText read_yaml_text(const std::filesystem::path& path) {
  detail::TextFile file = detail::read_text_file(path);
  return {std::move(file.text), std::move(file.problem)};
}

YAML::Node parse_yaml_document(std::string_view text, const std::string& source) {
  return detail::parse_document(text, source);
}

std::string printable(std::string_view text) { return detail::printable(text); }

}  // namespace decotune::presets
