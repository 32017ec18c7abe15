#pragma once
/// \file
/// Scenario files (docs/scenarios.md): the common header and [simulation] table,
/// and the chapter 3 heading/waypoint scenarios built into a HeadingAutopilot.

#include <memory>
#include <string>

#include "tfc/io/toml_reader.hpp"
#include "tfc/sim/simulator.hpp"
#include "tfc/systems/heading_autopilot.hpp"

namespace tfc::io {

struct Scenario {
  std::string file, name, description, kind;
  sim::SimulationOptions simulation;
  HeadingAutopilotConfig heading;  ///< kind heading or waypoint
  toml::table source;              ///< the table as read, overrides applied (for the summary)
};

inline sim::SimulationOptions read_simulation(TableReader t) {
  sim::SimulationOptions o;
  o.t_end = t.number("t_end_s", std::nullopt, 1e-9, 1e7);
  o.output_interval = t.number("output_interval_s", 0.1, 1e-6, 1e6);
  o.solver.method = t.string("method", "bdf", {"bdf", "adams"}) == "bdf" ? sim::Method::bdf : sim::Method::adams;
  o.solver.relative_tolerance = t.number("rtol", 1e-6, 1e-14, 1e-1);
  o.solver.absolute_tolerance = t.number("atol", 1e-8, 1e-16, 1.0);
  o.solver.max_step = t.number("max_step_s", 0.0, 0.0, 1e7);
  t.finish();
  return o;
}

inline void read_ship(TableReader t, HeadingAutopilotConfig& c, double default_rudder_deg) {
  const auto model = t.string("model", "nomoto1", {"nomoto1", "nomoto2"});
  c.model = model == "nomoto1" ? ShipModel::nomoto_first_order : ShipModel::nomoto_second_order;
  const double K = t.number("K", 0.185, 1e-9, 1e3);
  const double T1 = t.number("T1", 118.0, 1e-6, 1e6), T2 = t.number("T2", 7.8, 1e-6, 1e6);
  const double T3 = t.number("T3", 18.5, 0.0, 1e6);
  c.first_order = {K, T1 + T2 - T3};
  c.second_order = {K, T1, T2, T3};
  if (!(T1 + T2 - T3 > 0)) t.fail("T3", nullptr, "T1 + T2 - T3 must be positive");
  c.rudder_limit = deg2rad(t.number("rudder_limit_deg", default_rudder_deg, 1e-3, 90));
  t.finish();
}

inline void read_controller(TableReader t, HeadingAutopilotConfig& c) {
  const auto type = t.string("type", std::nullopt, {"smc", "pid", "lqr"});
  if (type == "smc") {
    c.controller = HeadingController::smc;
    c.surface.lambda = t.number("lambda", std::nullopt, 0.0, 1e9);
    c.surface.beta = t.number("beta", std::nullopt, 1e-12, 1e9);
    c.hysteresis = deg2rad(t.number("hysteresis_deg", 0.1, 0.0, 1e3));
  } else if (type == "pid") {
    c.controller = HeadingController::pid;
    c.pid.P = t.number("P", std::nullopt);
    c.pid.I = t.number("I", 0.0);
    c.pid.D = t.number("D", 0.0);
    c.pid.N = t.number("N", 100.0, 1e-9, 1e9);
    c.pid.anti_windup = t.boolean("anti_windup", false);
  } else {
    c.controller = HeadingController::lqr;
    const auto q = t.numbers("Q", std::nullopt, 0.0);
    c.lqr_q = Eigen::Map<const Eigen::VectorXd>(q.data(), Eigen::Index(q.size()));
    c.lqr_r = t.number("R", std::nullopt, 1e-300);
    const int need = c.model == ShipModel::nomoto_first_order ? 3 : 4;
    if (int(q.size()) != need)
      t.fail("Q", nullptr, detail::concat("needs ", need, " diagonal weights over [xi; plant states], got ", q.size()));
  }
  t.finish();
}

inline std::shared_ptr<const sim::StepSequence> read_setpoints(TableReader t) {
  const auto times = t.numbers("times_s", std::nullopt, 0.0);
  const auto values = t.numbers("heading_deg", std::nullopt, -1e4, 1e4);
  if (times.empty() || times.size() != values.size())
    t.fail("heading_deg", nullptr, "needs one value per entry of times_s");
  for (std::size_t i = 1; i < times.size(); ++i)
    if (!(times[i] > times[i - 1])) t.fail("times_s", nullptr, "times must increase");
  std::vector<double> radians;
  for (double v : values) radians.push_back(deg2rad(v));
  t.finish();
  return std::make_shared<sim::StepSequence>(times, radians);
}

inline WaypointRoute read_route(TableReader t) {
  WaypointRoute r;
  for (const auto& [x, y] : t.pairs("waypoints_m")) r.waypoints.push_back({x, y});
  if (r.waypoints.empty()) t.fail("waypoints_m", nullptr, "needs at least one waypoint");
  r.speed = t.number("speed_m_s", 1.0, 1e-6, 1e3);
  r.acceptance_radius = t.number("acceptance_radius_m", 5.0, 1e-6, 1e6);
  const auto start = t.numbers("start_m", std::vector<double>{0, 0});
  if (start.size() != 2) t.fail("start_m", nullptr, "expected [x, y]");
  r.start = {start[0], start[1]};
  r.initial_heading = deg2rad(t.number("initial_heading_deg", 0.0, -360, 360));
  t.finish();
  return r;
}

/// Reads and validates a scenario file, applying `overrides` (key=value) first.
inline Scenario read_scenario(const std::string& path, const std::vector<std::string>& overrides = {}) {
  Scenario s;
  s.file = path;
  s.source = parse_toml_file(path);
  for (const auto& o : overrides) apply_override(s.source, o);
  TableReader root(s.source, path);
  s.name = root.string("name", std::nullopt);
  s.description = root.string("description", "");
  s.kind = root.string("kind", std::nullopt, {"heading", "waypoint"});
  s.simulation = read_simulation(root.table("simulation"));
  read_ship(root.table("ship"), s.heading, s.kind == "waypoint" ? 60.0 : 45.0);
  read_controller(root.table("controller"), s.heading);
  if (s.kind == "heading") {
    s.heading.setpoints = read_setpoints(root.table("setpoints"));
  } else {
    s.heading.route = read_route(root.table("route"));
  }
  root.finish();
  return s;
}

}  // namespace tfc::io
