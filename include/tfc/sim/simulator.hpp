#pragma once
/// \file
/// The monolithic engine: a HybridSystem on one integrator, CVODE or ARKODE
/// (tfc/sim/simulation.hpp), its outputs sampled at a fixed interval. Compiled once where
/// TFC_PRECOMPILED_ENGINES is defined (tfc/sim/simulation_options.hpp).

#include "tfc/sim/hybrid_system.hpp"
#include "tfc/sim/simulation_options.hpp"
#ifndef TFC_ENGINES_DECLARED
#include <chrono>

#include "tfc/sim/simulation.hpp"
#endif

namespace tfc::sim {

/// Runs `system` from t_start to t_end on one integrator (the monolithic engine), sampling
/// its outputs every output_interval.
TFC_ENGINE_FUNCTION SimulationResult simulate(HybridSystem& system, const SimulationOptions& options);

#ifndef TFC_ENGINES_DECLARED
TFC_ENGINE_FUNCTION SimulationResult simulate(HybridSystem& system, const SimulationOptions& options) {
  detail::require_span(options);
  const auto wall_start = std::chrono::steady_clock::now();
  SimulationResult result{output_table(system.output_names(), options), {}};
  Simulation run(system, options);
  detail::Sampler sampler(result.table, options);
  const auto record = [&](double t) { sampler.take(t, [&](double* out) { system.outputs(t, run.state(), out); }); };
  record(run.time());
  for (long k = 1; !detail::reached(run.time(), options.t_end); ++k) {
    const double t_out = detail::output_time(options, k);
    if (t_out <= sampler.last()) continue;  // a root past it was sampled
    run.advance_to(t_out);
    record(run.time());
  }
  run.finish();
  result.stats = run.stats();
  result.stats.wall_time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start).count();
  return result;
}
#endif

}  // namespace tfc::sim
