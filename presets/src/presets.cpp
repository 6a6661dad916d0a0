// PresetError, did_you_mean and the built-in file lookup.
#include "decotune/presets/presets.hpp"

#include <algorithm>
#include <numeric>

#include "builtin_files.hpp"
#include "builtins.hpp"

namespace decotune::presets {
namespace {

std::string format_message(const std::string& file, int line, int column, const std::string& field,
                           const std::string& message) {
  std::string out = file.empty() ? std::string("<input>") : file;
  if (line > 0) {
    out += ':' + std::to_string(line);
    if (column > 0) out += ':' + std::to_string(column);
  }
  out += ": ";
  if (!field.empty()) out += field + ": ";
  out += message;
  return out;
}

// Levenshtein distance with two rolling rows.
std::size_t edit_distance(std::string_view a, std::string_view b) {
  std::vector<std::size_t> previous(b.size() + 1);
  std::vector<std::size_t> current(b.size() + 1);
  std::iota(previous.begin(), previous.end(), std::size_t{0});
  for (std::size_t i = 1; i <= a.size(); ++i) {
    current[0] = i;
    for (std::size_t j = 1; j <= b.size(); ++j) {
      const std::size_t substitution = previous[j - 1] + (a[i - 1] == b[j - 1] ? 0 : 1);
      current[j] = std::min({previous[j] + 1, current[j - 1] + 1, substitution});
    }
    std::swap(previous, current);
  }
  return previous[b.size()];
}

}  // namespace

PresetError::PresetError(std::string file, int line, int column, std::string field,
                         std::string message)
    : std::runtime_error(format_message(file, line, column, field, message)),
      file_(std::move(file)),
      line_(line),
      column_(column),
      field_(std::move(field)) {}

std::string did_you_mean(std::string_view word, const std::vector<std::string>& candidates) {
  const std::size_t threshold = std::max<std::size_t>(1, word.size() / 3);
  const std::string* best = nullptr;
  std::size_t best_distance = threshold + 1;
  for (const std::string& c : candidates) {
    // The distance is at least the difference in length: skip hopeless candidates cheaply.
    const std::size_t gap =
        c.size() > word.size() ? c.size() - word.size() : word.size() - c.size();
    if (gap >= best_distance) continue;
    const std::size_t d = edit_distance(word, c);
    if (d < best_distance) {
      best_distance = d;
      best = &c;
    }
  }
  return best != nullptr ? *best : std::string();
}

std::vector<std::string> builtin_preset_names() {
  return detail::builtin_names(detail::kPresetKind);
}

std::vector<std::string> builtin_scenario_names() {
  return detail::builtin_names(detail::kScenarioKind);
}

namespace detail {

std::optional<std::string_view> builtin_text(std::string_view kind,
                                             std::string_view name) noexcept {
  for (const BuiltinFile& f : builtin_files()) {
    if (f.kind == kind && f.name == name) return f.text;
  }
  return std::nullopt;
}

std::vector<std::string> builtin_names(std::string_view kind) {
  std::vector<std::string> names;
  for (const BuiltinFile& f : builtin_files()) {
    if (f.kind == kind) names.emplace_back(f.name);
  }
  std::sort(names.begin(), names.end());
  return names;
}

}  // namespace detail
}  // namespace decotune::presets
