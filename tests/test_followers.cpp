// Chapter 6, followers with dynamics of their own (tfc/formation/vehicle_formation.hpp),
// through their scenarios: ideally fast followers give back the kinematic chain; ships
// keep up with LQR and PID links and cannot with the SMC's; robots at the NXT's scale;
// the refused inputs.
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <tfc/io/run.hpp>

#include "test_helpers.hpp"

namespace {
namespace fs = std::filesystem;

struct Run {
  nlohmann::json summary;
  std::map<std::string, std::vector<double>> columns;
  const nlohmann::json& followers() const { return summary["metrics"]["followers"]; }
};

Run run(const std::string& name, const std::vector<std::string>& overrides = {}) {
  const fs::path dir = tfc_test::scratch_dir("followers");
  Run r;
  r.summary = tfc::io::run_scenario(tfc::io::read_scenario(tfc::paths::scenario(name), overrides), dir, false);
  std::ifstream in(dir / "timeseries.csv");
  std::string line, cell;
  std::getline(in, line);
  std::vector<std::string> names;
  for (std::stringstream s(line); std::getline(s, cell, ',');) names.push_back(cell);
  while (std::getline(in, line)) {
    std::stringstream s(line);
    for (const auto& n : names) {
      std::getline(s, cell, ',');
      r.columns[n].push_back(std::stod(cell));
    }
  }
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
  const std::vector<std::string> span{"simulation.t_end_s=300"};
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

TEST_CASE("followers: ships keep up with LQR and PID links, within their own speed") {
  for (const char* name : {"ch6_followers_nomoto_lqr", "ch6_followers_nomoto_pid"}) {
    INFO(name);
    const auto r = run(name);
    const auto& f = r.followers();
    INFO(f.dump());
    CHECK(f["keep_up"].get<bool>());
    CHECK(f["tracking_error_settled_max_m"].get<double>() < 0.3);  // measured 0.16 m
    CHECK(f["shape_bearing_error_max_deg"].get<double>() < 0.5);
    for (const auto& v : f["vehicles"]) CHECK(v["peak_speed_m_s"].get<double>() <= 3.0 + 1e-9);
    // The columns of the tensegrity points and the actuators are written.
    for (const char* c : {"uv2_ref_x_m", "uv4_ref_y_m", "uv3_rudder_deg", "uv3_throttle", "link3_measured_m"})
      CHECK(r.columns.count(c) == 1);
  }
  // LQR's links are measured within 0.13 m of the setpoint between the vehicles; PID's
  // keep their steady error |w| / (k + P) of up to 2 m.
  CHECK(run("ch6_followers_nomoto_lqr").followers()["shape_distance_error_max_m"].get<double>() < 0.3);
}

TEST_CASE("followers: ships cannot follow the SMC's links, and the metrics say so", "[long]") {
  const auto r = run("ch6_followers_nomoto_smc", {"simulation.t_end_s=100"});
  const auto& f = r.followers();
  INFO(f.dump());
  // The links reach 26 m in a few seconds at more than 20 m/s, and then chatter at
  // +-20 m/s; a ship of 3 m/s is left behind, its rudder at the limit.
  CHECK(r.summary["metrics"]["links"][0]["setpoint_changes"][0]["peak_speed_m_s"].get<double>() > 20);
  CHECK_FALSE(f["keep_up"].get<bool>());
  CHECK(f["tracking_error_settled_max_m"].get<double>() > 10);
  for (const auto& v : f["vehicles"]) {
    CHECK(v["peak_speed_m_s"].get<double>() <= 3.0 + 1e-9);
    CHECK(v["saturation_time_s"].get<double>() > 50);
  }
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
