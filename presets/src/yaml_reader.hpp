#pragma once
// Reading a YAML document against a fixed schema, with every problem reported as a PresetError
// that names the source, the 1-based line and column, the field path and what was expected.
// Internal to the presets library: yaml-cpp stays out of the public header.

#include <yaml-cpp/yaml.h>

#include <cstddef>
#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace decotune::presets::detail {

/// A place in a document, 1-based; 0 where unknown.
struct Where {
  int line{0};
  int column{0};
};

/// Where `node` starts, or {0, 0} when yaml-cpp does not know (invalid node, null mark).
Where where_of(const YAML::Node& node) noexcept;

/// How a value in messages reads: 'text' for a scalar (escaped, shortened, "(a quoted string)"
/// appended when it was quoted), "a map", "a list", "no value" for null.
std::string describe(const YAML::Node& node);

/// A key or scalar as it may be shown in a message: control bytes and bytes that are not
/// well-formed UTF-8 escaped as \xNN, shortened to about 60 bytes ("..." appended).
std::string printable(std::string_view text);

/// Nesting deeper than this in flow collections ([...], {...}) is refused before yaml-cpp sees
/// the text; deeper block nesting is caught by yaml-cpp's own depth guard.
inline constexpr int kMaxNesting = 64;

/// Parses `text` as exactly one YAML document (an empty text gives a null node). Throws
/// PresetError for syntax errors (with yaml-cpp's line and column), nesting deeper than
/// kMaxNesting and more than one document; never lets a yaml-cpp exception through and never
/// hands yaml-cpp 0.7 an input on which it is known not to terminate.
YAML::Node parse_document(std::string_view text, const std::string& source);

/// A value of the document being read: its node, its field path (`estimators.corrector.k1`,
/// `scenario.uncertainty[1]`) and where problems with it are reported.
class Value {
 public:
  Value(const std::string* source, YAML::Node node, std::string path, Where where)
      : source_(source), node_(std::move(node)), path_(std::move(path)), where_(where) {}

  [[nodiscard]] const YAML::Node& node() const noexcept { return node_; }
  [[nodiscard]] const std::string& path() const noexcept { return path_; }
  [[nodiscard]] Where where() const noexcept { return where_; }
  [[nodiscard]] const std::string& source() const noexcept { return *source_; }
  [[nodiscard]] bool is_null() const { return node_.IsNull(); }

  /// The value at `key` of this map value (the node must be a map child of this one).
  [[nodiscard]] Value child(std::string_view key, const YAML::Node& key_node,
                            const YAML::Node& value_node) const;
  /// Element `index` of this list value.
  [[nodiscard]] Value element(std::size_t index, const YAML::Node& element_node) const;

  /// Throws PresetError "<source>:<line>:<col>: <path>: expected <expectation>, got <got>
  /// [ (did you mean '<suggestion>'?)]"; `got` defaults to describe(node()).
  [[noreturn]] void fail(std::string_view expectation) const;
  [[noreturn]] void fail(std::string_view expectation, std::string_view got,
                         std::string_view suggestion = {}) const;

 private:
  const std::string* source_;  // outlives every Value of its document
  YAML::Node node_;
  std::string path_;
  Where where_;
};

/// The root value of a document parsed from `*source`.
Value root_value(const std::string* source, const YAML::Node& node);

/// A map value with its keys checked: keys must be scalars and appear once. Construction
/// refuses anything but a map or null (null reads as an empty map: `channels:` with nothing
/// under it). `what` names the fields in messages ("corrector parameters"): "expected a map of
/// <what> (<allowed>)" when it is not a map, "expected one of the <what> (<allowed>)" for an
/// unknown key.
class Map {
 public:
  Map(const Value& value, std::string_view what);
  /// The same, refusing every key not in `allowed` (with a did-you-mean among them).
  Map(const Value& value, std::string_view what, std::span<const std::string_view> allowed);

  /// Refuses every key not in `allowed`; `what` names them ("fields of a sine component").
  void check_keys(std::span<const std::string_view> allowed, std::string_view what) const;

  [[nodiscard]] const Value& self() const noexcept { return self_; }
  [[nodiscard]] std::optional<Value> find(std::string_view key) const;
  /// The value at `key`; refused as "expected <expectation>, got no value (the field is
  /// required)" at the map when missing.
  [[nodiscard]] Value require(std::string_view key, std::string_view expectation) const;
  /// Refuses the map for lacking `key`, as require() does.
  [[noreturn]] void missing(std::string_view key, std::string_view expectation) const;
  struct Entry {
    std::string key;
    Where key_where;  ///< where the key is (the value's own place is in `value`)
    Value value;
  };
  /// Every entry in document order.
  [[nodiscard]] const std::vector<Entry>& entries() const noexcept { return entries_; }

 private:
  /// Refuses a non-map value ("expected <expectation>") and collects the entries.
  void read(std::string_view expectation);

  Value self_;
  std::vector<Entry> entries_;
};

/// The elements of a list value; null reads as an empty list. `what` names the elements in
/// the message when the value is not a list ("signal components").
std::vector<Value> list(const Value& value, std::string_view what);

/// What a number must satisfy besides being finite.
enum class Range {
  kAny,           ///< any finite number
  kPositive,      ///< > 0
  kNonNegative,   ///< >= 0
  kUnit,          ///< in [0, 1]
  kPositiveUnit,  ///< in (0, 1]
};

/// An unquoted YAML number (core schema: 3, -1.5, .5, 2e-3), finite, within the range of a
/// double (1e400 and 1e-400 are refused) and within `range`.
double number(const Value& value, Range range);
/// Whether `v` satisfies `range`, and how a message says what it requires ("a finite number
/// >= 0").
bool within(double v, Range range) noexcept;
std::string_view range_expectation(Range range) noexcept;
/// The lowest and highest values `range` allows, and whether it allows them itself.
struct RangeBounds {
  double lowest;
  bool lowest_included;
  double highest;
  bool highest_included;
};
RangeBounds range_bounds(Range range) noexcept;

/// An unquoted integer in [lo, hi]; with hi the largest int, the message reads "an integer
/// >= lo".
int integer(const Value& value, int lo, int hi);
/// An unquoted integer in [0, 2^64 - 1].
std::uint64_t unsigned_integer(const Value& value);
/// `true` or `false`, unquoted: YAML 1.1's yes, no, on, off, y, n are refused.
bool boolean(const Value& value);
/// A scalar's text, which must be well-formed UTF-8; null reads as "".
std::string text(const Value& value);
/// One of `names`; `what` names the choice in messages ("a discretisation"). Returns the index
/// of the name in `names`.
std::size_t choice(const Value& value, std::string_view what,
                   std::span<const std::string_view> names);

/// "a, b, c": the names for a message.
std::string join(std::span<const std::string_view> names);

}  // namespace decotune::presets::detail
