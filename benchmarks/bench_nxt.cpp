// Chapter 5: wall time of the four NXT runs and the cost of a sampled-data event (every
// program tick, sensor reading and radio message stops and restarts the integrator: the
// scenarios' rk45, and BDF beside it), then the cost against the follower program's rate.
#include <tfc/io/scenario.hpp>

#include "bench_main.hpp"

namespace {
void add(tfc::bench::Registry& reg, const std::string& label, const tfc::io::Scenario& s) {
  reg.add(label, [s](benchmark::State& state) {
    tfc::sim::SimulationStats stats;
    for (auto _ : state) {
      tfc::nxt::NxtExperiment experiment(s.as<tfc::io::NxtScenario>().experiment);
      stats = tfc::sim::simulate(experiment, s.simulation).stats;
    }
    state.counters["events"] = double(stats.scheduled_events);
    state.counters["steps"] = double(stats.solver.steps);
    state.counters["rhs"] = double(stats.solver.rhs_evaluations);
    state.counters["s_per_event"] = tfc::bench::per_unit(double(stats.scheduled_events));
  });
}

void register_all(tfc::bench::Registry& reg) {
  for (const auto& name : reg.sizes<std::string>(
           {"ch5_nxt_lqr_hold", "ch5_nxt_pid_hold", "ch5_nxt_lqr_step", "ch5_nxt_pid_step"}, {"ch5_nxt_pid_step"}))
    add(reg, name, tfc::io::read_scenario(tfc::paths::scenario(name)));
  if (!reg.smoke)
    add(reg, "ch5_nxt_lqr_hold/method=bdf",
        tfc::io::read_scenario(tfc::paths::scenario("ch5_nxt_lqr_hold"), {"simulation.method=bdf"}));
  for (const auto& period : reg.sizes<std::string>({"0.002", "0.01", "0.02"}, {"0.02"}))
    add(reg, "ch5_nxt_lqr_hold/follower_period_s=" + period,
        tfc::io::read_scenario(tfc::paths::scenario("ch5_nxt_lqr_hold"), {"follower.period_s=" + period}));
}
}  // namespace

TFC_BENCHMARK_MAIN(register_all)
