#pragma once
/// \file
/// Runs a chapter 5 NXT scenario and reports it: the true formation error while the
/// leader moves (max, RMS), the follower's mean speed percentage then, the settling
/// after each setpoint change and after the leader stops, the time spent out of range
/// or halted, and the Bluetooth and sensor counters. --plot draws the layout of the
/// dissertation's Fig. 5.12-5.15 and the two robots' paths.

#include <cmath>

#include "tfc/io/output.hpp"
#include "tfc/io/plot.hpp"
#include "tfc/io/scenario.hpp"
#include "tfc/io/summary.hpp"
#include "tfc/sim/metrics.hpp"

namespace tfc::io {

/// Settling band of the NXT runs [m]: the ultrasonic sensor's resolution.
constexpr double nxt_settling_band_m = 0.01;

inline nlohmann::json nxt_metrics(const nxt::NxtExperiment& experiment, const sim::SimulationResult& result,
                                  double t_end) {
  const auto& c = experiment.config();
  const auto& table = result.table;
  const auto t = table.column("t"), error = table.column("error_m"), moving = table.column("leader_moving"),
             power = table.column("follower_power_pct"), truth = table.column("distance_true_m"),
             mode = table.column("follower_mode");
  double max_error = 0, sum2 = 0, power_sum = 0, moving_from = -1, moving_to = -1;
  std::size_t n = 0;
  double holding_s = 0, halted_s = 0;
  for (std::size_t i = 0; i < t.size(); ++i) {
    const double dt = i + 1 < t.size() ? t[i + 1] - t[i] : 0.0;
    holding_s += mode[i] == 1 ? dt : 0.0;
    halted_s += mode[i] == 2 ? dt : 0.0;
    if (moving[i] == 0) continue;
    if (moving_from < 0) moving_from = t[i];
    moving_to = t[i];
    max_error = std::max(max_error, std::abs(error[i]));
    sum2 += error[i] * error[i];
    power_sum += power[i];
    ++n;
  }
  // Windows in which the follower settles: from each setpoint change (the first at the
  // program's start) and from the leader's stop, to the next of those or the leader's start.
  std::vector<double> edges{c.follower_start};
  for (double ts : c.setpoints->times())
    if (ts > c.follower_start) edges.push_back(ts);
  if (c.leader.power)  // a leader without a power schedule stays at rest
    for (double tp : c.leader.power->times()) edges.push_back(tp);
  edges.push_back(t_end);
  const auto window_end = [&](double t0) {
    double end = t_end;
    for (double e : edges)
      if (e > t0 + 1e-9) end = std::min(end, e);
    return end;
  };
  nlohmann::json changes = nlohmann::json::array();
  const auto settle = [&](double t0, double from, double to) {
    const double size = std::abs(to - from);
    const auto m = sim::step_metrics(t, truth, t0, window_end(t0), from, to, size > 0 ? nxt_settling_band_m / size : 0);
    return nlohmann::json{{"t_s", t0},
                          {"from_m", from},
                          {"to_m", to},
                          {"settling_time_s", optional_number(m.settling_time)},
                          {"overshoot_m", m.overshoot_pct * size / 100}};
  };
  double previous = c.initial_distance;
  for (double t0 : edges) {
    if (t0 >= t_end || t0 < c.follower_start) continue;
    const double to = c.setpoints->value(t0);
    if (to != previous) changes.push_back(settle(t0, previous, to));
    previous = to;
  }
  nlohmann::json after_stop = nullptr;
  if (moving_to >= 0 && moving_to + 1 < t_end) {
    // From the leader's stop back into the band around the setpoint.
    const double t0 = moving_to;
    double last_outside = t0;
    const double target = c.setpoints->value(t0);
    for (std::size_t i = 0; i < t.size(); ++i)
      if (t[i] >= t0 && t[i] < window_end(t0) && std::abs(truth[i] - target) > nxt_settling_band_m) last_outside = t[i];
    after_stop = last_outside - t0;
  }
  const auto& link = experiment.bluetooth();
  return {{"leader_moving_s", n ? moving_to - moving_from : 0.0},
          {"max_abs_error_moving_m", max_error},
          {"rms_error_moving_m", n ? std::sqrt(sum2 / double(n)) : 0.0},
          {"mean_follower_power_moving_pct", n ? power_sum / double(n) : 0.0},
          {"setpoint_changes", changes},
          {"settling_after_leader_stop_s", after_stop},
          {"settling_band_m", nxt_settling_band_m},
          {"final_error_m", error.back()},
          {"holding_s", holding_s},
          {"halted_s", halted_s},
          {"ultrasonic_no_echo_readings", experiment.no_echo_readings()},
          {"bluetooth", {{"enabled", c.bluetooth.enabled},
                         {"sent", link.sent()},
                         {"lost", link.lost()},
                         {"received", link.received()}}}};
}

/// Runs a scenario of this kind into `dir` (run_scenario dispatches here).
inline nlohmann::json run_kind(const Scenario& scenario, const NxtScenario& kind, const std::filesystem::path& dir, bool plot) {
  nxt::NxtExperiment experiment(kind.experiment);
  const auto metrics = [&](const sim::SimulationResult& r) { return nxt_metrics(experiment, r, scenario.simulation.t_end); };
  const auto draw = [&](const sim::Recorder& table, OutputSet& out) {
    plot_panels(table,
                {{"distance [m]", {{"distance_true_m", "distance"}, {"distance_meas_m", "measured"}, {"distance_ref_m", "reference"}}},
                 {"error [m]", {{"error_m", "formation error"}}},
                 {"speed [%]", {{"follower_power_pct", "follower"}, {"leader_power_pct", "leader"}}},
                 {"force", {{"force", "F"}}},
                 {"wheel power difference [%]", {{"wheel_diff_pct", "left - right"}}}},
                scenario.name, out.stage("nxt.png"));
    plot_trajectories(table, {{"leader_x_m", "leader_y_m"}, {"follower_x_m", "follower_y_m"}}, {"leader", "follower"}, {},
                      scenario.name, out.stage("paths.png"));
  };
  return simulate_and_write(scenario, experiment, dir, plot, metrics, draw, {{"seed", kind.experiment.seed}});
}

}  // namespace tfc::io
