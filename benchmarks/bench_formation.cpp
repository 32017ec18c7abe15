// Chapter 4: wall time of the 4-vehicle LQR, PID and SMC runs, and of the LQR formation
// for m = 10 ... 10 000 vehicles, on the engines in the same run (the monolithic CVODE
// run, the partitioned and the exact engines, tfc/formation/run_by_parts.hpp), so that their
// ratios hold on a noisy machine; the ship-follower formation for m = 32 ... 1000; and a
// first-order consensus formation over each vehicle's 4 nearest (issue 28) for m = 100 ...
// 10 000 on the exact engine, beside the tensegrity chain of the same sizes.
// Google Benchmark fits the growth in m (linear expected).
#include <tfc/formation/run_by_parts.hpp>
#include <tfc/formation/vehicle_formation.hpp>
#include <tfc/io/scenario.hpp>
#include <tfc/sim/block_system.hpp>
#include <tfc/sim/exact_simulator.hpp>

#include "bench_main.hpp"

namespace {
using tfc::sim::Engine;

tfc::sim::SimulationStats run_once(const tfc::io::Scenario& s, Engine engine) {
  tfc::Formation formation(s.as<tfc::io::FormationScenario>().formation);
  switch (engine) {
    case Engine::exact: return tfc::simulate_exact(formation, s.simulation).stats;
    case Engine::partitioned: return tfc::simulate_partitioned(formation, s.simulation).stats;
    default: return tfc::sim::simulate(formation, s.simulation).stats;
  }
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
      {"ch4_formation_lqr"});  // the smoke run's SMC: ch4_scaling_smc, 4 vehicles, exact
  for (const auto& name : names) {
    const auto scenario = tfc::io::read_scenario(tfc::paths::scenario(name));
    const bool smc = name.find("smc") != std::string::npos;
    const bool affine = name.find("_bl") == std::string::npos && name.find("_st") == std::string::npos;
    for (const Engine engine : {Engine::monolithic, Engine::partitioned, Engine::exact}) {
      if (engine == Engine::exact && !affine) continue;  // not linear between events
      if (engine == Engine::partitioned && affine && smc) continue;  // the relay: the exact engine
      reg.add(name + "/" + to_string(engine), [scenario, engine](benchmark::State& state) {
        tfc::sim::SimulationStats stats;
        for (auto _ : state) stats = run_once(scenario, engine);
        count(state, stats, scenario.simulation.t_end);
      }, smc && engine == Engine::monolithic ? 3 : 5);
    }
  }
  // The chain: monolithic, exact on one thread, exact on the automatic count (all cores
  // from 512 links on); the SMC chain on the exact engine only (the monolithic run costs
  // O(m^2): every switch restarts every link).
  struct Chain {
    std::string label;
    Engine engine;
    int threads;
    std::string scenario;
    std::vector<int> sizes;
  };
  const std::vector<Chain> chains{
      {"ch4_scaling/monolithic", Engine::monolithic, 0, "ch4_scaling", reg.sizes<int>({10, 100, 1000, 10000}, {10})},
      {"ch4_scaling/exact/threads:1", Engine::exact, 1, "ch4_scaling", reg.sizes<int>({10, 100, 1000, 10000}, {10})},
      {"ch4_scaling/exact", Engine::exact, 0, "ch4_scaling", reg.sizes<int>({10, 100, 1000, 10000}, {10})},
      {"ch4_scaling_smc/exact/threads:1", Engine::exact, 1, "ch4_scaling_smc", reg.sizes<int>({10, 100, 1000}, {4})},
      {"ch4_scaling_smc/exact", Engine::exact, 0, "ch4_scaling_smc", reg.sizes<int>({10, 100, 1000}, {4})},
      {"ch4_scaling/partitioned", Engine::partitioned, 0, "ch4_scaling", reg.sizes<int>({10, 100, 1000}, {10})},
  };
  // Followers that are vehicles: ships behind the LQR chain (chapter 6), on the monolithic
  // engine with the sparse Jacobian the formation declares (each follower coupled to its
  // link, its parent and the virtual vehicle): linear in m, where a dense Newton matrix grew
  // some 8x per doubling. The large cases run once each (m = 1000: minutes), 700 s each.
  auto* ships = reg.add("ch6_followers_nomoto_lqr/monolithic", [](benchmark::State& state) {
    const auto m = state.range(0);
    // A zig-zag column (135, 225 deg repeated): the shipped square of 135, 225, 315 deg
    // would put every fourth ship on another, a start the formation refuses.
    const auto scenario = tfc::io::read_scenario(tfc::paths::scenario("ch6_followers_nomoto_lqr"),
                                                 {"formation.vehicles=" + std::to_string(m), "formation.theta_deg=[135, 225]"});
    tfc::VehicleFormation formation(scenario.as<tfc::io::FormationScenario>().vehicles());
    auto options = scenario.simulation;
    options.keep_table = false;  // 700 s of 1000 ships: 1.3e8 values, past what a table holds
    tfc::sim::SimulationStats stats;
    for (auto _ : state) stats = tfc::sim::simulate(formation, options).stats;
    count(state, stats, scenario.simulation.t_end);
    state.counters["s_per_vehicle"] = tfc::bench::per_unit(double(m));
    state.SetComplexityN(m);
  }, 1);
  for (const int m : reg.sizes<int>({32, 64, 128, 256, 512, 1000}, {8})) ships->Arg(m);
  if (!reg.smoke) ships->Complexity(benchmark::oN);
  // The graph formation: its diagram built and run on the exact engine (by the action of
  // the exponential of its sparse A: one part of 2m states) in the loop; the graph, the
  // scenario's input, before it. 300 s sampled every 5 s, as ch4_scaling.
  auto* graph = reg.add("graph_consensus/exact", [](benchmark::State& state) {
    const auto m = state.range(0);
    const auto side = long(std::ceil(std::sqrt(double(m))));
    const auto scenario = tfc::io::read_scenario(
        tfc::paths::scenario("graph_consensus_100"),
        {"graph.vehicles=" + std::to_string(m), "shape.columns=" + std::to_string(side), "simulation.output_interval_s=5"});
    const auto& kind = scenario.as<tfc::io::GraphScenario>();
    tfc::sim::SimulationStats stats;
    for (auto _ : state) {
      tfc::sim::BlockSystem system(tfc::consensus_diagram(*kind.graph, kind.consensus));
      stats = tfc::sim::simulate_exact(system, scenario.simulation).stats;
    }
    count(state, stats, scenario.simulation.t_end);
    state.counters["s_per_vehicle"] = tfc::bench::per_unit(double(m));
    state.SetComplexityN(m);
  }, 3);
  for (const int m : reg.sizes<int>({100, 1000, 10000}, {100})) graph->Arg(m);
  if (!reg.smoke) graph->Complexity(benchmark::oAuto);
  for (const auto& chain : chains) {
    auto* b = reg.add(chain.label, [chain](benchmark::State& state) {
      const auto m = state.range(0);
      std::vector<std::string> overrides{"formation.vehicles=" + std::to_string(m),
                                         "simulation.threads=" + std::to_string(chain.threads)};
      const auto scenario = tfc::io::read_scenario(tfc::paths::scenario(chain.scenario), overrides);
      tfc::sim::SimulationStats stats;
      for (auto _ : state) stats = run_once(scenario, chain.engine);
      count(state, stats, scenario.simulation.t_end);
      state.counters["s_per_vehicle"] = tfc::bench::per_unit(double(m));
      state.SetComplexityN(m);
    }, 3);
    for (const int m : chain.sizes) b->Arg(m);
    if (!reg.smoke) b->Complexity(benchmark::oAuto);
  }
}
}  // namespace

TFC_BENCHMARK_MAIN(register_all)
