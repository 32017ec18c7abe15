#pragma once
/// \file
/// Runs a formation scenario and reports it: chapter 4's kinematic chain, or chapter 6's
/// vehicle followers (tfc/formation/vehicle_formation.hpp). Its metrics are taken as the
/// run goes (tfc/io/formation_metrics.hpp, tfc/io/follower_metrics.hpp), the samples of
/// the links chosen in [output] streamed to the table file, the figures of the first eight
/// links drawn.

#include <algorithm>
#include <cmath>

#include "tfc/formation/run_by_parts.hpp"
#include "tfc/io/follower_metrics.hpp"
#include "tfc/io/formation_metrics.hpp"
#include "tfc/io/network_metrics.hpp"
#include "tfc/io/safe_area_metrics.hpp"
#include "tfc/io/safety_metrics.hpp"
#include "tfc/io/separation_metrics.hpp"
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

/// A network whose links wait differently (a relay): every link's peak error against its
/// nominal delay, the delay margin marked (network.png). Nothing where all wait alike.
inline void draw_network_delays(const nlohmann::json& network, const std::string& name, OutputSet& out) {
  std::vector<double> delay, peak;
  for (const auto& l : network["links"]) {
    delay.push_back(l["nominal_delay_s"].get<double>());
    peak.push_back(std::max(l["peak_error_m"].get<double>(), 1e-9));
  }
  if (*std::max_element(delay.begin(), delay.end()) == *std::min_element(delay.begin(), delay.end())) return;
  std::vector<std::pair<double, std::string>> marks;
  if (network["link_margins"].is_object() && network["link_margins"]["delay_margin_s"].is_number())
    marks.emplace_back(network["link_margins"]["delay_margin_s"].get<double>(), "delay margin");
  plot_series(delay, {{"link's peak |d - filtered setpoint| [m]", peak}}, marks, "nominal delay of the link's samples [s]",
              "peak link error [m]", true, name + ": each link against its delay", out.stage("network.png"));
}

/// The figures of a formation run: trajectories, distances and speeds, forces; with
/// vehicle followers also their tracking errors, speeds and actuators. The first eight
/// links only, so that the figures stay readable for large m.
inline void draw_formation(const sim::Recorder& table, OutputSet& out, const Scenario& scenario,
                           const FormationScenario& kind, const std::vector<std::string>& actuators,
                           const nlohmann::json& network = nullptr) {
  if (network.is_object()) draw_network_delays(network, scenario.name, out);
  const int shown = std::min(kind.formation.vehicles - 1, 8);
  const bool vehicles = kind.follower != nullptr;
  std::vector<std::pair<std::string, std::string>> xy;
  std::vector<std::string> titles;
  for (int i = 1; i <= shown + 1; ++i) {
    xy.emplace_back("uv" + std::to_string(i) + "_x_m", "uv" + std::to_string(i) + "_y_m");
    titles.push_back(i == 1 ? "UV1 (virtual)" : "UV" + std::to_string(i));
  }
  const auto& route = kind.formation.leader.route;
  std::vector<std::pair<double, double>> marks;
  for (const auto& p : route.waypoints) marks.emplace_back(p.x, p.y);
  const bool spatial = table.has_column("uv1_z_m");
  std::vector<Outline> outlines;
  if (const auto& area = kind.formation.safe_area) {
    outlines.push_back({"safe area", {}, true});
    for (const auto& v : area->vertices()) outlines.back().points.emplace_back(v.x, v.y);
  }
  if (kind.safety)
    for (const auto& o : kind.safety->obstacles) {  // as seen from above
      Outline line{&o == &kind.safety->obstacles.front() ? "obstacles" : "", {}, false};
      if (o.polygon)
        for (const auto& v : o.vertices) line.points.emplace_back(v.x, v.y);
      else
        for (int k = 0; k <= 48; ++k)
          line.points.emplace_back(o.center.x + o.radius * std::cos(2 * pi * k / 48),
                                   o.center.y + o.radius * std::sin(2 * pi * k / 48));
      outlines.push_back(std::move(line));
    }
  plot_trajectories(table, xy, titles, marks, scenario.name + (spatial ? ", top view" : ""),
                    out.stage("trajectories.png"), "x [m]", "y [m]", true, outlines);
  if (kind.safety && !kind.safety->obstacles.empty()) {  // the obstacles' neighbourhood, from above
    double x0 = 1e300, x1 = -1e300, y0 = 1e300, y1 = -1e300;
    for (const auto& o : outlines)
      for (const auto& [x, y] : o.points) {
        x0 = std::min(x0, x), x1 = std::max(x1, x), y0 = std::min(y0, y), y1 = std::max(y1, y);
      }
    const double pad = 60;
    plot_trajectories(table, xy, titles, marks, scenario.name + ": the obstacles, from above", out.stage("obstacles.png"),
                      "x [m]", "y [m]", false, outlines, std::array<double, 4>{x0 - pad, x1 + pad, y0 - pad, y1 + pad});
  }
  if (spatial) {  // in space: also seen from the side, and in perspective
    std::vector<std::array<std::string, 3>> xyz;
    std::vector<std::pair<std::string, std::string>> side;
    std::vector<std::array<double, 3>> marks3;
    for (int i = 1; i <= shown + 1; ++i) {
      const std::string p = "uv" + std::to_string(i);
      xyz.push_back({p + "_x_m", p + "_y_m", p + "_z_m"});
      side.emplace_back(p + "_x_m", p + "_z_m");
    }
    for (std::size_t k = 0; k < route.waypoints.size(); ++k)
      marks3.push_back({route.waypoints[k].x, route.waypoints[k].y, route.altitude(k)});
    plot_trajectories_3d(table, xyz, titles, marks3, scenario.name, out.stage("trajectories_3d.png"));
    plot_trajectories(table, side, titles, {}, scenario.name + ", side view", out.stage("side_view.png"), "x [m]",
                      "altitude [m]", false);
  }
  Panel distance{"distance [m]", {}}, speed{"speed [m/s]", {}}, force{"force [N]", {}};
  for (int j = 1; j <= shown; ++j) {
    const std::string p = "link" + std::to_string(j), n = std::to_string(j);
    distance.curves.push_back({p + "_d_m", "d" + n});
    if (vehicles) distance.curves.push_back({p + "_measured_m", "measured " + n});
    speed.curves.push_back({p + "_speed_m_s", "d'" + n});
    force.curves.push_back({p + "_force_n", "F" + n});
  }
  distance.curves.push_back({"link1_setpoint_m", "setpoint"});
  plot_panels(table, {distance, speed}, scenario.name, out.stage("distance_speed.png"));
  plot_panels(table, {force, {"disturbance [N]", {{"link1_dist_n", "w"}}}}, scenario.name, out.stage("force.png"));
  if (!vehicles) return;
  Panel error{"tracking error [m]", {}}, vehicle_speed{"vehicle speed [m/s]", {}};
  std::vector<Panel> actuator_panels;
  for (const auto& a : actuators) actuator_panels.push_back({a, {}});
  for (int i = 2; i <= shown + 1; ++i) {
    const std::string p = "uv" + std::to_string(i) + "_", n = "UV" + std::to_string(i);
    error.curves.push_back({p + "error_m", n});
    vehicle_speed.curves.push_back({p + "speed_m_s", n});
    for (std::size_t a = 0; a < actuators.size(); ++a) actuator_panels[a].curves.push_back({p + actuators[a], n});
  }
  plot_panels(table, {error, vehicle_speed}, scenario.name, out.stage("tracking.png"));
  plot_panels(table, actuator_panels, scenario.name, out.stage("actuators.png"));
}

/// Runs `run()`; a start the model refuses (a vehicle outside the safe area, an obstacle
/// on a start position) is a ScenarioError naming the scenario's key.
template <typename Run>
sim::SimulationResult with_start_keys(const Scenario& scenario, Run run) {
  try {
    return run();
  } catch (const InputError& e) {
    const std::string what = e.what();
    static const std::pair<const char*, const char*> keys[] = {{"visitor", "visitors"},
                                                               {"safe area", "safe_area"},
                                                               {"obstacle", "obstacles"},
                                                               {"within the separation", "safety_filter.separation_m"},
                                                               {"closer than their sizes", "formation.initial_distance_m"}};
    for (const auto& [phrase, key] : keys)
      if (what.find(phrase) != std::string::npos) throw ScenarioError(scenario.file + ": key '" + key + "': " + what);
    throw;
  }
}

/// Runs a scenario of this kind into `dir` (run_scenario dispatches here).
inline nlohmann::json run_kind(const Scenario& scenario, const FormationScenario& kind, const std::filesystem::path& dir, bool plot) {
  const double t_end = scenario.simulation.t_end;
  const auto columns_of = [](const std::vector<std::string>& outputs) {
    std::vector<std::string> columns{"t"};
    columns.insert(columns.end(), outputs.begin(), outputs.end());
    return columns;
  };
  // The metrics are taken as the run goes: no table is kept but for the figures.
  const nlohmann::json extra{{"vehicles", kind.formation.vehicles}};
  if (kind.follower) {  // vehicles that track their tensegrity points (chapter 6)
    VehicleFormation formation(kind.vehicles());
    const auto outputs = formation.output_names();
    const auto columns = columns_of(outputs);
    FormationMetrics links(formation.reference(), columns, t_end);
    FollowerMetrics followers(formation, columns, t_end);
    SeparationMetrics separation(formation, columns);
    std::optional<SafetyMetrics> safety;
    if (formation.safety_filter()) safety.emplace(formation, columns);
    const auto metrics = [&](const sim::SimulationResult& r) {
      auto m = links.json(r.stats, t_end, scenario.output.link_metrics);
      m["followers"] = followers.json();
      m["separation"] = separation.json();
      if (kind.formation.network) m["network"] = network_json(formation.reference());
      if (kind.formation.safe_area) m["safe_area"] = safe_area_json(formation.reference());
      if (safety) m["obstacles"] = safety->json();
      return m;
    };
    const auto draw = [&](const sim::Recorder& table, OutputSet& out) {
      draw_formation(table, out, scenario, kind, formation.follower().actuator_names(),
                     network_json(formation.reference()));
    };
    // The links are independent of the vehicles, but not the vehicles of the links: the
    // pursuit feeds a relay link's chattering d' forward, so an integrator of the vehicles
    // alone must resolve every switch as the whole one does (docs/future-work.md).
    const auto run = [&](sim::SimulationOptions options) {
      const bool chosen = options.engine == sim::Engine::automatic;
      if (!chosen && options.engine != sim::Engine::monolithic)
        throw ScenarioError(scenario.file + ": key 'simulation.engine': followers with dynamics run on the engine "
                            "'monolithic' only (each follower is coupled to its parent)");
      options.on_sample = [&, write = options.on_sample](const double* row, std::size_t size) {
        links.add(row);
        followers.add(row);
        separation.add(row);
        if (safety) safety->add(row);
        write(row, size);
      };
      return with_start_keys(scenario, [&] {
        auto result = sim::simulate(formation, options);
        if (chosen)
          result.ran_on({sim::Engine::monolithic, "followers with dynamics, each coupled to its parent: CVODE on the "
                                                  "whole, its Jacobian as sparse as the formation declares"});
        return result;
      });
    };
    return run_and_write(scenario, {outputs, kept_columns(outputs, scenario.output.links), false}, run, dir, plot,
                         metrics, draw, extra);
  }
  Formation formation(kind.formation);
  const auto outputs = formation.output_names();
  FormationMetrics tracker(formation, columns_of(outputs), t_end);
  const auto metrics = [&](const sim::SimulationResult& r) {
    auto m = tracker.json(r.stats, t_end, scenario.output.link_metrics);
    if (kind.formation.network) m["network"] = network_json(formation);
    if (kind.formation.safe_area) m["safe_area"] = safe_area_json(formation);
    return m;
  };
  const auto draw = [&](const sim::Recorder& table, OutputSet& out) {
    draw_formation(table, out, scenario, kind, {}, network_json(formation));
  };
  const auto run = [&](sim::SimulationOptions options) {
    options.on_sample = [&tracker, write = options.on_sample](const double* row, std::size_t size) {
      tracker.add(row);
      write(row, size);
    };
    if (options.engine == sim::Engine::exact || options.engine == sim::Engine::partitioned) try {
        require_by_parts(formation, sim::to_string(options.engine));
      } catch (const InputError& e) {
        throw ScenarioError(scenario.file + ": key 'simulation.engine': " + e.what());
      }
    return with_start_keys(scenario, [&] { return simulate_formation(formation, options); });
  };
  return run_and_write(scenario, {outputs, kept_columns(outputs, scenario.output.links), false}, run, dir, plot, metrics,
                       draw, extra);
}

}  // namespace tfc::io
