#pragma once
/// \file
/// Strict reading of a TOML table: every key is declared with its type, range and
/// default; an unknown key, a wrong type, a value out of range or a missing required
/// key throws ScenarioError naming the file, the dotted key and the line.

#include <nlohmann/json.hpp>
#include <sstream>
#include <cstdint>
#include <cmath>
#include <toml++/toml.h>

#include <algorithm>
#include <cctype>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <limits>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include "tfc/core/error.hpp"

namespace tfc::io {

class TableReader {
 public:
  TableReader(const toml::table& table, std::string file, std::string prefix = "")
      : table_(table), file_(std::move(file)), prefix_(std::move(prefix)) {}

  std::string key_name(const std::string& key) const { return prefix_.empty() ? key : prefix_ + "." + key; }

  [[noreturn]] void fail(const std::string& key, const toml::node* node, const std::string& what) const {
    std::string where = file_;
    const toml::node* located = node ? node : static_cast<const toml::node*>(&table_);
    if (located->source().begin.line > 0) where += ":" + std::to_string(located->source().begin.line);
    throw ScenarioError(where + ": key '" + key_name(key) + "': " + what);
  }

  bool has(const std::string& key) const { return table_.contains(key); }
  const std::string& file() const { return file_; }
  bool is_array(const std::string& key) const { return table_.contains(key) && table_.get(key)->is_array(); }
  /// The keys not read so far, in the file's order.
  std::vector<std::string> unread_keys() const {
    std::vector<std::string> keys;
    for (const auto& [k, v] : table_)
      if (!used_.count(std::string(k.str()))) keys.emplace_back(k.str());
    return keys;
  }
  /// The node under `key` (null if absent), marked as read, for structures read by hand.
  const toml::node* raw(const std::string& key) { return take(key); }

  double number(const std::string& key, std::optional<double> fallback,
                double min = -std::numeric_limits<double>::infinity(),
                double max = std::numeric_limits<double>::infinity()) {
    const toml::node* node = take(key);
    if (!node) return require(key, fallback, "a number");
    const auto v = node->value<double>();  // accepts integers too
    if (!v || !(node->is_floating_point() || node->is_integer())) fail(key, node, "expected a number, got " + type_name(*node));
    check_range(key, node, *v, min, max);
    return *v;
  }

  /// A whole number (2 and 2.0 pass, 2.5 is refused rather than truncated).
  std::int64_t integer(const std::string& key, std::optional<std::int64_t> fallback,
                       std::int64_t min = std::numeric_limits<std::int64_t>::min(),
                       std::int64_t max = std::numeric_limits<std::int64_t>::max()) {
    const toml::node* node = take(key);
    if (!node) return require(key, fallback, "a whole number");
    const auto v = node->value<double>();
    if (!v || !(node->is_floating_point() || node->is_integer())) fail(key, node, "expected a whole number, got " + type_name(*node));
    if (!(std::floor(*v) == *v) || std::abs(*v) > 9.007199254740992e15)
      fail(key, node, detail::concat("expected a whole number, got ", *v));
    check_range(key, node, *v, double(min), double(max));
    return node->is_integer() ? *node->value<std::int64_t>() : std::int64_t(*v);
  }

  bool boolean(const std::string& key, std::optional<bool> fallback) {
    const toml::node* node = take(key);
    if (!node) return require(key, fallback, "true or false");
    if (!node->is_boolean()) fail(key, node, "expected true or false, got " + type_name(*node));
    return *node->value<bool>();
  }

  std::string string(const std::string& key, std::optional<std::string> fallback,
                     const std::vector<std::string>& choices = {}) {
    const toml::node* node = take(key);
    std::string v;
    if (!node) {
      v = require(key, fallback, "a string");
    } else {
      if (!node->is_string()) fail(key, node, "expected a string, got " + type_name(*node));
      v = *node->value<std::string>();
    }
    if (!choices.empty() && std::find(choices.begin(), choices.end(), v) == choices.end()) {
      std::string list;
      for (const auto& c : choices) list += (list.empty() ? "" : ", ") + c;
      fail(key, node, "'" + v + "' is not one of: " + list);
    }
    return v;
  }

  std::vector<double> numbers(const std::string& key, std::optional<std::vector<double>> fallback,
                              double min = -std::numeric_limits<double>::infinity(),
                              double max = std::numeric_limits<double>::infinity()) {
    const toml::node* node = take(key);
    if (!node) return require(key, fallback, "an array of numbers");
    const toml::array* array = node->as_array();
    if (!array) fail(key, node, "expected an array of numbers, got " + type_name(*node));
    std::vector<double> out;
    for (const auto& item : *array) {
      const auto v = item.value<double>();
      if (!v || !(item.is_floating_point() || item.is_integer()))
        fail(key, &item, "expected an array of numbers, found " + type_name(item));
      check_range(key, &item, *v, min, max);
      out.push_back(*v);
    }
    return out;
  }

  /// An array of strings, each one of `choices` (if any), none twice.
  std::vector<std::string> strings(const std::string& key, std::optional<std::vector<std::string>> fallback,
                                   const std::vector<std::string>& choices = {}) {
    const toml::node* node = take(key);
    if (!node) return require(key, fallback, "an array of strings");
    const toml::array* array = node->as_array();
    if (!array) fail(key, node, "expected an array of strings, got " + type_name(*node));
    std::vector<std::string> out;
    for (const auto& item : *array) {
      if (!item.is_string()) fail(key, &item, "expected an array of strings, found " + type_name(item));
      std::string v = *item.value<std::string>();
      if (!choices.empty() && std::find(choices.begin(), choices.end(), v) == choices.end()) {
        std::string list;
        for (const auto& c : choices) list += (list.empty() ? "" : ", ") + c;
        fail(key, &item, "'" + v + "' is not one of: " + list);
      }
      if (std::find(out.begin(), out.end(), v) != out.end()) fail(key, &item, "'" + v + "' is given twice");
      out.push_back(std::move(v));
    }
    return out;
  }

  /// An array of [x, y] pairs.
  std::vector<std::pair<double, double>> pairs(const std::string& key) {
    const toml::node* node = take(key);
    if (!node) fail(key, nullptr, "is required (an array of [x, y] pairs)");
    const toml::array* array = node->as_array();
    if (!array) fail(key, node, "expected an array of [x, y] pairs, got " + type_name(*node));
    std::vector<std::pair<double, double>> out;
    for (const auto& item : *array) {
      const toml::array* pair = item.as_array();
      if (!pair || pair->size() != 2 || !pair->get(0)->value<double>() || !pair->get(1)->value<double>())
        fail(key, &item, "every entry must be an [x, y] pair of numbers");
      const double x = *pair->get(0)->value<double>(), y = *pair->get(1)->value<double>();
      check_range(key, &item, x, -1e9, 1e9);
      check_range(key, &item, y, -1e9, 1e9);
      out.emplace_back(x, y);
    }
    return out;
  }

  /// An array of rows of numbers, each `min_width` to `max_width` long (points [x, y] or
  /// [x, y, z], edges [from, to] or [from, to, weight]); `what` says what a row is.
  std::vector<std::vector<double>> rows(const std::string& key, std::size_t min_width, std::size_t max_width,
                                        const std::string& what) {
    const toml::node* node = take(key);
    if (!node) fail(key, nullptr, "is required (an array of " + what + ")");
    const toml::array* array = node->as_array();
    if (!array) fail(key, node, "expected an array of " + what + ", got " + type_name(*node));
    std::vector<std::vector<double>> out;
    for (const auto& item : *array) {
      const toml::array* row = item.as_array();
      if (!row || row->size() < min_width || row->size() > max_width)
        fail(key, &item, "every entry must be " + what);
      std::vector<double> values;
      for (const auto& x : *row) {
        const auto v = x.value<double>();
        if (!v || !(x.is_floating_point() || x.is_integer())) fail(key, &item, "every entry must be " + what);
        check_range(key, &item, *v, -1e9, 1e9);
        values.push_back(*v);
      }
      out.push_back(std::move(values));
    }
    return out;
  }

  /// A sub-table, read by its own reader (absent: an empty table).
  /// An optional array of tables ([[key]]): calls each(reader) for every entry, its keys
  /// named key[i].name in errors.
  template <typename Each>
  void tables(const std::string& key, Each each) {
    const toml::node* node = take(key);
    if (!node) return;
    const toml::array* list = node->as_array();
    if (!list) fail(key, node, "expected an array of tables [[" + key + "]]");
    for (std::size_t i = 0; i < list->size(); ++i) {
      const toml::table* entry = list->get(i)->as_table();
      if (!entry) fail(key, list->get(i), "every entry must be a table");
      TableReader t(*entry, file_, key_name(key) + "[" + std::to_string(i) + "]");
      each(t);
      t.finish();
    }
  }

  TableReader table(const std::string& key) {
    const toml::node* node = take(key);
    if (node && !node->is_table()) fail(key, node, "expected a table, got " + type_name(*node));
    static const toml::table empty;
    return TableReader(node ? *node->as_table() : empty, file_, key_name(key));
  }

  /// Every key of this table must have been read.
  void finish() const {
    for (const auto& [k, v] : table_)
      if (!used_.count(std::string(k.str()))) fail(std::string(k.str()), &v, "unknown key");
  }

 private:
  const toml::node* take(const std::string& key) {
    used_.insert(key);
    return table_.get(key);
  }
  template <typename T>
  T require(const std::string& key, const std::optional<T>& fallback, const char* what) const {
    if (!fallback) fail(key, nullptr, std::string("is required (") + what + ")");
    return *fallback;
  }
  void check_range(const std::string& key, const toml::node* node, double v, double min, double max) const {
    if (!std::isfinite(v)) fail(key, node, detail::concat("value ", v, " is not a finite number"));
    if (!(v >= min && v <= max))
      fail(key, node, detail::concat("value ", v, " is out of range [", min, ", ", max, "]"));
  }
  static std::string type_name(const toml::node& n) {
    switch (n.type()) {
      case toml::node_type::string: return "a string";
      case toml::node_type::integer: return "an integer";
      case toml::node_type::floating_point: return "a number";
      case toml::node_type::boolean: return "a boolean";
      case toml::node_type::array: return "an array";
      case toml::node_type::table: return "a table";
      default: return "a date/time";
    }
  }

  const toml::table& table_;
  std::string file_, prefix_;
  std::set<std::string> used_;
};

/// What a scenario's text may hold, checked before it is parsed: a parser or a reader
/// walking a deeper or larger text would take gigabytes and minutes, or overflow its stack.
struct TomlBounds {
  static constexpr std::size_t file_bytes = 1 << 20;  ///< a scenario file: 1 MiB
  static constexpr int depth = 16;                     ///< arrays and inline tables nested
  static constexpr int key_parts = 16;                 ///< parts of one dotted key or table header
  static constexpr std::size_t array_items = 100000;   ///< entries of one array
};

/// Refuses a TOML text past TomlBounds, naming `where` and the line. A lexical pass: strings
/// and comments are skipped, brackets and braces counted, dotted keys' parts counted (a
/// run of bare words and quoted parts joined by dots; a number's point makes two parts,
/// far below the bound).
inline void check_toml_bounds(const std::string& text, const std::string& where) {
  int line = 1;
  const auto refuse = [&](const std::string& what) { throw ScenarioError(where + ":" + std::to_string(line) + ": " + what); };
  if (text.size() > TomlBounds::file_bytes)
    refuse(detail::concat("the text is ", text.size(), " bytes, more than a scenario's ", TomlBounds::file_bytes));
  std::vector<std::size_t> open;  // the entries of each array or inline table still open
  int parts = 1;
  bool in_key = false;
  const auto end_key = [&] {
    if (in_key && parts > TomlBounds::key_parts)
      refuse(detail::concat("a key of ", parts, " dotted parts, more than ", TomlBounds::key_parts));
    in_key = false;
    parts = 1;
  };
  const auto bare = [](char c) { return std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '-' || c == '+'; };
  for (std::size_t i = 0; i < text.size(); ++i) {
    const char c = text[i];
    if (c == '\n') {
      end_key();
      ++line;
    } else if (c == '#') {
      while (i + 1 < text.size() && text[i + 1] != '\n') ++i;
    } else if (c == '"' || c == '\'') {
      const bool triple = text.compare(i, 3, std::string(3, c)) == 0;
      const std::string close = triple ? std::string(3, c) : std::string(1, c);
      std::size_t j = i + close.size();
      for (; j < text.size(); ++j) {
        if (text[j] == '\n') {
          if (!triple) break;  // the parser reports it
          ++line;
        }
        if (c == '"' && text[j] == '\\') {
          ++j;
          continue;
        }
        if (text.compare(j, close.size(), close) == 0) break;
      }
      i = std::min(text.size(), j + close.size()) - 1;
      in_key = true;
    } else if (c == '.') {
      if (in_key) ++parts;
    } else if (c == '[' || c == '{') {
      end_key();
      if (!open.empty()) ++open.back();
      open.push_back(0);
      if (int(open.size()) > TomlBounds::depth)
        refuse(detail::concat("arrays and tables nested more than ", TomlBounds::depth, " deep"));
    } else if (c == ']' || c == '}') {
      end_key();
      if (!open.empty()) open.pop_back();
    } else if (c == ',' || c == '=') {
      end_key();
      if (c == ',' && !open.empty() && ++open.back() >= TomlBounds::array_items)
        refuse(detail::concat("an array of more than ", TomlBounds::array_items, " entries"));
    } else if (bare(c)) {
      in_key = true;
    } else if (c != ' ' && c != '\t' && c != '\r') {
      end_key();
    }
  }
  end_key();
}

/// Parses a TOML text that `where` names in errors (a file, or "<string>"); a syntax error
/// becomes a ScenarioError with the line, a text past TomlBounds is refused before it is parsed.
inline toml::table parse_toml_text(const std::string& text, const std::string& where) {
  check_toml_bounds(text, where);
  try {
    return toml::parse(text, where);
  } catch (const toml::parse_error& e) {
    throw ScenarioError(where + ":" + std::to_string(e.source().begin.line) + ": " + std::string(e.description()));
  }
}

/// Parses a TOML file; a syntax error becomes a ScenarioError with file and line, a text
/// past TomlBounds is refused before it is parsed.
inline toml::table parse_toml_file(const std::string& path) {
  std::error_code ec;
  const auto size = std::filesystem::file_size(path, ec);
  if (ec) throw ScenarioError(path + ": cannot read: " + ec.message());
  if (size > TomlBounds::file_bytes)
    throw ScenarioError(detail::concat(path, ": the file is ", size, " bytes, more than a scenario's ", TomlBounds::file_bytes));
  std::ifstream in(path, std::ios::binary);
  std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  if (!in && !in.eof()) throw ScenarioError(path + ": cannot read");
  return parse_toml_text(text, path);
}

/// Applies `key=value` overrides (dotted keys, TOML values) to a parsed table; a key's part
/// that is a number indexes an array (an array of tables, or of values).
inline void apply_override(toml::table& root, const std::string& assignment) {
  const auto eq = assignment.find('=');
  if (eq == std::string::npos || eq == 0)
    throw ScenarioError("--set '" + assignment + "': expected key=value");
  const std::string key = assignment.substr(0, eq), text = assignment.substr(eq + 1);
  if (key.size() > 256 || std::count(key.begin(), key.end(), '.') >= TomlBounds::key_parts)
    throw ScenarioError(detail::concat("--set '", key.substr(0, 40), key.size() > 40 ? "...'" : "'", ": a key of at most ",
                                       TomlBounds::key_parts, " parts and 256 characters"));
  check_toml_bounds("v = " + text, "--set " + key);
  toml::table parsed;
  try {
    parsed = toml::parse("v = " + text);
  } catch (const toml::parse_error&) {
    try {  // a bare word: take it as a string
      parsed = toml::parse("v = \"" + text + "\"");
    } catch (const toml::parse_error&) {
      throw ScenarioError("--set " + key + ": cannot read value '" + text + "'");
    }
  }
  // Through tables by name and arrays by index: obstacles.0.radius_m, obstacles.0.center_m.1.
  toml::node* node = &root;
  std::string above = "the file";
  std::size_t start = 0;
  for (;;) {
    const auto dot = key.find('.', start);
    const std::string part = key.substr(start, dot == std::string::npos ? std::string::npos : dot - start);
    if (part.empty()) throw ScenarioError("--set '" + key + "': empty key part");
    const bool last = dot == std::string::npos;
    if (toml::table* table = node->as_table()) {
      if (last) {
        parsed.get("v")->visit([&](const auto& value) { table->insert_or_assign(part, value); });
        return;
      }
      if (!table->contains(part)) table->insert(part, toml::table{});
      node = table->get(part);
    } else if (toml::array* array = node->as_array()) {
      const bool digits = part.size() <= 9 && part.find_first_not_of("0123456789") == std::string::npos;
      const std::size_t index = digits ? std::stoul(part) : 0;
      if (!digits || index >= array->size())
        throw ScenarioError(detail::concat("--set '", key, "': '", part, "' is not an index of '", above, "' (it has ",
                                           array->size(), " entries, from 0)"));
      if (last) {
        parsed.get("v")->visit([&](const auto& value) { array->replace(array->cbegin() + std::ptrdiff_t(index), value); });
        return;
      }
      node = array->get(index);
    } else {
      throw ScenarioError("--set '" + key + "': '" + above + "' is not a table or an array");
    }
    above = key.substr(0, last ? key.size() : dot);
    start = dot + 1;
  }
}

/// The table as JSON (the parameters of summary.json).
inline nlohmann::json to_json(const toml::table& table) {
  std::ostringstream out;
  out << toml::json_formatter{table};
  return nlohmann::json::parse(out.str());
}

}  // namespace tfc::io
