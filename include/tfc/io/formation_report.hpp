#pragma once
/// \file
/// Runs a chapter 4 formation scenario and reports it: its metrics taken as the run goes
/// (tfc/io/formation_metrics.hpp), the samples of the links chosen in [output] streamed to
/// the table file, the figures of the first eight links.

#include <cmath>

#include "tfc/formation/run_by_parts.hpp"
#include "tfc/io/formation_metrics.hpp"
#include "tfc/io/output.hpp"
#include "tfc/io/plot.hpp"
#include "tfc/io/scenario.hpp"
#include "tfc/io/summary.hpp"
#include "tfc/sim/metrics.hpp"

namespace tfc::io {

/// The columns a run writes: the virtual vehicle's, and those of the links in `links` and
/// their followers (none given: all).
inline std::vector<std::size_t> kept_columns(const std::vector<std::string>& outputs,
                                             const std::optional<std::vector<int>>& links) {
  std::vector<std::size_t> kept;
  if (!links) return kept;  // all
  const auto chosen = [&](const std::string& name) {
    for (int j : *links) {
      const std::string link = "link" + std::to_string(j) + "_", follower = "uv" + std::to_string(j + 1) + "_";
      if (name.rfind(link, 0) == 0 || name.rfind(follower, 0) == 0) return true;
    }
    return false;
  };
  kept.push_back(0);  // t
  for (std::size_t i = 0; i < outputs.size(); ++i) {
    const auto& n = outputs[i];
    const bool per_link = n.rfind("link", 0) == 0 || (n.rfind("uv", 0) == 0 && n.rfind("uv1_", 0) != 0);
    if (!per_link || chosen(n)) kept.push_back(i + 1);
  }
  return kept;
}

/// Runs a scenario of this kind into `dir` (run_scenario dispatches here).
inline nlohmann::json run_kind(const Scenario& scenario, const FormationScenario& kind, const std::filesystem::path& dir, bool plot) {
  Formation formation(kind.formation);
  const auto outputs = formation.output_names();
  std::vector<std::string> columns{"t"};
  columns.insert(columns.end(), outputs.begin(), outputs.end());
  // The metrics are taken as the run goes: no table is kept but for the figures.
  FormationMetrics tracker(formation, columns, scenario.simulation.t_end);
  const auto metrics = [&](const sim::SimulationResult& r) {
    return tracker.json(r.stats, scenario.simulation.t_end, scenario.output.link_metrics);
  };
  const auto draw = [&](const sim::Recorder& table, OutputSet& out) {
    const int shown = std::min(formation.links(), 8);  // figures stay readable for large m
    std::vector<std::pair<std::string, std::string>> xy;
    std::vector<std::string> titles;
    for (int i = 1; i <= shown + 1; ++i) {
      xy.emplace_back("uv" + std::to_string(i) + "_x_m", "uv" + std::to_string(i) + "_y_m");
      titles.push_back(i == 1 ? "UV1 (virtual)" : "UV" + std::to_string(i));
    }
    std::vector<std::pair<double, double>> marks;
    for (const auto& p : kind.formation.leader.route.waypoints) marks.emplace_back(p.x, p.y);
    plot_trajectories(table, xy, titles, marks, scenario.name, out.stage("trajectories.png"));
    Panel distance{"distance [m]", {}}, speed{"speed [m/s]", {}}, force{"force [N]", {}};
    for (int j = 1; j <= shown; ++j) {
      const std::string p = "link" + std::to_string(j);
      distance.curves.push_back({p + "_d_m", "d" + std::to_string(j)});
      speed.curves.push_back({p + "_speed_m_s", "d'" + std::to_string(j)});
      force.curves.push_back({p + "_force_n", "F" + std::to_string(j)});
    }
    distance.curves.push_back({"link1_setpoint_m", "setpoint"});
    plot_panels(table, {distance, speed}, scenario.name, out.stage("distance_speed.png"));
    plot_panels(table, {force, {"disturbance [N]", {{"link1_dist_n", "w"}}}}, scenario.name,
                out.stage("force.png"));
  };
  const auto run = [&](sim::SimulationOptions options) {
    options.on_sample = [&tracker, write = options.on_sample](const double* row, std::size_t size) {
      tracker.add(row);
      write(row, size);
    };
    switch (options.engine) {
      case sim::Engine::exact: return simulate_exact(formation, options);
      case sim::Engine::partitioned: return simulate_partitioned(formation, options);
      default: return sim::simulate(formation, options);
    }
  };
  return run_and_write(scenario, {outputs, kept_columns(outputs, scenario.output.links), false}, run, dir, plot, metrics,
                       draw, {{"vehicles", kind.formation.vehicles}});
}

}  // namespace tfc::io
