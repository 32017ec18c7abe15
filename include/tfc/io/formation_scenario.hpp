#pragma once
/// \file
/// Scenario kind "formation" (chapter 4): the virtual vehicle, the links' law, the
/// setpoints, the disturbance and the vehicle events; and, for chapter 6, [followers]:
/// followers that are vehicles tracking their tensegrity points (kinematic by default).

#include <optional>
#include <string>

#include "tfc/formation/formation.hpp"
#include "tfc/formation/mariner_follower.hpp"
#include "tfc/formation/aircraft_follower.hpp"
#include "tfc/formation/point_mass_follower.hpp"
#include "tfc/formation/robot_follower.hpp"
#include "tfc/formation/ship_follower.hpp"
#include "tfc/formation/vehicle_formation.hpp"
#include "tfc/io/part_readers.hpp"

namespace tfc::io {

struct FormationScenario {
  FormationConfig formation;
  /// Followers with dynamics of their own (chapter 6); null: the kinematic chain of eq. 4.1.
  std::shared_ptr<const Follower> follower;
  VehicleFormationConfig::Frame frame = VehicleFormationConfig::Frame::leader;
  std::optional<SafetyFilterConfig> safety;  ///< obstacle avoidance (vehicle followers only)
  std::optional<EnvironmentConfig> environment;  ///< the current and the wind (vehicle followers only)
  VehicleFormationConfig vehicles() const { return {formation, follower, frame, safety, environment}; }
};

/// Every default is the library's (VirtualVehicleConfig's, FixedWingKinematics's).
inline void read_virtual_vehicle(TableReader t, VirtualVehicleConfig& v) {
  if (t.string("model", "ship", {"ship", "aircraft"}) == "aircraft") {  // the 3-D formation's leader
    FixedWingKinematics plane;
    plane.bank_limit = deg2rad(t.number("bank_limit_deg", rad2deg(plane.bank_limit), 1e-3, 89.9));
    plane.flight_path_limit = deg2rad(t.number("flight_path_limit_deg", rad2deg(plane.flight_path_limit), 1e-3, 89.9));
    plane.bank_time_constant = t.number("bank_time_constant_s", plane.bank_time_constant, 1e-6, 1e4);
    plane.flight_path_time_constant = t.number("flight_path_time_constant_s", plane.flight_path_time_constant, 1e-6, 1e4);
    v.autopilot.heading_time_constant = t.number("heading_time_constant_s", v.autopilot.heading_time_constant, 1e-6, 1e4);
    v.autopilot.altitude_time_constant = t.number("altitude_time_constant_s", v.autopilot.altitude_time_constant, 1e-6, 1e4);
    v.aircraft = plane;
    v.route = read_route(t.table("route"), true);
    t.finish();
    return;
  }
  const double K = t.number("K", v.ship.K, 1e-9, 1e3);
  const double T1 = t.number("T1", v.ship.T1, 1e-6, 1e6), T2 = t.number("T2", v.ship.T2, 1e-6, 1e6);
  const double T3 = t.number("T3", v.ship.T3, 0.0, 1e6);
  v.ship = {K, T1, T2, T3};
  v.rudder_limit = deg2rad(t.number("rudder_limit_deg", rad2deg(v.rudder_limit), 1e-3, 90));
  const auto q = t.numbers("Q", std::vector<double>(v.q.data(), v.q.data() + 4), 0.0);
  if (q.size() != 4) t.fail("Q", nullptr, "needs 4 diagonal weights over [xi, psi, r, x3]");
  v.q = Eigen::Vector4d(q[0], q[1], q[2], q[3]);
  v.r = t.number("R", v.r, 1e-300);
  v.route = read_route(t.table("route"));
  t.finish();
}

inline LawSpec read_link_law(TableReader t) {
  const std::vector<std::string> builtin{"lqr", "pid", "smc"};
  const auto type = read_law_type(t, builtin);
  LawSpec law = LinkLawDefaults::lqr();
  if (is_user_law(type, builtin))
    law = read_user_law(t, type);
  else if (type == "lqr")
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

inline void read_events(TableReader& root, FormationConfig& f) {
  root.tables("events", [&](TableReader& t) {
    VehicleEvent ev;
    ev.vehicle = int(t.integer("vehicle", std::nullopt, 2, f.vehicles));
    ev.t = t.number("t_s", std::nullopt, 0.0);
    ev.rejoin = t.string("action", std::nullopt, {"fail", "rejoin"}) == "rejoin";
    f.events.push_back(ev);
  });
}

/// [safe_area]: the polygon, in space its altitude band, and where an entering vehicle
/// joins; a polygon Boost.Geometry finds invalid (self-intersecting) is refused by key.
inline SafeArea read_safe_area(TableReader t) {
  std::vector<Point> vertices;
  for (const auto& [x, y] : t.pairs("polygon_m")) vertices.push_back({x, y});
  const auto inf = std::numeric_limits<double>::infinity();
  std::vector<double> band{-inf, inf};
  if (t.has("altitude_m")) {
    band = t.numbers("altitude_m", std::nullopt);
    if (band.size() != 2 || !(band[0] < band[1])) t.fail("altitude_m", nullptr, "expected [floor, ceiling] with floor < ceiling");
  }
  const auto join = t.string("join", "end", {"end", "slot"}) == "slot" ? SafeArea::Join::slot : SafeArea::Join::end;
  const double margin = t.number("join_margin_m", 1.0, 0.0, 1e6);
  try {
    SafeArea area(vertices, band[0], band[1], join, margin);
    t.finish();
    return area;
  } catch (const InputError& e) {
    t.fail("polygon_m", nullptr, e.what());
  }
}

/// [[gusts]] (a force on one vehicle's link for a while) and [[visitors]] (vehicles that
/// start outside the chain and join on entering the safe area).
/// The most network clock ticks a second a formation run takes (each is an event).
inline constexpr double max_network_ticks = 1e5;

/// A point [x, y], or [x, y, z] where the formation moves in space.
inline Point3 read_point(TableReader& t, const std::string& key, std::optional<std::vector<double>> fallback, bool spatial) {
  const auto p = t.numbers(key, std::move(fallback), -1e9, 1e9);
  if (p.size() != 2 && p.size() != 3) t.fail(key, nullptr, "expected [x, y] or [x, y, z]");
  if (p.size() == 3 && !spatial) t.fail(key, t.raw(key), "a third coordinate, but the formation moves in a plane: give [x, y]");
  return {p[0], p[1], p.size() == 3 ? p[2] : 0.0};
}

inline void read_gusts_and_visitors(TableReader& root, FormationConfig& f) {
  root.tables("gusts", [&](TableReader& t) {
    LinkGust g;
    g.vehicle = int(t.integer("vehicle", std::nullopt, 2, f.vehicles));
    g.t = t.number("t_s", std::nullopt, 0.0);
    g.duration = t.number("duration_s", std::nullopt, 1e-9);
    g.force = t.number("force_n", std::nullopt);
    f.gusts.push_back(g);
  });
  root.tables("visitors", [&](TableReader& t) {
    Visitor v;
    v.vehicle = int(t.integer("vehicle", std::nullopt, 2, f.vehicles));
    v.position = read_point(t, "start_m", std::nullopt, in_space(f));
    v.velocity = read_point(t, "velocity_m_s", std::vector<double>{0, 0}, in_space(f));
    for (const auto& other : f.visitors)
      if (other.vehicle == v.vehicle) t.fail("vehicle", nullptr, detail::concat("vehicle ", v.vehicle, " is a visitor twice"));
    f.visitors.push_back(v);
  });
  if (!f.visitors.empty() && !f.safe_area)
    root.fail("visitors", nullptr, "visitors join on entering the safe area: give a [safe_area]");
}

/// [safety_filter] and [[obstacles]]: obstacle avoidance by a barrier filter on each
/// follower's command (tfc/guidance/safety_filter.hpp); every default is the library's.
inline SafetyFilterConfig read_safety_filter(TableReader& root, bool spatial) {
  SafetyFilterConfig c;
  {
    TableReader t = root.table("safety_filter");
    c.margin = t.number("margin_m", c.margin, 0.0, 1e6);
    c.separation = t.number("separation_m", c.separation, 0.0, 1e6);
    c.k1 = t.number("k1", c.k1, 1e-9, 1e6);
    c.k0 = t.number("k0", c.k0, 1e-9, 1e6);
    t.finish();
  }
  root.tables("obstacles", [&](TableReader& t) {
    if (t.has("polygon_m")) {
      std::vector<Point> vertices;
      for (const auto& [x, y] : t.pairs("polygon_m")) vertices.push_back({x, y});
      try {
        c.obstacles.push_back(Obstacle::polygon_of(vertices));
      } catch (const InputError& e) {
        t.fail("polygon_m", nullptr, e.what());
      }
      return;
    }
    const Point3 centre = read_point(t, "center_m", std::nullopt, spatial);
    const double r = t.number("radius_m", std::nullopt, 1e-9, 1e9);
    c.obstacles.push_back(Obstacle::circle(centre, r));
  });
  return c;
}

/// [network]: how each link's law sees its link (tfc/formation/network.hpp); every
/// default is the library's.
inline NetworkConfig read_network(TableReader t) {
  NetworkConfig n;
  const auto architecture = t.string("architecture", to_string(n.architecture), {"sensor", "broadcast", "relay"});
  n.architecture = architecture == "sensor"      ? NetworkArchitecture::sensor
                   : architecture == "broadcast" ? NetworkArchitecture::broadcast
                                                 : NetworkArchitecture::relay;
  auto& c = n.channel;
  c.period = t.number("period_s", c.period, 1e-6, 1e6);
  c.latency = t.number("latency_s", c.latency, 0.0, 1e6);
  c.jitter = t.number("jitter_s", c.jitter, 0.0, 1e6);
  c.loss_probability = t.number("loss_probability", c.loss_probability, 0.0, 1.0);
  c.burst_length = t.number("burst_length", c.burst_length, 0.0, 1e9);
  if (c.burst_length > 0 && c.burst_length < 1)
    t.fail("burst_length", nullptr, "the mean length of a loss burst is >= 1 message (0: independent losses)");
  if (c.burst_length > 0 && c.loss_probability >= 1) t.fail("loss_probability", nullptr, "bursts need a loss below 1");
  if (c.burst_length > 0 && c.loss_probability > sim::ChannelConfig::max_burst_loss(c.burst_length))
    t.fail("loss_probability", t.raw("loss_probability"),
           detail::concat(c.loss_probability, " is more than bursts of burst_length = ", c.burst_length,
                          " can lose: at most L / (L + 1) = ", sim::ChannelConfig::max_burst_loss(c.burst_length),
                          " (the Gilbert model)"));
  c.bandwidth = t.number("bandwidth_msg_s", c.bandwidth, 1e-9);
  n.own_clocks = t.string("clocks", n.own_clocks ? "own" : "shared", {"own", "shared"}) == "own";
  n.distance_noise = t.number("distance_noise_m", n.distance_noise, 0.0, 1e6);
  n.rate_noise = t.number("rate_noise_m_s", n.rate_noise, 0.0, 1e6);
  n.divergence = t.number("divergence_m", n.divergence, 1e-9);
  n.seed = std::uint64_t(t.integer("seed", std::int64_t(n.seed), 0));
  t.finish();
  return n;
}

/// [environment]: the current and the wind (docs/scenarios.md); every default is the library's.
inline EnvironmentConfig read_environment(TableReader t, bool ships_have_sway) {
  EnvironmentConfig e;
  const auto vector = [&](const std::string& key, std::size_t most) {
    const auto v = t.numbers(key, std::vector<double>{0, 0}, -1e3, 1e3);
    if (v.size() < 2 || v.size() > most)
      t.fail(key, t.raw(key), most == 2 ? "expected [east, north] in m/s" : "expected [east, north] or [east, north, up] in m/s");
    return Point3{v[0], v[1], v.size() == 3 ? v[2] : 0.0};
  };
  e.current = vector("current_m_s", 2);
  e.current_variation = t.number("current_variation_m_s", e.current_variation, 0.0, 100);
  e.current_time_constant = t.number("current_time_constant_s", e.current_time_constant, 1e-3, 1e7);
  e.wind = vector("wind_m_s", 3);
  const auto level = t.string("turbulence", "none", {"none", "light", "moderate", "severe"});
  e.turbulence = level == "light"      ? Turbulence::light
                 : level == "moderate" ? Turbulence::moderate
                 : level == "severe"   ? Turbulence::severe
                                       : Turbulence::none;
  e.turbulence_altitude = t.number("turbulence_altitude_m", e.turbulence_altitude, 1e-3, 1e5);
  e.turbulence_airspeed = t.number("turbulence_airspeed_m_s", e.turbulence_airspeed, 1e-3, 1e3);
  const auto drift = t.numbers("wave_drift_force_n", std::vector<double>{0, 0}, -1e9, 1e9);
  if (drift.size() != 2) t.fail("wave_drift_force_n", t.raw("wave_drift_force_n"), "expected [east, north] in N");
  e.wave_drift = {drift[0], drift[1], 0.0};
  e.wave_drift_variation = t.number("wave_drift_variation_n", e.wave_drift_variation, 0.0, 1e9);
  e.wave_drift_time_constant = t.number("wave_drift_time_constant_s", e.wave_drift_time_constant, 1e-3, 1e7);
  e.seed = std::uint64_t(t.integer("seed", std::int64_t(e.seed), 0));
  if ((norm(e.wave_drift) > 0 || e.wave_drift_variation > 0) && !ships_have_sway)
    t.fail(t.has("wave_drift_force_n") ? "wave_drift_force_n" : "wave_drift_variation_n", nullptr,
           "the waves' drift force needs a hull with sway and a mass: [followers] model = 'mariner'");
  t.finish();
  return e;
}

/// [followers]: the model of every follower and its tracking law's keys (docs/scenarios.md);
/// every default is the library's. The ship is the Mariner's form at its length and top speed.
inline void read_followers(TableReader t, FormationScenario& s) {
  const auto model = t.string("model", "kinematic", {"kinematic", "ship", "mariner", "robot", "point_mass", "aircraft"});
  s.frame = t.string("frame", "leader", {"leader", "parent"}) == "parent" ? VehicleFormationConfig::Frame::parent
                                                                        : VehicleFormationConfig::Frame::leader;
  const bool flies = model == "aircraft" || model == "point_mass" || model == "kinematic";
  if (!flies && s.formation.leader.aircraft)
    t.fail("model", nullptr, "an aircraft's followers fly: only 'aircraft', 'point_mass' (or 'kinematic') follow in space");
  if (!flies && !s.formation.phi.empty())
    t.fail("model", nullptr,
           "links with an elevation (phi_deg) need followers that fly: 'aircraft', 'point_mass' or 'kinematic'");
  if (model == "ship") {
    ShipFollowerConfig c;
    // The Mariner's form at the hull's length and top speed, then any constant given.
    const double length = t.number("length_m", c.hull.length, 1e-2, 1e3);
    const double top = t.number("top_speed_m_s", c.hull.surge.top_speed, 1e-3, 1e3);
    c.hull = ManoeuvringShip::mariner_form(length, top);
    auto& h = c.hull;
    h.K = t.number("K_prime", h.K, 1e-6, 1e3);
    h.T = t.number("T_prime", h.T, 1e-6, 1e3);
    h.n3 = t.number("n3_prime", h.n3, 0.0, 1e6);
    h.surge.time_constant = t.number("surge_time_constant_s", h.surge.time_constant, 1e-6, 1e6);
    h.rudder.limit = deg2rad(t.number("rudder_limit_deg", rad2deg(h.rudder.limit), 1e-3, 90));
    h.rudder.rate_limit = deg2rad(t.number("rudder_rate_limit_deg_s", rad2deg(h.rudder.rate_limit), 1e-3, 1e4));
    h.rudder.time_constant = t.number("rudder_time_constant_s", h.rudder.time_constant, 1e-6, 1e3);
    h.steerage_speed = t.number("steerage_speed_m_s", h.steerage_speed, 1e-6, 1e3);
    c.design_speed = t.number("design_speed_m_s", c.design_speed, 1e-6, 1e3);
    c.steerage_way = t.number("steerage_way_m_s", top / 3, 0.0, 1e3);
    if (!(c.steerage_way < top))
      t.fail("steerage_way_m_s", t.raw("steerage_way_m_s"),
             detail::concat(c.steerage_way, " is not below the top speed ", top, " m/s"));
    c.speed_response_time = t.number("speed_response_time_s", c.speed_response_time, 1e-6, 1e6);
    c.pursuit.approach_time = t.number("approach_time_s", c.pursuit.approach_time, 1e-6, 1e6);
    c.pursuit.integral_time = t.number("integral_time_s", 4 * c.pursuit.approach_time, 0.0, 1e7);
    c.heading_bandwidth = t.number("heading_bandwidth_rad_s", c.heading_bandwidth, 1e-6, 1e3);
    if (t.has("autopilot")) {
      TableReader a = t.table("autopilot");
      const auto type = a.string("type", std::nullopt, {"lqr", "pid"});
      c.autopilot = type == "pid" ? LawSpec(read_pid(a)) : LawSpec(read_lqr(a, 3, "[xi, psi, r]"));
      a.finish();
    }
    s.follower = std::make_shared<ShipFollower>(c);
  } else if (model == "mariner") {
    MarinerFollowerConfig c;
    c.min_speed = t.number("min_speed_m_s", c.min_speed, 1e-3, 1e3);
    c.top_speed = t.number("top_speed_m_s", c.top_speed, 1e-3, 1e3);
    if (!(c.min_speed < c.top_speed)) t.fail("top_speed_m_s", nullptr, "must exceed min_speed_m_s");
    c.surge_acceleration_limit = t.number("surge_acceleration_limit_m_s2", c.surge_acceleration_limit, 1e-9, 1e3);
    c.speed_response_time = t.number("speed_response_time_s", c.speed_response_time, 1e-6, 1e6);
    c.heading_bandwidth = t.number("heading_bandwidth_rad_s", c.heading_bandwidth, 1e-6, 1e3);
    c.pursuit.approach_time = t.number("approach_time_s", c.pursuit.approach_time, 1e-6, 1e6);
    c.pursuit.integral_time = t.number("integral_time_s", 4 * c.pursuit.approach_time, 0.0, 1e7);
    if (t.has("autopilot")) {
      TableReader a = t.table("autopilot");
      a.string("type", std::nullopt, {"pid"});  // the nonlinear ship has no Nomoto states for an LQR servo
      c.autopilot = read_pid(a);
      a.finish();
    }
    s.follower = std::make_shared<MarinerFollower>(c);
  } else if (model == "robot") {
    RobotFollowerConfig c;
    auto& d = c.drive;
    d.wheel_diameter = t.number("wheel_diameter_m", d.wheel_diameter, 1e-6, 10);
    d.track = t.number("track_m", d.track, 1e-6, 10);
    d.motor.top_speed_rpm = t.number("top_speed_rpm", d.motor.top_speed_rpm, 1e-6, 1e6);
    d.motor.time_constant = t.number("motor_time_constant_s", d.motor.time_constant, 1e-6, 1e3);
    c.heading_time_constant = t.number("heading_time_constant_s", c.heading_time_constant, 1e-6, 1e6);
    c.pursuit.approach_time = t.number("approach_time_s", c.pursuit.approach_time, 1e-6, 1e6);
    c.radius = t.number("radius_m", c.radius, 1e-6, 10);
    s.follower = std::make_shared<RobotFollower>(c);
  } else if (model == "point_mass") {
    PointMassFollowerConfig c;
    c.body.mass = t.number("mass_kg", c.body.mass, 1e-9, 1e9);
    c.body.force_limit = t.number("force_limit_n", c.body.force_limit, 1e-9, 1e12);
    c.tracking.natural_frequency = t.number("natural_frequency_rad_s", c.tracking.natural_frequency, 1e-6, 1e6);
    c.tracking.damping = t.number("damping", c.tracking.damping, 1e-6, 1e3);
    c.radius = t.number("radius_m", c.radius, 1e-6, 1e4);
    s.follower = std::make_shared<PointMassFollower>(c);
  } else if (model == "aircraft") {
    AircraftFollowerConfig c;
    auto& b = c.body;
    b.mass = t.number("mass_kg", b.mass, 1e-6, 1e6);
    b.wing_area = t.number("wing_area_m2", b.wing_area, 1e-6, 1e4);
    b.span = t.number("span_m", b.span, 1e-6, 1e3);
    b.air_density = t.number("air_density_kg_m3", b.air_density, 1e-6, 10);
    b.parasitic_drag = t.number("parasitic_drag", b.parasitic_drag, 1e-6, 10);
    b.oswald = t.number("oswald_efficiency", b.oswald, 1e-3, 1);
    b.lift_max = t.number("lift_coefficient_max", b.lift_max, 1e-3, 10);
    b.load_factor_max = t.number("load_factor_max", b.load_factor_max, 1.0 + 1e-9, 100);
    b.bank_limit = deg2rad(t.number("bank_limit_deg", rad2deg(b.bank_limit), 1e-3, 89.9));
    b.speed_max = t.number("speed_max_m_s", b.speed_max, 1e-3, 1e3);
    b.cruise_speed = t.number("cruise_speed_m_s", b.cruise_speed, 1e-3, 1e3);
    c.stall_margin = t.number("stall_margin", c.stall_margin, 1.0, 10);
    c.speed_response_time = t.number("speed_response_time_s", c.speed_response_time, 1e-6, 1e6);
    c.tracking.natural_frequency = t.number("natural_frequency_rad_s", c.tracking.natural_frequency, 1e-6, 1e6);
    c.tracking.damping = t.number("damping", c.tracking.damping, 1e-6, 1e3);
    c.radius = t.number("radius_m", b.span / 2, 1e-6, 1e4);
    c.velocity_filter_time_constant =
        t.number("velocity_filter_time_constant_s", c.velocity_filter_time_constant, 0.0, 1e3);
    try {
      s.follower = std::make_shared<AircraftFollower>(c);
    } catch (const InputError& e) {
      t.fail("model", nullptr, e.what());
    }
  }
  t.finish();
}

/// [formation], [virtual_vehicle], [controller], [setpoints], [disturbance], [[events]],
/// [network], [safe_area], [[gusts]], [[visitors]], [followers], [safety_filter], [[obstacles]].
inline FormationScenario read_formation_scenario(TableReader& root) {
  FormationScenario s;
  auto& f = s.formation;
  {
    TableReader t = root.table("formation");
    // Every default is the library's (FormationConfig's), except theta's, which it needs given.
    f.vehicles = int(t.integer("vehicles", f.vehicles, 2, 100000));  // the largest chain a run can write
    auto theta = read_degrees(t, "theta_deg", std::vector<double>{135, 225, 315});
    if (theta.empty()) t.fail("theta_deg", nullptr, "needs at least one orientation");
    for (int j = 0; j < f.vehicles - 1; ++j) f.theta.push_back(theta[std::size_t(j) % theta.size()]);
    if (t.has("phi_deg")) {  // in space: each link's elevation, repeated as theta's
      const auto phi = read_degrees(t, "phi_deg", std::nullopt);
      if (phi.empty()) t.fail("phi_deg", nullptr, "needs at least one elevation");
      for (double p : phi)
        if (std::abs(p) >= pi / 2) t.fail("phi_deg", nullptr, "an elevation must lie within (-90, 90) degrees");
      for (int j = 0; j < f.vehicles - 1; ++j) f.phi.push_back(phi[std::size_t(j) % phi.size()]);
    }
    f.initial_distance = t.number("initial_distance_m", f.initial_distance, 0.0);
    f.setpoint_time_constant = t.number("setpoint_time_constant_s", f.setpoint_time_constant, 1e-6, 1e6);
    f.orientation_time_constant = t.number("orientation_time_constant_s", f.orientation_time_constant, 1e-6, 1e6);
    f.rest_at_setpoint =
        t.string("rest_length", f.rest_at_setpoint ? "setpoint" : "zero", {"setpoint", "zero"}) == "setpoint";
    const auto& smd = f.link_dynamics;
    f.link_dynamics = {t.number("mass", smd.m, 1e-9), t.number("spring", smd.k, 0.0), t.number("damper", smd.b, 0.0)};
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
  read_events(root, f);
  if (root.has("network")) {
    f.network = read_network(root.table("network"));
    // Every clock's tick is an event of the run: past some 1e5 a second the run takes
    // millions of them and ends at the engine's event bound, blaming whatever switched last.
    const double ticks = (f.network->own_clocks ? f.vehicles - 1 : 1) / f.network->channel.period;
    if (ticks > max_network_ticks)
      root.fail("network", root.raw("network"),
                detail::concat("period_s = ", f.network->channel.period, " with ", f.vehicles - 1,
                               f.network->own_clocks ? " clocks of their own" : " vehicles on one clock", " ticks ", ticks,
                               " times a second, more than a run takes (", max_network_ticks, "): lengthen period_s"));
  }
  if (root.has("safe_area")) f.safe_area = read_safe_area(root.table("safe_area"));
  read_gusts_and_visitors(root, f);
  read_followers(root.table("followers"), s);
  if (s.follower) try {
      check_turn_envelope(f, *s.follower);
    } catch (const InputError& e) {
      const char* key = f.leader.aircraft ? "virtual_vehicle.bank_limit_deg" : "virtual_vehicle.route.turn_radius_m";
      throw ScenarioError(root.file() + ": key '" + key + "': " + e.what());
    }
  if (root.has("environment")) {
    if (!s.follower)
      root.fail("environment", nullptr, "a current or a wind moves vehicles: give [followers] a model that moves");
    s.environment = read_environment(root.table("environment"), s.follower->model() == "mariner");
  }
  if (root.has("safety_filter") || root.has("obstacles")) {
    if (!s.follower || !s.follower->commands_acceleration())
      root.fail("safety_filter", nullptr,
                "obstacle avoidance filters an acceleration command: it needs [followers] model = 'point_mass'");
    s.safety = read_safety_filter(root, in_space(f));
  }
  if (!s.follower)
    for (const auto& v : f.visitors)
      if (norm(v.velocity) > 0)
        root.fail("visitors", nullptr,
                  detail::concat("visitor ", v.vehicle, " has a velocity, but kinematic followers out of the chain stay "
                                 "where they are: give [followers] a model that moves"));
  return s;
}

}  // namespace tfc::io
