#pragma once
/// \file
/// Scenario kind "compare" (docs/graphs.md, docs/scenarios.md): the tensegrity chain of
/// chapter 4 against second-order consensus over a graph (tfc/graph/chain_consensus.hpp)
/// on the same runs. The file is a formation scenario (its [formation] without `vehicles`,
/// [virtual_vehicle], [controller], [setpoints], [disturbance], [[events]], [network]) with
///  - [compare]: `vehicles` (the counts m to run, each its own chain of the file's theta) and
///    `cases`: "route" (the route, setpoints and disturbance), "loss" (and the file's
///    [[events]]), "network" (and the file's [network], on both designs);
///  - [consensus]: `neighbours` (k of the k-nearest graph), `kp`, `kd`, `force_limit_n`.

#include <algorithm>
#include <string>
#include <vector>

#include "tfc/graph/chain_consensus.hpp"
#include "tfc/io/formation_scenario.hpp"

namespace tfc::io {

struct CompareScenario {
  std::vector<int> vehicles;       ///< the counts m
  std::vector<std::string> cases;  ///< "route", "loss", "network"
  ChainConsensusConfig consensus;  ///< its formation: the file's, with the file's events and network
  std::vector<FormationConfig> formations;  ///< per count, as read with formation.vehicles = m

  /// The formation of count index j in case `name`: without the events but in "loss",
  /// without the network but in "network".
  FormationConfig task(std::size_t j, const std::string& name) const {
    FormationConfig f = formations[j];
    if (name != "loss") f.events.clear();
    if (name != "network") f.network.reset();
    return f;
  }
};

/// The kind's tables; root is the scenario's top level, source the file as read (the
/// formation is read again from it at every count).
inline CompareScenario read_compare_scenario(TableReader& root, const toml::table& source) {
  CompareScenario s;
  for (const char* part : {"followers", "safe_area", "gusts", "visitors", "obstacles", "safety_filter", "environment"})
    if (root.has(part))
      root.fail(part, root.raw(part),
                "the compare kind runs the chapter 4 chain against a graph on the same task; this part has no counterpart "
                "in the graph formation");
  if (source.at_path("formation.vehicles"))
    root.fail("formation", nullptr, "key 'formation.vehicles': the compare kind takes its counts from compare.vehicles");
  s.consensus.formation = read_formation_scenario(root).formation;
  if (in_space(s.consensus.formation))
    root.fail("formation", nullptr, "the compare kind runs in the plane: no phi_deg, no aircraft");
  {
    TableReader t = root.table("compare");
    for (const double m : t.numbers("vehicles", std::vector<double>{4, 20, 100}, 2, 10000)) {
      if (std::floor(m) != m) t.fail("vehicles", nullptr, tfc::detail::concat("a vehicle count is a whole number, not ", m));
      s.vehicles.push_back(int(m));
    }
    if (s.vehicles.empty()) t.fail("vehicles", nullptr, "needs at least one count");
    s.cases = t.strings("cases", std::vector<std::string>{"route", "loss", "network"}, {"route", "loss", "network"});
    if (s.cases.empty()) t.fail("cases", nullptr, "needs at least one case");
    if (std::count(s.cases.begin(), s.cases.end(), "loss") && s.consensus.formation.events.empty())
      t.fail("cases", nullptr, "the case 'loss' runs the file's [[events]]: there are none");
    if (std::count(s.cases.begin(), s.cases.end(), "network") && !s.consensus.formation.network)
      t.fail("cases", nullptr, "the case 'network' runs the file's [network]: there is none");
    t.finish();
  }
  {
    TableReader t = root.table("consensus");
    s.consensus.neighbours = int(t.integer("neighbours", 3, 1, 1000));
    s.consensus.kp = t.number("kp", 1.0, 1e-9, 1e6);
    s.consensus.kd = t.number("kd", 2.0, 1e-9, 1e6);
    if (t.has("force_limit_n")) s.consensus.force_limit = t.number("force_limit_n", std::nullopt, 1e-9, 1e9);
    t.finish();
  }
  for (const int m : s.vehicles) {
    toml::table at = source;
    apply_override(at, tfc::detail::concat("formation.vehicles=", m));
    TableReader r(at, root.file());
    s.formations.push_back(read_formation_scenario(r).formation);  // refuses an event's vehicle past m by key
  }
  return s;
}

}  // namespace tfc::io
