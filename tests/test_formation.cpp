// Chapter 4 formation: link gains, setpoint tracking per controller, disturbance
// rejection, rest length, eq. 4.1 geometry, vehicle loss and re-joining.
#include <filesystem>
#include <tfc/formation/formation_dot.hpp>
#include <tfc/io/formation_report.hpp>

#include "test_helpers.hpp"

// A namespace of its own: the test programs compile their files as unity builds.
namespace tfc_test_formation {

namespace {

struct Run {
  tfc::io::Scenario scenario;
  std::unique_ptr<tfc::Formation> formation;
  tfc::sim::SimulationResult result;
  nlohmann::json metrics;
};
Run run(const std::string& name, const std::vector<std::string>& overrides = {}) {
  Run r{tfc::io::read_scenario(tfc::paths::scenario(name), overrides), nullptr, {tfc::sim::Recorder({}), {}}, {}};
  r.formation = std::make_unique<tfc::Formation>(r.scenario.as<tfc::io::FormationScenario>().formation);
  r.result = tfc::sim::simulate(*r.formation, r.scenario.simulation);
  r.metrics = tfc::io::formation_metrics(*r.formation, r.result, r.scenario.simulation.t_end);
  return r;
}
const nlohmann::json& first_change(const Run& r, int link = 0) {
  return r.metrics["links"][link]["setpoint_changes"][0];
}
}  // namespace

TEST_CASE("ch4 LQR links: K = [-2.83, 20.37, 44.19], 26 m in about 21 s, speed under 3.5 m/s") {
  const auto r = run("ch4_formation_lqr");
  const auto& K = r.metrics["link_lqr_gain"];
  CHECK(K[0].get<double>() == Approx(-2.83).margin(0.005));
  CHECK(K[1].get<double>() == Approx(20.37).margin(0.005));
  CHECK(K[2].get<double>() == Approx(44.19).margin(0.005));
  for (int j = 0; j < 3; ++j)
    for (const auto& change : r.metrics["links"][j]["setpoint_changes"]) {
      INFO(change.dump());
      REQUIRE(change["reached_s"].is_number());       // every setpoint reached
      CHECK(change["peak_speed_m_s"].get<double>() < 3.5);
    }
  // Dissertation: "roughly 25 s"; the SPEC's independent implementation: 21 s, 2.4 m/s.
  CHECK(first_change(r)["reached_s"].get<double>() == Approx(21.7).margin(2));
  CHECK(first_change(r)["peak_speed_m_s"].get<double>() == Approx(2.4).margin(0.2));
  CHECK(r.metrics["waypoints_reached"].get<std::size_t>() >= 2);
}

TEST_CASE("ch4 PID and SMC links reach every setpoint, LQR rejects the disturbance best", "[long]") {
  const auto lqr = run("ch4_formation_lqr");
  const auto pid = run("ch4_formation_pid");
  // I = 0 leaves a steady error |w| / (k + P) of up to 2 m, so the 2 % band can stay
  // out of reach; "reaches every setpoint" is held as: within that offset at the
  // window's end.
  const auto& d = pid.result.table;
  const auto dist = d.column("link1_d_m"), setpoint = d.column("link1_setpoint_m");
  for (double end : {99.9, 199.9, 299.9, 399.9, 499.9, 599.9, 699.9}) {
    const auto k = std::size_t(std::lround(end / 0.1));
    INFO("t = " << end);
    CHECK(std::abs(dist[k] - setpoint[k]) <= 3.0 / 1.5 + 0.05);
  }
  const double pid_rms = pid.metrics["disturbance_error_rms_worst_m"].get<double>();
  const double lqr_rms = lqr.metrics["disturbance_error_rms_worst_m"].get<double>();
  CHECK(lqr_rms < pid_rms);
  CHECK(pid_rms == Approx(1.2).margin(0.2));  // |w| / (k + P) averaged over the stair values
  CHECK(lqr_rms < 0.01);

  // SMC over the first setpoint window (the full 700 s run is the benchmark's job).
  const auto smc = run("ch4_formation_smc", {"simulation.t_end_s=100"});
  CHECK(first_change(smc)["reached_s"].get<double>() < 6);
  CHECK(first_change(smc)["peak_speed_m_s"].get<double>() > 20);
  CHECK(smc.metrics["relay_switches_per_s"].get<double>() > 50);
  CHECK(smc.metrics["disturbance_error_rms_worst_m"].get<double>() > lqr_rms);
}

TEST_CASE("rest length = setpoint: force ~ 0 at equilibrium, rest length 0: force ~ k d") {
  const auto free = run("ch4_formation_lqr", {"disturbance.enabled=false", "simulation.t_end_s=100"});
  const auto F = free.result.table.column("link1_force_n");
  CHECK(std::abs(F.back()) < 1e-3);
  const auto zero = run("ch4_formation_lqr", {"disturbance.enabled=false", "simulation.t_end_s=100",
                                              "formation.rest_length=\"zero\""});
  CHECK(zero.result.table.column("link1_force_n").back() == Approx(26).margin(0.05));
}

TEST_CASE("eq. 4.1: each follower sits at d (cos(theta + psi), sin(theta + psi)) from its reference") {
  const auto r = run("ch4_formation_lqr", {"simulation.t_end_s=150"});
  const auto& table = r.result.table;
  const double theta[3] = {135, 225, 315};
  for (std::size_t row = 0; row < table.rows(); row += 97) {
    const double psi = tfc::deg2rad(table.at(row, table.column_index("psi_deg")));
    for (int j = 1; j <= 3; ++j) {
      const auto col = [&](const std::string& n) { return table.at(row, table.column_index(n)); };
      const double d = col("link" + std::to_string(j) + "_d_m");
      const double a = tfc::deg2rad(theta[j - 1]) + psi;
      const std::string from = "uv" + std::to_string(j), to = "uv" + std::to_string(j + 1);
      CHECK(col(to + "_x_m") - col(from + "_x_m") == Approx(d * std::cos(a)).margin(1e-9));
      CHECK(col(to + "_y_m") - col(from + "_y_m") == Approx(d * std::sin(a)).margin(1e-9));
    }
  }
}

TEST_CASE("vehicle loss: the chain re-forms, holds its setpoints, no position jumps, re-join") {
  const auto r = run("ch4_dropout");
  const auto& table = r.result.table;
  const auto t = table.column("t");
  const auto at = [&](double time) { return std::size_t(std::lround(time / 0.1)); };
  // No vehicle jumps: across each event the position moves only as far as its speed
  // allows in one 0.1 s sample, and never faster than 20 m/s anywhere.
  for (int i = 1; i <= 4; ++i) {
    const auto x = table.column("uv" + std::to_string(i) + "_x_m"), y = table.column("uv" + std::to_string(i) + "_y_m");
    const auto step = [&](std::size_t k) { return std::hypot(x[k] - x[k - 1], y[k] - y[k - 1]); };
    double worst = 0;
    for (std::size_t k = 1; k < t.size(); ++k) worst = std::max(worst, step(k));
    INFO("UV" << i);
    CHECK(worst < 2.0);
    for (double event : {250.0, 350.0}) {
      CHECK(step(at(event)) < 0.3);
      // After the re-join the links swing back to their designed orientation (30 s lag).
      CHECK(step(at(event) + 1) < 0.5);
    }
  }
  // ... and by 599 s the shape is the designed one again: 135, 225, 315 degrees, each
  // link's bearing from its parent relative to the virtual vehicle's heading.
  const auto psi = table.column("psi_deg");
  for (int i = 2; i <= 4; ++i) {
    const auto k = at(599);
    const auto column = [&](int v, const char* c) { return table.column("uv" + std::to_string(v) + c)[k]; };
    const double bearing = tfc::rad2deg(std::atan2(column(i, "_y_m") - column(i - 1, "_y_m"), column(i, "_x_m") - column(i - 1, "_x_m")));
    const double designed = 135 + 90 * (i - 2);
    INFO("UV" << i << " bearing " << bearing << " psi " << psi[k]);
    CHECK(std::abs(tfc::rad2deg(tfc::wrap_angle(tfc::deg2rad(bearing - psi[k] - designed)))) < 0.1);
  }
  const auto active = table.column("link1_active");
  CHECK(active[at(249)] == 1);
  CHECK(active[at(300)] == 0);
  CHECK(active[at(360)] == 1);
  // After the loss UV3 hangs on UV1 and holds the setpoint (26 m from 300 s on).
  const auto d2 = table.column("link2_d_m");
  CHECK(d2[at(349)] == Approx(26).margin(0.05));
  // After re-joining, UV2 and UV3 hold the setpoint again (26 m from 500 s).
  CHECK(table.column("link1_d_m")[at(599)] == Approx(26).margin(0.05));
  CHECK(d2[at(599)] == Approx(26).margin(0.05));
  const auto d3 = table.column("link3_d_m");
  CHECK(d3[at(599)] == Approx(26).margin(0.05));
}

TEST_CASE("formation refuses bad configurations") {
  REQUIRE_TFC_ERROR(tfc::io::read_scenario(tfc::paths::scenario("ch4_formation_lqr"), {"formation.vehicles=1"}),
                    tfc::ErrorCode::scenario, "key 'formation.vehicles': value 1 is out of range");
  REQUIRE_TFC_ERROR(run("ch4_dropout", {"events=[{vehicle = 9, t_s = 1, action = \"fail\"}]"}),
                    tfc::ErrorCode::scenario, "key 'events[0].vehicle': value 9 is out of range [2, 4]");
  REQUIRE_TFC_ERROR(tfc::io::read_scenario(tfc::paths::scenario("ch4_formation_lqr"), {"controller.Q=[1, 2]"}),
                    tfc::ErrorCode::scenario, "key 'controller.Q': needs 3 diagonal weights");
}

TEST_CASE("scaling: any number of vehicles, block-diagonal or banded Jacobian, the same answer") {
  const auto r = run("ch4_scaling", {"formation.vehicles=40", "simulation.t_end_s=99"});
  CHECK(r.formation->links() == 39);
  CHECK(r.result.table.column("link39_d_m").back() == Approx(26).margin(0.05));
  const auto band = run("ch4_scaling", {"formation.vehicles=40", "simulation.t_end_s=99", "simulation.jacobian=band"});
  const auto a = r.result.table.column("link39_d_m"), b = band.result.table.column("link39_d_m");
  REQUIRE(a.size() == b.size());
  for (std::size_t k = 0; k < a.size(); ++k) CHECK(a[k] == Approx(b[k]).margin(1e-4));  // rtol 1e-6 of 26 m, twice
}

TEST_CASE("ch4 chattering-free links: boundary layer and super-twisting reach as fast as the relay with 10x less force variation", "[long]") {
  const std::vector<std::string> first_150_s{"simulation.t_end_s=150"};
  const auto relay = run("ch4_formation_smc", first_150_s);
  const auto& relay_link = relay.metrics["links"][0];
  const double relay_reached = first_change(relay)["reached_s"], relay_tv = relay_link["force_total_variation_n"];
  for (const char* name : {"ch4_formation_smc_bl", "ch4_formation_smc_st"}) {
    const auto r = run(name, first_150_s);
    INFO(name << ": " << r.metrics.dump());
    for (int j = 0; j < 3; ++j) {
      const auto& link = r.metrics["links"][j];
      REQUIRE(link["setpoint_changes"][0]["reached_s"].is_number());
      CHECK(link["setpoint_changes"][0]["reached_s"].get<double>() <= 1.2 * relay_reached);
      CHECK(link["setpoint_changes"][0]["peak_speed_m_s"].get<double>() > 20);  // still the SMC's fast reaching
      CHECK(link["force_total_variation_n"].get<double>() * 10 <= relay_tv);
      CHECK(link["disturbance_error_rms_m"].get<double>() < relay_link["disturbance_error_rms_m"].get<double>());
    }
    const auto& law = r.formation->link_law();
    const double bound = law.get<tfc::BoundaryLayerSmc>() ? law.get<tfc::BoundaryLayerSmc>()->amplitude
                                                           : law.get<tfc::SuperTwistingSmc>()->limit;
    CHECK(bound == 10000);
  }
}

TEST_CASE("vehicle loss and re-join: forces stay continuous for every law, a re-joining vehicle starts at rest") {
  const auto at = [](double time) { return std::size_t(std::lround(time / 0.1)); };
  // The dissertation's PID link (I = 0) re-bases through its derivative filter.
  const std::vector<std::string> pid = {"controller={type = \"pid\", P = 0.5, D = 5, N = 10}"};
  for (const auto& o : {std::vector<std::string>{}, pid}) {
    const auto r = run("ch4_dropout", o);
    const auto& table = r.result.table;
    INFO((o.empty() ? "lqr" : "pid"));
    // At the loss (250 s) UV3's link is re-hung on UV1: its force does not jump.
    const auto f2 = table.column("link2_force_n");
    CHECK(std::abs(f2[at(250)] - f2[at(250) - 1]) < 0.05 * std::max(1.0, std::abs(f2[at(250) - 1])) + 0.05);
    // At the re-join (350 s) UV2's link starts from zero force, not the force it failed with.
    const auto f1 = table.column("link1_force_n");
    CHECK(std::abs(f1[at(350)]) < 1e-9);
  }
}

TEST_CASE("vehicle events at t = 0 act before the first step") {
  const auto r = run("ch4_dropout", {"events=[{vehicle = 2, t_s = 0, action = \"fail\"}]"});
  const auto active = r.result.table.column("link1_active");
  CHECK(active.front() == 0);
  CHECK(active.back() == 0);
  CHECK(r.formation->chain().parent(3) == 1);
}

TEST_CASE("formation diagram: drawn from the chain as it hangs, with the event sources that act on it") {
  auto c = tfc::io::read_scenario(tfc::paths::scenario("ch4_dropout"), {"events=[{vehicle = 3, t_s = 0, action = \"fail\"}]"})
               .as<tfc::io::FormationScenario>()
               .formation;
  tfc::Formation formation(c);
  REQUIRE_TFC_ERROR(tfc::to_dot(formation, "ch4"), tfc::ErrorCode::invalid_argument, "lay out the chain first");
  std::vector<double> x(formation.state_size());
  formation.initial_state(x.data());
  const auto dot = tfc::to_dot(formation, "ch4 \"dropout\"");
  CHECK_THAT(dot, Catch::Contains("digraph \"ch4 \\\"dropout\\\"\""));  // the title quoted
  CHECK_THAT(dot, Catch::Contains("UV1 -> UV2"));
  CHECK_THAT(dot, Catch::Contains("UV2 -> UV4"));  // UV3 failed at t = 0: UV4 hangs on UV2
  CHECK_FALSE(dot.find("-> UV3 [label=\"reference vehicle\"]") != std::string::npos);
  CHECK_THAT(dot, Catch::Contains("out of the chain"));
  CHECK_THAT(dot, Catch::Contains("events -> UV3 [style=dashed]"));
}

TEST_CASE("formation blocks: UV1, the sources and a link per follower, the states and roots laid out by the diagram") {
  auto c = tfc::io::read_scenario(tfc::paths::scenario("ch4_formation_smc")).as<tfc::io::FormationScenario>().formation;
  c.vehicles = 5;
  c.theta.resize(4, c.theta.back());
  tfc::Formation formation(c);
  const auto& parts = formation.parts();
  REQUIRE(parts.block_count() == 7);  // UV1, setpoint, disturbance, UV2..UV5 (no gusts)
  CHECK(parts.block_name(0) == "UV1");
  CHECK(parts.block_name(2) == "disturbance");
  CHECK(parts.block_name(6) == "UV5");
  // UV1 and each link are independent parts: the Jacobian's blocks, in the order of the states.
  const int n = formation.link_size();
  CHECK(parts.independent_parts() == std::vector<int>{6, n, n, n, n});
  CHECK(formation.jacobian_blocks() == parts.independent_parts());
  for (int i = 2; i <= 5; ++i) CHECK(formation.link_offset(i) == std::size_t(6 + n * (i - 2)));
  CHECK(formation.state_size() == std::size_t(6 + 4 * n));
  // The waypoint's root, then a relay's per link; each link reads the setpoint and its force.
  CHECK(formation.root_count() == 5);
  CHECK(formation.root_directions() == std::vector<int>{tfc::WaypointGuidance::acceptance_direction, 0, 0, 0, 0});
  int feeds = 0;
  for (const auto& k : parts.connections()) feeds += (k.from == "setpoint.y") + (k.from == "disturbance.y");
  CHECK(feeds == 8);
  REQUIRE_TFC_ERROR(tfc::sim::DiagramBuilder().add("UV 2", tfc::GustForce(c.gusts, 2)), tfc::ErrorCode::invalid_argument,
                    "must be letters");
  // A gust on UV3: its force block between the disturbance and the link, its edges scheduled.
  c.gusts = {{3, 4.0, 2.0, 50.0}};
  tfc::Formation gusty(c);
  REQUIRE(gusty.parts().block_count() == 8);
  CHECK(gusty.parts().block_name(4) == "gust3");
  CHECK(gusty.parts().independent_parts() == parts.independent_parts());
  CHECK(gusty.next_scheduled(3.0) == Approx(4.0));
  CHECK(gusty.next_scheduled(4.0) == Approx(6.0));
}

TEST_CASE("formation defaults: one source, the library's, for the reader as for code") {
  const auto s = tfc::io::read_scenario(tfc::paths::scenario("ch4_formation_smc"),
                                        {"formation={}", "controller={type = \"smc\", lambda = 1, beta = 1}"});
  const auto& read = s.as<tfc::io::FormationScenario>().formation;
  const tfc::FormationConfig library;
  CHECK(read.vehicles == library.vehicles);
  CHECK(read.setpoint_time_constant == library.setpoint_time_constant);
  CHECK(read.orientation_time_constant == library.orientation_time_constant);
  CHECK(read.initial_distance == library.initial_distance);
  CHECK(read.rest_at_setpoint == library.rest_at_setpoint);
  CHECK(read.link_dynamics.m == library.link_dynamics.m);
  const auto* relay = std::get_if<tfc::RelaySmc>(&read.link_law);
  REQUIRE(relay);
  CHECK(relay->relay.hysteresis == tfc::SmcDefaults::hysteresis);
  CHECK(relay->relay.amplitude == tfc::LinkLawDefaults::relay_amplitude);
  REQUIRE(relay->filter);
  CHECK(relay->filter->wn == tfc::LinkLawDefaults::relay_filter().wn);
  CHECK(relay->filter->zeta == tfc::LinkLawDefaults::relay_filter().zeta);
  // ... and the documented ones (docs/scenarios.md): 0.1 m, 300 rad/s, 0.9
  CHECK(relay->relay.hysteresis == 0.1);
  CHECK(relay->filter->wn == 300);
  CHECK(relay->filter->zeta == 0.9);
}

}  // namespace tfc_test_formation
