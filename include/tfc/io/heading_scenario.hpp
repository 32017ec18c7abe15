#pragma once
/// \file
/// Scenario kinds "heading" and "waypoint" (chapter 3): a ship, its autopilot's law, and
/// heading setpoints or a waypoint route (docs/scenarios.md).

#include "tfc/io/part_readers.hpp"
#include "tfc/systems/heading_autopilot.hpp"

namespace tfc::io {

struct HeadingScenario {
  HeadingAutopilotConfig autopilot;
};

inline void read_ship(TableReader t, HeadingAutopilotConfig& c, double default_rudder_deg) {
  const auto model = t.string("model", "nomoto1", {"nomoto1", "nomoto2", "mariner"});
  c.model = model == "nomoto1"   ? ShipModel::nomoto_first_order
            : model == "nomoto2" ? ShipModel::nomoto_second_order
                                 : ShipModel::mariner;
  read_ship_parameters(t, c, c.model == ShipModel::mariner);
  c.rudder_limit = deg2rad(t.number("rudder_limit_deg", default_rudder_deg, 1e-3, 90));
  t.finish();
}

inline void read_controller(TableReader t, HeadingAutopilotConfig& c) {
  const std::vector<std::string> builtin{"smc", "pid", "lqr"};
  const auto type = read_law_type(t, builtin);
  if (is_user_law(type, builtin))
    c.law = read_user_law(t, type);
  else if (type == "smc")
    c.law = read_smc(t, deg2rad(1), "_deg", c.rudder_limit, false);
  else if (type == "pid")
    c.law = read_pid(t);
  else  // the Mariner's design model is first order
    c.law = read_lqr(t, c.model == ShipModel::nomoto_second_order ? 4 : 3, "[xi; plant states]");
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

/// [ship], [controller] and [setpoints] (heading) or [route] (waypoint).
inline HeadingScenario read_heading_scenario(TableReader& root, bool waypoint) {
  HeadingScenario s;
  read_ship(root.table("ship"), s.autopilot, waypoint ? 60.0 : 45.0);
  read_controller(root.table("controller"), s.autopilot);
  if (waypoint)
    s.autopilot.route = read_route(root.table("route"));
  else
    s.autopilot.setpoints = read_setpoints(root.table("setpoints"));
  return s;
}

}  // namespace tfc::io
