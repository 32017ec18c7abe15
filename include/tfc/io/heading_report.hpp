#pragma once
/// \file
/// Runs a chapter 3 scenario and reports it: timeseries.csv, summary.json (metrics
/// and solver statistics) and, on request, the figures.

#include "tfc/io/output.hpp"
#include "tfc/io/summary.hpp"
#include "tfc/io/plot.hpp"
#include "tfc/io/scenario.hpp"
#include "tfc/sim/metrics.hpp"

namespace tfc::io {

/// Seconds at the end of each setpoint window over which the steady-state error is taken.
constexpr double steady_window_s = 20;

/// Metrics of a heading/waypoint run, as written to summary.json.
inline nlohmann::json heading_metrics(const HeadingAutopilot& system, const sim::SimulationResult& result,
                                      double t_end) {
  const auto& c = system.config();
  const auto& table = result.table;
  const auto t = table.column("t"), psi = table.column("psi_deg"), delta = table.column("delta_deg");
  nlohmann::json m;
  double max_rudder = 0;
  for (double d : delta) max_rudder = std::max(max_rudder, std::abs(d));
  m["max_abs_rudder_deg"] = max_rudder;
  m["rudder_limit_deg"] = rad2deg(c.rudder_limit);
  m["relay_switches"] = result.stats.switches;  // only a relay switches
  // Rudder activity. A relay command changes only by its located switches (2 U each),
  // which samples would miss; a continuous command's variation is taken from the samples.
  const auto sampled_variation = [](const std::vector<double>& y) {
    double tv = 0;
    for (std::size_t i = 1; i < y.size(); ++i) tv += std::abs(y[i] - y[i - 1]);
    return tv;
  };
  const double command_tv = system.law().get<RelaySmc>()
                                ? 2 * rad2deg(c.rudder_limit) * double(result.stats.switches)
                                : sampled_variation(delta);
  m["rudder_command_total_variation_deg"] = command_tv;
  double energy = 0;  // integral of the commanded rudder squared (exact for a relay: |delta| = U)
  for (std::size_t i = 1; i < t.size(); ++i) energy += 0.5 * (delta[i] * delta[i] + delta[i - 1] * delta[i - 1]) * (t[i] - t[i - 1]);
  m["rudder_energy_deg2_s"] = energy;
  if (c.model == ShipModel::mariner) {
    const auto rudder = table.column("rudder_deg"), speed = table.column("speed_m_s");
    m["rudder_total_variation_deg"] = sampled_variation(rudder);  // the servo is rate limited: continuous
    double max_actual = 0, min_speed = speed.front();
    for (double d : rudder) max_actual = std::max(max_actual, std::abs(d));
    for (double v : speed) min_speed = std::min(min_speed, v);
    m["max_abs_rudder_actual_deg"] = max_actual;
    m["min_speed_m_s"] = min_speed;
  } else {
    m["rudder_total_variation_deg"] = command_tv;
  }
  if (c.setpoints) {
    nlohmann::json steps = nlohmann::json::array();
    const auto& times = c.setpoints->times();
    const auto& values = c.setpoints->values();
    for (std::size_t k = 1; k < times.size(); ++k) {
      const double window_end = k + 1 < times.size() ? times[k + 1] : t_end;
      const auto s = sim::step_metrics(t, psi, times[k], window_end, rad2deg(values[k - 1]), rad2deg(values[k]));
      double residual = 0;  // the largest error in the window's last steady_window_s
      for (std::size_t i = 0; i < t.size(); ++i)
        if (t[i] >= window_end - steady_window_s && t[i] < window_end)
          residual = std::max(residual, std::abs(psi[i] - rad2deg(values[k])));
      steps.push_back({{"t_step_s", times[k]},
                       {"steady_state_error_deg", residual},
                       {"from_deg", s.from},
                       {"to_deg", s.to},
                       {"settling_time_s", optional_number(s.settling_time)},
                       {"first_entry_s", optional_number(s.first_entry)},
                       {"overshoot_pct", s.overshoot_pct}});
    }
    m["steps"] = steps;
  }
  if (c.route) {
    nlohmann::json wps = nlohmann::json::array();
    const auto& reached = system.waypoint_times();
    for (std::size_t i = 0; i < c.route->waypoints.size(); ++i)
      wps.push_back({{"index", i},
                     {"x_m", c.route->waypoints[i].x},
                     {"y_m", c.route->waypoints[i].y},
                     {"reached_s", i < reached.size() ? nlohmann::json(reached[i]) : nlohmann::json(nullptr)}});
    m["waypoints"] = wps;
    m["all_waypoints_reached"] = reached.size() == c.route->waypoints.size();
  }
  if (c.sensing) {  // what the law read against the truth
    const auto seen = table.column("psi_seen_deg"), r = table.column("r_deg_s"), r_seen = table.column("r_seen_deg_s");
    double square = 0, worst = 0, rate_square = 0;
    for (std::size_t i = 0; i < t.size(); ++i) {
      const double e = rad2deg(wrap_angle(deg2rad(seen[i] - psi[i])));
      square += e * e, worst = std::max(worst, std::abs(e));
      rate_square += std::pow(r_seen[i] - r[i], 2);
    }
    nlohmann::json e{{"filter", c.sensing->filter ? "kalman" : "none"},
                     {"compass_sigma_deg", rad2deg(c.sensing->compass.channels[0].sigma)},
                     {"heading_error_rms_deg", std::sqrt(square / double(t.size()))},
                     {"heading_error_max_deg", worst},
                     {"rate_error_rms_deg_s", std::sqrt(rate_square / double(t.size()))}};
    if (c.sensing->filter) {  // the innovations' normalised squares, each tick's once (a row shows the last tick's)
      const auto nis = table.column("nis"), dof = table.column("nis_dof");
      double sum = 0, rows = 0, count = 0;
      for (std::size_t i = 1; i < t.size(); ++i)
        if (dof[i] > 0) sum += nis[i], rows += dof[i], count += 1;
      e["nis_mean_per_row"] = rows > 0 ? sum / rows : 0.0;
      e["updates"] = count;
    }
    m["estimation"] = e;
  }
  if (system.design()) {
    const auto& K = system.design()->K;
    m["lqr_gain"] = std::vector<double>(K.data(), K.data() + K.size());
  }
  return m;
}

/// Runs the scenario, writes DIR/timeseries.csv, DIR/summary.json and (plot) PNGs.
/// All files appear together or not at all. Returns the summary.
/// Runs a scenario of this kind into `dir` (run_scenario dispatches here).
inline nlohmann::json run_kind(const Scenario& scenario, const HeadingScenario& heading, const std::filesystem::path& dir, bool plot) {
  HeadingAutopilot system(heading.autopilot);
  const auto metrics = [&](const sim::SimulationResult& r) {
    return heading_metrics(system, r, scenario.simulation.t_end);
  };
  const auto draw = [&](const sim::Recorder& table, OutputSet& out) {
    const std::string title = scenario.name;
    std::vector<Panel> panels{{"heading [deg]", {{"psi_deg", "psi"}, {"psi_ref_deg", "psi ref"}}},
                              {"rudder [deg]", {{"delta_deg", "delta"}}},
                              {"yaw rate [deg/s]", {{"r_deg_s", "r"}}}};
    if (heading.autopilot.model == ShipModel::mariner) panels[1].curves.push_back({"rudder_deg", "delta (servo)"});
    if (heading.autopilot.sensing) {
      panels[0].curves.push_back({"psi_seen_deg", heading.autopilot.sensing->filter ? "psi estimated" : "psi read"});
      panels[2].curves.push_back({"r_seen_deg_s", heading.autopilot.sensing->filter ? "r estimated" : "r read"});
    }
    plot_panels(table, panels, title, out.stage("heading.png"));
    if (heading.autopilot.route) {
      std::vector<std::pair<double, double>> marks;
      for (const auto& p : heading.autopilot.route->waypoints) marks.emplace_back(p.x, p.y);
      plot_trajectories(table, {{"x_m", "y_m"}}, {"ship"}, marks, title, out.stage("trajectory.png"));
    }
  };
  return simulate_and_write(scenario, system, dir, plot, metrics, draw);
}

}  // namespace tfc::io
