#pragma once
/// \file
/// Scenario files (docs/scenarios.md): the common header and [simulation] table, and
/// one kind of system, held as a sum type. The kind is read and dispatched here, once;
/// each kind's reader lives in its own header.

#include <nlohmann/json.hpp>

#include <iomanip>
#include <string>
#include <variant>
#include <vector>

#include "tfc/io/compare_scenario.hpp"
#include "tfc/io/formation_scenario.hpp"
#include "tfc/io/graph_scenario.hpp"
#include "tfc/io/heading_scenario.hpp"
#include "tfc/io/manoeuvre_scenario.hpp"
#include "tfc/io/nxt_scenario.hpp"

namespace tfc::io {

struct Scenario {
  using System = std::variant<HeadingScenario, FormationScenario, NxtScenario, ManoeuvreScenario, GraphScenario, CompareScenario>;

  std::string file, name, description;
  std::string kind;  ///< as written: heading, waypoint, formation, nxt, manoeuvre, graph, compare
  sim::SimulationOptions simulation;
  OutputOptions output;
  nlohmann::json parameters;  ///< the file as read, overrides applied (for the summary)
  System system;
  /// [sweep]: the key varied, its values, and the scenario at each (the file's own
  /// system is the scenario as written, checked too); empty: one run.
  std::string sweep_key;
  std::vector<double> sweep_values;
  std::vector<Scenario> sweep_runs;

  /// The system of kind K; a ScenarioError naming both kinds if it is another.
  template <typename K>
  const K& as() const {
    if (const K* k = std::get_if<K>(&system)) return *k;
    throw ScenarioError(file + ": a scenario of kind '" + kind + "' where another kind was expected");
  }
  template <typename K>
  K& as() {
    return const_cast<K&>(static_cast<const Scenario&>(*this).as<K>());
  }
};

/// The runs of one [sweep] at most: each is a whole scenario held until the sweep is done.
inline constexpr std::size_t max_sweep_runs = 1000;

/// A scenario's name names its output folder (out/NAME) and titles its figures: a name,
/// not a path.
inline void check_name(TableReader& root, const std::string& name) {
  const auto fail = [&](const std::string& what) { root.fail("name", root.raw("name"), what); };
  if (name.empty() || name == "." || name == "..") fail("'" + name + "' is not a name (it would name out/ itself or above)");
  if (name.size() > 200) fail("is longer than 200 characters");
  for (char c : name) {
    if (c == '/' || c == '\\') fail("'" + name + "' holds a path separator: a name is not a path");
    if (static_cast<unsigned char>(c) < 0x20 || c == 0x7f) fail("holds a control character");
  }
}

// Header-only by default; tfc's own programs read scenarios through tfc_scenarios
// (TFC_PRECOMPILED_SCENARIOS, src/scenarios.cpp): a unit that reads one then compiles none of
// the kinds' readers (formation_sim's unit took 116 s under the sanitizers).
#if defined(TFC_PRECOMPILED_SCENARIOS) && !defined(TFC_INSTANTIATE_SCENARIOS)
/// Reads and validates a scenario from its table (`path` names it in errors).
Scenario read_scenario_table(toml::table source, const std::string& path);
/// Reads and validates a scenario file, applying `overrides` (key=value) first.
Scenario read_scenario(const std::string& path, const std::vector<std::string>& overrides = {});
#else
#ifdef TFC_INSTANTIATE_SCENARIOS
#define TFC_SCENARIO_READER
#else
#define TFC_SCENARIO_READER inline
#endif
/// Reads and validates a scenario from its table (`path` names it in errors).
TFC_SCENARIO_READER Scenario read_scenario_table(toml::table source, const std::string& path) {
  Scenario s;
  s.file = path;
  s.parameters = to_json(source);
  TableReader root(source, path);
  if (root.has("sweep")) {  // one scenario per value of the key, each read as a file of its own
    TableReader t = root.table("sweep");
    s.sweep_key = t.string("key", std::nullopt);
    s.sweep_values = t.numbers("values", std::nullopt);
    if (s.sweep_values.empty()) t.fail("values", nullptr, "needs at least one value");
    if (s.sweep_values.size() > max_sweep_runs)
      t.fail("values", t.raw("values"),
             detail::concat(s.sweep_values.size(), " values, more than a sweep's ", max_sweep_runs,
                            " (each is a run of its own: split the study)"));
    t.finish();
    toml::table member = source;
    member.erase("sweep");
    for (double v : s.sweep_values) {
      toml::table run = member;
      apply_override(run, s.sweep_key + "=" + tfc::detail::concat(std::setprecision(15), v));
      s.sweep_runs.push_back(read_scenario_table(std::move(run), path + " [sweep " + s.sweep_key + " = " +
                                                                   tfc::detail::concat(std::setprecision(15), v) + "]"));
    }
  }
  s.name = root.string("name", std::nullopt);
  check_name(root, s.name);
  s.description = root.string("description", "");
  s.kind = root.string("kind", std::nullopt, {"heading", "waypoint", "formation", "nxt", "manoeuvre", "graph", "compare"});
  // Banded Jacobians where the system offers a bandwidth (the formation's links, when the
  // followers are kinematic: vehicles couple each follower to its parent).
  const bool kinematic = source.at_path("followers.model").value_or(std::string("kinematic")) == "kinematic";
  s.simulation =
      read_simulation(root.table("simulation"), s.kind == "formation" && kinematic ? Formation::bandwidth() : -1);
  if (s.kind == "heading" || s.kind == "waypoint")
    s.system = read_heading_scenario(root, s.kind == "waypoint");
  else if (s.kind == "formation")
    s.system = read_formation_scenario(root);
  else if (s.kind == "nxt")
    s.system = read_nxt_scenario(root);
  else if (s.kind == "manoeuvre")
    s.system = read_manoeuvre_scenario(root);
  else if (s.kind == "graph")
    s.system = read_graph_scenario(root);
  else
    s.system = read_compare_scenario(root, source);
  const auto* formation = std::get_if<FormationScenario>(&s.system);
  s.output = read_output(root.table("output"), formation ? formation->formation.vehicles - 1 : -1);
  root.finish();
  return s;
}

/// Reads and validates a scenario file, applying `overrides` (key=value) first.
TFC_SCENARIO_READER Scenario read_scenario(const std::string& path, const std::vector<std::string>& overrides = {}) {
  toml::table source = parse_toml_file(path);
  for (const auto& o : overrides) apply_override(source, o);
  return read_scenario_table(std::move(source), path);
}

#undef TFC_SCENARIO_READER
#endif

/// Reads and validates a scenario from TOML text, applying `overrides` first; `name` stands
/// for the file in errors, and the paths the text names are the working folder's (tfc.run).
inline Scenario read_scenario_text(const std::string& text, const std::string& name,
                                   const std::vector<std::string>& overrides = {}) {
  toml::table source = parse_toml_text(text, name);
  for (const auto& o : overrides) apply_override(source, o);
  return read_scenario_table(std::move(source), name);
}

}  // namespace tfc::io
