// Chapter 5: wall time of the four NXT runs and the cost of a sampled-data event
// (every program tick, sensor reading and radio message stops and restarts CVODE),
// then the cost against the follower program's rate.
#include <cstdio>
#include <string>
#include <tfc/io/scenario.hpp>

#include "timing.hpp"

namespace {
tfc::sim::SimulationStats run_once(const tfc::io::Scenario& s) {
  tfc::nxt::NxtExperiment experiment(s.nxt);
  return tfc::sim::simulate(experiment, s.simulation).stats;
}
void report(const std::string& label, const tfc::io::Scenario& s) {
  tfc::sim::SimulationStats stats;
  const auto timing = tfc::bench::time_call([&] { stats = run_once(s); }, 7);
  std::printf("| %s | %.3f s | %ld | %ld | %ld | %.1f us |\n", label.c_str(), timing.median_s, stats.scheduled_events,
              stats.solver.steps, stats.solver.rhs_evaluations, timing.median_s / double(stats.scheduled_events) * 1e6);
}
}  // namespace

int main() {
  const std::string dir = std::string(TFC_SOURCE_DIR) + "/scenarios/";
  std::puts("| run | median wall | scheduled events | steps | RHS evals | per event |");
  std::puts("|---|---:|---:|---:|---:|---:|");
  for (const char* name : {"ch5_nxt_lqr_hold", "ch5_nxt_pid_hold", "ch5_nxt_lqr_step", "ch5_nxt_pid_step"})
    report(name, tfc::io::read_scenario(dir + name + ".toml"));
  for (const char* period : {"0.002", "0.01", "0.02"})
    report(std::string("ch5_nxt_lqr_hold, follower every ") + period + " s",
           tfc::io::read_scenario(dir + "ch5_nxt_lqr_hold.toml", {std::string("follower.period_s=") + period}));
  return 0;
}
