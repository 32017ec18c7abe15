// Wall time and solver statistics of each chapter 3 scenario (and of the same designs on the
// nonlinear Mariner, and the chattering-free SMC variants): median of repeated runs, and the
// SMC's cost per located relay switch.
#include <cstdio>
#include <string>
#include <tfc/io/scenario.hpp>

#include "timing.hpp"

int main() {
  const std::string dir = std::string(TFC_SOURCE_DIR) + "/scenarios/";
  std::puts("| scenario | median wall | steps | RHS evals | switches | restarts | cost per switch |");
  std::puts("|---|---:|---:|---:|---:|---:|---:|");
  double lqr_heading = 0;
  for (const char* name : {"ch3_heading_lqr", "ch3_heading_pd", "ch3_heading_smc", "ch3_waypoint_lqr",
                           "ch3_waypoint_pd", "ch3_waypoint_smc", "ch3_heading_smc_bl", "ch3_heading_smc_st",
                           "mariner_heading_lqr", "mariner_heading_smc", "mariner_heading_smc_bl",
                           "mariner_heading_smc_st"}) {
    const auto scenario = tfc::io::read_scenario(dir + name + ".toml");
    tfc::sim::SimulationStats stats;
    const auto timing = tfc::bench::time_call(
        [&] {
          tfc::HeadingAutopilot system(scenario.heading);
          stats = tfc::sim::simulate(system, scenario.simulation).stats;
        },
        11);
    if (std::string(name) == "ch3_heading_lqr") lqr_heading = timing.median_s;
    const double per_switch = stats.switches ? timing.median_s / double(stats.switches) * 1e6 : 0;
    std::printf("| %s | %.2f ms | %ld | %ld | %ld | %ld | %s |\n", name, timing.median_s * 1e3, stats.solver.steps,
                stats.solver.rhs_evaluations, stats.switches, stats.solver.restarts,
                stats.switches ? (std::to_string(per_switch).substr(0, 5) + " us").c_str() : "-");
    if (std::string(name) == "ch3_heading_smc")
      std::printf("|  SMC / LQR heading wall-time ratio: %.1f |\n", timing.median_s / lqr_heading);
  }
  return 0;
}
