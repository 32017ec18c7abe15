// Chapter 6, obstacle avoidance (tfc/guidance/safety_filter.hpp): the barrier filter
// leaves a free command alone and keeps every command within the bound; a point mass
// driven at a circle and at a polygon keeps the margin; a command the bound cannot make
// safe is reported, not passed; the scenarios in the plane and in space never come
// closer than the margin, report their active barriers and re-form; the refused inputs.
#include <tfc/guidance/safety_filter.hpp>
#include <tfc/io/run.hpp>

#include "test_helpers.hpp"

// A namespace of its own: the test programs compile their files as unity builds.
namespace tfc_test_obstacles {

namespace {
using tfc::Point3;

tfc::SafetyFilter filter_of(std::vector<tfc::Obstacle> obstacles, double margin = 2) {
  tfc::SafetyFilterConfig c;
  c.obstacles = std::move(obstacles);
  c.margin = margin;
  return tfc::SafetyFilter(c);
}

/// A point mass from (0, 0) pulled towards `goal` by a PD, through the filter (explicit
/// Euler, 1 ms): the least clearance on the way, and where it ends.
double drive(const tfc::SafetyFilter& f, Point3 goal, double a_max, Point3& end) {
  Point3 p{0, 0, 0}, v{0, 0, 0};
  double least = std::numeric_limits<double>::infinity();
  for (int k = 0; k < 60000; ++k) {
    const Point3 track = 0.25 * (goal - p) + (-1.0) * v;
    const double scale = std::min(1.0, a_max / std::max(1e-12, tfc::norm(track)));
    const auto r = f.filter(p, v, scale * track, a_max, {}, false);
    INFO("t " << k * 1e-3 << " p " << p.x << ", " << p.y << " v " << v.x << ", " << v.y << " slack " << r.slack);
    CHECK_FALSE(r.infeasible());
    CHECK(tfc::norm(r.acceleration) <= a_max * (1 + 1e-9));
    v = v + 1e-3 * r.acceleration;
    p = p + 1e-3 * v;
    least = std::min(least, f.clearance(p, false));
  }
  end = p;
  return least;
}

/// A scenario's obstacle metrics.
nlohmann::json obstacles_of(const std::string& name) {
  const auto dir = tfc_test::scratch_dir("obstacles");
  return tfc::io::run_scenario(tfc::io::read_scenario(tfc::paths::scenario(name)), dir, false)["metrics"]["obstacles"];
}
}  // namespace

TEST_CASE("safety filter: a command far from every obstacle passes unchanged") {
  const auto f = filter_of({tfc::Obstacle::circle({100, 0, 0}, 5)});
  const auto r = f.filter({0, 0, 0}, {1, 0, 0}, {0.3, 0.1, 0}, 10, {}, false);
  CHECK_FALSE(r.modified);
  CHECK(r.active == 0);
  CHECK(r.acceleration.x == Approx(0.3));
  CHECK(r.acceleration.y == Approx(0.1));
}

TEST_CASE("safety filter: a point mass driven through a circle and a square keeps the margin and gets past") {
  Point3 end;
  SECTION("a circle on the straight line to the goal") {
    const auto f = filter_of({tfc::Obstacle::circle({40, 0.5, 0}, 6)});
    const double least = drive(f, {80, 0, 0}, 2, end);
    CHECK(least >= 2 - 1e-3);
    CHECK(least < 2.5);  // it went round close by, not the long way
    CHECK(tfc::norm(end - Point3{80, 0, 0}) < 0.5);
  }
  SECTION("a square across the line, hit on its edge, slid along to its corner") {
    const auto f = filter_of({tfc::Obstacle::polygon_of({{35, -5}, {45, -5}, {45, 4}, {35, 4}})});
    const double least = drive(f, {80, 6, 0}, 2, end);
    CHECK(least >= 2 - 1e-3);
    CHECK(tfc::norm(end - Point3{80, 6, 0}) < 0.5);
  }
  SECTION("a goal square behind an edge: the filter is no planner, it stops at the margin (a deadlock)") {
    const auto f = filter_of({tfc::Obstacle::polygon_of({{35, -5}, {45, -5}, {45, 4}, {35, 4}})});
    const double least = drive(f, {80, 0, 0}, 2, end);
    CHECK(least == Approx(2).margin(1e-2));
    CHECK(end.x == Approx(33).margin(1e-2));
  }
}

TEST_CASE("safety filter: a vehicle too fast to stop within its bound is reported infeasible") {
  const auto f = filter_of({tfc::Obstacle::circle({10, 0, 0}, 3)});
  // 10 m from the centre at 5 m/s: h'' + 2 h' + h >= 0 asks a_x <= -3.75 m/s^2 of a 1 m/s^2 vehicle.
  const auto r = f.filter({0, 0, 0}, {5, 0, 0}, {0, 0, 0}, 1, {}, false);
  CHECK(r.infeasible());
  CHECK(r.slack > 0);
  CHECK(tfc::norm(r.acceleration) <= 1 + 1e-9);  // the bound holds even then
  CHECK(r.acceleration.x < -0.9);                  // braking as hard as it can
}

TEST_CASE("safety filter: between two circles both barriers bind, and the command is their projection") {
  const auto f = filter_of({tfc::Obstacle::circle({5, 3.5, 0}, 1), tfc::Obstacle::circle({5, -3.5, 0}, 1)});
  // Each asks -10 a_x -/+ 7 a_y >= -10.25: of a_x = 5 forward only 1.025 is left.
  const auto r = f.filter({0, 0, 0}, {1, 0, 0}, {5, 0, 0}, 10, {}, false);
  CHECK(r.active == 2);
  CHECK(r.acceleration.x == Approx(1.025));
  CHECK(r.acceleration.y == Approx(0).margin(1e-12));
}

TEST_CASE("safety filter: two vehicles each take half of their pair's barrier") {
  tfc::SafetyFilterConfig c;
  c.separation = 5;
  const tfc::SafetyFilter f(c);
  // Head on at 2 m/s each, 8 m apart: each must brake; one that filters too shares it.
  const auto alone = f.filter({0, 0, 0}, {2, 0, 0}, {0, 0, 0}, 10, {{{8, 0, 0}, {-2, 0, 0}, false}}, false);
  const auto shared = f.filter({0, 0, 0}, {2, 0, 0}, {0, 0, 0}, 10, {{{8, 0, 0}, {-2, 0, 0}, true}}, false);
  CHECK(alone.acceleration.x < 0);
  CHECK(shared.acceleration.x == Approx(alone.acceleration.x / 2).epsilon(1e-9));
}

TEST_CASE("obstacles: the chapter 4 formation through the field never comes closer than the margin, and re-forms") {
  const auto o = obstacles_of("ch6_obstacles");
  CHECK(o["clearance_min_m"].get<double>() >= 2 - 1e-3);  // the margin, to the integrator's accuracy
  CHECK(o["clearance_min_m"].get<double>() < 2.01);        // and the filter does work up to it
  CHECK(o["separation_min_m"].get<double>() >= 5);
  CHECK(o["infeasible_max_s"].get<double>() == 0);
  int most = 0;
  for (const auto& v : o["vehicles"]) most = std::max(most, v["barriers_active_max"].get<int>());
  CHECK(most >= 1);  // the active barriers are reported
  CHECK(o["filter_active_max_s"].get<double>() > 10);
  CHECK(o["reformed"] == true);
}

TEST_CASE("obstacles in space: five aircraft past spheres and a tower keep the margin and re-form") {
  const auto o = obstacles_of("ch6_obstacles_3d");
  CHECK(o["clearance_min_m"].get<double>() >= 3 - 1e-3);
  CHECK(o["separation_min_m"].get<double>() >= 8);
  CHECK(o["infeasible_max_s"].get<double>() == 0);
  CHECK(o["filter_active_max_s"].get<double>() > 0);
  CHECK(o["reformed"] == true);
}

TEST_CASE("obstacles in space: a barrier too late for the thrust is reported infeasible, not passed") {
  // Roots at -3: the aircraft brake too late for 10 m/s^2, and the filter says so.
  const auto dir = tfc_test::scratch_dir("obstacles_late");
  const auto o = tfc::io::run_scenario(tfc::io::read_scenario(tfc::paths::scenario("ch6_obstacles_3d"),
                                                              {"safety_filter.k1=6", "safety_filter.k0=9"}),
                                       dir, false)["metrics"]["obstacles"];
  CHECK(o["infeasible_max_s"].get<double>() > 0.5);
  CHECK(o["clearance_min_m"].get<double>() < 3);  // what the reported infeasibility cost
  bool named = false;
  for (const auto& v : o["vehicles"]) named = named || v["slack_max_m_s2"].get<double>() > 0;
  CHECK(named);
}

TEST_CASE("obstacles: bad input is named", "[errors]") {
  const auto refused = [](const std::vector<std::string>& overrides, const std::string& text) {
    INFO(text);
    CHECK_THROWS_WITH(tfc::io::read_scenario(tfc::paths::scenario("ch6_obstacles"), overrides),
                      Catch::Matchers::Contains(text));
  };
  refused({"obstacles=[{polygon_m = [[0, 0], [10, 10], [10, 0], [0, 10]]}]"},
          "key 'obstacles[0].polygon_m': safe area: the polygon intersects itself");
  refused({"obstacles=[{center_m = [50, 0], radius_m = 0}]"}, "key 'obstacles[0].radius_m'");
  refused({"obstacles=[{center_m = [50], radius_m = 3}]"}, "key 'obstacles[0].center_m'");
  refused({"safety_filter.margin_m=-1"}, "key 'safety_filter.margin_m'");
  refused({"followers={model = \"kinematic\"}"}, "it needs [followers] model = 'point_mass'");
  const auto run = [](const std::vector<std::string>& overrides) {
    const auto dir = tfc_test::scratch_dir("obstacles_refused");
    return tfc::io::run_scenario(tfc::io::read_scenario(tfc::paths::scenario("ch6_obstacles"), overrides), dir, false);
  };
  REQUIRE_TFC_ERROR(run({"obstacles=[{center_m = [-20, 20], radius_m = 3}]"}), tfc::ErrorCode::scenario,
                    "key 'obstacles': vehicle formation: obstacle 1 overlaps the start of vehicle 2");
  // Clear of each other (3 m, two sizes of 1 m), but within the filter's separation.
  REQUIRE_TFC_ERROR(run({"formation.initial_distance_m=3"}), tfc::ErrorCode::scenario,
                    "key 'safety_filter.separation_m': vehicle formation: vehicles 2 and 3 start 3 m apart, within the "
                    "separation 5 m");
  REQUIRE_TFC_ERROR(run({"formation.initial_distance_m=0"}), tfc::ErrorCode::scenario,
                    "key 'formation.initial_distance_m': vehicle formation: vehicles 1 and 2 start 0 m apart, closer "
                    "than their sizes allow");
  refused({"obstacles=[{center_m = [80, 12, 5], radius_m = 3}]"}, "key 'obstacles[0].center_m': a third coordinate");
}

}  // namespace tfc_test_obstacles
