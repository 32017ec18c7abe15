// Chapter 4: wall time of the 4-vehicle LQR, PID and SMC runs, and of the LQR formation
// for m = 10 ... 10 000 vehicles; Google Benchmark fits the growth in m (linear expected,
// through the banded Jacobian).
#include <tfc/io/scenario.hpp>

#include "bench_main.hpp"

namespace {
tfc::sim::SimulationStats run_once(const tfc::io::Scenario& s) {
  tfc::Formation formation(s.as<tfc::io::FormationScenario>().formation);
  return tfc::sim::simulate(formation, s.simulation).stats;
}

void count(benchmark::State& state, const tfc::sim::SimulationStats& stats, double t_end) {
  state.counters["steps"] = double(stats.solver.steps);
  state.counters["rhs"] = double(stats.solver.rhs_evaluations);
  state.counters["switches"] = double(stats.switches);
  state.counters["switches_per_sim_s"] = double(stats.switches) / t_end;
}

void register_all(tfc::bench::Registry& reg) {
  const auto names = reg.sizes<std::string>(
      {"ch4_formation_lqr", "ch4_formation_pid", "ch4_formation_smc", "ch4_formation_smc_bl",
       "ch4_formation_smc_st"},
      {"ch4_formation_lqr"});
  for (const auto& name : names) {
    const auto scenario = tfc::io::read_scenario(tfc::paths::scenario(name));
    const bool smc = name.find("smc") != std::string::npos;
    reg.add(name, [scenario](benchmark::State& state) {
      tfc::sim::SimulationStats stats;
      for (auto _ : state) stats = run_once(scenario);
      count(state, stats, scenario.simulation.t_end);
    }, smc ? 3 : 5);
  }
  const auto vehicles = reg.sizes<int>({10, 100, 1000, 10000}, {10});
  auto* b = reg.add("ch4_scaling", [](benchmark::State& state) {
    const auto m = state.range(0);
    const auto scenario = tfc::io::read_scenario(tfc::paths::scenario("ch4_scaling"),
                                                 {"formation.vehicles=" + std::to_string(m)});
    tfc::sim::SimulationStats stats;
    for (auto _ : state) stats = run_once(scenario);
    count(state, stats, scenario.simulation.t_end);
    state.counters["s_per_vehicle"] = tfc::bench::per_unit(double(m));
    state.SetComplexityN(m);
  }, 3);
  for (const int m : vehicles) b->Arg(m);
  if (!reg.smoke) b->Complexity(benchmark::oAuto);
}
}  // namespace

TFC_BENCHMARK_MAIN(register_all)
