#pragma once
/// \file
/// Scenario files (docs/scenarios.md): the common header and [simulation] table,
/// and the chapter 3 heading/waypoint scenarios built into a HeadingAutopilot.

#include <memory>
#include <string>

#include "tfc/formation/formation.hpp"
#include "tfc/io/toml_reader.hpp"
#include "tfc/nxt/experiment.hpp"
#include "tfc/sim/simulator.hpp"
#include "tfc/systems/heading_autopilot.hpp"
#include "tfc/systems/manoeuvre_trial.hpp"

namespace tfc::io {

struct Scenario {
  std::string file, name, description, kind;
  sim::SimulationOptions simulation;
  HeadingAutopilotConfig heading;  ///< kind heading or waypoint
  FormationConfig formation;       ///< kind formation
  nxt::NxtExperimentConfig nxt;    ///< kind nxt
  ManoeuvreConfig manoeuvre;       ///< kind manoeuvre
  toml::table source;              ///< the table as read, overrides applied (for the summary)
};

inline sim::SimulationOptions read_simulation(TableReader t, long bandwidth = -1) {
  sim::SimulationOptions o;
  o.t_end = t.number("t_end_s", std::nullopt, 1e-9, 1e7);
  o.output_interval = t.number("output_interval_s", 0.1, 1e-6, 1e6);
  o.solver.method = t.string("method", "bdf", {"bdf", "adams"}) == "bdf" ? sim::Method::bdf : sim::Method::adams;
  o.solver.relative_tolerance = t.number("rtol", 1e-6, 1e-14, 1e-1);
  o.solver.absolute_tolerance = t.number("atol", 1e-8, 1e-16, 1.0);
  o.solver.max_step = t.number("max_step_s", 0.0, 0.0, 1e7);
  o.max_output_values = t.number("max_output_values", o.max_output_values, 1.0, 1e12);
  // Banded Jacobians where the system offers a bandwidth (the formation's links).
  const bool band = t.string("jacobian", bandwidth >= 0 ? "band" : "dense", {"dense", "band"}) == "band";
  if (band && bandwidth < 0) t.fail("jacobian", nullptr, "'band' is only available for formation scenarios");
  if (band) {
    o.solver.jacobian = sim::Jacobian::band;
    o.solver.upper_bandwidth = o.solver.lower_bandwidth = bandwidth;
  }
  t.finish();
  return o;
}

/// K .. T3 (the Nomoto models) and, with `mariner`, the nonlinear ship's keys.
inline void read_ship_parameters(TableReader& t, HeadingAutopilotConfig& c, bool mariner) {
  const double K = t.number("K", 0.185, 1e-9, 1e3);
  const double T1 = t.number("T1", 118.0, 1e-6, 1e6), T2 = t.number("T2", 7.8, 1e-6, 1e6);
  const double T3 = t.number("T3", 18.5, 0.0, 1e6);
  c.first_order = {K, T1 + T2 - T3};
  c.second_order = {K, T1, T2, T3};
  if (!(T1 + T2 - T3 > 0)) t.fail("T3", nullptr, "T1 + T2 - T3 must be positive");
  if (mariner) {  // the nonlinear ship; K .. T3 above are its Nomoto design model
    c.mariner.constant_terms = t.boolean("constant_terms", true);
    c.mariner.rudder_limit = deg2rad(t.number("servo_limit_deg", 40.0, 1e-3, 90));
    c.mariner.rudder_rate_limit = deg2rad(t.number("servo_rate_limit_deg_s", 5.0, 1e-3, 1e3));
    c.mariner.rudder_time_constant = t.number("servo_time_constant_s", 1.0, 1e-3, 100);
  }
}

inline void read_ship(TableReader t, HeadingAutopilotConfig& c, double default_rudder_deg) {
  const auto model = t.string("model", "nomoto1", {"nomoto1", "nomoto2", "mariner"});
  c.model = model == "nomoto1"   ? ShipModel::nomoto_first_order
            : model == "nomoto2" ? ShipModel::nomoto_second_order
                                 : ShipModel::mariner;
  read_ship_parameters(t, c, c.model == ShipModel::mariner);
  c.rudder_limit = deg2rad(t.number("rudder_limit_deg", default_rudder_deg, 1e-3, 90));
  t.finish();
}

inline void read_manoeuvre(TableReader& root, Scenario& s) {
  {
    TableReader t = root.table("ship");
    HeadingAutopilotConfig ships;
    read_ship_parameters(t, ships, true);
    t.finish();
    s.manoeuvre.first_order = ships.first_order;
    s.manoeuvre.second_order = ships.second_order;
    s.manoeuvre.mariner = ships.mariner;
  }
  TableReader t = root.table("manoeuvre");
  s.manoeuvre.kind = t.string("type", std::nullopt, {"step", "zigzag"}) == "step" ? Manoeuvre::step : Manoeuvre::zigzag;
  s.manoeuvre.rudder = deg2rad(t.number("rudder_deg", std::nullopt, -90, 90));
  if (s.manoeuvre.kind == Manoeuvre::zigzag) s.manoeuvre.trigger = deg2rad(t.number("trigger_deg", std::nullopt, 1e-3, 180));
  t.finish();
}

inline Pid read_pid(TableReader& t) {
  Pid pid(t.number("P", std::nullopt), t.number("I", 0.0), t.number("D", 0.0), t.number("N", 100.0, 1e-9, 1e9));
  pid.anti_windup = t.boolean("anti_windup", false);
  return pid;
}

/// Q (and R) of an LQR servo with `states` diagonal weights over [xi; plant states].
inline LqrServoWeights read_lqr(TableReader& t, std::size_t states, const char* over) {
  const auto q = t.numbers("Q", std::nullopt, 0.0);
  if (q.size() != states) t.fail("Q", nullptr, detail::concat("needs ", states, " diagonal weights over ", over));
  LqrServoWeights w;
  w.q = Eigen::Map<const Eigen::VectorXd>(q.data(), Eigen::Index(q.size()));
  w.r = t.number("R", std::nullopt, 1e-300);
  w.anti_windup = t.boolean("anti_windup", false);
  return w;
}

/// A relay's hysteresis: a located relay needs a band (h = 0 would switch endlessly).
inline double read_hysteresis(TableReader& t, const std::string& key, double fallback, double scale) {
  const double h = t.number(key, fallback, 0.0, 1e6);
  if (!(h > 0)) t.fail(key, nullptr, "must be > 0: a relay without hysteresis switches endlessly at one instant (Zeno)");
  return h * scale;
}

/// The sliding-mode laws; `scale` converts the file's S units (degrees for a ship),
/// `amplitude` is the output bound (the actuator's, set again by the host).
inline LawSpec read_smc(TableReader& t, double scale, const std::string& unit, double amplitude, bool filtered) {
  const SlidingSurface surface{t.number("lambda", std::nullopt, 0.0, 1e9), t.number("beta", std::nullopt, 1e-12, 1e9)};
  const auto variant = t.string("variant", "relay", {"relay", "boundary_layer", "super_twisting"});
  if (variant == "boundary_layer")
    return BoundaryLayerSmc(surface, amplitude, scale * t.number("layer" + unit, SmcDefaults::boundary_layer, 1e-9, 1e6));
  const double h = read_hysteresis(t, "hysteresis" + unit, SmcDefaults::hysteresis, scale);
  if (variant == "super_twisting") {
    const double k1 = t.number("k1", std::nullopt, 0.0, 1e9), k2 = t.number("k2", std::nullopt, 0.0, 1e9);
    return SuperTwistingSmc(surface, k1, k2, amplitude, h);
  }
  std::optional<SecondOrderFilter> filter;
  if (filtered)
    filter = SecondOrderFilter{t.number("filter_wn_rad_s", SmcDefaults::filter_wn, 1e-6, 1e6),
                               t.number("filter_zeta", SmcDefaults::filter_zeta, 1e-3, 10)};
  return RelaySmc(surface, amplitude, h, filter);
}

inline void read_controller(TableReader t, HeadingAutopilotConfig& c) {
  const auto type = t.string("type", std::nullopt, {"smc", "pid", "lqr"});
  if (type == "smc")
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

inline std::vector<double> read_degrees(TableReader& t, const std::string& key, std::optional<std::vector<double>> fallback) {
  std::vector<double> out;
  for (double v : t.numbers(key, std::move(fallback), -360, 360)) out.push_back(deg2rad(v));
  return out;
}

inline void read_virtual_vehicle(TableReader t, VirtualVehicleConfig& v) {
  const double K = t.number("K", 0.185, 1e-9, 1e3);
  const double T1 = t.number("T1", 118.0, 1e-6, 1e6), T2 = t.number("T2", 7.8, 1e-6, 1e6);
  const double T3 = t.number("T3", 18.5, 0.0, 1e6);
  v.ship = {K, T1, T2, T3};
  v.rudder_limit = deg2rad(t.number("rudder_limit_deg", 45.0, 1e-3, 90));
  const auto q = t.numbers("Q", std::vector<double>{3, 1000, 1, 1}, 0.0);
  if (q.size() != 4) t.fail("Q", nullptr, "needs 4 diagonal weights over [xi, psi, r, x3]");
  v.q = Eigen::Vector4d(q[0], q[1], q[2], q[3]);
  v.r = t.number("R", 100.0, 1e-300);
  v.route = read_route(t.table("route"));
  t.finish();
}

inline LawSpec read_link_law(TableReader t) {
  const auto type = t.string("type", std::nullopt, {"lqr", "pid", "smc"});
  LawSpec law = LinkLawDefaults::lqr();
  if (type == "lqr")
    law = read_lqr(t, 3, "[xi, d, d']");
  else if (type == "pid")
    law = read_pid(t);
  else  // relay_amplitude_n: the force bound of every variant
    law = read_smc(t, 1.0, "", t.number("relay_amplitude_n", LinkLawDefaults::relay_amplitude, 1e-9, 1e12), true);
  t.finish();
  return law;
}

inline sim::SignalPtr read_disturbance(TableReader t) {
  const bool enabled = t.boolean("enabled", true);
  const double amplitude = t.number("pulse_amplitude_n", 2.0);
  const double period = t.number("pulse_period_s", 100.0, 1e-6);
  const double width = t.number("pulse_width_s", 3.0, 1e-9);
  if (!(width < period)) t.fail("pulse_width_s", nullptr, "must be shorter than pulse_period_s");
  const auto stair = t.numbers("stair_values_n", std::vector<double>{0, -1, -2, -3, -2, -1});
  if (stair.empty()) t.fail("stair_values_n", nullptr, "needs at least one value");
  const double step = t.number("stair_step_s", 50.0, 1e-6);
  t.finish();
  if (!enabled) return nullptr;
  return std::make_shared<sim::SignalSum>(std::vector<sim::SignalPtr>{
      std::make_shared<sim::PulseTrain>(amplitude, period, width), std::make_shared<sim::RepeatingStair>(stair, step)});
}

inline std::shared_ptr<const sim::StepSequence> read_schedule(TableReader& t, const std::string& times_key,
                                                              const std::string& values_key, double min, double max) {
  const auto times = t.numbers(times_key, std::nullopt, 0.0);
  const auto values = t.numbers(values_key, std::nullopt, min, max);
  if (times.empty() || times.size() != values.size())
    t.fail(values_key, nullptr, detail::concat("needs one value per entry of ", times_key));
  for (std::size_t i = 1; i < times.size(); ++i)
    if (!(times[i] > times[i - 1])) t.fail(times_key, nullptr, "times must increase");
  return std::make_shared<sim::StepSequence>(times, values);
}

inline void read_events(TableReader& root, FormationConfig& f, const std::string& file) {
  const toml::node* node = root.raw("events");
  if (!node) return;
  const toml::array* events = node->as_array();
  if (!events) root.fail("events", node, "expected an array of tables [[events]]");
  for (std::size_t i = 0; i < events->size(); ++i) {
    const toml::table* e = events->get(i)->as_table();
    if (!e) root.fail("events", events->get(i), "every entry must be a table");
    TableReader t(*e, file, "events[" + std::to_string(i) + "]");
    VehicleEvent ev;
    ev.vehicle = int(t.integer("vehicle", std::nullopt, 2, f.vehicles));
    ev.t = t.number("t_s", std::nullopt, 0.0);
    ev.rejoin = t.string("action", std::nullopt, {"fail", "rejoin"}) == "rejoin";
    t.finish();
    f.events.push_back(ev);
  }
}

inline void read_formation(TableReader& root, Scenario& s) {
  auto& f = s.formation;
  {
    TableReader t = root.table("formation");
    f.vehicles = int(t.integer("vehicles", 4, 2, 1000000));
    auto theta = read_degrees(t, "theta_deg", std::vector<double>{135, 225, 315});
    if (theta.empty()) t.fail("theta_deg", nullptr, "needs at least one orientation");
    for (int j = 0; j < f.vehicles - 1; ++j) f.theta.push_back(theta[std::size_t(j) % theta.size()]);
    f.initial_distance = t.number("initial_distance_m", 0.0, 0.0);
    f.setpoint_time_constant = t.number("setpoint_time_constant_s", 1.0, 1e-6, 1e6);
    f.orientation_time_constant = t.number("orientation_time_constant_s", FormationConfig::default_orientation_time_constant, 1e-6, 1e6);
    f.rest_at_setpoint = t.string("rest_length", "setpoint", {"setpoint", "zero"}) == "setpoint";
    f.link_dynamics = {t.number("mass", 1.0, 1e-9), t.number("spring", 1.0, 0.0), t.number("damper", 1.0, 0.0)};
    t.finish();
  }
  read_virtual_vehicle(root.table("virtual_vehicle"), f.leader);
  f.link_law = read_link_law(root.table("controller"));
  {
    TableReader t = root.table("setpoints");
    f.setpoints = read_schedule(t, "times_s", "distance_m", 0.0, 1e6);
    t.finish();
  }
  f.disturbance = read_disturbance(root.table("disturbance"));
  read_events(root, f, s.file);
}

inline void read_drive(TableReader& t, DifferentialDrive& d) {
  d.wheel_diameter = t.number("wheel_diameter_m", 0.056, 1e-3, 1.0);
  d.track = t.number("track_m", 0.12, 1e-3, 2.0);
  d.motor.top_speed_rpm = t.number("top_speed_rpm", 170.0, 1.0, 1e4);
  d.motor.time_constant = t.number("motor_time_constant_s", 0.1, 1e-4, 10.0);
  d.left_efficiency = t.number("left_efficiency", 1.0, 0.0, 2.0);
  d.right_efficiency = t.number("right_efficiency", 1.0, 0.0, 2.0);
}

inline void read_nxt_controller(TableReader t, nxt::FollowerProgramConfig& f) {
  const auto type = t.string("type", std::nullopt, {"lqr", "pid"});
  if (type == "lqr") {
    if (t.has("Q") && t.has("K")) t.fail("K", t.raw("K"), "give either K or Q and R, not both");
    if (t.has("Q")) {  // design it, or take the program's gains as the dissertation gives them
      const auto q = t.numbers("Q", std::nullopt, 0.0);
      if (q.size() != 3) t.fail("Q", nullptr, "needs 3 diagonal weights over [xi, d, d']");
      f.law = LqrServoLaw::from(lqr_servo(f.smd.A(), f.smd.B(), Eigen::RowVector2d(1, 0),
                                          Eigen::Matrix3d(Eigen::Vector3d(q[0], q[1], q[2]).asDiagonal()),
                                          Eigen::Matrix<double, 1, 1>::Constant(t.number("R", std::nullopt, 1e-300))));
    } else {
      const auto k = t.numbers("K", std::vector<double>{-0.8165, 5.2837, 12.3504});
      if (k.size() != 3 || k[0] == 0) t.fail("K", nullptr, "needs [Ki, Kd, Kv] over [xi, d, d'] with Ki != 0");
      LqrServoLaw lqr;
      lqr.Ki = k[0];
      lqr.Kx = (Eigen::RowVectorXd(2) << k[1], k[2]).finished();
      f.law = lqr;
    }
  } else {
    f.law = read_pid(t);
  }
  t.finish();
}

inline void read_nxt(TableReader& root, Scenario& s) {
  auto& c = s.nxt;
  c.seed = std::uint64_t(root.integer("seed", 1, 0, std::int64_t(9007199254740992)));
  {
    TableReader t = root.table("protocol");
    c.initial_distance = t.number("initial_distance_m", 0.5, 0.0, 2.5);
    c.follower_start = t.number("follower_start_s", 10.0, 0.0);
    t.finish();
  }
  {
    TableReader t = root.table("setpoints");
    c.setpoints = read_schedule(t, "times_s", "distance_m", 0.0, 2.5);
    t.finish();
  }
  {
    TableReader t = root.table("leader");
    read_drive(t, c.leader_drive);
    c.leader.power = read_schedule(t, "power_times_s", "power_pct", -100, 100);
    c.leader.period = t.number("period_s", 0.01, 1e-4, 1.0);
    c.leader.heading_gain = t.number("heading_gain_pct_per_rad", 100.0, 0.0, 1e4);
    c.rear_offset = t.number("rear_offset_m", 0.1, 0.0, 1.0);
    t.finish();
  }
  auto& f = c.follower;
  {
    TableReader t = root.table("follower");
    read_drive(t, c.follower_drive);
    f.period = t.number("period_s", 0.005, 1e-4, 1.0);
    f.speed_gain = t.number("speed_gain_pct_per_m_s", -100 / c.follower_drive.top_speed(), -1e6, 1e6);
    f.rate_limit = t.number("rate_limit_pct_per_s", 100.0, 1e-6, 1e6);
    f.power_limit = t.number("power_limit_pct", 60.0, 1e-3, 100.0);
    f.stop_beyond_cm = int(t.integer("stop_beyond_cm", 100, 0, 255));
    f.halt_below_cm = int(t.integer("halt_below_cm", 20, 0, 255));
    if (!(f.halt_below_cm < f.stop_beyond_cm)) t.fail("halt_below_cm", nullptr, "must be below stop_beyond_cm");
    f.steering_gain = t.number("steering_gain_pct_per_rad", 40.0, -1e4, 1e4);
    f.setpoint_time_constant = t.number("setpoint_time_constant_s", 0.0, 0.0, 1e3);
    f.rest_at_setpoint = t.string("rest_length", "setpoint", {"setpoint", "zero"}) == "setpoint";
    f.smd = {t.number("mass", 1.0, 1e-9), t.number("spring", 1.0, 0.0), t.number("damper", 1.0, 0.0)};
    c.head_offset = t.number("head_offset_m", 0.05, 0.0, 1.0);
    {
      TableReader h = t.table("head");
      f.head_pid.P = h.number("P", 0.5);
      f.head_pid.I = h.number("I", 0.0);
      f.head_pid.D = h.number("D", 0.02);
      f.head_pid.N = h.number("N", 50.0, 1e-9, 1e9);
      c.head_motor.top_speed_rpm = h.number("top_speed_rpm", 170.0, 1.0, 1e4);
      c.head_motor.time_constant = h.number("motor_time_constant_s", 0.05, 1e-4, 10.0);
      h.finish();
    }
    t.finish();
  }
  read_nxt_controller(root.table("controller"), f);
  {
    TableReader t = root.table("ultrasonic");
    c.ultrasonic.cone_half_angle = deg2rad(t.number("cone_half_angle_deg", 15.0, 0.1, 90.0));
    c.ultrasonic.noise_sigma_cm = t.number("noise_sigma_cm", 0.5, 0.0, 100.0);
    c.ultrasonic.update_interval = t.number("update_interval_s", 0.03, 1e-4, 10.0);
    t.finish();
  }
  {
    TableReader t = root.table("light");
    c.light.ambient_pct = t.number("ambient_pct", 10.0, 0.0, 100.0);
    c.light.source_pct = t.number("source_pct", 40.0, 0.0, 1e4);
    c.light.reference_distance = t.number("reference_distance_m", 0.4, 1e-3, 10.0);
    c.light.axis_offset = deg2rad(t.number("axis_offset_deg", 20.0, 0.0, 90.0));
    c.light.wall_angle = deg2rad(t.number("wall_angle_deg", 5.0, 0.0, 90.0));
    c.light.lobe_exponent = t.number("lobe_exponent", 2.0, 0.0, 100.0);
    t.finish();
  }
  {
    TableReader t = root.table("bluetooth");
    c.bluetooth.enabled = t.boolean("enabled", true);
    c.bluetooth.period = t.number("period_s", 0.1, 1e-3, 100.0);
    c.bluetooth.latency = t.number("latency_s", 0.03, 0.0, 100.0);
    c.bluetooth.loss_probability = t.number("loss_probability", 0.0, 0.0, 1.0);
    c.bluetooth.lost_after = t.number("lost_after_s", sim::never, 0.0);
    t.finish();
  }
  if (const toml::node* node = root.raw("obstacles")) {
    const toml::array* list = node->as_array();
    if (!list) root.fail("obstacles", node, "expected an array of tables [[obstacles]]");
    for (std::size_t i = 0; i < list->size(); ++i) {
      const toml::table* o = list->get(i)->as_table();
      if (!o) root.fail("obstacles", list->get(i), "every entry must be a table");
      TableReader t(*o, s.file, "obstacles[" + std::to_string(i) + "]");
      c.obstacles.push_back({{t.number("x_m", std::nullopt), t.number("y_m", std::nullopt)}, t.number("radius_m", 0.0, 0.0)});
      t.finish();
    }
  }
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
  s.kind = root.string("kind", std::nullopt, {"heading", "waypoint", "formation", "nxt", "manoeuvre"});
  if (s.kind == "manoeuvre") {
    s.simulation = read_simulation(root.table("simulation"));
    read_manoeuvre(root, s);
    root.finish();
    return s;
  }
  if (s.kind == "nxt") {
    s.simulation = read_simulation(root.table("simulation"));
    read_nxt(root, s);
    root.finish();
    return s;
  }
  if (s.kind == "formation") {
    s.simulation = read_simulation(root.table("simulation"), Formation::bandwidth());
    read_formation(root, s);
    root.finish();
    return s;
  }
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
