// Chapter 3 scenarios end to end (SPEC section 3 table) and scenario-file validation.
#include <atomic>
#include <thread>
#include <unistd.h>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <tfc/io/answer_file.hpp>
#include <tfc/io/run.hpp>

#include "test_helpers.hpp"

// A namespace of its own: the test programs compile their files as unity builds.
namespace tfc_test_scenarios {

namespace {
namespace fs = std::filesystem;

nlohmann::json run(const std::string& name, const std::vector<std::string>& overrides = {}) {
  const auto scenario = tfc::io::read_scenario(tfc::paths::scenario(name), overrides);
  const fs::path dir = tfc_test::scratch_dir(name) / "out";
  const auto summary = tfc::io::run_scenario(scenario, dir, false);
  CHECK(fs::exists(dir / "timeseries.csv"));
  CHECK(fs::exists(dir / "summary.json"));
  return summary;
}

// Every setpoint step settles within [lo, hi] s with overshoot below max_os %.
void check_steps(const nlohmann::json& summary, double lo, double hi, double max_os) {
  const auto& m = summary["metrics"];
  for (const auto& step : m["steps"]) {
    INFO("step at " << step["t_step_s"] << " s: " << step.dump());
    REQUIRE(step["settling_time_s"].is_number());
    CHECK(step["settling_time_s"].get<double>() >= lo);
    CHECK(step["settling_time_s"].get<double>() <= hi);
    CHECK(step["overshoot_pct"].get<double>() < max_os);
  }
  CHECK(m["max_abs_rudder_deg"].get<double>() <= m["rudder_limit_deg"].get<double>() + 1e-9);
}

fs::path write_file(const std::string& name, const std::string& text) {
  const fs::path p = tfc_test::scratch_dir("file") / name;
  std::ofstream(p) << text;
  return p;
}
}  // namespace

// Tolerances: the dissertation reads its settling times off plots ("about 70 s").
// We hold each within the band below around its figure and report the exact values
// in docs/reproduction.md. SMC and PD saturate the rudder, so their settling grows
// with the step size; the setpoint steps are 10 to 40 degrees.
TEST_CASE("ch3 SMC heading: settles in about 70 s without overshoot, chattering relay") {
  const auto s = run("ch3_heading_smc");
  check_steps(s, 55, 80, 0.5);
  CHECK(s["metrics"]["relay_switches"].get<long>() > 10000);
  CHECK(s["solver"]["switches"] == s["metrics"]["relay_switches"]);
}

TEST_CASE("ch3 PD heading: settles in about 100 s with under 2 % overshoot") {
  check_steps(run("ch3_heading_pd"), 80, 110, 2.0);
}

TEST_CASE("ch3 LQR servo heading: settles in about 90 s without overshoot") {
  const auto s = run("ch3_heading_lqr");
  check_steps(s, 70, 100, 0.1);
  const auto K = s["metrics"]["lqr_gain"];
  CHECK(K[0].get<double>() == Approx(-0.1732051).epsilon(5e-7));
  CHECK(K[1].get<double>() == Approx(6.298308).epsilon(5e-7));
  CHECK(K[2].get<double>() == Approx(80.24071).epsilon(5e-7));
}

TEST_CASE("ch3 waypoints: every waypoint reached in order by all three controllers", "[long]") {
  for (const std::string c : {"smc", "pd", "lqr"}) {
    INFO(c);
    const auto s = run("ch3_waypoint_" + c);
    const auto& m = s["metrics"];
    CHECK(m["all_waypoints_reached"].get<bool>());
    double last = 0;
    for (const auto& wp : m["waypoints"]) {
      REQUIRE(wp["reached_s"].is_number());
      CHECK(wp["reached_s"].get<double>() > last);
      last = wp["reached_s"].get<double>();
    }
    CHECK(m["max_abs_rudder_deg"].get<double>() <= 60 + 1e-9);
  }
}

TEST_CASE("waypoint heading error is wrapped: no turn goes the long way round") {
  CHECK(tfc::wrap_angle(tfc::deg2rad(-340)) == Approx(tfc::deg2rad(20)));
  CHECK(tfc::wrap_angle(tfc::deg2rad(180)) == Approx(tfc::pi));
  CHECK(tfc::wrap_angle(tfc::deg2rad(-180)) == Approx(tfc::pi));
  // Heading 170 deg, waypoint at bearing -170 deg: a 20 deg turn to port (r > 0),
  // not 340 deg to starboard.
  const double b = tfc::deg2rad(-170);
  const std::string wp = "[[" + std::to_string(300 * std::cos(b)) + ", " + std::to_string(300 * std::sin(b)) + "]]";
  const auto scenario = tfc::io::read_scenario(
      tfc::paths::scenario("ch3_waypoint_lqr"),
      {"route.initial_heading_deg=170", "route.waypoints_m=" + wp, "simulation.t_end_s=400"});
  tfc::HeadingAutopilot system(scenario.as<tfc::io::HeadingScenario>().autopilot);
  const auto result = tfc::sim::simulate(system, scenario.simulation);
  const auto error = result.table.column("error_deg"), r = result.table.column("r_deg_s");
  CHECK(error.front() == Approx(20).margin(1e-6));
  double worst = 0;
  for (double e : error) worst = std::max(worst, std::abs(e));
  CHECK(worst < 45);  // grows a little while the slow ship starts turning, never flips
  CHECK(r[20] > 0);
  CHECK(result.table.column("psi_deg").back() > 170);  // turned to port, through 180
  CHECK(system.waypoint_times().size() == 1);
}

TEST_CASE("waypoints: a waypoint whose circle the ship is inside already is reached on entry, not on exit") {
  // Entering the first circle (x = 90) puts the ship inside the second one (centre 92, 0):
  // counted on exit, the second would never be reached, since the ship steers to its centre.
  auto c = tfc::io::read_scenario(tfc::paths::scenario("ch3_waypoint_lqr"),
                                  {"route.waypoints_m=[[100, 0], [92, 0], [92, 200]]", "route.acceptance_radius_m=10",
                                   "route.speed_m_s=1"})
               .as<tfc::io::HeadingScenario>()
               .autopilot;
  tfc::HeadingAutopilot ship(c);
  tfc::sim::simulate(ship, {0, 400, 0.5});
  const auto& times = ship.waypoint_times();
  REQUIRE(times.size() == 3);
  CHECK(times[0] == Approx(90).margin(0.5));
  CHECK(times[1] == times[0]);
  CHECK(times[2] > times[1] + 150);
}

TEST_CASE("heading estimation: the raw compass and gyro make the rudder chatter, the Kalman filter gives it back its calm", "[long]") {
  const auto truth = run("ch3_heading_lqr")["metrics"], raw = run("ch3_heading_lqr_raw")["metrics"],
             lqg = run("ch3_heading_lqg")["metrics"];
  const double tv_truth = truth["rudder_total_variation_deg"], tv_raw = raw["rudder_total_variation_deg"],
               tv_lqg = lqg["rudder_total_variation_deg"];
  // 1 deg of compass noise times the heading gain 6.3 at 10 Hz: the raw rudder travels 85 000 deg.
  CHECK(tv_raw > 100 * tv_truth);
  CHECK(tv_lqg < 3 * tv_truth);
  CHECK(tv_raw > 50 * tv_lqg);
  CHECK(double(raw["max_abs_rudder_deg"]) == Approx(45));  // at its limit
  // The filter reads the heading ten times better than the compass does.
  CHECK(double(raw["estimation"]["heading_error_rms_deg"]) == Approx(1).epsilon(0.05));
  CHECK(double(lqg["estimation"]["heading_error_rms_deg"]) < 0.1);
  // Consistent: the innovations' mean normalised square is 1 (10 100 updates: +-0.03).
  CHECK(double(lqg["estimation"]["nis_mean_per_row"]) == Approx(1).margin(0.03));
  for (const auto& step : lqg["steps"]) CHECK(double(step["steady_state_error_deg"]) < 0.2);
}

TEST_CASE("heading estimation: bad sensors and estimators are refused with the key") {
  const auto refused = [](const std::vector<std::string>& sets, const std::string& message) {
    REQUIRE_TFC_ERROR(tfc::io::read_scenario(tfc::paths::scenario("ch3_heading_lqg"), sets), tfc::ErrorCode::scenario, message);
  };
  refused({"sensors.compass_period_s=0"}, "key 'sensors.compass_period_s': value 0 is out of range");
  refused({"sensors.compass_sigma_deg=-1"}, "key 'sensors.compass_sigma_deg': value -1 is out of range");
  refused({"estimator.type=\"particle\""}, "key 'estimator.type': 'particle' is not one of: kalman, none");
  refused({"estimator.process_noise=-1"}, "key 'estimator.process_noise': value -1 is out of range");
  refused({"ship.model=\"nomoto2\"", "controller.Q=[3, 1000, 0.1, 0.1]"}, "key 'sensors': needs ship.model \"nomoto1\" or \"mariner\"");
  const auto text = [] {
    std::ifstream in(tfc::paths::scenario("ch3_heading_lqr_raw"));
    std::stringstream s;
    s << in.rdbuf();
    return s.str();
  }();
  const auto no_gyro = write_file("tfc_no_gyro.toml", std::string(text).replace(text.find("gyro_sigma_deg_s = 0.05\n"), 24, ""));
  REQUIRE_TFC_ERROR(tfc::io::read_scenario(no_gyro.string()), tfc::ErrorCode::scenario,
                    "key 'sensors.gyro_sigma_deg_s': is required with [estimator] type = \"none\"");
}

TEST_CASE("bad scenario files are refused with file, key and line") {
  const auto base = std::string("name = \"bad\"\nkind = \"heading\"\n[simulation]\nt_end_s = 10\n") +
                    "[controller]\ntype = \"smc\"\nlambda = 7\nbeta = 100\n" +
                    "[setpoints]\ntimes_s = [0, 1]\nheading_deg = [0, 10]\n";
  const auto refused = [](const std::string& text, const std::string& message) {
    const auto path = write_file("tfc_bad.toml", text);
    REQUIRE_TFC_ERROR(tfc::io::read_scenario(path.string()), tfc::ErrorCode::scenario, message);
  };
  CHECK_NOTHROW(tfc::io::read_scenario(write_file("tfc_good.toml", base).string()));
  refused(base + "[ship]\nrudder_limt_deg = 30\n", "tfc_bad.toml:13: key 'ship.rudder_limt_deg': unknown key");
  refused(std::string(base).replace(base.find("t_end_s = 10"), 12, "t_end_s = \"long\""),
          "tfc_bad.toml:4: key 'simulation.t_end_s': expected a number, got a string");
  refused(base + "[ship]\nrudder_limit_deg = 120\n", "key 'ship.rudder_limit_deg': value 120 is out of range [0.001, 90]");
  refused(std::string(base).replace(base.find("type = \"smc\"\n"), 13, ""), "key 'controller.type': is required");
  refused(std::string(base).replace(base.find("type = \"smc\""), 12, "type = \"fuzzy\""),
          "key 'controller.type': 'fuzzy' is not one of: smc, pid, lqr");
  refused(base + "[ship\n", "tfc_bad.toml:12: Error while parsing table header");  // syntax error
  refused(std::string(base).replace(base.find("heading_deg = [0, 10]"), 21, "heading_deg = [0]"),
          "key 'setpoints.heading_deg': needs one value per entry of times_s");
  REQUIRE_TFC_ERROR(tfc::io::read_scenario(write_file("tfc_good.toml", base).string(), {"controller.beta=-1"}),
                    tfc::ErrorCode::scenario, "key 'controller.beta': value -1 is out of range");
  REQUIRE_TFC_ERROR(tfc::io::read_scenario(write_file("tfc_good.toml", base).string(), {"nonsense"}),
                    tfc::ErrorCode::scenario, "expected key=value");
}

TEST_CASE("outputs are all or nothing, and tfc replaces only what it wrote") {
  const fs::path root = tfc_test::scratch_dir("partial");
  const fs::path dir = root / "out";
  const auto staged = [&] {  // what is left beside the target but the target
    int n = 0;
    for (const auto& e : fs::directory_iterator(root)) n += e.path() != dir;
    return n;
  };
  {
    tfc::io::OutputSet out(dir);
    std::ofstream(out.stage("timeseries.csv")) << "t\n0\n";
    // destroyed without commit(): a failed run
  }
  CHECK_FALSE(fs::exists(dir));
  CHECK(staged() == 0);
  {
    tfc::io::OutputSet out(dir);
    std::ofstream(out.stage("timeseries.csv")) << "t\n0\n";
    std::ofstream(out.stage("summary.json")) << "{}\n";
    out.commit();
  }
  CHECK(fs::exists(dir / "timeseries.csv"));
  CHECK(fs::exists(dir / ".tfc-output"));
  {  // a second run replaces the folder as a whole: no file of the first survives
    tfc::io::OutputSet out(dir);
    std::ofstream(out.stage("summary.json")) << "{}\n";
    CHECK(fs::exists(dir / "timeseries.csv"));  // the earlier output stays until the commit
    out.commit();
  }
  CHECK(fs::exists(dir / "summary.json"));
  CHECK_FALSE(fs::exists(dir / "timeseries.csv"));
  {  // a failed run leaves the earlier result as it was
    tfc::io::OutputSet out(dir);
    std::ofstream(out.stage("timeseries.csv")) << "t\n1\n";
  }
  CHECK(fs::exists(dir / "summary.json"));
  CHECK(staged() == 0);  // no staging folder left behind

  // A folder of the user's, even one holding a summary.json, is refused and kept.
  const fs::path mine = root / "mine";
  fs::create_directories(mine);
  std::ofstream(mine / "precious.txt") << "keep\n";
  std::ofstream(mine / "summary.json") << "{}\n";
  REQUIRE_TFC_ERROR(tfc::io::OutputSet{mine}, tfc::ErrorCode::invalid_argument, "is not empty and not a tfc result");
  CHECK(fs::exists(mine / "precious.txt"));
  std::ofstream(root / "file") << "a file\n";
  REQUIRE_TFC_ERROR(tfc::io::OutputSet{root / "file"}, tfc::ErrorCode::invalid_argument, "exists and is not a folder");
  fs::remove(root / "file");
  REQUIRE_TFC_ERROR(tfc::io::OutputSet{"."}, tfc::ErrorCode::invalid_argument, "is the working folder or holds it");
  REQUIRE_TFC_ERROR(tfc::io::OutputSet{fs::current_path().parent_path()}, tfc::ErrorCode::invalid_argument,
                    "is the working folder or holds it");
  fs::remove_all(mine);

  // A staging folder whose process is gone (a run killed) is removed by the next run; one of
  // a process still running, or without tfc's mark, is not.
  const fs::path dead = root / ".out.partial-999999999-0", alive = root / (".out.partial-" + std::to_string(::getppid()) + "-0"),
                 foreign = root / ".out.partial-999999998-0";
  for (const auto& d : {dead, alive, foreign}) fs::create_directories(d);
  std::ofstream(dead / ".tfc-output") << "";
  std::ofstream(alive / ".tfc-output") << "";
  { tfc::io::OutputSet out(dir); }
  CHECK_FALSE(fs::exists(dead));
  CHECK(fs::exists(alive));
  CHECK(fs::exists(foreign));
}

TEST_CASE("outputs: concurrent runs into one folder never lose a finished result") {
  const fs::path dir = tfc_test::scratch_dir("concurrent") / "out";
  std::vector<std::thread> runs;
  std::atomic<int> missing{0};
  for (int r = 0; r < 4; ++r)
    runs.emplace_back([&, r] {
      for (int k = 0; k < 40; ++k) {
        {
          tfc::io::OutputSet out(dir);
          std::ofstream(out.stage("summary.json")) << "{\"run\": " << r << "}\n";
          out.commit();
        }
        if (!fs::exists(dir / "summary.json")) ++missing;
      }
    });
  for (auto& t : runs) t.join();
  CHECK(missing == 0);
  int left = 0;
  for (const auto& e : fs::directory_iterator(dir.parent_path())) left += e.path() != dir;
  CHECK(left == 0);
}

TEST_CASE("scenario values the models cannot use are refused when the file is read, naming the key", "[errors]") {
  const auto refused = [](const std::string& name, const std::vector<std::string>& overrides, const std::string& text) {
    INFO(name << " " << text);
    REQUIRE_TFC_ERROR(tfc::io::read_scenario(tfc::paths::scenario(name), overrides), tfc::ErrorCode::scenario, text);
  };
  for (const char* bad : {"nan", "inf", "-inf"}) {
    refused("ch3_waypoint_lqr", {std::string("route.waypoints_m=[[") + bad + ", 0]]"}, "key 'route.waypoints_m': value");
    refused("ch3_heading_lqr", {std::string("controller.R=") + bad}, "key 'controller.R': value");
    refused("ch4_formation_lqr", {std::string("disturbance.pulse_amplitude_n=") + bad}, "key 'disturbance.pulse_amplitude_n': value");
    refused("ch6_safe_area", {std::string("gusts=[{vehicle = 4, t_s = 100, duration_s = 20, force_n = ") + bad + "}]"},
            "key 'gusts[0].force_n': value");
  }
  refused("ch3_heading_lqr", {"controller.R=1e400"}, "key 'controller.R'");  // inf as TOML reads it
  refused("ch6_followers_nomoto_lqr", {"followers.steerage_way_m_s=3"},
          "key 'followers.steerage_way_m_s': 3 is not below the top speed 3 m/s");
  refused("ch6_followers_nomoto_lqr", {"followers.T3=20"}, "key 'followers.T3': unknown key");  // the old hull's
  refused("ch3_heading_lqr", {"name=\"a/b\""}, "key 'name': 'a/b' holds a path separator");
  refused("ch3_heading_lqr", {"name=\"..\""}, "key 'name': '..' is not a name");
  refused("ch3_heading_lqr", {"controller.R=\"five\""}, "key 'controller.R': expected a number, got a string");
  refused("ch3_heading_lqr", {"controller.R=0"}, "key 'controller.R': value 0 is out of range");
  refused("ch3_heading_lqr", {"controller.R=-1"}, "key 'controller.R': value -1 is out of range");
  refused("ch4_formation_lqr", {"formation.vehicles=-3"}, "key 'formation.vehicles': value -3 is out of range");
  refused("ch4_formation_lqr", {"formation.vehicles=1e12"}, "key 'formation.vehicles': value 1e+12 is out of range [2, 100000]");
  refused("ch4_formation_lqr", {"formation.vehicles=true"}, "key 'formation.vehicles': expected a whole number, got a boolean");
  refused("ch4_formation_lqr", {"simulation.t_end_s=nan"}, "key 'simulation.t_end_s'");
  refused("ch4_formation_lqr", {"simulation.output_interval_s=0"}, "key 'simulation.output_interval_s'");
}

namespace {
/// The dotted keys of a table's numbers and arrays of numbers (arrays of tables left out:
/// --set cannot name their entries), with whether each is an array.
void numeric_keys(const toml::table& table, const std::string& prefix, std::vector<std::pair<std::string, bool>>& out) {
  for (const auto& [k, node] : table) {
    const std::string key = prefix + std::string(k.str());
    if (const auto* sub = node.as_table()) {
      numeric_keys(*sub, key + ".", out);
    } else if (node.is_number()) {
      out.emplace_back(key, false);
    } else if (const auto* array = node.as_array(); array && !array->empty() && array->get(0)->is_number()) {
      out.emplace_back(key, true);
    }
  }
}
}  // namespace

TEST_CASE("every number of every shipped scenario refuses nan, inf and a string, naming its key", "[errors][long]") {
  long checked = 0;
  for (const auto& entry : fs::directory_iterator(tfc::paths::scenario_dir)) {
    if (entry.path().extension() != ".toml") continue;
    std::vector<std::pair<std::string, bool>> keys;
    numeric_keys(tfc::io::parse_toml_file(entry.path().string()), "", keys);
    for (const auto& [key, array] : keys) {
      for (const std::string bad : {"nan", "inf", "-inf", "\"text\""}) {
        const std::string value = array ? "[" + bad + "]" : bad;
        INFO(entry.path().filename().string() << ": --set " << key << "=" << value);
        try {
          (void)tfc::io::read_scenario(entry.path().string(), {key + "=" + value});
          FAIL("accepted");
        } catch (const tfc::ScenarioError& e) {
          CHECK_THAT(std::string(e.what()), Catch::Matchers::Contains("key '" + key + "'"));
        }
        ++checked;
      }
    }
  }
  CHECK(checked > 1000);
}

TEST_CASE("scenario texts past the bounds are refused before they are parsed", "[errors]") {
  const auto refused = [](const std::string& text, const std::string& message) {
    INFO(message);
    REQUIRE_TFC_ERROR(tfc::io::check_toml_bounds(text, "s.toml"), tfc::ErrorCode::scenario, message);
  };
  std::string deep = "[a";
  for (int i = 0; i < 20; ++i) deep += ".a";
  refused(deep + "]\n", "s.toml:1: a key of 21 dotted parts, more than 16");
  refused("x = " + std::string(17, '[') + std::string(17, ']') + "\n", "s.toml:1: arrays and tables nested more than 16 deep");
  refused("x = {" + deep.substr(1) + " = 1}\n", "a key of 21 dotted parts");
  std::string wide = "x = [";
  for (int i = 0; i < 100000; ++i) wide += "1,";
  refused(wide + "1]\n", "an array of more than 100000 entries");
  // What the bounds let through: numbers, dates, strings with dots and brackets, comments.
  CHECK_NOTHROW(tfc::io::check_toml_bounds("a.b.c = 1.5 # a.b.c.d.e.f.g.h.i.j.k.l.m.n.o.p.q.r\nd = \"a.b.c.d.e.f.g.h.i.j.k.l.m.n.o.p.q.r [[[[[[[[[[[[[[[[[[\"\n"
                                           "t = 1979-05-27T07:32:00.999\n[[x.y]]\nz = [[1.5, 2.5], [3.5e-3, 4]]\n", "s.toml"));
}

TEST_CASE("answer files: numbers within tolerance agree, every other difference is named by its pointer") {
  const auto summary = nlohmann::json::parse(R"({"scenario": "s", "solver": {"switches": 10, "events": 3, "steps": 99},
      "metrics": {"a": 1.0, "steps": [{"t": 2.0}], "name": "x"}})");
  auto answer = tfc::io::answer_of(summary);
  CHECK(answer["counts"]["switches"] == 10);
  CHECK_FALSE(answer.contains("solver"));  // step counts and wall time are the engine's
  CHECK(tfc::io::compare_to_answer(summary, answer).empty());

  answer["metrics"]["a"] = 1.0 + 5e-7;  // inside the default 1e-9 + 1e-6 |answer|
  CHECK(tfc::io::compare_to_answer(summary, answer).empty());
  answer["metrics"]["a"] = 1.01;
  auto d = tfc::io::compare_to_answer(summary, answer);
  REQUIRE(d.size() == 1);
  CHECK_THAT(d[0], Catch::Matchers::StartsWith("/metrics/a: 1.0 differs from the answer 1.01"));
  answer["tolerances"] = {{"/metrics/a", {{"relative", 0.02}}}};  // a looser band for one value
  CHECK(tfc::io::compare_to_answer(summary, answer).empty());
  answer["tolerances"] = {{"/metrics/ab", {{"relative", 0.02}}}};  // a prefix of the name only: no match
  CHECK(tfc::io::compare_to_answer(summary, answer).size() == 1);
  answer.erase("tolerances");
  answer["metrics"]["a"] = 1.0;

  answer["metrics"]["steps"][0]["t"] = 3.0;
  answer["metrics"]["name"] = "y";
  answer["metrics"]["gone"] = 1;
  answer["counts"]["switches"] = 12;  // 10 against 12: past the counts' 2 %
  d = tfc::io::compare_to_answer(summary, answer);
  REQUIRE(d.size() == 4);
  const auto all = [&] {
    std::string s;
    for (const auto& line : d) s += line + "\n";
    return s;
  }();
  CHECK_THAT(all, Catch::Matchers::Contains("/metrics/steps/0/t: 2.0 differs from the answer 3.0"));
  CHECK_THAT(all, Catch::Matchers::Contains("/metrics/name: \"x\" where the answer has \"y\""));
  CHECK_THAT(all, Catch::Matchers::Contains("/metrics/gone: missing from the run"));
  CHECK_THAT(all, Catch::Matchers::Contains("/counts/switches: 10 differs from the answer 12"));
  // Event counts agree within 2 %, whatever the file's "tolerance"; "tolerances" can name them.
  const auto counted = nlohmann::json::parse(R"({"scenario": "s", "solver": {"switches": 196002, "events": 3},
      "metrics": {"links": [{"relay_switches": 49000, "count": 3}]}})");
  auto expected = tfc::io::answer_of(counted);
  expected["counts"]["switches"] = 196002 * 1.019;
  expected["metrics"]["links"][0]["relay_switches"] = 49000 * 0.981;
  CHECK(tfc::io::compare_to_answer(counted, expected).empty());
  expected["counts"]["switches"] = 196002 * 1.03;
  expected["metrics"]["links"][0]["count"] = 4;  // a number of links, not of events: exact
  CHECK(tfc::io::compare_to_answer(counted, expected).size() == 2);
  expected["tolerances"] = {{"/counts/switches", {{"relative", 0.05}}}};
  CHECK(tfc::io::compare_to_answer(counted, expected).size() == 1);
  answer = tfc::io::answer_of(summary);
  answer["metrics"].erase("name");
  CHECK(tfc::io::compare_to_answer(summary, answer) ==
        std::vector<std::string>{"/metrics/name: new in the run (\"x\"), not in the answer file"});

  const auto file = tfc_test::scratch_dir("answer") / "s.json";
  answer = tfc::io::answer_of(summary);
  answer["tolerance"] = {{"relative", 1e-3}};
  std::ofstream(file) << answer.dump();
  tfc::io::write_answer_file(summary, file);  // rewriting keeps the file's tolerance
  CHECK(tfc::io::read_answer_file(file)["tolerance"]["relative"] == 1e-3);
  REQUIRE_TFC_ERROR(tfc::io::read_answer_file(file.parent_path() / "none.json"), tfc::ErrorCode::invalid_argument,
                    "cannot open the answer file");
}

}  // namespace tfc_test_scenarios
