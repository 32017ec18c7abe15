#pragma once
/// \file
/// Runs any scenario kind and writes its outputs (formation_sim's one entry point).

#include "tfc/io/formation_report.hpp"
#include "tfc/io/heading_report.hpp"
#include "tfc/io/manoeuvre_report.hpp"
#include "tfc/io/nxt_report.hpp"

namespace tfc::io {

inline nlohmann::json run_scenario(const Scenario& scenario, const std::filesystem::path& dir, bool plot) {
  if (scenario.kind == "formation") return run_formation_scenario(scenario, dir, plot);
  if (scenario.kind == "nxt") return run_nxt_scenario(scenario, dir, plot);
  if (scenario.kind == "manoeuvre") return run_manoeuvre_scenario(scenario, dir, plot);
  return run_heading_scenario(scenario, dir, plot);
}

}  // namespace tfc::io
