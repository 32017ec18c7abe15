#pragma once
/// \file
/// Readers of the parts several scenario kinds share: the [simulation] table, step
/// schedules, waypoint routes, angles, ship parameters and the control laws.

#include <algorithm>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "tfc/control/law_design.hpp"
#include "tfc/guidance/waypoints.hpp"
#include "tfc/io/table_writer.hpp"
#include "tfc/io/toml_reader.hpp"
#include "tfc/sim/signals.hpp"
#include "tfc/sim/simulator.hpp"
#include "tfc/systems/heading_autopilot.hpp"

namespace tfc::io {

inline sim::SimulationOptions read_simulation(TableReader t, long bandwidth = -1) {
  sim::SimulationOptions o;
  o.t_end = t.number("t_end_s", std::nullopt, 1e-9, 1e7);
  o.output_interval = t.number("output_interval_s", 0.1, 1e-6, 1e6);
  const auto method = t.string("method", "bdf", {"bdf", "adams", "rk45"});
  o.solver.method = method == "bdf" ? sim::Method::bdf : method == "adams" ? sim::Method::adams : sim::Method::rk45;
  o.solver.relative_tolerance = t.number("rtol", 1e-6, 1e-14, 1e-1);
  o.solver.absolute_tolerance = t.number("atol", 1e-8, 1e-16, 1.0);
  o.solver.max_step = t.number("max_step_s", 0.0, 0.0, 1e7);
  o.max_output_values = t.number("max_output_values", o.max_output_values, 1.0, 1e12);
  // automatic: block-diagonal where the system names blocks (the formation), sparse where
  // it declares a pattern (vehicle formations), else dense.
  const auto jacobian = t.string("jacobian", "automatic", {"automatic", "dense", "band", "block", "sparse"});
  if ((jacobian == "band" || jacobian == "block") && bandwidth < 0)
    t.fail("jacobian", nullptr, "'" + jacobian + "' is only available for formation scenarios with kinematic followers");
  if (jacobian == "dense") o.solver.jacobian = sim::Jacobian::dense;
  if (jacobian == "sparse") o.solver.jacobian = sim::Jacobian::sparse;
  if (jacobian == "band") {
    o.solver.jacobian = sim::Jacobian::band;
    o.solver.upper_bandwidth = o.solver.lower_bandwidth = bandwidth;
  }
  if (jacobian == "block") o.solver.jacobian = sim::Jacobian::block;
  // The exact engine: a formation's links, or a system linear between its events, by
  // their exact flow (tfc/formation/run_by_parts.hpp, tfc/sim/exact_simulator.hpp); the
  // system refuses it at the start of the run when it is not linear.
  // automatic: the fastest of them that runs the system exactly (summary.json says which and why).
  const auto engine = t.string("engine", "automatic", {"automatic", "monolithic", "exact", "partitioned"});
  if (engine == "partitioned" && bandwidth < 0)
    t.fail("engine", nullptr, "'partitioned' runs a formation's links apart: only for formation scenarios with kinematic followers");
  o.engine = engine == "exact"         ? sim::Engine::exact
             : engine == "partitioned" ? sim::Engine::partitioned
             : engine == "monolithic"  ? sim::Engine::monolithic
                                       : sim::Engine::automatic;
  o.threads = int(t.integer("threads", 0, 0, 1024));
  t.finish();
  return o;
}

/// The [output] table: what a run writes beside summary.json.
struct OutputOptions {
  enum class Format { csv, hdf5 };
  /// How summary.json reports a formation's links: each link, or the max and RMS over them
  /// (automatic: each link up to automatic_link_limit links, the aggregate always).
  enum class LinkMetrics { automatic, per_link, aggregate };
  static constexpr int automatic_link_limit = 10;

  Format format = Format::csv;
  /// The links (1-based) whose columns (and their followers') are written; none: all.
  std::optional<std::vector<int>> links;
  LinkMetrics link_metrics = LinkMetrics::automatic;
  /// Set by a caller that keeps the table in memory (tfc.run; never by a file): the rows go
  /// there too, and, without `write_table`, only there.
  std::shared_ptr<ColumnTable> capture;
  bool write_table = true;
};

/// `links`: the formation's link count, -1 for a kind without links.
inline OutputOptions read_output(TableReader t, int links) {
  OutputOptions o;
  o.format = t.string("format", "csv", {"csv", "hdf5"}) == "hdf5" ? OutputOptions::Format::hdf5 : OutputOptions::Format::csv;
  if (const toml::node* node = t.raw("links")) {
    if (links < 0) t.fail("links", node, "only a formation has links");
    if (node->is_string()) {
      const auto v = *node->value<std::string>();
      if (v != "all" && v != "none") t.fail("links", node, "'" + v + "' is not one of: all, none, or an array of link numbers");
      if (v == "none") o.links = std::vector<int>{};
    } else if (const toml::array* list = node->as_array()) {
      o.links = std::vector<int>{};
      for (const auto& item : *list) {
        const auto j = item.value<std::int64_t>();
        if (!j || !item.is_integer()) t.fail("links", &item, "expected whole link numbers");
        if (*j < 1 || *j > links)
          t.fail("links", &item, detail::concat("link ", *j, " is not one of the formation's links 1 to ", links));
        o.links->push_back(int(*j));
      }
    } else {
      t.fail("links", node, "expected \"all\", \"none\" or an array of link numbers");
    }
  }
  const auto detail = t.string("link_metrics", "automatic", {"automatic", "per_link", "aggregate"});
  if (detail != "automatic" && links < 0) t.fail("link_metrics", nullptr, "only a formation has links");
  o.link_metrics = detail == "per_link"    ? OutputOptions::LinkMetrics::per_link
                   : detail == "aggregate" ? OutputOptions::LinkMetrics::aggregate
                                           : OutputOptions::LinkMetrics::automatic;
  t.finish();
  return o;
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

/// A route; with `aircraft`, its altitudes too.
inline WaypointRoute read_route(TableReader t, bool aircraft = false) {
  WaypointRoute r;  // its defaults are the library's
  for (const auto& [x, y] : t.pairs("waypoints_m")) r.waypoints.push_back({x, y});
  if (r.waypoints.empty()) t.fail("waypoints_m", nullptr, "needs at least one waypoint");
  r.speed = t.number("speed_m_s", r.speed, 1e-6, 1e3);
  r.acceptance_radius = t.number("acceptance_radius_m", r.acceptance_radius, 1e-6, 1e6);
  const auto start = t.numbers("start_m", std::vector<double>{0, 0});
  if (start.size() != 2) t.fail("start_m", nullptr, "expected [x, y]");
  r.start = {start[0], start[1]};
  r.initial_heading = deg2rad(t.number("initial_heading_deg", 0.0, -360, 360));
  if (aircraft) {  // altitudes: one per waypoint
    r.start_altitude = t.number("start_altitude_m", r.start_altitude, -1e4, 1e5);
    r.altitudes = t.numbers("altitudes_m", std::vector<double>(r.waypoints.size(), r.start_altitude), -1e4, 1e5);
    if (r.altitudes.size() != r.waypoints.size())
      t.fail("altitudes_m", nullptr,
             detail::concat("needs one altitude per waypoint (", r.waypoints.size(), "), got ", r.altitudes.size()));
  }
  if (t.has("turn_radius_m")) {  // the corners rounded: a turn-rate-limited path
    r.turn_radius = t.number("turn_radius_m", std::nullopt, 1e-3, 1e7);
    std::vector<RoundedWaypoint> rounded;
    try {
      rounded = rounded_corners(r.start, r.waypoints, r.turn_radius);
    } catch (const InputError& e) {
      t.fail("turn_radius_m", t.raw("turn_radius_m"), e.what());
    }
    std::vector<Point> points;
    std::vector<double> altitudes;
    for (const auto& w : rounded) {
      points.push_back(w.at);
      if (!r.altitudes.empty()) altitudes.push_back(r.altitudes[w.source]);
    }
    r.waypoints = std::move(points);
    r.altitudes = std::move(altitudes);
  }
  t.finish();
  return r;
}

inline std::vector<double> read_degrees(TableReader& t, const std::string& key, std::optional<std::vector<double>> fallback) {
  std::vector<double> out;
  for (double v : t.numbers(key, std::move(fallback), -360, 360)) out.push_back(deg2rad(v));
  return out;
}

/// K .. T3 (the Nomoto models) and, with `mariner`, the nonlinear ship's keys.
inline void read_ship_parameters(TableReader& t, HeadingAutopilotConfig& c, bool mariner) {
  const NomotoSecondOrder defaults = NomotoSecondOrder::mariner();
  const double K = t.number("K", defaults.K, 1e-9, 1e3);
  const double T1 = t.number("T1", defaults.T1, 1e-6, 1e6), T2 = t.number("T2", defaults.T2, 1e-6, 1e6);
  const double T3 = t.number("T3", defaults.T3, 0.0, 1e6);
  c.first_order = {K, T1 + T2 - T3};
  c.second_order = {K, T1, T2, T3};
  if (!(T1 + T2 - T3 > 0)) t.fail("T3", nullptr, "T1 + T2 - T3 must be positive");
  if (mariner) {  // the nonlinear ship; K .. T3 above are its Nomoto design model
    auto& m = c.mariner;  // defaults: MarinerNonlinear's
    m.constant_terms = t.boolean("constant_terms", m.constant_terms);
    m.rudder_limit = deg2rad(t.number("servo_limit_deg", rad2deg(m.rudder_limit), 1e-3, 90));
    m.rudder_rate_limit = deg2rad(t.number("servo_rate_limit_deg_s", rad2deg(m.rudder_rate_limit), 1e-3, 1e3));
    m.rudder_time_constant = t.number("servo_time_constant_s", m.rudder_time_constant, 1e-3, 100);
  }
}

/// A law's `type`: one of the library's `builtin` names or a user's law's registered by
/// tfc::register_law (tfc/control/user_law.hpp).
inline std::string read_law_type(TableReader& t, const std::vector<std::string>& builtin) {
  auto choices = builtin;
  for (auto& name : registered_laws()) choices.push_back(std::move(name));
  return t.string("type", std::nullopt, choices);
}
/// Whether `type` (read by read_law_type) is a user's law.
inline bool is_user_law(const std::string& type, const std::vector<std::string>& builtin) {
  return std::find(builtin.begin(), builtin.end(), type) == builtin.end();
}
/// The user's law registered as `type`, made by its factory from the table's other keys
/// (numbers, or arrays of numbers); a key the factory did not read is refused by name, as
/// is whatever the factory refused.
inline UserLaw read_user_law(TableReader& t, const std::string& type) {
  std::map<std::string, std::vector<double>> values;
  for (const auto& key : t.unread_keys())
    values[key] = t.is_array(key) ? t.numbers(key, std::nullopt) : std::vector<double>{t.number(key, std::nullopt)};
  const LawParameters parameters(std::move(values));
  const auto factory = registered_law(type);
  std::optional<UserLaw> law;
  try {
    law.emplace(factory(parameters));
  } catch (const Error& e) {
    t.fail("type", nullptr, "the law '" + type + "' refused its parameters: " + e.what());
  }
  for (const auto& key : parameters.unread()) t.fail(key, nullptr, "unknown key (the law '" + type + "' reads no such key)");
  return std::move(*law);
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

}  // namespace tfc::io
