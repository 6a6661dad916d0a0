#pragma once
// Names of enumerators for files and the command line: a table of (value, name) pairs and the two
// look-ups every enum's to_string / parse_* pair is made of.

#include <array>
#include <cstddef>
#include <optional>
#include <string_view>
#include <utility>

namespace decotune::detail {

template <class E, std::size_t N>
using NameTable = std::array<std::pair<E, std::string_view>, N>;

/// The name of `e`; the first entry's name for a value the table lacks.
template <class E, std::size_t N>
constexpr std::string_view name_of(const NameTable<E, N>& table, E e) noexcept {
  for (const auto& [value, name] : table) {
    if (value == e) return name;
  }
  return table[0].second;
}

/// The value named `name`, or std::nullopt.
template <class E, std::size_t N>
constexpr std::optional<E> value_of(const NameTable<E, N>& table, std::string_view name) noexcept {
  for (const auto& [value, n] : table) {
    if (n == name) return value;
  }
  return std::nullopt;
}

}  // namespace decotune::detail
