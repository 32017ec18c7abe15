#pragma once
/// \file
/// Runs a chapter 4 formation scenario and reports it: per link and per setpoint
/// change the first entry into the 2 % band ("reaches"), settling time, overshoot and
/// peak speed; the formation error while the disturbance acts, measured in the last
/// 25 s of each setpoint window where setpoint and stair are constant (SPEC section 4).

#include <cmath>

#include "tfc/formation/exact_run.hpp"
#include "tfc/io/output.hpp"
#include "tfc/io/plot.hpp"
#include "tfc/io/scenario.hpp"
#include "tfc/io/summary.hpp"
#include "tfc/sim/metrics.hpp"

namespace tfc::io {

/// Seconds at the end of each setpoint window over which the disturbance error is measured.
constexpr double disturbance_window_s = 25;

inline nlohmann::json formation_metrics(const Formation& formation, const sim::SimulationResult& result, double t_end) {
  const auto& c = formation.config();
  const auto& table = result.table;
  const auto t = table.column("t");
  const auto& times = c.setpoints->times();
  const auto& values = c.setpoints->values();
  nlohmann::json links = nlohmann::json::array();
  double worst_rms = 0;
  for (int j = 1; j <= formation.links(); ++j) {
    const std::string prefix = "link" + std::to_string(j);
    const auto d = table.column(prefix + "_d_m"), speed = table.column(prefix + "_speed_m_s"),
               active = table.column(prefix + "_active");
    nlohmann::json changes = nlohmann::json::array();
    double sum2 = 0, max_error = 0;
    std::size_t samples = 0;
    for (std::size_t k = 0; k < times.size(); ++k) {
      const double t0 = times[k], t1 = k + 1 < times.size() ? times[k + 1] : t_end;
      if (t0 >= t_end) break;
      const double from = k == 0 ? c.initial_distance : values[k - 1];
      const auto m = sim::step_metrics(t, d, t0, t1, from, values[k]);
      double peak = 0;
      for (std::size_t i = 0; i < t.size(); ++i) {
        if (t[i] < t0 || t[i] >= t1 || active[i] == 0) continue;
        peak = std::max(peak, std::abs(speed[i]));
        if (t[i] >= t1 - disturbance_window_s) {
          const double e = values[k] - d[i];
          sum2 += e * e;
          max_error = std::max(max_error, std::abs(e));
          ++samples;
        }
      }
      changes.push_back({{"t_s", t0},
                         {"from_m", from},
                         {"to_m", values[k]},
                         {"reached_s", optional_number(m.first_entry)},
                         {"settling_time_s", optional_number(m.settling_time)},
                         {"overshoot_pct", m.overshoot_pct},
                         {"peak_speed_m_s", peak}});
    }
    const double rms = samples ? std::sqrt(sum2 / double(samples)) : 0.0;
    // Force activity from the samples (a relay's filtered ripple between samples is not seen).
    const auto force = table.column(prefix + "_force_n");
    double variation = 0, energy = 0;
    for (std::size_t i = 1; i < t.size(); ++i) {
      variation += std::abs(force[i] - force[i - 1]);
      energy += 0.5 * (force[i] * force[i] + force[i - 1] * force[i - 1]) * (t[i] - t[i - 1]);
    }
    worst_rms = std::max(worst_rms, rms);
    links.push_back({{"link", j},
                     {"setpoint_changes", changes},
                     {"disturbance_error_rms_m", rms},
                     {"disturbance_error_max_m", max_error},
                     {"force_total_variation_n", variation},
                     {"force_energy_n2_s", energy}});
  }
  nlohmann::json m{{"links", links}, {"disturbance_error_rms_worst_m", worst_rms},
                   {"relay_switches", result.stats.switches},  // only a relay switches
                   {"waypoints_reached", formation.waypoint_times().size()}};
  if (formation.link_design()) {
    const auto& K = formation.link_design()->K;
    m["link_lqr_gain"] = {K(0), K(1), K(2)};
  }
  const double seconds = t_end - result.table.at(0, 0);
  m["relay_switches_per_s"] = double(m["relay_switches"].get<long>()) / seconds;
  return m;
}

/// Runs a scenario of this kind into `dir` (run_scenario dispatches here).
inline nlohmann::json run_kind(const Scenario& scenario, const FormationScenario& kind, const std::filesystem::path& dir, bool plot) {
  Formation formation(kind.formation);
  const auto metrics = [&](const sim::SimulationResult& r) {
    return formation_metrics(formation, r, scenario.simulation.t_end);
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
  const auto run = [&] {
    return scenario.simulation.engine == sim::Engine::exact ? simulate_exact(formation, scenario.simulation)
                                                            : sim::simulate(formation, scenario.simulation);
  };
  return run_and_write(scenario, run, dir, plot, metrics, draw,
                       {{"vehicles", kind.formation.vehicles}});
}

}  // namespace tfc::io
