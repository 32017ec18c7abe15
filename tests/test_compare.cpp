// The tensegrity chain against consensus over a graph on the same task (issue 28):
// tfc/graph/chain_consensus.hpp's formation holding the chain's shape about UV1, a lost
// vehicle, and the compare scenario kind's measures, refusals and claims.
#include <cmath>
#include <tfc/graph/chain_consensus.hpp>
#include <tfc/io/run.hpp>
#include <tfc/sim/block_system.hpp>
#include <tfc/sim/simulator.hpp>

#include "test_helpers.hpp"

// A namespace of its own: the test programs compile their files as unity builds.
namespace tfc_test_compare {

/// The compare scenario's task at m vehicles, as read from its file.
tfc::FormationConfig task(int m, std::vector<std::string> overrides = {}) {
  overrides.push_back("compare.vehicles=[" + std::to_string(m) + "]");
  const auto s = tfc::io::read_scenario(tfc::paths::scenario("compare_tensegrity_consensus"), overrides);
  return s.as<tfc::io::CompareScenario>().formations.front();
}

/// Vehicle i's distance from its place q_1 + l R(psi) c_i in the run's last sample.
double final_error(const tfc::sim::SimulationResult& r, const tfc::FormationConfig& f, int i, double l) {
  const auto last = [&](const std::string& column) { return r.table.column(column).back(); };
  const auto c = tfc::chain_places(f)[std::size_t(i - 1)];
  const double psi = last("uv1_7"), cs = std::cos(psi), sn = std::sin(psi);
  const std::string uv = "uv" + std::to_string(i);
  return std::hypot(last(uv + "_1") - last("uv1_1") - l * (cs * c.x - sn * c.y),
                    last(uv + "_2") - last("uv1_2") - l * (sn * c.x + cs * c.y));
}

TEST_CASE("compare: consensus on the chain's places holds the shape about UV1, through a step and a loss") {
  // No disturbance: each vehicle comes to its place after the setpoint's step (26 -> 30 m at
  // 100 s) and stays there as UV1 turns. UV2 lost at 250 s stops where it is; the others,
  // which read UV1 or each other, hold their places (the graph keeps UV2's place open).
  auto f = task(6, {"disturbance.pulse_amplitude_n=0", "disturbance.stair_values_n=[0]", "setpoints.times_s=[0, 100]",
                    "setpoints.distance_m=[26, 30]", "simulation.t_end_s=250"});
  tfc::ChainConsensusConfig c{f, 3, 21.4, 45.2};
  const auto graph = tfc::chain_consensus_graph(c);
  CHECK(graph.vertices() == 6);
  tfc::sim::BlockSystem system(tfc::chain_consensus_diagram(c, graph));
  const auto r = tfc::sim::simulate(system, tfc::sim::SimulationOptions(0, 250, 0.5));
  for (int i = 2; i <= 6; ++i) CHECK(final_error(r, f, i, 30) < 0.05);  // UV1 turns at 300 m: a small lag
  // Lost at 250 s, back at 350 s (the file's events).
  c.formation.events = task(6).events;
  REQUIRE(c.formation.events.size() == 2);
  tfc::sim::BlockSystem lost(tfc::chain_consensus_diagram(c, graph));
  const auto l = tfc::sim::simulate(lost, tfc::sim::SimulationOptions(0, 340, 0.5));
  const auto x2 = l.table.column("uv2_1");
  const auto at = [](double t) { return std::size_t(t / 0.5); };
  CHECK(x2[at(340)] == Approx(x2[at(251)]).margin(1e-12));  // UV2 stays where it stopped
  CHECK(std::abs(x2[at(249)] - x2[at(240)]) > 1);           // while it was moving before
  for (int i = 3; i <= 6; ++i) CHECK(final_error(l, f, i, 30) < 0.5);
  CHECK(final_error(l, f, 2, 30) > 50);
}

TEST_CASE("compare: the kind runs both designs on the same cases and says where each wins", "[long]") {
  const auto dir = tfc_test::scratch_dir("compare");
  const auto s = tfc::io::read_scenario(tfc::paths::scenario("compare_tensegrity_consensus"),
                                        {"compare.vehicles=[4, 20]", "compare.cases=[\"route\", \"loss\"]"});
  const auto summary = tfc::io::run_scenario(s, dir, false);
  const auto& runs = summary["metrics"]["runs"];
  REQUIRE(runs.size() == 8);  // 2 counts x 2 cases x 2 designs
  const auto run = [&](const char* design, int m, const char* name) {
    for (const auto& r : runs)
      if (r["design"] == design && r["vehicles"] == m && r["case"] == name) return r;
    FAIL("no run " << design << " " << m << " " << name);
    return nlohmann::json();
  };
  // The chain's errors add up along it: vehicle k's peak grows with k (string instability
  // of positions, each link's own error alike); the LQR links' integrator removes the
  // disturbance's steady error, which the consensus law (no integral) keeps.
  for (const int m : {4, 20}) {
    const auto chain = run("tensegrity", m, "route"), graph = run("consensus", m, "route");
    const auto peaks = chain["peak_error_by_vehicle_m"].get<std::vector<double>>();
    CHECK(peaks.size() == std::size_t(m - 1));
    for (std::size_t k = 2; k < peaks.size(); k += 2) CHECK(peaks[k] > peaks[k - 2]);
    CHECK(chain["steady_error_m"].get<double>() < 0.1 * graph["steady_error_m"].get<double>());
    CHECK(chain["survives"] == true);
  }
  // At 4 vehicles consensus is faster and closer; at 20 its slow modes keep the error.
  CHECK(run("consensus", 4, "route")["settling_time_s"].get<double>() < run("tensegrity", 4, "route")["settling_time_s"].get<double>());
  CHECK(run("consensus", 4, "route")["peak_error_m"].get<double>() < run("tensegrity", 4, "route")["peak_error_m"].get<double>());
  CHECK(run("consensus", 20, "route")["settling_time_s"].is_null());
  // A lost vehicle: back at its place after the re-join, consensus in less than half the
  // chain's time (11 s against 28 s: a PD on its whole error against a servo on the link).
  for (const int m : {4, 20}) {
    const auto chain = run("tensegrity", m, "loss"), graph = run("consensus", m, "loss");
    CHECK(graph["recovered_s"].get<double>() < 0.5 * chain["recovered_s"].get<double>());
    CHECK(chain["survives"] == true);
    CHECK(graph["survives"] == true);
  }
  CHECK(run("consensus", 20, "loss")["settles"] == false);  // its quiet ends stay outside the band
  // The delay that breaks each: the LQR link's margin (ch6: 35.8 ms); none on the others alone for the graph.
  const auto& designs = summary["metrics"]["designs"];
  CHECK(designs[0]["tensegrity"]["breaking_delay_s"].get<double>() == Approx(0.0358).epsilon(0.01));
  CHECK(designs[0]["consensus"]["breaking_delay_s"].is_null());
  CHECK(designs[0]["consensus"]["losses"][0]["all_reach_uv1"] == true);
  CHECK(std::filesystem::exists(dir / "compare.csv"));
}

TEST_CASE("compare: a scenario of the kind is refused by key where it cannot run", "[errors]") {
  const auto read = [](std::vector<std::string> overrides) {
    (void)tfc::io::read_scenario(tfc::paths::scenario("compare_tensegrity_consensus"), overrides);
  };
  CHECK_THROWS_WITH(read({"formation.vehicles=6"}), Catch::Matchers::Contains("the compare kind takes its counts from compare.vehicles"));
  CHECK_THROWS_WITH(read({"compare.cases=[\"route\", \"route\"]"}), Catch::Matchers::Contains("'route' is given twice"));
  CHECK_THROWS_WITH(read({"compare.cases=[\"storm\"]"}), Catch::Matchers::Contains("'storm' is not one of: route, loss, network"));
  CHECK_THROWS_WITH(read({"compare.vehicles=[4.5]"}), Catch::Matchers::Contains("a vehicle count is a whole number, not 4.5"));
  CHECK_THROWS_WITH(read({"consensus.kp=0"}), Catch::Matchers::Contains("key 'consensus.kp'"));
  CHECK_THROWS_WITH(read({"formation.phi_deg=[10]"}), Catch::Matchers::Contains("the compare kind runs in the plane"));
}

}  // namespace tfc_test_compare
