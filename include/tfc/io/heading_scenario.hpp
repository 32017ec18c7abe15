#pragma once
/// \file
/// Scenario kinds "heading" and "waypoint" (chapter 3): a ship, its autopilot's law, and
/// heading setpoints or a waypoint route (docs/scenarios.md).

#include "tfc/estimation/sensor_models.hpp"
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

/// [sensors] and [estimator]: a compass (and a yaw-rate gyro) the law reads, raw or through
/// a Kalman filter on the first-order Nomoto model.
inline HeadingSensing read_sensing(TableReader sensors, TableReader estimator) {
  HeadingSensing h;
  const auto seed = std::uint64_t(sensors.integer("seed", 1, 0));
  h.compass = compass(deg2rad(sensors.number("compass_sigma_deg", 1.0, 0, 90)), sensors.number("compass_period_s", 0.1, 1e-4, 1e3),
                      seed, deg2rad(sensors.number("compass_resolution_deg", 0.0, 0, 90)));
  if (sensors.has("gyro_sigma_deg_s")) {
    SensorSpec gyro = compass(deg2rad(sensors.number("gyro_sigma_deg_s", std::nullopt, 0, 90)),
                              sensors.number("gyro_period_s", h.compass.period, 1e-4, 1e3), seed + 1);
    gyro.name = "gyro";
    gyro.channels[0].name = "yaw rate";
    gyro.channels[0].angle = false;
    h.gyro = gyro;
  }
  sensors.finish();
  h.filter = estimator.string("type", "kalman", {"kalman", "none"}) == "kalman";
  h.process_noise = estimator.number("process_noise", h.process_noise, 0, 1e3);
  h.initial_heading_sigma = deg2rad(estimator.number("heading_sigma_deg", rad2deg(h.initial_heading_sigma), 1e-9, 180));
  h.initial_rate_sigma = deg2rad(estimator.number("rate_sigma_deg_s", rad2deg(h.initial_rate_sigma), 1e-9, 90));
  if (!h.filter && !h.gyro) sensors.fail("gyro_sigma_deg_s", nullptr, "is required with [estimator] type = \"none\" (the law reads the yaw rate)");
  estimator.finish();
  return h;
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
  if (root.has("sensors") && waypoint) root.fail("sensors", nullptr, "applies to heading setpoints, not to a route");
  if (root.has("sensors") && s.autopilot.model == ShipModel::nomoto_second_order)
    root.fail("sensors", nullptr, "needs ship.model \"nomoto1\" or \"mariner\" (the filter runs on the first-order Nomoto model)");
  if (root.has("sensors")) s.autopilot.sensing = read_sensing(root.table("sensors"), root.table("estimator"));
  else if (root.has("estimator")) root.fail("estimator", nullptr, "needs a [sensors] table (what the estimator reads)");
  return s;
}

}  // namespace tfc::io
