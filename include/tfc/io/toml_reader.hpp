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
      out.emplace_back(*pair->get(0)->value<double>(), *pair->get(1)->value<double>());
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

/// Parses a TOML file; a syntax error becomes a ScenarioError with file and line.
inline toml::table parse_toml_file(const std::string& path) {
  try {
    return toml::parse_file(path);
  } catch (const toml::parse_error& e) {
    throw ScenarioError(path + ":" + std::to_string(e.source().begin.line) + ": " + std::string(e.description()));
  }
}

/// Applies `key=value` overrides (dotted keys, TOML values) to a parsed table.
inline void apply_override(toml::table& root, const std::string& assignment) {
  const auto eq = assignment.find('=');
  if (eq == std::string::npos || eq == 0)
    throw ScenarioError("--set '" + assignment + "': expected key=value");
  const std::string key = assignment.substr(0, eq), text = assignment.substr(eq + 1);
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
  toml::table* table = &root;
  std::size_t start = 0;
  for (;;) {
    const auto dot = key.find('.', start);
    const std::string part = key.substr(start, dot == std::string::npos ? std::string::npos : dot - start);
    if (part.empty()) throw ScenarioError("--set '" + key + "': empty key part");
    if (dot == std::string::npos) {
      parsed.get("v")->visit([&](const auto& value) { table->insert_or_assign(part, value); });
      return;
    }
    if (!table->contains(part)) table->insert(part, toml::table{});
    table = (*table)[part].as_table();
    if (!table) throw ScenarioError("--set '" + key + "': '" + part + "' is not a table");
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
