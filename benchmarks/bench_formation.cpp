// Chapter 4: wall time of the 4-vehicle LQR, PID and SMC runs, and of the LQR
// formation for m = 10 ... 10 000 vehicles with the ratio to m = 10 (linear cost
// through the banded Jacobian).
#include <cstdio>
#include <string>
#include <tfc/io/scenario.hpp>

#include "timing.hpp"

namespace {
tfc::sim::SimulationStats run_once(const tfc::io::Scenario& s) {
  tfc::Formation formation(s.formation);
  return tfc::sim::simulate(formation, s.simulation).stats;
}
}  // namespace

int main() {
  const std::string dir = std::string(TFC_SOURCE_DIR) + "/scenarios/";
  std::puts("| scenario | median wall | steps | RHS evals | switches | switches/s |");
  std::puts("|---|---:|---:|---:|---:|---:|");
  for (const char* name : {"ch4_formation_lqr", "ch4_formation_pid", "ch4_formation_smc", "ch4_formation_smc_bl",
                           "ch4_formation_smc_st"}) {
    const auto s = tfc::io::read_scenario(dir + name + ".toml");
    tfc::sim::SimulationStats stats;
    const auto timing = tfc::bench::time_call([&] { stats = run_once(s); }, std::string(name).find("smc") != std::string::npos ? 3 : 11);
    std::printf("| %s | %.3f s | %ld | %ld | %ld | %.0f |\n", name, timing.median_s, stats.solver.steps,
                stats.solver.rhs_evaluations, stats.switches, double(stats.switches) / s.simulation.t_end);
  }
  std::puts("\n| vehicles | median wall | ratio to m = 10 | per vehicle | steps |");
  std::puts("|---:|---:|---:|---:|---:|");
  double base = 0;
  for (int m : {10, 100, 1000, 10000}) {
    const auto s = tfc::io::read_scenario(dir + "ch4_scaling.toml", {"formation.vehicles=" + std::to_string(m)});
    tfc::sim::SimulationStats stats;
    const auto timing = tfc::bench::time_call([&] { stats = run_once(s); }, m >= 1000 ? 3 : 7);
    if (m == 10) base = timing.median_s;
    std::printf("| %d | %.3f s | %.1f | %.1f us | %ld |\n", m, timing.median_s, timing.median_s / base,
                timing.median_s / m * 1e6, stats.solver.steps);
  }
  return 0;
}
