// Chapter 6, the safe area (tfc/formation/safe_area.hpp): the signed distance of
// Boost.Geometry's polygon and band; a vehicle leaving is rejected at a located event and
// the chain re-forms with the positions continuous; a visitor entering joins the chain's
// end; the refused inputs.
#include <map>
#include <tfc/io/run.hpp>
#include <tfc/io/safe_area_metrics.hpp>
#include <tfc/sim/simulator.hpp>

#include "test_helpers.hpp"

// A namespace of its own: the test programs compile their files as unity builds.
namespace tfc_test_safe_area {

namespace {
tfc::SafeArea square(double half) { return tfc::SafeArea({{-half, -half}, {half, -half}, {half, half}, {-half, half}}); }

/// The chapter 4 formation (LQR links, kinematic followers) in a strip |y| < 30 m, a gust
/// on UV2's link pushing it north.
tfc::FormationConfig strip_formation() {
  tfc::FormationConfig c;
  c.vehicles = 4;
  c.theta = {tfc::deg2rad(135), tfc::deg2rad(225), tfc::deg2rad(315)};
  c.leader.route.waypoints = {{1000, 0}};
  c.setpoints = std::make_shared<tfc::sim::StepSequence>(std::vector<double>{0}, std::vector<double>{26});
  c.safe_area = tfc::SafeArea({{-100, -30}, {2000, -30}, {2000, 30}, {-100, 30}});
  c.gusts = {{2, 60, 20, 500}};
  return c;
}
}  // namespace

TEST_CASE("safe area: the signed distance is the polygon's, and the band's in space") {
  const auto a = square(10);
  CHECK(a.signed_distance({0, 0, 0}) == Approx(10));
  CHECK(a.signed_distance({7, 1, 0}) == Approx(3));
  CHECK(a.signed_distance({13, 0, 0}) == Approx(-3));
  CHECK(a.signed_distance({13, 14, 0}) == Approx(-5));  // to the corner (10, 10)
  const tfc::SafeArea clockwise({{-10, 10}, {10, 10}, {10, -10}, {-10, -10}});  // orientation corrected
  CHECK(clockwise.signed_distance({7, 1, 0}) == Approx(3));
  const tfc::SafeArea band({{-10, -10}, {10, -10}, {10, 10}, {-10, 10}}, 100, 200);
  CHECK(band.signed_distance({0, 0, 150}) == Approx(10));  // the polygon nearer than the band
  CHECK(band.signed_distance({0, 0, 195}) == Approx(5));
  CHECK(band.signed_distance({0, 0, 90}) == Approx(-10));
  CHECK(band.vertices().size() == 5);  // closed
}

TEST_CASE("safe area: a polygon that crosses itself, or has no area, is refused", "[errors]") {
  REQUIRE_TFC_ERROR(tfc::SafeArea({{0, 0}, {10, 10}, {10, 0}, {0, 10}}), tfc::ErrorCode::invalid_argument,
                    "the polygon intersects itself");
  REQUIRE_TFC_ERROR(tfc::SafeArea({{0, 0}, {10, 0}}), tfc::ErrorCode::invalid_argument, "at least 3 vertices");
  REQUIRE_TFC_ERROR(tfc::SafeArea({{0, 0}, {10, 0}, {20, 0}}), tfc::ErrorCode::invalid_argument, "not valid");
  REQUIRE_TFC_ERROR(tfc::SafeArea({{0, 0}, {10, 0}, {0, 10}}, 5, 5), tfc::ErrorCode::invalid_argument, "floor < ceiling");
}

TEST_CASE("safe area: a vehicle pushed out is rejected at the located crossing, the chain re-forms in place") {
  tfc::Formation f(strip_formation());
  tfc::sim::SimulationOptions o(0, 150, 0.05);
  const auto r = tfc::sim::simulate(f, o);
  const auto& events = f.chain().area_events();
  REQUIRE(events.size() == 1);
  CHECK(events[0].vehicle == 2);
  CHECK_FALSE(events[0].entered);
  CHECK(events[0].t > 60);
  CHECK(events[0].t < 80);
  CHECK(f.chain().outside(2));
  CHECK(f.chain().parent(3) == 1);  // UV3 re-hung on UV2's parent
  // Located: UV2 stopped where it crossed, on the edge y = 30 m.
  const auto y2 = r.table.column("uv2_y_m");
  CHECK(y2.back() == Approx(30).margin(1e-6));
  // Continuous: no vehicle jumps between two samples (1 m/s and the links' pace).
  const auto t = r.table.column("t");
  for (int i = 3; i <= 4; ++i) {
    const auto x = r.table.column("uv" + std::to_string(i) + "_x_m"), y = r.table.column("uv" + std::to_string(i) + "_y_m");
    for (std::size_t k = 1; k < t.size(); ++k) {
      INFO("UV" << i << " at t = " << t[k]);
      CHECK(std::hypot(x[k] - x[k - 1], y[k] - y[k - 1]) < 0.5);
    }
  }
  // UV3 walks to 26 m from UV1 and stays inside.
  const auto d2 = r.table.column("link2_d_m");
  CHECK(d2.back() == Approx(26).margin(0.1));
  const auto json = tfc::io::safe_area_json(f);
  CHECK(json["rejected"] == 1);
  CHECK(json["outside_at_end"] == nlohmann::json::array({2}));
}

TEST_CASE("safe area: ch6_safe_area rejects UV4 and takes UV5 in at the chain's end, which it keeps up with") {
  const auto dir = tfc_test::scratch_dir("safe_area");
  const auto summary = tfc::io::run_scenario(tfc::io::read_scenario(tfc::paths::scenario("ch6_safe_area")), dir, false);
  const auto& area = summary["metrics"]["safe_area"];
  REQUIRE(area["events"].size() == 2);
  CHECK(area["events"][0]["vehicle"] == 4);
  CHECK(area["events"][0]["action"] == "rejected");
  CHECK(area["events"][1]["vehicle"] == 5);
  CHECK(area["events"][1]["action"] == "joined");
  CHECK(area["events"][1]["parent"] == 3);
  CHECK(area["events"][1]["t_s"].get<double>() == Approx((-28.0 + 120) / 0.6).epsilon(1e-6));  // 2 m inside y = -30
  const auto& uv5 = summary["metrics"]["followers"]["vehicles"][3];
  REQUIRE(uv5["vehicle"] == 5);
  CHECK(uv5["keeps_up"] == true);
}

TEST_CASE("safe area: bad input is named", "[errors]") {
  const auto refused = [](const std::vector<std::string>& overrides, const std::string& text) {
    INFO(text);
    CHECK_THROWS_WITH(tfc::io::read_scenario(tfc::paths::scenario("ch6_safe_area"), overrides),
                      Catch::Matchers::Contains(text));
  };
  refused({"safe_area.polygon_m=[[0, 0], [100, 100], [100, 0], [0, 100]]"},
          "key 'safe_area.polygon_m': safe area: the polygon intersects itself");
  refused({"safe_area.altitude_m=[10, 5]"}, "key 'safe_area.altitude_m'");
  refused({"safe_area.join=\"front\""}, "key 'safe_area.join'");
  refused({"visitors=[{vehicle = 9, start_m = [0, -100]}]"}, "key 'visitors[0].vehicle'");
  refused({"followers={model = \"kinematic\"}"}, "kinematic followers out of the chain stay where they are");
  refused({"gusts=[{vehicle = 4, t_s = 100, duration_s = 0, force_n = 5}]"}, "key 'gusts[0].duration_s'");
  const auto run = [](const std::vector<std::string>& overrides) {
    const auto dir = tfc_test::scratch_dir("safe_area_refused");
    return tfc::io::run_scenario(tfc::io::read_scenario(tfc::paths::scenario("ch6_safe_area"), overrides), dir, false);
  };
  REQUIRE_TFC_ERROR(run({"visitors=[{vehicle = 5, start_m = [100, 0]}]"}), tfc::ErrorCode::scenario,
                    "key 'visitors': formation: visitor 5 starts 30 m inside the safe area");
  REQUIRE_TFC_ERROR(run({"safe_area.polygon_m=[[10, 10], [100, 10], [100, 100], [10, 100]]"}),
                    tfc::ErrorCode::scenario, "key 'safe_area': formation: vehicle 2 starts 28.3847");
  refused({"visitors=[{vehicle = 5, start_m = [150, -120, 3]}]"}, "key 'visitors[0].start_m': a third coordinate");
  CHECK_THROWS_WITH(run({"simulation.engine=\"exact\""}), Catch::Matchers::Contains("on the engine 'monolithic' only"));
}

TEST_CASE("safe area in space: aircraft that climb out of the altitude band are rejected at its ceiling, and glide back") {
  const auto dir = tfc_test::scratch_dir("safe_area_3d");
  const auto summary = tfc::io::run_scenario(
      tfc::io::read_scenario(tfc::paths::scenario("ch6_3d_formation_lqr"),
                             {"formation.initial_distance_m=26",
                              "safe_area={polygon_m = [[-1000, -1000], [20000, -1000], [20000, 20000], [-1000, 20000]], "
                              "altitude_m = [0, 260]}"}),
      dir, false);
  const auto& area = summary["metrics"]["safe_area"];
  REQUIRE(area["rejected"].get<int>() >= 4);
  // A rejected aircraft glides back in through the ceiling, joins at the chain's end, climbs
  // with it and is rejected again: each vehicle's events alternate, a rejection first.
  CHECK(area["joined"].get<int>() >= 4);
  std::map<int, std::string> last;
  for (const auto& e : area["events"]) {
    CHECK(e["t_s"].get<double>() > 150);  // in the climb from 200 m to 300 m, after the first turn
    const int v = e["vehicle"].get<int>();
    const std::string action = e["action"];
    CHECK(action == (last.count(v) && last[v] == "rejected" ? "joined" : "rejected"));
    last[v] = action;
  }
}

TEST_CASE("safe area: a vehicle re-joining behind one that joined at the chain's end keeps the chain a chain") {
  // m = 4, visitor UV2: UV4 fails, UV2 joins at the end (on UV3), UV4 re-joins on UV3 and
  // takes UV2 on; when UV3 fails, UV4 is re-hung on UV1 and UV2 stays on UV4. A chain that
  // became a tree would leave UV3 two followers, and one of them hanging on a lost vehicle.
  auto scenario = tfc::io::read_scenario(
      tfc::paths::scenario("ch6_safe_area"),
      {"formation.vehicles=4", "formation.theta_deg=[135, 135, 135]", "gusts=[]",
       "visitors=[{vehicle = 2, start_m = [150, -120], velocity_m_s = [0.8, 0.6]}]",
       "events=[{vehicle = 4, t_s = 50, action = \"fail\"}, {vehicle = 4, t_s = 200, action = \"rejoin\"}, "
       "{vehicle = 3, t_s = 250, action = \"fail\"}]",
       "simulation.t_end_s=260"});
  auto& kind = scenario.as<tfc::io::FormationScenario>();
  tfc::VehicleFormation formation(kind.vehicles());
  tfc::sim::simulate(formation, scenario.simulation);
  const auto& f = formation.reference();
  for (const auto& e : f.chain().area_events()) UNSCOPED_INFO("area event: UV" << e.vehicle << " at " << e.t << (e.entered ? " in on " : " out ") << e.parent);
  REQUIRE(f.chain().area_events().size() == 1);
  CHECK(f.chain().area_events()[0].vehicle == 2);
  CHECK(f.chain().area_events()[0].parent == 3);  // joined at the end, before UV4 came back
  CHECK_FALSE(f.chain().active(3));
  CHECK(f.chain().parent(4) == 1);
  CHECK(f.chain().parent(2) == 4);
  for (int i = 2; i <= 4; ++i) {
    if (!f.chain().active(i)) continue;
    INFO("UV" << i);
    CHECK((f.chain().parent(i) == 1 || f.chain().active(f.chain().parent(i))));
  }
}

}  // namespace tfc_test_safe_area
