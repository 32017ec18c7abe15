#pragma once
/// \file
/// Answer files: the metrics of a run's summary.json kept as the reference it is compared
/// against, with tolerances (the SUNDIALS practice). Drift inside the wide bands of the
/// tests then shows, and a change of the answers is a reviewed diff.
///
/// An answer file is JSON:
///   {"scenario": "...", "tolerance": {"relative": 1e-6, "absolute": 1e-9},
///    "tolerances": {"/metrics/links/0/force_tv_N": {"relative": 1e-3}},   (optional)
///    "metrics": {...}, "counts": {"switches": ..., "events": ...}}
/// Numbers agree when |run - answer| <= absolute + relative |answer|; the most specific
/// entry of "tolerances" (a JSON-pointer prefix) overrides "tolerance", which event counts
/// (switches, events, relay_switches...: is_event_count) do not take: they agree within
/// event_count_tolerance (2 %) unless "tolerances" names them. Everything else
/// (strings, booleans, nulls, array lengths, object keys) must match exactly.

#include <nlohmann/json.hpp>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "tfc/core/error.hpp"
#include "tfc/io/output.hpp"

namespace tfc::io {
/// How far a number of a run may lie from its answer: absolute + relative |answer|.
struct Tolerance {
  double relative = 1e-6;
  double absolute = 1e-9;
};

namespace detail {
using tfc::detail::concat;  // tfc::io::detail hides tfc::detail inside tfc::io

inline Tolerance tolerance_from(const nlohmann::json& j, Tolerance base) {
  if (j.contains("relative")) base.relative = j.at("relative").get<double>();
  if (j.contains("absolute")) base.absolute = j.at("absolute").get<double>();
  return base;
}

/// The tolerance of an event count (the run's switches and events, a relay's switches):
/// a relay switches at every crossing of its band, so the count follows every rounding of
/// the integrator, and another SUNDIALS, compiler or libm moves it by a few in ten thousand.
inline constexpr Tolerance event_count_tolerance{0.02, 0};
inline bool is_event_count(const std::string& path) {
  const std::string leaf = path.substr(path.rfind('/') + 1);
  for (const char* key : {"switches", "events", "root_events", "scheduled_events", "relay_switches", "relay_switches_per_s"})
    if (leaf == key) return true;
  return false;
}

inline Tolerance tolerance_at(const nlohmann::json& answer, const std::string& path) {
  const Tolerance base = is_event_count(path)               ? event_count_tolerance
                         : answer.contains("tolerance") ? tolerance_from(answer["tolerance"], {})
                                                        : Tolerance{};
  if (!answer.contains("tolerances")) return base;
  Tolerance t = base;
  std::size_t best = 0;
  for (const auto& [prefix, value] : answer["tolerances"].items()) {
    const bool matches = path.compare(0, prefix.size(), prefix) == 0 &&
                         (path.size() == prefix.size() || path[prefix.size()] == '/');
    if (matches && prefix.size() >= best) {
      best = prefix.size();
      t = tolerance_from(value, base);
    }
  }
  return t;
}

inline std::string escape_pointer(const std::string& key) {
  std::string out;
  for (char c : key) out += c == '~' ? std::string("~0") : c == '/' ? std::string("~1") : std::string(1, c);
  return out;
}

inline void compare_json(const nlohmann::json& run, const nlohmann::json& expected, const std::string& path,
                         const nlohmann::json& answer, std::vector<std::string>& out) {
  if (expected.is_number() && run.is_number()) {
    const double a = run.get<double>(), b = expected.get<double>();
    const Tolerance t = tolerance_at(answer, path);
    if (!(std::abs(a - b) <= t.absolute + t.relative * std::abs(b)))
      out.push_back(concat(path, ": ", run.dump(), " differs from the answer ", expected.dump(),
                                   " by ", std::abs(a - b), " (tolerance ", t.absolute, " + ", t.relative,
                                   " |answer|)"));
    return;
  }
  if (expected.type() != run.type()) {
    out.push_back(concat(path, ": ", run.dump(), " where the answer has ", expected.dump()));
    return;
  }
  if (expected.is_object()) {
    for (const auto& [key, value] : expected.items()) {
      const auto child = path + "/" + escape_pointer(key);
      if (!run.contains(key))
        out.push_back(child + ": missing from the run (the answer has " + value.dump() + ")");
      else
        compare_json(run[key], value, child, answer, out);
    }
    for (const auto& [key, value] : run.items())
      if (!expected.contains(key))
        out.push_back(path + "/" + escape_pointer(key) + ": new in the run (" + value.dump() +
                      "), not in the answer file");
    return;
  }
  if (expected.is_array()) {
    if (expected.size() != run.size()) {
      out.push_back(concat(path, ": ", run.size(), " entries where the answer has ", expected.size()));
      return;
    }
    for (std::size_t i = 0; i < expected.size(); ++i)
      compare_json(run[i], expected[i], path + "/" + std::to_string(i), answer, out);
    return;
  }
  if (expected != run) out.push_back(path + ": " + run.dump() + " where the answer has " + expected.dump());
}

}  // namespace detail

/// What of a summary.json an answer file keeps: the metrics and the event counts (not the
/// solver's step counts or wall time, which belong to the engine, not to the result).
inline nlohmann::json answer_of(const nlohmann::json& summary) {
  const auto& solver = summary.at("solver");
  return {{"scenario", summary.at("scenario")},
          {"metrics", summary.at("metrics")},
          {"counts", {{"switches", solver.at("switches")}, {"events", solver.at("events")}}}};
}

/// The differences between a run's summary and an answer file, one line each (empty: agree).
inline std::vector<std::string> compare_to_answer(const nlohmann::json& summary, const nlohmann::json& answer) {
  std::vector<std::string> out;
  const auto run = answer_of(summary);
  for (const char* part : {"scenario", "metrics", "counts"}) {
    if (!answer.contains(part))
      throw Error(ErrorCode::invalid_argument, std::string("answer file has no '") + part + "'");
    detail::compare_json(run[part], answer[part], std::string("/") + part, answer, out);
  }
  return out;
}

inline nlohmann::json read_answer_file(const std::filesystem::path& file) {
  std::ifstream in(file);
  if (!in) throw Error(ErrorCode::invalid_argument, "cannot open the answer file " + file.string());
  try {
    return nlohmann::json::parse(in);
  } catch (const nlohmann::json::exception& e) {
    throw Error(ErrorCode::invalid_argument, file.string() + ": not JSON: " + e.what());
  }
}

/// Writes the answer of `summary` to `file`, keeping the tolerances of the file it replaces.
inline void write_answer_file(const nlohmann::json& summary, const std::filesystem::path& file) {
  auto answer = answer_of(summary);
  nlohmann::json kept = {{"tolerance", {{"relative", Tolerance{}.relative}, {"absolute", Tolerance{}.absolute}}}};
  if (std::filesystem::exists(file)) {
    const auto old = read_answer_file(file);
    for (const char* key : {"tolerance", "tolerances"})
      if (old.contains(key)) kept[key] = old[key];
  }
  kept.update(answer);
  write_file_atomically(file, kept.dump(2) + "\n");
}

}  // namespace tfc::io
