#pragma once
/// \file
/// Runs any scenario kind and writes its outputs (formation_sim's one entry point).
///
/// Header-only by default. tfc's own programs compile it once (CMake target tfc_scenarios,
/// src/scenarios.cpp, which defines TFC_PRECOMPILED_SCENARIOS for its users): their units
/// see only the declaration, instead of instantiating every kind's run, engine and writers
/// again (each such unit took 45-65 s to compile, 100-130 s under the sanitizers).

#if defined(TFC_PRECOMPILED_SCENARIOS) && !defined(TFC_INSTANTIATE_SCENARIOS)
#include <filesystem>

#include "tfc/io/scenario.hpp"
#else
#include "tfc/formation/formation_dot.hpp"
#include "tfc/io/compare_report.hpp"
#include "tfc/io/formation_report.hpp"
#include "tfc/io/graph_report.hpp"
#include "tfc/io/heading_report.hpp"
#include "tfc/io/manoeuvre_report.hpp"
#include "tfc/io/nxt_report.hpp"
#include "tfc/io/sweep_report.hpp"
#endif

namespace tfc::io {

/// Runs `scenario` into `dir` (its CSV or HDF5 table, summary.json, figures if `plot`; a
/// sweep's runs in folders of their own) and returns its summary.
#if defined(TFC_PRECOMPILED_SCENARIOS) && !defined(TFC_INSTANTIATE_SCENARIOS)
nlohmann::json run_scenario(const Scenario& scenario, const std::filesystem::path& dir, bool plot);
#else
#ifndef TFC_INSTANTIATE_SCENARIOS
inline
#endif
nlohmann::json run_scenario(const Scenario& scenario, const std::filesystem::path& dir, bool plot) {
  if (!scenario.sweep_runs.empty())
    return run_sweep(scenario, dir, plot, [&](const Scenario& run, const std::filesystem::path& folder) {
      return run_scenario(run, folder, plot);
    });
  return std::visit([&](const auto& system) { return run_kind(scenario, system, dir, plot); }, scenario.system);
}
#endif

/// A formation scenario's parts as Graphviz DOT text, its chain laid out as at t = 0
/// (tfc/formation/formation_dot.hpp; formation_sim --dot). Throws ScenarioError for a
/// scenario of another kind.
#if defined(TFC_PRECOMPILED_SCENARIOS) && !defined(TFC_INSTANTIATE_SCENARIOS)
std::string scenario_dot(const Scenario& scenario);
#else
#ifndef TFC_INSTANTIATE_SCENARIOS
inline
#endif
std::string scenario_dot(const Scenario& scenario) {
  const auto* kind = std::get_if<FormationScenario>(&scenario.system);
  if (!kind)
    throw ScenarioError(scenario.file + ": --dot draws a formation (kind = \"formation\"); this scenario is another kind");
  Formation formation(kind->formation);
  std::vector<double> x(formation.state_size());
  formation.initial_state(x.data());
  return to_dot(formation, scenario.name, kind->follower ? kind->follower->model() : "");
}
#endif

}  // namespace tfc::io
