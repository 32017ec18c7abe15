#pragma once
/// \file
/// Runs a manoeuvre scenario on the four ship models side by side and reports, per
/// model: the yaw rate and speed at the end, the steady yaw-rate gain (step), the
/// tactical diameter and advance (a turn past 180 deg), and the zig-zag's first and
/// second overshoots and period; with the other models' deviation from the nonlinear ship.

#include <cmath>

#include "tfc/io/output.hpp"
#include "tfc/io/plot.hpp"
#include "tfc/io/scenario.hpp"
#include "tfc/io/summary.hpp"

namespace tfc::io {

inline nlohmann::json manoeuvre_metrics(const ManoeuvreTrial& trial, const sim::SimulationResult& result) {
  const auto& c = trial.config();
  const auto& table = result.table;
  const auto t = table.column("t");
  nlohmann::json ships = nlohmann::json::object();
  for (const char* name : ManoeuvreTrial::names) {
    const std::string p = name;
    const auto psi = table.column(p + "_psi_deg"), r = table.column(p + "_r_deg_s"), x = table.column(p + "_x_m"),
               y = table.column(p + "_y_m"), speed = table.column(p + "_speed_m_s");
    nlohmann::json m{{"final_yaw_rate_deg_s", r.back()}, {"final_speed_m_s", speed.back()}};
    if (c.kind == Manoeuvre::step) {
      m["yaw_rate_gain_1_s"] = r.back() / rad2deg(c.rudder);
      nlohmann::json tactical = nullptr, advance = nullptr;
      for (std::size_t i = 0; i < t.size(); ++i) {
        if (advance.is_null() && std::abs(psi[i]) >= 90) advance = x[i];
        if (tactical.is_null() && std::abs(psi[i]) >= 180) tactical = std::abs(y[i]);
      }
      m["advance_m"] = advance;
      m["tactical_diameter_m"] = tactical;
    } else {
      // Swings between reversals: the first overshoot beyond +trigger, the second beyond -trigger.
      const double trigger = rad2deg(c.trigger);
      double first = 0, second = 0;
      int phase = 0;  // 0: towards +trigger, 1: first swing, 2: second swing, 3: done
      std::vector<double> reversals;
      for (std::size_t i = 0; i < t.size(); ++i) {
        if (phase == 0 && psi[i] >= trigger) phase = 1, reversals.push_back(t[i]);
        else if (phase == 1 && psi[i] <= -trigger) phase = 2, reversals.push_back(t[i]);
        else if (phase == 2 && psi[i] >= trigger) phase = 3, reversals.push_back(t[i]);
        if (phase == 1) first = std::max(first, psi[i] - trigger);
        if (phase == 2) second = std::max(second, -trigger - psi[i]);
      }
      m["first_overshoot_deg"] = phase >= 2 ? nlohmann::json(first) : nlohmann::json(nullptr);
      m["second_overshoot_deg"] = phase >= 3 ? nlohmann::json(second) : nlohmann::json(nullptr);
      m["period_s"] = reversals.size() == 3 ? nlohmann::json(reversals[2] - reversals[0]) : nlohmann::json(nullptr);
    }
    ships[p] = m;
  }
  // How far each linear model is from the nonlinear ship, in % of the nonlinear value.
  nlohmann::json deviation = nlohmann::json::object();
  for (const char* linear : {"nomoto1", "nomoto2", "norrbin"}) {
    nlohmann::json d = nlohmann::json::object();
    for (const auto& [key, value] : ships["mariner"].items())
      if (value.is_number() && ships[linear][key].is_number() && value.get<double>() != 0)
        d[key] = 100 * (ships[linear][key].get<double>() - value.get<double>()) / std::abs(value.get<double>());
    deviation[linear] = d;
  }
  return {{"ships", ships}, {"deviation_from_mariner_pct", deviation}, {"rudder_reversals", result.stats.switches}};
}

/// Runs a scenario of this kind into `dir` (run_scenario dispatches here).
inline nlohmann::json run_kind(const Scenario& scenario, const ManoeuvreScenario& kind, const std::filesystem::path& dir, bool plot) {
  ManoeuvreTrial trial(kind.trial);
  const auto metrics = [&](const sim::SimulationResult& r) { return manoeuvre_metrics(trial, r); };
  const auto draw = [&](const sim::Recorder& table, OutputSet& out) {
    Panel heading{"heading [deg]", {}}, rate{"yaw rate [deg/s]", {}}, rudder{"rudder [deg]", {}};
    const auto& titles = ManoeuvreTrial::titles;
    std::vector<std::pair<std::string, std::string>> xy;
    for (std::size_t k = 0; k < titles.size(); ++k) {
      const std::string p = ManoeuvreTrial::names[k];
      heading.curves.push_back({p + "_psi_deg", titles[k]});
      rate.curves.push_back({p + "_r_deg_s", titles[k]});
      rudder.curves.push_back({p + "_rudder_deg", titles[k]});
      xy.emplace_back(p + "_x_m", p + "_y_m");
    }
    plot_panels(table, {heading, rate, rudder}, scenario.name, out.stage("manoeuvre.png"));
    plot_trajectories(table, xy, {titles.begin(), titles.end()}, {}, scenario.name, out.stage("tracks.png"));
  };
  return simulate_and_write(scenario, trial, dir, plot, metrics, draw);
}

}  // namespace tfc::io
