// Wall time and solver statistics of each chapter 3 scenario (and of the same designs on
// the nonlinear Mariner, and the chattering-free SMC variants), and the SMC's cost per
// located relay switch, on the scenario's engine (and the relay SMC on both).
#include <tfc/io/scenario.hpp>
#include <tfc/sim/engine.hpp>

#include "bench_main.hpp"

namespace {
void register_all(tfc::bench::Registry& reg) {
  const auto names = reg.sizes<std::string>(
      {"ch3_heading_lqr", "ch3_heading_pd", "ch3_heading_smc", "ch3_waypoint_lqr", "ch3_waypoint_pd",
       "ch3_waypoint_smc", "ch3_heading_smc_bl", "ch3_heading_smc_st", "mariner_heading_lqr",
       "mariner_heading_smc", "mariner_heading_smc_bl", "mariner_heading_smc_st"},
      {"ch3_heading_smc", "mariner_heading_lqr"});
  std::vector<std::pair<std::string, std::string>> runs;  // (scenario, engine override)
  for (const auto& name : names) runs.emplace_back(name, "");
  runs.emplace_back("ch3_heading_smc", "monolithic");
  for (const auto& [name, engine] : runs) {
    const auto scenario = tfc::io::read_scenario(
        tfc::paths::scenario(name), engine.empty() ? std::vector<std::string>{} : std::vector{"simulation.engine=" + engine});
    const std::string label = name + "/" + tfc::sim::to_string(scenario.simulation.engine);
    reg.add(label, [scenario](benchmark::State& state) {
      tfc::sim::SimulationStats stats;
      for (auto _ : state) {
        tfc::HeadingAutopilot system(scenario.as<tfc::io::HeadingScenario>().autopilot);
        stats = tfc::sim::simulate_on_engine(system, scenario.simulation).stats;
      }
      state.counters["steps"] = double(stats.solver.steps);
      state.counters["rhs"] = double(stats.solver.rhs_evaluations);
      state.counters["switches"] = double(stats.switches);
      state.counters["restarts"] = double(stats.solver.restarts);
      if (stats.switches) state.counters["s_per_switch"] = tfc::bench::per_unit(double(stats.switches));
    });
  }
}
}  // namespace

TFC_BENCHMARK_MAIN(register_all)
