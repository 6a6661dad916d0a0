#include "yaml_reader.hpp"

#include <yaml-cpp/depthguard.h>
#include <yaml-cpp/eventhandler.h>
#include <yaml-cpp/parser.h>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <limits>
#include <sstream>
#include <string_view>
#include <system_error>
#include <vector>

#include "decotune/presets/presets.hpp"

namespace decotune::presets::detail {
namespace {

constexpr std::size_t kShownBytes = 60;

bool is_digit(char c) noexcept { return c >= '0' && c <= '9'; }

// [-+]?(\.[0-9]+|[0-9]+(\.[0-9]*)?)([eE][-+]?[0-9]+)?: the YAML 1.2 core schema's numbers
// (without .inf/.nan, handled apart).
bool is_core_number(std::string_view s) noexcept {
  std::size_t i = 0;
  auto digits = [&] {
    const std::size_t from = i;
    while (i < s.size() && is_digit(s[i])) ++i;
    return i - from;
  };
  if (i < s.size() && (s[i] == '-' || s[i] == '+')) ++i;
  if (i < s.size() && s[i] == '.') {
    ++i;
    if (digits() == 0) return false;
  } else {
    if (digits() == 0) return false;
    if (i < s.size() && s[i] == '.') {
      ++i;
      digits();
    }
  }
  if (i < s.size() && (s[i] == 'e' || s[i] == 'E')) {
    ++i;
    if (i < s.size() && (s[i] == '-' || s[i] == '+')) ++i;
    if (digits() == 0) return false;
  }
  return i == s.size();
}

// [-+]?[0-9]+
bool is_core_integer(std::string_view s) noexcept {
  std::size_t i = (!s.empty() && (s[0] == '-' || s[0] == '+')) ? 1 : 0;
  if (i == s.size()) return false;
  return std::all_of(s.begin() + static_cast<std::ptrdiff_t>(i), s.end(), is_digit);
}

// The core schema's spellings of infinity and not-a-number.
bool is_core_special(std::string_view s) noexcept {
  if (!s.empty() && (s[0] == '-' || s[0] == '+')) s.remove_prefix(1);
  for (std::string_view w : {".inf", ".Inf", ".INF", ".nan", ".NaN", ".NAN"}) {
    if (s == w) return true;
  }
  return false;
}

// Whether a scalar carries no tag that makes it a string: plain, or explicitly !!int/!!float.
bool is_numeric_tag(const std::string& tag) noexcept {
  return tag == "?" || tag == "tag:yaml.org,2002:float" || tag == "tag:yaml.org,2002:int";
}

std::string_view range_text(Range r) noexcept {
  switch (r) {
    case Range::kAny:
      return "a finite number";
    case Range::kPositive:
      return "a finite number > 0";
    case Range::kNonNegative:
      return "a finite number >= 0";
    case Range::kUnit:
      return "a number in [0, 1]";
    case Range::kPositiveUnit:
      return "a number in (0, 1]";
  }
  return "a finite number";
}

bool in_range(double v, Range r) noexcept {
  switch (r) {
    case Range::kAny:
      return true;
    case Range::kPositive:
      return v > 0.0;
    case Range::kNonNegative:
      return v >= 0.0;
    case Range::kUnit:
      return v >= 0.0 && v <= 1.0;
    case Range::kPositiveUnit:
      return v > 0.0 && v <= 1.0;
  }
  return false;
}

std::string path_join(const std::string& parent, std::string_view key) {
  std::string key_text = printable(key);
  return parent.empty() ? key_text : parent + "." + key_text;
}

[[noreturn]] void refuse_nesting(const std::string& source, int line, int column) {
  throw PresetError(source, line, column, "",
                    "expected YAML nested at most " + std::to_string(kMaxNesting) +
                        " levels deep, got deeper nesting");
}

bool is_blank(char c) noexcept { return c == ' ' || c == '\t' || c == '\r'; }

// Whether `token` is a block scalar header: | or > with optional indentation and chomping
// indicators ("|", ">-", "|2+").
bool is_block_scalar_header(std::string_view token) noexcept {
  if (token.empty() || (token[0] != '|' && token[0] != '>')) return false;
  return std::all_of(token.begin() + 1, token.end(),
                     [](char c) { return c == '+' || c == '-' || (c >= '1' && c <= '9'); });
}

// Refuses nesting deeper than kMaxNesting before yaml-cpp, which recurses once or more per
// level, sees the text. yaml-cpp's own depth guard stops at about 500 levels, which needs more
// than 128 KiB of stack: more than a small worker thread has.
//
// Flow collections ([...], {...}) are counted exactly. Block nesting is bounded from above by
// the number of open indentation levels plus the compact "- " indicators that start a line
// ("- - x" opens two sequences on one line). Quoted scalars, comments and block scalar
// content are skipped; a bracket or quote counts only where a token can start (after
// whitespace, a line start or one of [ { , :), so "a[1]" or "it's" in a plain scalar do not.
void check_nesting(std::string_view text, const std::string& source) {
  int flow = 0;
  int line = 1;
  int column = 0;
  char quote = 0;  // the open quote character, 0 outside quoted scalars
  bool comment = false;
  char previous = '\n';
  std::vector<std::size_t> indents;  // indentation of the open block levels, increasing
  constexpr std::size_t kNone = std::string_view::npos;
  std::size_t block_scalar_parent = kNone;  // inside a block scalar: its header line's indent
  std::size_t line_indent = 0;
  std::size_t line_start = 0;
  std::size_t content_end = 0;  // end of the line's content before a comment

  // At the first character of a line outside quotes and flow collections.
  auto start_line = [&](std::size_t at) {
    line_start = at;
    content_end = std::string_view::npos;
    std::size_t n = 0;
    while (at + n < text.size() && text[at + n] == ' ') ++n;
    line_indent = n;
    const std::size_t content = at + n;
    if (content >= text.size() || text[content] == '\n' || is_blank(text[content]) ||
        text[content] == '#') {
      return;  // blank or comment-only lines do not change the structure
    }
    if (block_scalar_parent != kNone) {
      if (n > block_scalar_parent) return;  // block scalar content
      block_scalar_parent = kNone;
    }
    while (!indents.empty() && indents.back() > n) indents.pop_back();
    if (indents.empty() || indents.back() < n) indents.push_back(n);
    std::size_t depth = indents.size();
    for (std::size_t k = content; k < text.size() && text[k] == '-';) {
      if (k + 1 < text.size() && !is_blank(text[k + 1]) && text[k + 1] != '\n') break;
      ++depth;
      ++k;
      while (k < text.size() && is_blank(text[k])) ++k;
    }
    if (depth > static_cast<std::size_t>(kMaxNesting)) {
      refuse_nesting(source, line, static_cast<int>(n) + 1);
    }
  };
  // At the end of a line outside quotes and flow collections: does a block scalar start?
  auto end_line = [&](std::size_t at) {
    std::string_view content = text.substr(line_start, std::min(at, content_end) - line_start);
    while (!content.empty() && is_blank(content.back())) content.remove_suffix(1);
    const std::size_t space = content.find_last_of(" \t");
    const std::string_view token =
        space == std::string_view::npos ? content : content.substr(space + 1);
    // The header follows a key, a "- " or "---" ("a |" is a plain scalar).
    std::string_view before = content.substr(0, content.size() - token.size());
    while (!before.empty() && is_blank(before.back())) before.remove_suffix(1);
    const bool after_indicator = before.empty() || before.back() == ':' || before.back() == '-';
    if (block_scalar_parent == kNone && after_indicator && is_block_scalar_header(token)) {
      block_scalar_parent = line_indent;
    }
  };

  start_line(0);
  for (std::size_t i = 0; i < text.size(); ++i) {
    const char c = text[i];
    ++column;
    if (c == '\n') {
      const bool structural = quote == 0 && flow == 0;
      if (structural) end_line(i);
      ++line;
      column = 0;
      comment = false;
      previous = c;
      if (structural) start_line(i + 1);
      continue;
    }
    if (comment) continue;
    if (quote != 0) {
      if (quote == '"' && c == '\\') {
        if (i + 1 < text.size() && text[i + 1] != '\n') {
          ++i;
          ++column;
        }
      } else if (c == quote) {
        if (quote == '\'' && i + 1 < text.size() && text[i + 1] == '\'') {
          ++i;
          ++column;
        } else {
          quote = 0;
        }
      }
      previous = c;
      continue;
    }
    if (block_scalar_parent != kNone && flow == 0 && line_indent > block_scalar_parent) {
      continue;  // block scalar content is text, whatever it contains
    }
    const bool token_start = is_blank(previous) || previous == '\n' || previous == '[' ||
                             previous == '{' || previous == ',' || previous == ':';
    if (c == '#' && (is_blank(previous) || previous == '\n')) {
      comment = true;
      if (content_end == std::string_view::npos) content_end = i;
    } else if ((c == '\'' || c == '"') && token_start) {
      quote = c;
    } else if ((c == '[' || c == '{') && token_start) {
      if (++flow > kMaxNesting) refuse_nesting(source, line, column);
    } else if ((c == ']' || c == '}') && flow > 0) {
      --flow;
    }
    previous = c;
  }
}

// The length of the well-formed UTF-8 sequence `s` starts with (1 for ASCII), or 0 when it
// does not start with one (stray continuation byte, overlong form, surrogate, cut short).
std::size_t utf8_sequence_length(std::string_view s) noexcept {
  const auto byte = [&](std::size_t i) { return static_cast<unsigned char>(s[i]); };
  const unsigned lead = byte(0);
  if (lead < 0x80U) return 1;
  std::size_t length = 0;
  unsigned lo = 0x80U;  // the allowed range of the second byte
  unsigned hi = 0xBFU;
  if (lead >= 0xC2U && lead <= 0xDFU) {
    length = 2;
  } else if (lead >= 0xE0U && lead <= 0xEFU) {
    length = 3;
    if (lead == 0xE0U) lo = 0xA0U;
    if (lead == 0xEDU) hi = 0x9FU;
  } else if (lead >= 0xF0U && lead <= 0xF4U) {
    length = 4;
    if (lead == 0xF0U) lo = 0x90U;
    if (lead == 0xF4U) hi = 0x8FU;
  } else {
    return 0;
  }
  if (s.size() < length || byte(1) < lo || byte(1) > hi) return 0;
  for (std::size_t i = 2; i < length; ++i) {
    if ((byte(i) & 0xC0U) != 0x80U) return 0;
  }
  return length;
}

int one_based(int zero_based) noexcept { return zero_based >= 0 ? zero_based + 1 : 0; }

// The outline of one document as the parser reports it: where it starts and whether it is
// nothing but a null (what yaml-cpp reports for a token it cannot place).
class DocumentShape final : public YAML::EventHandler {
 public:
  [[nodiscard]] const YAML::Mark& start() const noexcept { return start_; }
  [[nodiscard]] bool lone_null() const noexcept { return events_ == 1 && nulls_ == 1; }

  void OnDocumentStart(const YAML::Mark& mark) override { start_ = mark; }
  void OnDocumentEnd() override {}
  void OnNull(const YAML::Mark&, YAML::anchor_t) override {
    ++events_;
    ++nulls_;
  }
  void OnAlias(const YAML::Mark&, YAML::anchor_t) override { ++events_; }
  void OnScalar(const YAML::Mark&, const std::string&, YAML::anchor_t,
                const std::string&) override {
    ++events_;
  }
  void OnSequenceStart(const YAML::Mark&, const std::string&, YAML::anchor_t,
                       YAML::EmitterStyle::value) override {
    ++events_;
  }
  void OnSequenceEnd() override {}
  void OnMapStart(const YAML::Mark&, const std::string&, YAML::anchor_t,
                  YAML::EmitterStyle::value) override {
    ++events_;
  }
  void OnMapEnd() override {}

 private:
  YAML::Mark start_{YAML::Mark::null_mark()};
  int events_{0};
  int nulls_{0};
};

}  // namespace

Where where_of(const YAML::Node& node) noexcept {
  try {
    if (!node.IsDefined()) return {};
    const YAML::Mark m = node.Mark();
    if (m.is_null() || m.line < 0) return {};
    return {one_based(m.line), one_based(m.column)};
  } catch (const YAML::Exception&) {
    return {};
  }
}

std::string printable(std::string_view text) {
  std::string out;
  std::size_t i = 0;
  while (i < text.size() && out.size() < kShownBytes) {
    const auto b = static_cast<unsigned char>(text[i]);
    const std::size_t length = utf8_sequence_length(text.substr(i));
    if (b >= 0x20U && b != 0x7FU && length > 0) {
      out.append(text.substr(i, length));
      i += length;
    } else {
      char buffer[8];
      std::snprintf(buffer, sizeof buffer, "\\x%02X", static_cast<unsigned>(b));
      out += buffer;
      ++i;
    }
  }
  if (i < text.size()) out += "...";
  return out;
}

std::string describe(const YAML::Node& node) {
  if (!node.IsDefined() || node.IsNull()) return "no value";
  if (node.IsSequence()) return "a list";
  if (node.IsMap()) return "a map";
  std::string s = "'" + printable(node.Scalar()) + "'";
  const std::string& tag = node.Tag();
  if (tag == "!") {
    s += " (a quoted string)";
  } else if (!is_numeric_tag(tag) && !tag.empty()) {
    s += " (tagged " + printable(tag) + ")";
  }
  return s;
}

YAML::Node parse_document(std::string_view text, const std::string& source) {
  check_nesting(text, source);
  const std::string input(text);
  try {
    // First pass over the events only, at most two documents: yaml-cpp 0.7's LoadAll() never
    // ends on a stray ',' outside a flow collection (it yields empty documents forever,
    // allocating as it goes; jbeder/yaml-cpp#1040), so it is not used.
    std::istringstream stream(input);
    YAML::Parser parser(stream);
    DocumentShape first;
    if (!parser.HandleNextDocument(first)) return YAML::Node();
    DocumentShape second;
    if (parser.HandleNextDocument(second)) {
      const YAML::Mark m = second.start();
      const bool stray_comma = second.lone_null() && m.pos >= 0 &&
                               static_cast<std::size_t>(m.pos) < input.size() &&
                               input[static_cast<std::size_t>(m.pos)] == ',';
      throw PresetError(source, one_based(m.line), one_based(m.column), "",
                        stray_comma ? std::string("expected well-formed YAML, got a syntax error: "
                                                  "',' outside a flow collection")
                                    : std::string("expected a single YAML document, got more "
                                                  "than one"));
    }
    return YAML::Load(input);
  } catch (const YAML::DeepRecursion& e) {
    throw PresetError(source, one_based(e.mark.line), one_based(e.mark.column), "",
                      "expected YAML nested at most " + std::to_string(kMaxNesting) +
                          " levels deep, got deeper nesting");
  } catch (const YAML::Exception& e) {
    throw PresetError(source, one_based(e.mark.line), one_based(e.mark.column), "",
                      "expected well-formed YAML, got a syntax error: " + printable(e.msg));
  }
}

Value root_value(const std::string* source, const YAML::Node& node) {
  Where w = where_of(node);
  if (w.line == 0) w = {1, 1};
  return Value(source, node, "", w);
}

Value Value::child(std::string_view key, const YAML::Node& key_node,
                   const YAML::Node& value_node) const {
  // A null value's mark is where yaml-cpp noticed it was missing (often the next line): report
  // at its key instead.
  Where w = value_node.IsNull() ? Where{} : where_of(value_node);
  if (w.line == 0) w = where_of(key_node);
  if (w.line == 0) w = where_;
  return Value(source_, value_node, path_join(path_, key), w);
}

Value Value::element(std::size_t index, const YAML::Node& element_node) const {
  Where w = element_node.IsNull() ? Where{} : where_of(element_node);
  if (w.line == 0) w = where_;
  return Value(source_, element_node, path_ + "[" + std::to_string(index) + "]", w);
}

void Value::fail(std::string_view expectation) const { fail(expectation, describe(node_)); }

void Value::fail(std::string_view expectation, std::string_view got,
                 std::string_view suggestion) const {
  std::string message = "expected " + std::string(expectation);
  if (!got.empty()) message += ", got " + std::string(got);
  if (!suggestion.empty()) message += " (did you mean '" + std::string(suggestion) + "'?)";
  throw PresetError(*source_, where_.line, where_.column, path_, std::move(message));
}

Map::Map(const Value& value, std::string_view what) : self_(value) {
  read("a map of " + std::string(what));
}

Map::Map(const Value& value, std::string_view what, std::span<const std::string_view> allowed)
    : self_(value) {
  read("a map of " + std::string(what) + " (" + join(allowed) + ")");
  check_keys(allowed, "the " + std::string(what));
}

void Map::read(std::string_view expectation) {
  const Value& value = self_;
  const YAML::Node& node = value.node();
  if (node.IsNull()) return;
  if (!node.IsMap()) value.fail(expectation);
  for (auto it = node.begin(); it != node.end(); ++it) {
    const YAML::Node key_node = it->first;
    const YAML::Node value_node = it->second;
    Where key_where = where_of(key_node);
    if (key_where.line == 0) key_where = value.where();
    if (!key_node.IsScalar()) {
      Value(&value.source(), key_node, value.path(), key_where).fail("a key that is a name");
    }
    const std::string& key = key_node.Scalar();
    for (const Entry& e : entries_) {
      if (e.key == key) {
        Value(&value.source(), key_node, path_join(value.path(), key), key_where)
            .fail("each key at most once", "'" + printable(key) + "' again (first at line " +
                                               std::to_string(e.key_where.line) + ")");
      }
    }
    entries_.push_back({key, key_where, value.child(key, key_node, value_node)});
  }
}

void Map::check_keys(std::span<const std::string_view> allowed, std::string_view what) const {
  for (const Entry& e : entries_) {
    if (std::find(allowed.begin(), allowed.end(), e.key) != allowed.end()) continue;
    const std::vector<std::string> candidates(allowed.begin(), allowed.end());
    Value(&self_.source(), e.value.node(), e.value.path(), e.key_where)
        .fail("one of " + std::string(what) + " (" + join(allowed) + ")",
              "'" + printable(e.key) + "'", did_you_mean(e.key, candidates));
  }
}

std::optional<Value> Map::find(std::string_view key) const {
  for (const Entry& e : entries_) {
    if (e.key == key) return e.value;
  }
  return std::nullopt;
}

Value Map::require(std::string_view key, std::string_view expectation) const {
  if (auto v = find(key)) return *v;
  missing(key, expectation);
}

void Map::missing(std::string_view key, std::string_view expectation) const {
  Value(&self_.source(), YAML::Node(), path_join(self_.path(), key), self_.where())
      .fail(expectation, "no value (the field is required)");
}

std::vector<Value> list(const Value& value, std::string_view what) {
  const YAML::Node& node = value.node();
  std::vector<Value> out;
  if (node.IsNull()) return out;
  if (!node.IsSequence()) value.fail("a list of " + std::string(what));
  out.reserve(node.size());
  std::size_t i = 0;
  for (auto it = node.begin(); it != node.end(); ++it, ++i) out.push_back(value.element(i, *it));
  return out;
}

double number(const Value& value, Range range) {
  const YAML::Node& node = value.node();
  const std::string_view expectation = range_text(range);
  if (!node.IsScalar() || !is_numeric_tag(node.Tag())) value.fail(expectation);
  std::string_view s = node.Scalar();
  if (is_core_special(s)) value.fail(expectation);
  if (!is_core_number(s)) value.fail(expectation);
  if (s.front() == '+') s.remove_prefix(1);  // from_chars takes no '+'
  double v = 0.0;
  const auto [end, ec] = std::from_chars(s.data(), s.data() + s.size(), v);
  if (ec == std::errc::result_out_of_range) {
    value.fail(std::string(expectation) + " within the range of a double", describe(node));
  }
  if (ec != std::errc() || end != s.data() + s.size() || !std::isfinite(v)) {
    value.fail(expectation);
  }
  if (!in_range(v, range)) value.fail(expectation);
  return v;
}

bool within(double v, Range range) noexcept { return std::isfinite(v) && in_range(v, range); }
std::string_view range_expectation(Range range) noexcept { return range_text(range); }
RangeBounds range_bounds(Range range) noexcept {
  constexpr double inf = std::numeric_limits<double>::infinity();
  switch (range) {
    case Range::kAny:
      return {-inf, false, inf, false};
    case Range::kPositive:
      return {0.0, false, inf, false};
    case Range::kNonNegative:
      return {0.0, true, inf, false};
    case Range::kUnit:
      return {0.0, true, 1.0, true};
    case Range::kPositiveUnit:
      return {0.0, false, 1.0, true};
  }
  return {-inf, false, inf, false};
}

int integer(const Value& value, int lo, int hi) {
  const YAML::Node& node = value.node();
  const bool unbounded = hi == std::numeric_limits<int>::max();
  const std::string expectation =
      unbounded ? "an integer >= " + std::to_string(lo)
                : "an integer in [" + std::to_string(lo) + ", " + std::to_string(hi) + "]";
  if (!node.IsScalar() || !is_numeric_tag(node.Tag())) value.fail(expectation);
  std::string_view s = node.Scalar();
  if (!is_core_integer(s)) value.fail(expectation);
  if (s.front() == '+') s.remove_prefix(1);
  int v = 0;
  const auto [end, ec] = std::from_chars(s.data(), s.data() + s.size(), v);
  if (ec == std::errc::result_out_of_range && unbounded && s.front() != '-') {
    value.fail(expectation + " and at most " + std::to_string(hi));
  }
  if (ec != std::errc() || end != s.data() + s.size() || v < lo || v > hi) {
    value.fail(expectation);
  }
  return v;
}

std::uint64_t unsigned_integer(const Value& value) {
  const YAML::Node& node = value.node();
  const std::string expectation =
      "an integer in [0, " + std::to_string(std::numeric_limits<std::uint64_t>::max()) + "]";
  if (!node.IsScalar() || !is_numeric_tag(node.Tag())) value.fail(expectation);
  std::string_view s = node.Scalar();
  if (!is_core_integer(s) || s.front() == '-') value.fail(expectation);
  if (s.front() == '+') s.remove_prefix(1);
  std::uint64_t v = 0;
  const auto [end, ec] = std::from_chars(s.data(), s.data() + s.size(), v);
  if (ec != std::errc() || end != s.data() + s.size()) value.fail(expectation);
  return v;
}

bool boolean(const Value& value) {
  const YAML::Node& node = value.node();
  // A quoted "true" is a string, as a quoted number is.
  const bool plain =
      node.IsScalar() && (is_numeric_tag(node.Tag()) || node.Tag() == "tag:yaml.org,2002:bool");
  if (plain && node.Scalar() == "true") return true;
  if (plain && node.Scalar() == "false") return false;
  value.fail("true or false");
}

std::string text(const Value& value) {
  const YAML::Node& node = value.node();
  if (node.IsNull()) return {};
  if (!node.IsScalar()) value.fail("a string");
  // YAML text is UTF-8; a string that is not could not be written back unchanged.
  const std::string& s = node.Scalar();
  for (std::size_t i = 0; i < s.size();) {
    const std::size_t length = utf8_sequence_length(std::string_view(s).substr(i));
    if (length == 0) value.fail("a string of UTF-8 text");
    i += length;
  }
  return s;
}

std::size_t choice(const Value& value, std::string_view what,
                   std::span<const std::string_view> names) {
  const YAML::Node& node = value.node();
  const std::string expectation = std::string(what) + " (" + join(names) + ")";
  if (!node.IsScalar()) value.fail(expectation);
  const std::string& s = node.Scalar();
  for (std::size_t i = 0; i < names.size(); ++i) {
    if (names[i] == s) return i;
  }
  const std::vector<std::string> candidates(names.begin(), names.end());
  value.fail(expectation, describe(node), did_you_mean(s, candidates));
}

std::string join(std::span<const std::string_view> names) {
  std::string out;
  for (std::string_view n : names) {
    if (!out.empty()) out += ", ";
    out += n;
  }
  return out;
}

}  // namespace decotune::presets::detail
