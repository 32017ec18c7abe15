// The exact engines (tfc/formation/run_by_parts.hpp for formations, tfc/sim/exact_simulator.hpp
// for one system) against the monolithic one, CVODE on the whole system: the same table,
// switch times and counts, and metrics, to the integration tolerance; and their refusals.
#include <algorithm>
#include <cmath>
#include <tfc/formation/run_by_parts.hpp>
#include <tfc/io/formation_report.hpp>
#include <tfc/io/heading_report.hpp>
#include <tfc/sim/exact_simulator.hpp>

#include "test_helpers.hpp"

// A namespace of its own: the test programs compile their files as unity builds.
namespace tfc_test_exact_engine {

namespace {
using tfc::sim::SimulationResult;

struct Both {
  tfc::io::Scenario scenario;
  SimulationResult monolithic, exact;
  nlohmann::json monolithic_metrics, exact_metrics;
};
/// The scenario on both engines. The tolerances (CVODE's, for the whole formation on the
/// monolithic engine and for the virtual vehicle alone on the exact one) are set tight, so
/// that what differs is the monolithic engine's integration error on the links.
/// `partitioned`: that engine in place of the exact one.
Both run_both(const std::string& name, std::vector<std::string> overrides, const std::string& tolerance = "1e-10",
              bool partitioned = false) {
  overrides.insert(overrides.end(), {"simulation.rtol=" + tolerance, "simulation.atol=" + tolerance});
  auto scenario = tfc::io::read_scenario(tfc::paths::scenario(name), overrides);
  const auto& config = scenario.as<tfc::io::FormationScenario>().formation;
  tfc::Formation a(config), b(config);
  auto mono = tfc::sim::simulate(a, scenario.simulation);
  auto exact = partitioned ? tfc::simulate_partitioned(b, scenario.simulation) : tfc::simulate_exact(b, scenario.simulation);
  const double t_end = scenario.simulation.t_end;
  auto mm = tfc::io::formation_metrics(a, mono, t_end), em = tfc::io::formation_metrics(b, exact, t_end);
  return {std::move(scenario), std::move(mono), std::move(exact), std::move(mm), std::move(em)};
}
/// max |a - b| over a column of two tables with the same rows.
double max_difference(const tfc::sim::Recorder& a, const tfc::sim::Recorder& b, const std::string& column) {
  const auto x = a.column(column), y = b.column(column);
  REQUIRE(x.size() == y.size());
  double d = 0;
  for (std::size_t i = 0; i < x.size(); ++i) d = std::max(d, std::abs(x[i] - y[i]));
  return d;
}
void same_grid(const Both& r) {
  REQUIRE(r.exact.table.columns() == r.monolithic.table.columns());
  REQUIRE(r.exact.table.rows() == r.monolithic.table.rows());
  CHECK(max_difference(r.exact.table, r.monolithic.table, "t") < 1e-9);
  CHECK(r.exact.stats.scheduled_events == r.monolithic.stats.scheduled_events);
}
}  // namespace

TEST_CASE("exact engine: the LQR formation as CVODE gives it at tight tolerances") {
  const auto r = run_both("ch4_formation_lqr", {});
  same_grid(r);
  CHECK(r.exact.stats.switches == 0);
  for (int j = 1; j <= 3; ++j) {
    const std::string link = "link" + std::to_string(j);
    INFO(link);
    CHECK(max_difference(r.exact.table, r.monolithic.table, link + "_d_m") < 1e-6);
    CHECK(max_difference(r.exact.table, r.monolithic.table, link + "_speed_m_s") < 1e-6);
    CHECK(max_difference(r.exact.table, r.monolithic.table, link + "_force_n") < 1e-4);
  }
  // The geometry: the virtual vehicle integrated on its own, the followers from eq. 4.1.
  for (const char* c : {"uv1_x_m", "uv1_y_m", "uv4_x_m", "uv4_y_m", "psi_deg"})
    CHECK(max_difference(r.exact.table, r.monolithic.table, c) < 1e-6);
  // The metrics the reproduction reports, to the integration tolerance.
  for (int j = 0; j < 3; ++j) {
    const auto& e = r.exact_metrics["links"][j], &m = r.monolithic_metrics["links"][j];
    CHECK(e["disturbance_error_max_m"].get<double>() == Approx(m["disturbance_error_max_m"].get<double>()).epsilon(1e-4));
    for (std::size_t k = 0; k < e["setpoint_changes"].size(); ++k) {
      const auto &ce = e["setpoint_changes"][k], &cm = m["setpoint_changes"][k];
      CHECK(ce["reached_s"] == cm["reached_s"]);  // on the 0.1 s grid
      CHECK(ce["overshoot_pct"].get<double>() == Approx(cm["overshoot_pct"].get<double>()).margin(1e-4));
    }
  }
}

TEST_CASE("exact engine: the PID formation as CVODE gives it") {
  // 3e-6 m, whatever CVODE's tolerance: the monolithic engine's last step before a setpoint
  // or disturbance step sees the new input at its end (the signals are right-continuous),
  // so its force jumps by 2e-4 N at the left limit; the exact flow keeps the old input to
  // the instant (docs/engine.md).
  const auto r = run_both("ch4_formation_pid", {"simulation.t_end_s=250"});
  same_grid(r);
  for (int j = 1; j <= 3; ++j)
    CHECK(max_difference(r.exact.table, r.monolithic.table, "link" + std::to_string(j) + "_d_m") < 1e-5);
}

TEST_CASE("exact engine: the relay SMC formation switches as CVODE locates it, at the same times", "[long]") {
  // 110 s: the first two setpoints and a disturbance pulse. CVODE at rtol 1e-8 (at the
  // scenario's 1e-5 it is itself 2 cm off after the step at 100 s).
  const auto r = run_both("ch4_formation_smc", {"simulation.t_end_s=110"}, "1e-8");
  same_grid(r);
  const double mono = double(r.monolithic.stats.switches), exact = double(r.exact.stats.switches);
  INFO("switches: monolithic " << mono << ", exact " << exact);
  REQUIRE(mono > 10000);
  CHECK(std::abs(exact - mono) <= 0.01 * mono);
  for (int j = 1; j <= 3; ++j) {
    const std::string link = "link" + std::to_string(j);
    INFO(link);
    CHECK(max_difference(r.exact.table, r.monolithic.table, link + "_d_m") < 5e-4);
  }
  for (int j = 0; j < 3; ++j) {
    const auto &e = r.exact_metrics["links"][j], &m = r.monolithic_metrics["links"][j];
    CHECK(e["force_total_variation_n"].get<double>() ==
          Approx(m["force_total_variation_n"].get<double>()).epsilon(0.01));
  }
}

TEST_CASE("exact engine: a vehicle lost and re-joining, as CVODE gives it") {
  const auto r = run_both("ch4_dropout", {});
  same_grid(r);
  for (const auto& c : r.exact.table.columns())
    if (c.find("_d_m") != std::string::npos || (c.rfind("uv", 0) == 0 && c.find("_m") != std::string::npos)) {
      INFO(c);
      CHECK(max_difference(r.exact.table, r.monolithic.table, c) < 1e-5);
    }
}

TEST_CASE("exact engine: refused for links that are not linear between events", "[errors]") {
  auto s = tfc::io::read_scenario(tfc::paths::scenario("ch4_formation_smc_bl"), {"simulation.engine=exact"});
  tfc::Formation f(s.as<tfc::io::FormationScenario>().formation);
  REQUIRE_TFC_ERROR(tfc::simulate_exact(f, s.simulation), tfc::ErrorCode::invalid_argument,
                    "engine 'exact' needs links that are linear between events");
  REQUIRE_TFC_ERROR(tfc::io::read_scenario(tfc::paths::scenario("ch3_heading_smc"), {"simulation.engine=partitioned"}),
                    tfc::ErrorCode::scenario, "'partitioned' runs a formation's links apart");
}

TEST_CASE("partitioned engine: nonlinear links, each on its own integrator, as CVODE gives the whole", "[long]") {
  for (const std::string name : {"ch4_formation_smc_bl", "ch4_formation_smc_st"}) {
    INFO(name);
    const auto r = run_both(name, {"simulation.t_end_s=250"}, "1e-9", true);
    same_grid(r);
    CHECK(r.exact.stats.switches == r.monolithic.stats.switches);
    CHECK(r.exact.stats.solver.steps > 0);
    // Each engine's own integration error: at 1e-9 both are 3e-5 m off the 1e-11 solution
    // right after the step at 200 s on the super-twisting law (its sqrt|S|); 1e-6 m elsewhere.
    const double tolerance = name == "ch4_formation_smc_st" ? 1e-4 : 1e-5;
    for (int j = 1; j <= 3; ++j) {
      const std::string link = "link" + std::to_string(j);
      INFO(link);
      CHECK(max_difference(r.exact.table, r.monolithic.table, link + "_d_m") < tolerance);
      CHECK(max_difference(r.exact.table, r.monolithic.table, link + "_speed_m_s") < 10 * tolerance);
    }
    const auto &e = r.exact_metrics["links"][0]["setpoint_changes"], &m = r.monolithic_metrics["links"][0]["setpoint_changes"];
    for (std::size_t k = 0; k < e.size(); ++k)
      if (!m[k]["settling_time_s"].is_null())
        CHECK(e[k]["settling_time_s"].get<double>() == Approx(m[k]["settling_time_s"].get<double>()).margin(0.101));
  }
}

TEST_CASE("partitioned engine: a vehicle lost and re-joining, and the LQR links as the exact flow gives them") {
  const auto dropout = run_both("ch4_dropout", {}, "1e-10", true);
  same_grid(dropout);
  for (const auto& c : dropout.exact.table.columns())
    if (c.find("_d_m") != std::string::npos || (c.rfind("uv", 0) == 0 && c.find("_m") != std::string::npos)) {
      INFO(c);
      CHECK(max_difference(dropout.exact.table, dropout.monolithic.table, c) < 1e-5);
    }
  // Threads: bit-identical for any count, as on the exact engine.
  std::vector<tfc::sim::SimulationResult> runs;
  for (const int threads : {1, 2}) {
    auto s = tfc::io::read_scenario(tfc::paths::scenario("ch4_formation_smc_st"),
                                    {"simulation.t_end_s=60", "formation.vehicles=7",
                                     "simulation.threads=" + std::to_string(threads)});
    tfc::Formation f(s.as<tfc::io::FormationScenario>().formation);
    runs.push_back(tfc::simulate_partitioned(f, s.simulation));
  }
  CHECK(runs[1].stats.switches == runs[0].stats.switches);
  REQUIRE(runs[1].table.rows() == runs[0].table.rows());
  for (std::size_t r = 0; r < runs[0].table.rows(); ++r)
    for (std::size_t c = 0; c < runs[0].table.columns().size(); ++c) REQUIRE(runs[1].table.at(r, c) == runs[0].table.at(r, c));
}

namespace {
/// A heading scenario on both engines, CVODE at a tolerance tight enough to count every
/// switch of the chattering relay as the exact engine does (at 1e-10 the second-order ship
/// already ends two switches and 5e-3 deg off).
struct HeadingBoth {
  SimulationResult monolithic, exact;
  nlohmann::json monolithic_metrics, exact_metrics;
};
HeadingBoth heading_both(std::vector<std::string> overrides) {
  overrides.insert(overrides.end(), {"simulation.rtol=1e-12", "simulation.atol=1e-14"});
  auto scenario = tfc::io::read_scenario(tfc::paths::scenario("ch3_heading_smc"), overrides);
  const auto& config = scenario.as<tfc::io::HeadingScenario>().autopilot;
  tfc::HeadingAutopilot a(config), b(config);
  REQUIRE(b.affine());
  auto mono = tfc::sim::simulate(a, scenario.simulation);
  auto exact = tfc::sim::simulate_exact(b, scenario.simulation);
  const double t_end = scenario.simulation.t_end;
  auto mm = tfc::io::heading_metrics(a, mono, t_end), em = tfc::io::heading_metrics(b, exact, t_end);
  return {std::move(mono), std::move(exact), std::move(mm), std::move(em)};
}
}  // namespace

TEST_CASE("exact engine: the relay SMC heading autopilot as CVODE gives it, Nomoto 1 and 2") {
  for (const std::string model : {"nomoto1", "nomoto2"}) {
    INFO(model);
    const auto r = heading_both({"ship.model=" + model, "simulation.t_end_s=300"});
    REQUIRE(r.exact.table.rows() == r.monolithic.table.rows());
    CHECK(max_difference(r.exact.table, r.monolithic.table, "t") < 1e-9);
    // Every switch located on both: the same count, thousands of them. CVODE takes a few
    // of them as roots just before a setpoint step that the exact engine makes at the step
    // (docs/engine.md).
    CHECK(r.exact.stats.switches > 5000);
    CHECK(r.exact.stats.switches == r.monolithic.stats.switches);
    CHECK(std::abs(r.exact.stats.root_events - r.monolithic.stats.root_events) <= r.exact.stats.scheduled_events);
    CHECK(r.exact.stats.scheduled_events == r.monolithic.stats.scheduled_events);
    CHECK(r.exact.stats.solver.steps == 0);
    CHECK(max_difference(r.exact.table, r.monolithic.table, "psi_deg") < 1e-5);
    CHECK(max_difference(r.exact.table, r.monolithic.table, "r_deg_s") < 1e-5);
    CHECK(max_difference(r.exact.table, r.monolithic.table, "s_surface") < 1e-3);
    const auto &e = r.exact_metrics["steps"], &m = r.monolithic_metrics["steps"];
    REQUIRE(e.size() == m.size());
    for (std::size_t k = 0; k < e.size(); ++k) {
      INFO("step " << k);
      for (const char* key : {"settling_time_s", "overshoot_pct", "steady_state_error_deg"}) {
        INFO(key);
        REQUIRE(e[k][key].is_null() == m[k][key].is_null());
        if (!e[k][key].is_null()) CHECK(e[k][key].get<double>() == Approx(m[k][key].get<double>()).margin(1e-5));
      }
    }
    CHECK(r.exact_metrics["rudder_total_variation_deg"] == r.monolithic_metrics["rudder_total_variation_deg"]);
  }
}

namespace {
/// x' = -x |x| + u, u stepping at t = 1: claims to be affine and is not.
class NotAffine final : public tfc::sim::HybridSystem {
 public:
  std::size_t state_size() const override { return 1; }
  void initial_state(double* x) override { x[0] = 1, u_ = 0; }
  void derivatives(double, const double* x, double* dx) const override { dx[0] = -x[0] * std::abs(x[0]) + u_; }
  double next_scheduled(double t) const override { return t < 1 ? 1.0 : tfc::sim::never; }
  int on_scheduled(double, double*) override { return u_ = 1, 0; }
  bool affine() const override { return true; }
  std::vector<std::string> output_names() const override { return {"x"}; }
  void outputs(double, const double* x, double* out) const override { out[0] = x[0]; }

 private:
  double u_ = 0;
};
}  // namespace

TEST_CASE("exact engine: refuses a system that is not linear between events", "[errors]") {
  auto s = tfc::io::read_scenario(tfc::paths::scenario("ch3_heading_lqr"), {"simulation.engine=exact"});
  tfc::HeadingAutopilot lqr(s.as<tfc::io::HeadingScenario>().autopilot);
  CHECK_FALSE(lqr.affine());  // its rudder saturates
  REQUIRE_TFC_ERROR(tfc::sim::simulate_exact(lqr, s.simulation), tfc::ErrorCode::invalid_argument,
                    "engine 'exact' needs a system that is linear between its events");
  NotAffine wrong;  // the claim is checked at the start and at every event
  REQUIRE_TFC_ERROR(tfc::sim::simulate_exact(wrong, {0, 2, 0.1}), tfc::ErrorCode::solver_failure,
                    "not affine in its states");
}

TEST_CASE("exact engine: bit-identical for any thread count") {
  for (const std::string name : {"ch4_formation_smc", "ch4_scaling"}) {
    INFO(name);
    std::vector<tfc::sim::SimulationResult> runs;
    for (const int threads : {1, 2, 3}) {
      auto s = tfc::io::read_scenario(tfc::paths::scenario(name),
                                      {"simulation.t_end_s=60", "formation.vehicles=7",
                                       "simulation.threads=" + std::to_string(threads)});
      tfc::Formation f(s.as<tfc::io::FormationScenario>().formation);
      runs.push_back(tfc::simulate_exact(f, s.simulation));
    }
    for (std::size_t k = 1; k < runs.size(); ++k) {
      CHECK(runs[k].stats.switches == runs[0].stats.switches);
      CHECK(runs[k].stats.root_events == runs[0].stats.root_events);
      REQUIRE(runs[k].table.rows() == runs[0].table.rows());
      bool identical = true;
      for (std::size_t r = 0; r < runs[0].table.rows(); ++r)
        for (std::size_t c = 0; c < runs[0].table.columns().size(); ++c)
          identical = identical && runs[k].table.at(r, c) == runs[0].table.at(r, c);
      CHECK(identical);
    }
  }
}

TEST_CASE("exact engine: a relay switching faster than the event guard stops the run", "[errors]") {
  auto s = tfc::io::read_scenario(tfc::paths::scenario("ch4_formation_smc"), {"simulation.t_end_s=5"});
  s.simulation.max_event_rate = 1;
  s.simulation.event_window = 2;
  tfc::Formation f(s.as<tfc::io::FormationScenario>().formation);
  REQUIRE_TFC_ERROR(tfc::simulate_exact(f, s.simulation), tfc::ErrorCode::solver_failure, "a cascade of events (Zeno)");
}

TEST_CASE("engines by parts: gusts run, a network or a safe area is refused by name, not dropped", "[errors]") {
  for (const auto& [name, part] : std::vector<std::pair<std::string, std::string>>{
           {"ch6_network_loss", "a network ([network])"}, {"ch6_safe_area", "a safe area ([safe_area])"}}) {
    auto s = tfc::io::read_scenario(tfc::paths::scenario(name), {"simulation.t_end_s=1"});
    tfc::Formation f(s.as<tfc::io::FormationScenario>().formation);
    REQUIRE_TFC_ERROR(tfc::simulate_exact(f, s.simulation), tfc::ErrorCode::invalid_argument,
                      "the engine 'exact' does not model " + part);
    REQUIRE_TFC_ERROR(tfc::simulate_partitioned(f, s.simulation), tfc::ErrorCode::invalid_argument,
                      "the engine 'partitioned' does not model " + part);
  }
}

TEST_CASE("engines by parts: a gust on one link as CVODE on the whole gives it, on the exact and partitioned engines") {
  // 500 N on UV3's link over [40, 55) s and -300 N on UV2's over [42.5, 47.5) s: scheduled
  // edges of one link's input each, which the links by parts take at the edge.
  const std::vector<std::string> gusts{
      "gusts=[{vehicle = 3, t_s = 40, duration_s = 15, force_n = 500}, {vehicle = 2, t_s = 42.5, duration_s = 5, force_n = -300}]",
      "simulation.t_end_s=80"};
  for (const bool partitioned : {false, true}) {
    for (const char* name : {"ch4_formation_lqr", "ch4_formation_smc"}) {
      INFO(name << (partitioned ? " partitioned" : " exact"));
      const bool relay = std::string(name) == "ch4_formation_smc";
      const auto r = run_both(name, gusts, "1e-10", partitioned);
      same_grid(r);
      CHECK(r.exact.stats.scheduled_events == r.monolithic.stats.scheduled_events);
      // The gusts in the table, beside the disturbance every link sees (link 3 has no gust).
      const auto w1 = r.exact.table.column("link1_dist_n"), w2 = r.exact.table.column("link2_dist_n"),
                 w3 = r.exact.table.column("link3_dist_n");
      double up = 0, down = 0;
      for (std::size_t k = 0; k < w3.size(); ++k) {
        up = std::max(up, w2[k] - w3[k]);
        down = std::min(down, w1[k] - w3[k]);
      }
      CHECK(up == Approx(500));
      CHECK(down == Approx(-300));
      for (int j = 1; j <= 3; ++j) {
        const std::string link = "link" + std::to_string(j);
        INFO(link);
        CHECK(max_difference(r.exact.table, r.monolithic.table, link + "_dist_n") == 0);
        // A relay's chattering d' differs between engines by its switching, d does not.
        CHECK(max_difference(r.exact.table, r.monolithic.table, link + "_d_m") < (relay ? 1e-3 : 1e-6));
      }
      // The gust moves UV3's link: it is not the run without it.
      const auto calm = run_both(name, {"simulation.t_end_s=80"}, "1e-6", partitioned);
      CHECK(max_difference(r.exact.table, calm.exact.table, "link2_d_m") > (relay ? 1e-3 : 0.05));
    }
  }
}

}  // namespace tfc_test_exact_engine
