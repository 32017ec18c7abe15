#pragma once
/// \file
/// Runs any scenario kind and writes its outputs (formation_sim's one entry point).

#include "tfc/io/formation_report.hpp"
#include "tfc/io/heading_report.hpp"
#include "tfc/io/manoeuvre_report.hpp"
#include "tfc/io/nxt_report.hpp"

namespace tfc::io {

inline nlohmann::json run_scenario(const Scenario& scenario, const std::filesystem::path& dir, bool plot) {
  return std::visit([&](const auto& system) { return run_kind(scenario, system, dir, plot); }, scenario.system);
}

}  // namespace tfc::io
