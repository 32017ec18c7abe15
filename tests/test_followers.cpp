// Chapter 6, followers with dynamics of their own (tfc/formation/vehicle_formation.hpp),
// through their scenarios: ideally fast followers give back the kinematic chain; ships
// keep up with LQR and PID links and cannot with the SMC's; the nonlinear Mariner; robots
// at the NXT's scale; the formation in space, its loss and re-join; the refused inputs.
#include <filesystem>
#include <fstream>
#include <map>
#include <random>
#include <set>
#include <sstream>
#include <tfc/io/run.hpp>
#include <tfc/sim/sparse_jacobian.hpp>
#include <tfc/formation/vehicle_formation.hpp>
#include <tfc/formation/neighbour_grid.hpp>

#include "test_helpers.hpp"

// A namespace of its own: the test programs compile their files as unity builds.
namespace tfc_test_followers {

namespace {
namespace fs = std::filesystem;

struct Run {
  nlohmann::json summary;
  std::map<std::string, std::vector<double>> columns;
  const nlohmann::json& followers() const { return summary["metrics"]["followers"]; }
};

/// The scenario's run; with `kinematic`, its followers made kinematic (eq. 4.1).
Run run(const std::string& name, const std::vector<std::string>& overrides = {}, bool kinematic = false) {
  const fs::path dir = tfc_test::scratch_dir("followers");
  Run r;
  auto scenario = tfc::io::read_scenario(tfc::paths::scenario(name), overrides);
  if (kinematic) scenario.as<tfc::io::FormationScenario>().follower = nullptr;
  r.summary = tfc::io::run_scenario(scenario, dir, false);
  r.columns = tfc_test::read_columns(dir / "timeseries.csv");
  return r;
}

/// The largest distance between the vehicles of two runs over their common samples.
double largest_deviation(const Run& a, const Run& b, int vehicles) {
  double worst = 0;
  for (int i = 2; i <= vehicles; ++i) {
    const std::string p = "uv" + std::to_string(i);
    const auto &ax = a.columns.at(p + "_x_m"), &ay = a.columns.at(p + "_y_m");
    const auto &bx = b.columns.at(p + "_x_m"), &by = b.columns.at(p + "_y_m");
    REQUIRE(ax.size() == bx.size());
    for (std::size_t k = 0; k < ax.size(); ++k) worst = std::max(worst, std::hypot(ax[k] - bx[k], ay[k] - by[k]));
  }
  return worst;
}
}  // namespace

TEST_CASE("followers: ideally fast point masses give back the kinematic chain of eq. 4.1") {
  const std::vector<std::string> span{"simulation.t_end_s=300", "formation.initial_distance_m=26"};
  const auto kinematic = run("ch4_formation_lqr", span);
  const auto ideal = [&](double wn) {
    auto o = span;
    o.insert(o.end(), {"followers.model=\"point_mass\"", "followers.force_limit_n=1e6",
                       "followers.natural_frequency_rad_s=" + std::to_string(wn)});
    return run("ch4_formation_lqr", o);
  };
  const auto slow = ideal(5), fast = ideal(20);
  const double slow_gap = largest_deviation(kinematic, slow, 4), fast_gap = largest_deviation(kinematic, fast, 4);
  INFO("wn 5: " << slow_gap << " m, wn 20: " << fast_gap << " m");
  // A PD on the point leaves an error of the order of the point's acceleration / wn^2.
  CHECK(fast_gap < 0.01);
  CHECK(fast_gap < slow_gap / 10);
  // The links are the reference generator: the same metrics as the kinematic run's.
  CHECK(fast.summary["metrics"]["links"][0]["setpoint_changes"][0]["reached_s"] ==
        kinematic.summary["metrics"]["links"][0]["setpoint_changes"][0]["reached_s"]);
  CHECK(fast.followers()["keep_up"].get<bool>());
}

TEST_CASE("followers: ships that turn as ships do fall behind in the leader's sharp turns, within their rudder") {
  for (const char* name : {"ch6_followers_nomoto_lqr", "ch6_followers_nomoto_pid"}) {
    INFO(name);
    const auto r = run(name);
    const auto& f = r.followers();
    INFO(f.dump());
    // The virtual vehicle's 45-degree turns swing the points faster than a 2 m hull that
    // turns on a 13 m circle can follow: up to 25 m behind (measured 23.2 and 24.0 m),
    // settled within 5.2 m, the last window's 1.6 m keep-up bound missed.
    CHECK_FALSE(f["keep_up"].get<bool>());
    CHECK(f["tracking_error_max_m"].get<double>() > 15);
    CHECK(f["tracking_error_max_m"].get<double>() < 35);
    CHECK(f["tracking_error_settled_max_m"].get<double>() < 6);
    CHECK(f["saturation_time_max_s"].get<double>() > 100);
    for (const auto& v : f["vehicles"]) CHECK(v["peak_speed_m_s"].get<double>() <= 3.0 + 1e-9);
    // The rudder moves within its servo's 40 deg and 44.9 deg/s.
    const auto& t = r.columns.at("t");
    for (int i = 2; i <= 4; ++i) {
      const auto& rudder = r.columns.at("uv" + std::to_string(i) + "_rudder_deg");
      for (std::size_t k = 1; k < t.size(); ++k) {
        CHECK(std::abs(rudder[k]) <= 40 + 0.01);  // to the integrator's tolerance
        // within 0.01 deg a sample, as the angle: the integrator's error over a sample
        if (std::abs(rudder[k] - rudder[k - 1]) > 44.86 * (t[k] - t[k - 1]) + 0.01) FAIL("rudder rate at t = " << t[k]);
      }
    }
    // The columns of the tensegrity points and the actuators are written.
    for (const char* c : {"uv2_ref_x_m", "uv4_ref_y_m", "uv3_rudder_deg", "uv3_throttle", "link3_measured_m"})
      CHECK(r.columns.count(c) == 1);
  }
}

TEST_CASE("followers: ships cannot follow the SMC's links, and the metrics say so", "[long]") {
  const auto r = run("ch6_followers_nomoto_smc", {"simulation.t_end_s=200"});
  const auto& f = r.followers();
  INFO(f.dump());
  // The links step to 40 m at more than 20 m/s, and chatter at +-20 m/s; a ship of 3 m/s
  // is left behind, its rudder at the limit.
  CHECK(r.summary["metrics"]["links"][0]["setpoint_changes"][0]["peak_speed_m_s"].get<double>() > 20);
  CHECK_FALSE(f["keep_up"].get<bool>());
  CHECK(f["tracking_error_settled_max_m"].get<double>() > 10);
  for (const auto& v : f["vehicles"]) {
    CHECK(v["peak_speed_m_s"].get<double>() <= 3.0 + 1e-9);
    CHECK(v["saturation_time_s"].get<double>() > 50);
  }
}

TEST_CASE("followers: nonlinear Mariners hold the formation at ship scale, on a route they can turn with") {
  const auto r = run("ch6_followers_mariner_lqr");
  const auto& f = r.followers();
  INFO(f.dump());
  const auto& t = r.columns.at("t");
  for (int i = 2; i <= 4; ++i) {
    const auto& e = r.columns.at("uv" + std::to_string(i) + "_error_m");
    const auto& speed = r.columns.at("uv" + std::to_string(i) + "_speed_m_s");
    for (std::size_t k = 0; k < t.size(); ++k) {
      // At the ends of the windows on the straight legs: within a few metres (the PD
      // without integral leaves 2 m against the hull's asymmetry).
      if (t[k] == 3999 || t[k] == 11999 || t[k] == 27999) CHECK(e[k] < 5);
      CHECK(speed[k] <= 9.5 + 1e-6);
    }
  }
  // On 1.0-2.6 km links and a 15 km turn radius the ships keep up: settled within 10 % of
  // the setpoint (measured 125 m, in the first turn), the shape's direction within 3 deg.
  CHECK(f["keep_up"].get<bool>());
  CHECK(f["tracking_error_settled_max_m"].get<double>() < 150);
  CHECK(f["shape_bearing_error_max_deg"].get<double>() < 5);
  // And never near each other: at least 876 m of water between two hulls.
  CHECK(r.summary["metrics"]["separation"]["least_clearance_m"].get<double>() > 500);
  // The same route with sharp corners is refused at load: the shape would swing faster
  // than a Mariner can follow.
  CHECK_THROWS_WITH(run("ch6_followers_mariner_lqr", {"virtual_vehicle.route.turn_radius_m=5000"}),
                    Catch::Matchers::Contains("key 'virtual_vehicle.route.turn_radius_m'") &&
                        Catch::Matchers::Contains("a turn radius of at least 13788"));
}

TEST_CASE("followers: NXT robots hold the chapter 4 formation at 1/50 scale") {
  const auto r = run("ch6_followers_robots", {"simulation.t_end_s=300"});
  const auto& f = r.followers();
  INFO(f.dump());
  CHECK(f["keep_up"].get<bool>());
  CHECK(f["tracking_error_settled_max_m"].get<double>() < 0.005);
  CHECK(f["saturation_time_max_s"].get<double>() == 0);
  CHECK(f["top_speed_m_s"].get<double>() == Approx(170 * 2 * tfc::pi / 60 * 0.028));
}

/// A difference Jacobian of the whole system at (t, x) against the pattern it declares:
/// the entries that move, and those of them outside the pattern.
struct PatternCheck {
  int entries = 0, outside = 0;
};
PatternCheck check_pattern(const tfc::VehicleFormation& formation, double t, const std::vector<double>& x) {
  const auto n = formation.state_size();
  const auto s = tfc::sim::SparseStructure::of(formation.jacobian_pattern(), n);
  std::vector<std::vector<char>> inside(n, std::vector<char>(n, 0));
  for (std::size_t j = 0; j < n; ++j)
    for (auto k = s.column_starts[j]; k < s.column_starts[j + 1]; ++k) inside[std::size_t(s.rows[std::size_t(k)])][j] = 1;
  std::vector<double> dx(n), moved(n), f(n);
  formation.derivatives(t, x.data(), dx.data());
  PatternCheck c;
  for (std::size_t j = 0; j < n; ++j) {
    moved = x;
    moved[j] += 1e-6 * std::max(1.0, std::abs(x[j]));
    formation.derivatives(t, moved.data(), f.data());
    for (std::size_t i = 0; i < n; ++i)
      if (f[i] != dx[i]) ++c.entries, c.outside += inside[i][j] ? 0 : 1;
  }
  return c;
}

/// Where its connection into `to` comes from.
std::string source_of(const tfc::VehicleFormation& formation, const std::string& to) {
  for (const auto& c : formation.reference().parts().connections())
    if (c.to == to) return c.from;
  return "";
}

TEST_CASE("followers: the declared Jacobian pattern holds every entry of the Jacobian, and the sparse run agrees") {
  // Ships (their pose from their states): every entry of a difference Jacobian of the whole
  // system, away from the start, lies inside the groups of the formation's diagram.
  auto scenario = tfc::io::read_scenario(tfc::paths::scenario("ch6_followers_nomoto_lqr"),
                                         {"formation.vehicles=6", "formation.theta_deg=[135, 225, 315, 225, 135]"});
  tfc::VehicleFormation formation(scenario.as<tfc::io::FormationScenario>().vehicles());
  const auto n = formation.state_size();
  std::vector<double> x(n), dx(n);
  formation.initial_state(x.data());
  formation.derivatives(0, x.data(), dx.data());
  for (std::size_t i = 0; i < n; ++i) x[i] += 5 * dx[i];  // 5 s on: the links and the ships moving
  const auto pattern = formation.jacobian_pattern();
  REQUIRE(pattern.depends.size() == 11);  // the virtual vehicle, 5 links, 5 followers
  // Groups: UV1, links UV2..UV6 (1..5), vehicles 2..6 (6..10); vehicle 5: UV1, its link,
  // vehicle 4, itself.
  CHECK(pattern.depends[9] == std::vector<int>{0, 4, 8, 9});
  CHECK(tfc::sim::SparseStructure::of(pattern, n).colours < int(n) / 2);
  const auto c = check_pattern(formation, 5, x);
  CHECK(c.entries > int(n));
  CHECK(c.outside == 0);
  // The run on the sparse Jacobian (the default) and on the dense one agree, both at a
  // tolerance tight enough that what differs is not their integration error.
  scenario.simulation.t_end = 60;
  scenario.simulation.solver.relative_tolerance = 1e-9;
  scenario.simulation.solver.absolute_tolerance = 1e-11;
  auto dense = scenario.simulation;
  dense.solver.jacobian = tfc::sim::Jacobian::dense;
  const auto a = tfc::sim::simulate(formation, scenario.simulation), b = tfc::sim::simulate(formation, dense);
  for (const char* column : {"uv6_x_m", "uv6_y_m", "link5_measured_m"}) {
    const auto u = a.table.column(column), v = b.table.column(column);
    for (std::size_t k = 0; k < u.size(); k += 50) CHECK(u[k] == Approx(v[k]).margin(1e-5));
  }
}

TEST_CASE("followers: a follower re-hung at a failure is re-wired to its new parent, and the pattern follows") {
  // Ships; vehicle 3 lost at t = 20: vehicle 4's point is placed from vehicle 2's pose, the
  // lost one coasts (its point read from UV1, which it does not use), and the difference
  // Jacobian there lies inside the pattern the diagram now gives.
  auto scenario = tfc::io::read_scenario(tfc::paths::scenario("ch6_followers_nomoto_lqr"),
                                         {"formation.vehicles=5", "formation.theta_deg=[135, 225, 315, 225]"});
  auto config = scenario.as<tfc::io::FormationScenario>().vehicles();
  config.formation.events.push_back({3, 20.0});
  tfc::VehicleFormation formation(config);
  const auto n = formation.state_size();
  std::vector<double> x(n), dx(n);
  formation.initial_state(x.data());
  CHECK(source_of(formation, "point4.parent") == "vehicle3.pose");
  formation.derivatives(0, x.data(), dx.data());
  for (std::size_t i = 0; i < n; ++i) x[i] += 20 * dx[i];
  formation.on_scheduled(20, x.data());
  CHECK_FALSE(formation.reference().chain().active(3));
  CHECK(formation.reference().chain().parent(4) == 2);
  CHECK(source_of(formation, "point4.parent") == "vehicle2.pose");
  CHECK(source_of(formation, "point3.parent") == "UV1.pose");
  CHECK(source_of(formation, "point3.frame") == "UV1.pose");
  const auto pattern = formation.jacobian_pattern();  // groups: UV1, links UV2..UV5, vehicles 2..5
  CHECK(pattern.depends[7] == std::vector<int>{0, 3, 5, 7});  // vehicle 4: UV1, its link, vehicle 2, itself
  const auto c = check_pattern(formation, 20, x);
  CHECK(c.entries > int(n));
  CHECK(c.outside == 0);
  // Its column of the lost vehicle's states: only its own rows move.
  formation.derivatives(20, x.data(), dx.data());
  auto moved = x;
  std::vector<double> f(n);
  moved[formation.follower_offset(3) + 5] += 0.1;  // its surge speed
  formation.derivatives(20, moved.data(), f.data());
  for (std::size_t i = 0; i < n; ++i)
    if (i < formation.follower_offset(3) || i >= formation.follower_offset(4)) CHECK(f[i] == dx[i]);
}

TEST_CASE("followers: in the parent's frame a point mass feeds its turn rates through, and the pattern takes its ancestors") {
  // Point masses in space, each link in its parent's frame: vehicle i's point moves with its
  // parent's turn rates, which the parent's command sets from its own point: vehicle 5
  // depends on every vehicle above it. In UV1's frame no rate is read: its parent alone.
  const auto pattern_of = [](const std::string& frame) {
    auto scenario = tfc::io::read_scenario(tfc::paths::scenario("ch6_3d_formation_lqr"), {"followers.frame=\"" + frame + "\""});
    tfc::VehicleFormation formation(scenario.as<tfc::io::FormationScenario>().vehicles());
    const auto n = formation.state_size();
    std::vector<double> x(n), dx(n);
    formation.initial_state(x.data());
    formation.derivatives(0, x.data(), dx.data());
    for (std::size_t i = 0; i < n; ++i) x[i] += 2 * dx[i];
    const auto c = check_pattern(formation, 2, x);
    CHECK(c.entries > int(n));
    CHECK(c.outside == 0);
    return formation.jacobian_pattern();
  };
  // Groups: UV1, links UV2..UV5 (1..4), vehicles 2..5 (5..8).
  CHECK(pattern_of("parent").depends[8] == std::vector<int>{0, 1, 2, 3, 4, 5, 6, 7, 8});
  CHECK(pattern_of("leader").depends[8] == std::vector<int>{0, 4, 7, 8});
}

TEST_CASE("followers: bad input is named", "[errors]") {
  const auto refused = [](const std::vector<std::string>& overrides, const std::string& text) {
    INFO(text);
    CHECK_THROWS_WITH(tfc::io::read_scenario(tfc::paths::scenario("ch6_followers_nomoto_lqr"), overrides),
                      Catch::Matchers::Contains(text));
  };
  refused({"followers.model=\"boat\""}, "key 'followers.model': 'boat' is not one of");
  refused({"followers.top_speed_m_s=0"}, "key 'followers.top_speed_m_s'");
  refused({"followers.force_limit_n=3"}, "key 'followers.force_limit_n': unknown key");  // not a ship's
  refused({"simulation.jacobian=\"block\""}, "only available for formation scenarios with kinematic followers");
  refused({"simulation.engine=\"partitioned\""}, "only for formation scenarios with kinematic followers");
  const fs::path dir = tfc_test::scratch_dir("followers_engine");
  CHECK_THROWS_WITH(tfc::io::run_scenario(tfc::io::read_scenario(tfc::paths::scenario("ch6_followers_nomoto_lqr"),
                                                                 {"simulation.engine=\"exact\""}),
                                          dir, false),
                    Catch::Matchers::Contains("followers with dynamics run on the engine 'monolithic' only"));
}

TEST_CASE("separation: the neighbour grid finds every close pair, and the closest, as the brute force does") {
  std::mt19937 rng(7);
  for (const bool spatial : {false, true}) {
    std::uniform_real_distribution<double> at(-50, 50);
    std::vector<tfc::Point3> p(400);
    for (auto& q : p) q = {at(rng), at(rng), spatial ? at(rng) : 0.0};
    p[17] = p[300];  // two at one point
    tfc::NeighbourGrid grid;
    for (const double h : {0.5, 3.0, 20.0}) {
      std::set<std::pair<int, int>> found, expected;
      grid.pairs_within(p, h, spatial, [&](int i, int j, double d) {
        CHECK(i < j);
        CHECK(d == Approx(tfc::norm(p[std::size_t(i)] - p[std::size_t(j)])));
        found.insert({i, j});
      });
      for (int i = 0; i < int(p.size()); ++i)
        for (int j = i + 1; j < int(p.size()); ++j)
          if (tfc::norm(p[std::size_t(i)] - p[std::size_t(j)]) < h) expected.insert({i, j});
      CHECK(found == expected);
      CHECK(expected.size() > 0);
    }
    p[17].x += 0.01;  // the closest pair, apart
    const auto c = grid.closest(p, spatial);
    CHECK(c.i == 17);
    CHECK(c.j == 300);
    CHECK(c.distance == Approx(0.01));
  }
  CHECK_THROWS_WITH(tfc::NeighbourGrid().pairs_within({}, 0.0, false, [](int, int, double) {}),
                    Catch::Matchers::Contains("cell size must be > 0"));
}

TEST_CASE("route: rounded corners are arcs of the radius, tangent to both legs") {
  // A 90-degree left turn at (100, 0) towards (100, 100), radius 20 m: the arc from (80, 0)
  // to (100, 20) about (80, 20), in 18 pieces of 5 degrees.
  const auto w = tfc::rounded_corners({0, 0}, {{100, 0}, {100, 100}}, 20);
  REQUIRE(w.size() == 19 + 1);
  CHECK(w.front().at.x == Approx(80));
  CHECK(w.front().at.y == Approx(0).margin(1e-12));
  CHECK(w[18].at.x == Approx(100));
  CHECK(w[18].at.y == Approx(20));
  for (std::size_t k = 0; k <= 18; ++k) {
    CHECK(std::hypot(w[k].at.x - 80, w[k].at.y - 20) == Approx(20));
    CHECK(w[k].source == 0);
  }
  CHECK(w.back().at.x == 100);
  CHECK(w.back().at.y == 100);
  CHECK(w.back().source == 1);
  // A right turn mirrors it; a straight corner stays a corner.
  const auto right = tfc::rounded_corners({0, 0}, {{100, 0}, {100, -100}}, 20);
  CHECK(right[18].at.y == Approx(-20));
  CHECK(tfc::rounded_corners({0, 0}, {{50, 0}, {100, 0}}, 20).size() == 2);
  CHECK_THROWS_WITH(tfc::rounded_corners({0, 0}, {{100, 0}, {100, 100}}, 60),
                    Catch::Matchers::Contains("the largest radius that fits is 50"));
}

TEST_CASE("separation: a formation whose vehicles touch is reported, and one that starts so is refused") {
  // UV3 hangs from UV2 at 170 deg: 2 d sin(5 deg) from UV1, 4.5 m at d = 26 m; at d = 10 m
  // it is 1.74 m, within the 2 m of two point masses of radius 1 m.
  const std::vector<std::string> close{"formation.vehicles=3", "formation.theta_deg=[0, 170]",
                                       "setpoints.times_s=[0, 100]", "setpoints.distance_m=[26, 10]",
                                       "simulation.t_end_s=200", "formation.initial_distance_m=26",
                                       "followers.model=\"point_mass\"", "followers.force_limit_n=1e3"};
  const auto r = run("ch4_formation_lqr", close);
  const auto& s = r.summary["metrics"]["separation"];
  INFO(s.dump());
  CHECK(s["collision"].get<bool>());
  CHECK(s["pair"] == nlohmann::json::array({1, 3}));
  CHECK(s["radius_m"].get<double>() == 1.0);
  CHECK(s["contact_distance_m"].get<double>() == 2.0);
  CHECK(s["least_distance_m"].get<double>() == Approx(20 * std::sin(tfc::deg2rad(5))).margin(0.05));
  CHECK(s["t_s"].get<double>() > 100);
  // In contact from when the link is within 2 / (2 sin 5 deg) = 11.5 m to the end.
  CHECK(s["contact_time_s"].get<double>() > 80);
  CHECK(s["contact_time_s"].get<double>() < 100);
  CHECK(s["pairs_in_contact"].get<int>() == 1);
  // The same, with the vehicles smaller than the gap, does not touch.
  auto small = close;
  small.push_back("followers.radius_m=0.5");
  const auto apart = run("ch4_formation_lqr", small);
  const auto& clear = apart.summary["metrics"]["separation"];
  CHECK_FALSE(clear["collision"].get<bool>());
  CHECK(clear["least_clearance_m"].get<double>() == Approx(20 * std::sin(tfc::deg2rad(5)) - 1).margin(0.05));
  CHECK(clear["contact_time_s"].get<double>() == 0);
  // Started at 10 m, UV1 and UV3 overlap: refused, naming them and the key.
  auto overlap = close;
  overlap[5] = "formation.initial_distance_m=10";
  CHECK_THROWS_WITH(run("ch4_formation_lqr", overlap),
                    Catch::Matchers::Contains("key 'formation.initial_distance_m'") &&
                        Catch::Matchers::Contains("vehicles 1 and 3 start 1.74"));
}

TEST_CASE("separation: no shipped scenario's vehicles touch (the answer files)") {
  int checked = 0;
  for (const auto& entry : fs::directory_iterator(fs::path(tfc::paths::scenario_dir) / ".." / "tests" / "answers")) {
    std::ifstream in(entry.path());
    const auto answer = nlohmann::json::parse(in);
    if (!answer["metrics"].contains("separation")) continue;
    const auto& s = answer["metrics"]["separation"];
    INFO(entry.path().filename().string() << ": " << s.dump());
    ++checked;
    CHECK_FALSE(s["collision"].get<bool>());
    CHECK(s["least_clearance_m"].get<double>() > 0);
  }
  CHECK(checked >= 10);  // every scenario whose followers are vehicles
}

TEST_CASE("followers in space: aircraft hold the 3-D formation through the climb and the turns") {
  const auto r = run("ch6_3d_formation_lqr");
  const auto& f = r.followers();
  INFO(f.dump());
  CHECK(f["model"] == "aircraft");
  CHECK(f["keep_up"].get<bool>());
  CHECK(f["tracking_error_settled_max_m"].get<double>() < 2.0);  // measured 1.34 m: the PD's lag in the turns
  CHECK(f["shape_distance_error_max_m"].get<double>() < 1.0);    // 0.76 m
  CHECK(f["shape_bearing_error_max_deg"].get<double>() < 2.5);   // 1.58 deg
  CHECK(r.summary["metrics"]["waypoints_reached"].get<int>() >= 2);
  // The leader climbs 100 m; each follower sits d sin(phi) above or below its parent.
  const auto& z1 = r.columns.at("uv1_z_m");
  CHECK(z1.front() == Approx(200));
  CHECK(z1.back() == Approx(300).margin(0.5));
  const double d = r.columns.at("link1_d_m").back();
  CHECK(r.columns.at("uv2_z_m").back() - z1.back() == Approx(d * std::sin(tfc::deg2rad(10))).margin(0.5));
  CHECK(r.columns.count("uv5_ref_z_m") == 1);
  // They fly as aircraft: never below the least airspeed (1.2 x the stall) nor above the
  // level top speed, banked within 45 deg, at a load factor within the wing's.
  const tfc::PointMassAircraft plane{};
  for (int i = 2; i <= 5; ++i) {
    const std::string p = "uv" + std::to_string(i);
    INFO(p);
    const auto& v = r.columns.at(p + "_speed_m_s");
    CHECK(*std::min_element(v.begin(), v.end()) > 1.2 * plane.stall_speed() - 0.01);
    CHECK(*std::max_element(v.begin(), v.end()) < plane.level_top_speed() + 0.01);
    for (double b : r.columns.at(p + "_bank_deg")) REQUIRE(std::abs(b) <= 45 + 1e-9);
    for (double n : r.columns.at(p + "_load_factor")) REQUIRE((n >= 0 && n <= 3));
    const auto& T = r.columns.at(p + "_thrust_n");
    CHECK(*std::min_element(T.begin(), T.end()) >= 0);
  }
}

TEST_CASE("followers in space: ideal point masses give back the kinematic chain, which in the plane is eq. 4.1") {
  const std::vector<std::string> span{"simulation.t_end_s=300"};
  auto ideal = span;
  ideal.insert(ideal.end(),
               {"followers.model=\"point_mass\"", "followers.force_limit_n=1e6", "followers.natural_frequency_rad_s=20"});
  const auto a = run("ch6_3d_formation_lqr", ideal), b = run("ch6_3d_formation_lqr", span, true);
  double worst = 0;
  std::size_t off = 0, samples = 0;
  for (int i = 2; i <= 5; ++i) {
    const std::string p = "uv" + std::to_string(i);
    for (std::size_t k = 0; k < a.columns.at(p + "_x_m").size(); ++k, ++samples) {
      const double dx = a.columns.at(p + "_x_m")[k] - b.columns.at(p + "_x_m")[k];
      const double dy = a.columns.at(p + "_y_m")[k] - b.columns.at(p + "_y_m")[k];
      const double dz = a.columns.at(p + "_z_m")[k] - b.columns.at(p + "_z_m")[k];
      const double gap = std::sqrt(dx * dx + dy * dy + dz * dz);
      worst = std::max(worst, gap);
      if (gap > 0.01) ++off;
    }
  }
  // Within 1 cm but where the leader's flight-path rate steps (its clipped climb command
  // at the waypoint of the climb): the chain's points then jump in velocity by d gamma',
  // 9 m/s for UV5, 104 m behind, which a PD of wn = 20 rad/s closes with Delta v / wn.
  INFO("worst " << worst << " m; samples beyond 1 cm: " << off << " of " << samples);
  CHECK(worst < 0.6);
  CHECK(double(off) < 0.05 * double(samples));  // measured 2.9 %
  // The spatial path with a vanishing elevation is the planar one: chapter 4's positions.
  const auto plane = run("ch4_formation_lqr", span), space = run("ch4_formation_lqr", {span[0], "formation.phi_deg=[1e-9]"});
  double gap = 0, height = 0;
  for (int i = 2; i <= 4; ++i) {
    const std::string p = "uv" + std::to_string(i);
    for (std::size_t k = 0; k < plane.columns.at(p + "_x_m").size(); ++k) {
      gap = std::max(gap, std::abs(plane.columns.at(p + "_x_m")[k] - space.columns.at(p + "_x_m")[k]));
      gap = std::max(gap, std::abs(plane.columns.at(p + "_y_m")[k] - space.columns.at(p + "_y_m")[k]));
      height = std::max(height, std::abs(space.columns.at(p + "_z_m")[k]));
    }
  }
  CHECK(gap < 1e-9);
  CHECK(height < 1e-8);
}

TEST_CASE("followers in space: a lost aircraft coasts, the chain re-forms and re-joins, positions continuous") {
  const auto r = run("ch6_3d_dropout");
  CHECK(r.summary["solver"]["scheduled_events"].get<long>() >= 2);
  const auto& t = r.columns.at("t");
  const auto& active = r.columns.at("link2_active");
  for (std::size_t k = 0; k < t.size(); ++k)
    if (t[k] > 250.05 && t[k] < 279.95) REQUIRE(active[k] == 0);
  // No vehicle moves further between samples than its speed allows: no jump at the events.
  for (int i = 2; i <= 5; ++i) {
    const std::string p = "uv" + std::to_string(i);
    const auto &x = r.columns.at(p + "_x_m"), &y = r.columns.at(p + "_y_m"), &z = r.columns.at(p + "_z_m");
    const auto& v = r.columns.at(p + "_speed_m_s");
    double worst = 0;
    for (std::size_t k = 1; k < t.size(); ++k) {
      const double step = std::sqrt(std::pow(x[k] - x[k - 1], 2) + std::pow(y[k] - y[k - 1], 2) + std::pow(z[k] - z[k - 1], 2));
      worst = std::max(worst, step / ((t[k] - t[k - 1]) * std::max(v[k], v[k - 1])));
    }
    INFO(p);
    CHECK(worst < 1.05);
  }
  // While lost, UV3 glides: no thrust, wings level, its phugoid settling on the glide of its
  // trim lift coefficient, 5.7 deg down at about its 25 m/s; it sinks some 74 m in 30 s.
  const auto k0 = std::size_t(2510), k1 = std::size_t(2790);
  const auto& z3 = r.columns.at("uv3_z_m");
  CHECK(r.columns.at("uv3_thrust_n")[k0] == 0);
  CHECK(r.columns.at("uv3_bank_deg")[k0] == 0);
  CHECK(z3[k0] - z3[k1] == Approx(25 * std::sin(tfc::deg2rad(5.7)) * 28).epsilon(0.1));
  CHECK(r.columns.at("uv3_speed_m_s")[k1] == Approx(25).margin(1.0));
  // Re-joined 74 m low, it climbs back on its point within 20 s, and UV4, hung back on it,
  // with it: the 300 s window's settled samples (275-300 s) catch their last metres
  // (keep_up false for UV3 and UV4; 5.8 and 5.5 m against 2 m).
  const auto& v = r.followers()["vehicles"];
  for (int i : {1, 2}) {
    CHECK_FALSE(v[std::size_t(i)]["keeps_up"].get<bool>());
    CHECK(v[std::size_t(i)]["tracking_error_settled_max_m"].get<double>() < 8);
  }
  for (int i : {0, 3}) CHECK(v[std::size_t(i)]["keeps_up"].get<bool>());
  const auto& e3 = r.columns.at("uv3_error_m");
  CHECK(*std::max_element(e3.begin() + 3050, e3.end()) < 3);  // from 305 s on
}

TEST_CASE("followers in space: a turn tighter than the followers' speeds allow is refused, naming the bank limit", "[errors]") {
  // At the leader's 30 deg bank (110 m turns), the point 136 m out would move at -6 to
  // 56 m/s; the aircraft hold 17.8 to 32.4 m/s. At most 7.6 deg keeps it within.
  CHECK_THROWS_WITH(tfc::io::read_scenario(tfc::paths::scenario("ch6_3d_formation_lqr"), {"virtual_vehicle.bank_limit_deg=30"}),
                    Catch::Matchers::Contains("key 'virtual_vehicle.bank_limit_deg'") &&
                        Catch::Matchers::Contains("a bank limit of at most 7.6"));
  // Point masses have no least speed and no top speed: the same turn is theirs.
  CHECK_NOTHROW(tfc::io::read_scenario(tfc::paths::scenario("ch6_obstacles_3d")));
}

TEST_CASE("followers in space: aircraft follow the SMC's chattering links through a filter, and not without it", "[long]") {
  // The first 150 s. Through the 0.2 s filter on the point's velocity they keep up; given the
  // chatter raw (24 m/s each switch), lift and bank sit at their limits and they fall behind.
  const auto filtered = run("ch6_3d_formation_smc", {"simulation.t_end_s=150"});
  const auto raw = run("ch6_3d_formation_smc", {"simulation.t_end_s=150", "followers.velocity_filter_time_constant_s=0"});
  INFO(filtered.followers().dump());
  INFO(raw.followers().dump());
  CHECK(filtered.followers()["keep_up"].get<bool>());
  CHECK(filtered.followers()["tracking_error_settled_max_m"].get<double>() < 2.5);
  CHECK_FALSE(raw.followers()["keep_up"].get<bool>());
  for (const auto& v : raw.followers()["vehicles"]) CHECK(v["saturation_time_s"].get<double>() > 100);
  CHECK(raw.followers()["tracking_error_max_m"].get<double>() > 20);
}

TEST_CASE("environment: a 0.5 m/s current on the small ships and a 10 m/s wind on the aircraft leave no settled error") {
  // A straight route and one setpoint: nothing but the current or the wind disturbs them.
  const std::vector<std::string> straight{"setpoints.times_s=[0]",           "setpoints.distance_m=[26]",
                                          "disturbance.pulse_amplitude_n=0", "disturbance.stair_values_n=[0]",
                                          "simulation.t_end_s=400"};
  auto ships = straight;
  ships.insert(ships.end(), {"virtual_vehicle.route.waypoints_m=[[3000, 0]]", "environment={current_m_s = [0, 0.5]}"});
  const auto with = run("ch6_followers_nomoto_lqr", ships);
  INFO(with.followers().dump());
  CHECK(with.followers()["keep_up"].get<bool>());
  CHECK(with.followers()["tracking_error_settled_max_m"].get<double>() < 0.1);  // measured 2e-9 m
  // Without the pursuit's integral the current holds each ship T_a c = 2.5 m off its point.
  ships.push_back("followers.integral_time_s=0");
  const auto without = run("ch6_followers_nomoto_lqr", ships);
  CHECK(without.followers()["tracking_error_settled_max_m"].get<double>() == Approx(5 * 0.5).epsilon(0.01));
  // The aircraft's PD acts on its velocity over the ground: a steady cross wind enters only
  // the air velocity it flies, and leaves no error.
  auto planes = straight;
  planes.insert(planes.end(), {"virtual_vehicle.route.waypoints_m=[[12000, 0]]", "virtual_vehicle.route.altitudes_m=[200]",
                               "simulation.t_end_s=300", "environment={wind_m_s = [0, 10]}"});
  const auto windy = run("ch6_3d_formation_lqr", planes);
  INFO(windy.followers().dump());
  CHECK(windy.followers()["tracking_error_settled_max_m"].get<double>() < 0.1);  // measured 1e-12 m
  const auto& v = windy.columns.at("uv3_speed_m_s");
  CHECK(v.back() == Approx(25).epsilon(1e-6));  // over the ground, as its point; it flies 26.9 m/s through the air
  // A 10 m/s head wind asks for 35 m/s of air speed, past its 32.35: it falls behind.
  planes.back() = "environment={wind_m_s = [-10, 0]}";
  CHECK_FALSE(run("ch6_3d_formation_lqr", planes).followers()["keep_up"].get<bool>());
  // The Mariners on a straight route in a 200 kN beam drift force of the waves: the
  // pursuit's integral takes it out; without it they sit 6.9 m off (the current of 0.5 m/s,
  // T_a c = 30 m without; none with).
  std::vector<std::string> mariners{"setpoints.times_s=[0]",           "setpoints.distance_m=[1690]",
                                    "disturbance.pulse_amplitude_n=0", "disturbance.stair_values_n=[0]",
                                    "simulation.t_end_s=8000",         "virtual_vehicle.route.waypoints_m=[[200000, 0]]",
                                    "environment={wave_drift_force_n = [0, 200000]}"};
  CHECK(run("ch6_followers_mariner_lqr", mariners).followers()["tracking_error_settled_max_m"].get<double>() < 0.1);
  mariners.push_back("followers.integral_time_s=0");
  CHECK(run("ch6_followers_mariner_lqr", mariners).followers()["tracking_error_settled_max_m"].get<double>() ==
        Approx(6.93).margin(0.1));
  // Light turbulence on the cross wind: the errors stay within a metre.
  planes.back() = "environment={wind_m_s = [0, 10], turbulence = \"light\"}";
  const auto gusty = run("ch6_3d_formation_lqr", planes);
  CHECK(gusty.followers()["keep_up"].get<bool>());
  CHECK(gusty.followers()["tracking_error_settled_max_m"].get<double>() < 1.0);  // measured 0.76 m
}

TEST_CASE("environment: bad input is named", "[errors]") {
  const auto refused = [](const std::string& name, const std::vector<std::string>& overrides, const std::string& text) {
    INFO(text);
    CHECK_THROWS_WITH(tfc::io::read_scenario(tfc::paths::scenario(name), overrides), Catch::Matchers::Contains(text));
  };
  refused("ch6_3d_formation_lqr", {"environment={wind_m_s = [1]}"}, "key 'environment.wind_m_s'");
  refused("ch6_followers_nomoto_lqr", {"environment={current_m_s = [1, 2, 3]}"}, "key 'environment.current_m_s'");
  refused("ch6_3d_formation_lqr", {"environment={turbulence = \"strong\"}"}, "key 'environment.turbulence'");
  refused("ch6_3d_formation_lqr", {"environment={gust = 1}"}, "key 'environment.gust': unknown key");
  refused("ch6_followers_nomoto_lqr", {"environment={current_time_constant_s = 0}"},
          "key 'environment.current_time_constant_s'");
  refused("ch4_formation_lqr", {"environment={current_m_s = [0, 1]}"}, "give [followers] a model that moves");
  refused("ch6_followers_nomoto_lqr", {"followers.integral_time_s=-1"}, "key 'followers.integral_time_s'");
  refused("ch6_followers_nomoto_lqr", {"environment={wave_drift_force_n = [0, 1000]}"},
          "key 'environment.wave_drift_force_n': the waves' drift force needs a hull with sway and a mass");
  refused("ch6_followers_mariner_lqr", {"environment={wave_drift_force_n = [1, 2, 3]}"},
          "key 'environment.wave_drift_force_n': expected [east, north] in N");
}

TEST_CASE("followers in space: bad input is named", "[errors]") {
  const auto refused = [](const std::string& name, const std::vector<std::string>& overrides, const std::string& text) {
    INFO(text);
    CHECK_THROWS_WITH(tfc::io::read_scenario(tfc::paths::scenario(name), overrides), Catch::Matchers::Contains(text));
  };
  refused("ch6_3d_formation_lqr", {"formation.phi_deg=[95]"}, "key 'formation.phi_deg': an elevation must lie within");
  refused("ch6_3d_formation_lqr", {"virtual_vehicle.route.altitudes_m=[1, 2]"},
          "key 'virtual_vehicle.route.altitudes_m': needs one altitude per waypoint (3), got 2");
  refused("ch6_3d_formation_lqr", {"followers.model=\"ship\""},
          "only 'aircraft', 'point_mass' (or 'kinematic') follow in space");
  refused("ch6_3d_formation_lqr", {"followers.load_factor_max=0.5"}, "key 'followers.load_factor_max'");
  refused("ch6_3d_formation_lqr", {"followers.lift_coefficient_max=0.1"},
          "key 'followers.model': aircraft: the stall speed");
  refused("ch6_3d_formation_lqr", {"followers.stall_margin=3"}, "is not below the level top speed");
  refused("ch6_3d_formation_lqr", {"followers.velocity_filter_time_constant_s=-1"},
          "key 'followers.velocity_filter_time_constant_s'");
  refused("ch6_3d_formation_lqr", {"virtual_vehicle.K=1"}, "key 'virtual_vehicle.K': unknown key");
  // A vehicle follower starts in the chain: an event at t = 0 is refused when the run starts.
  const fs::path dir = tfc_test::scratch_dir("followers_events");
  std::ifstream in(tfc::paths::scenario("ch6_3d_dropout"));
  std::stringstream text;
  text << in.rdbuf();
  std::string source = text.str();
  source.replace(source.find("t_s = 250"), 9, "t_s = 0");
  std::ofstream(dir / "early.toml") << source;
  CHECK_THROWS_WITH(tfc::io::run_scenario(tfc::io::read_scenario((dir / "early.toml").string()), dir / "out", false),
                    Catch::Matchers::Contains("vehicle 3's event at t = 0"));
}

}  // namespace tfc_test_followers
