#pragma once
/// \file
/// The scenarios of a folder with their one-line descriptions (formation_sim --list).

#include <algorithm>
#include <filesystem>
#include <string>
#include <vector>

#include "tfc/io/toml_reader.hpp"

namespace tfc::io {

struct ScenarioEntry {
  std::string file, description;
};

/// Where a program finds the shipped scenarios: share/tfc/scenarios beside the
/// installed program (<prefix>/bin/../share/tfc/scenarios), else `fallback` (the
/// checkout, for a program run from its build folder).
inline std::filesystem::path default_scenario_dir(const std::filesystem::path& fallback) {
  std::error_code ec;
  const auto program = std::filesystem::read_symlink("/proc/self/exe", ec);
  if (!ec) {
    const auto installed = program.parent_path().parent_path() / "share" / "tfc" / "scenarios";
    if (std::filesystem::is_directory(installed, ec)) return installed;
  }
  return fallback;
}

inline std::vector<ScenarioEntry> list_scenarios(const std::filesystem::path& dir) {
  std::vector<ScenarioEntry> out;
  std::error_code ec;
  for (const auto& entry : std::filesystem::directory_iterator(dir, ec)) {
    if (entry.path().extension() != ".toml") continue;
    std::string description;
    try {
      description = parse_toml_file(entry.path().string())["description"].value_or(std::string());
    } catch (const Error& e) {
      description = std::string("(unreadable: ") + e.what() + ")";
    }
    out.push_back({entry.path().string(), description});
  }
  if (ec) throw Error(ErrorCode::invalid_argument, "cannot list " + dir.string() + ": " + ec.message());
  std::sort(out.begin(), out.end(), [](const auto& a, const auto& b) { return a.file < b.file; });
  return out;
}

}  // namespace tfc::io
