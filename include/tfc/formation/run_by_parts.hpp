#pragma once
/// \file
/// A tfc::Formation on the engines by parts (tfc/sim/run_by_parts.hpp), which run its
/// diagram's independent parts apart: the virtual vehicle on an integrator of its own (six
/// states, its own steps and waypoint events), and every link either by the exact flow of
/// its affine dynamics, its relay switches located on the closed form (the exact engine),
/// or on an integrator of its own (the partitioned engine, any law). Nothing in a link
/// depends on another link or on the virtual vehicle, so one switch costs one link a root
/// search or a restart, not every link a restart. The vehicles meet only at the scheduled
/// events (setpoint and disturbance steps, gusts, a vehicle lost or re-joining), where the
/// formation acts on the whole, and at the samples, where the geometry of eq. 4.1 is
/// assembled. Same output table and statistics as sim::simulate on the whole formation
/// (the monolithic engine), to the integration tolerance (tests/test_exact_engine.cpp).

#include "tfc/formation/formation.hpp"
#include "tfc/sim/run_by_parts.hpp"
#include "tfc/sim/simulator.hpp"

namespace tfc {

/// The parts of a formation the engines by parts do not model: they run the links apart
/// from the chain's located events (a safe-area crossing is a root of the whole: the
/// virtual vehicle's states and every link's up to the vehicle) and the network's ticks
/// (each reads and stops links across the chain). Refused by name rather than dropped in
/// silence. Gusts are scheduled edges of one link's input: modelled.
TFC_ENGINE_FUNCTION void require_by_parts(const Formation& formation, const char* engine);
/// Runs the formation on the exact engine: the same table and statistics as
/// sim::simulate(formation, options), to the integration tolerance. The links run on
/// options.threads threads (0: up to one per hardware thread, where there are links
/// enough), with bit-identical results for any count. Needs links whose law is affine
/// between events (Law::affine: an LQR servo or PID without a limit, the relay SMC with or
/// without its filter); throws InputError otherwise, naming the engines to use instead.
TFC_ENGINE_FUNCTION sim::SimulationResult simulate_exact(Formation& formation, const sim::SimulationOptions& options);
/// Runs the formation on the partitioned engine: the virtual vehicle and every link each
/// on an integrator of its own (options.solver), in parallel as simulate_exact; any law.
/// A switch or a step of one link's integrator is that link's alone.
TFC_ENGINE_FUNCTION sim::SimulationResult simulate_partitioned(Formation& formation,
                                                               const sim::SimulationOptions& options);
/// What Engine::automatic picks for a formation: the exact engine where every link's law
/// is linear between its events; else CVODE on the whole (for the boundary-layer and
/// super-twisting SMC the partitioned engine measured 1.0-2.6x slower for 4 to 64
/// vehicles, docs/engine.md), as where the formation has a part the engines by parts do not
/// model.
TFC_ENGINE_FUNCTION sim::EngineChoice choose_engine(const Formation& formation);
/// sim::simulate, simulate_exact or simulate_partitioned as options.engine says
/// (automatic: choose_engine; the statistics then say which ran and why).
TFC_ENGINE_FUNCTION sim::SimulationResult simulate_formation(Formation& formation, const sim::SimulationOptions& options);

#ifndef TFC_ENGINES_DECLARED
TFC_ENGINE_FUNCTION void require_by_parts(const Formation& formation, const char* engine) {
  const auto& c = formation.config();
  const char* part = c.safe_area  ? "a safe area ([safe_area])"
                     : c.network  ? "a network ([network])"
                                  : nullptr;
  if (part)
    throw InputError(ErrorCode::invalid_argument,
                     detail::concat("simulate: the engine '", engine, "' does not model ", part,
                            " of this formation: run it on the engine 'monolithic' (sim::simulate)"));
}

TFC_ENGINE_FUNCTION sim::SimulationResult simulate_exact(Formation& formation, const sim::SimulationOptions& options) {
  require_by_parts(formation, "exact");
  if (!formation.link_law().affine())
    throw InputError(ErrorCode::invalid_argument,
                     "simulate: the engine 'exact' needs links that are linear between events (an LQR servo or PID "
                     "without a force limit, or the relay SMC); this law is not (boundary layer or super-twisting): "
                     "use the engine 'partitioned' or 'monolithic'");
  return sim::simulate_by_parts(formation, formation.parts(), options, sim::Engine::exact);
}

TFC_ENGINE_FUNCTION sim::SimulationResult simulate_partitioned(Formation& formation, const sim::SimulationOptions& options) {
  require_by_parts(formation, "partitioned");
  return sim::simulate_by_parts(formation, formation.parts(), options, sim::Engine::partitioned);
}

TFC_ENGINE_FUNCTION sim::EngineChoice choose_engine(const Formation& formation) {
  const auto& c = formation.config();
  if (c.network) return {sim::Engine::monolithic, "a [network]: its ticks and the chain's events couple the links; CVODE on the whole"};
  if (c.safe_area) return {sim::Engine::monolithic, "a [safe_area]: its crossings are located on the whole; CVODE on the whole"};
  if (formation.link_law().affine())
    return {sim::Engine::exact, "every link's law is linear between its events: the links by their exact flow, "
                                "the virtual vehicle on CVODE"};
  return {sim::Engine::monolithic, "the links' law is not linear between its events: CVODE on the whole (faster "
                                   "than the partitioned engine for these laws)"};
}

TFC_ENGINE_FUNCTION sim::SimulationResult simulate_formation(Formation& formation, const sim::SimulationOptions& options) {
  sim::EngineChoice choice{options.engine, ""};
  if (options.engine == sim::Engine::automatic) choice = choose_engine(formation);
  auto result = choice.engine == sim::Engine::exact         ? simulate_exact(formation, options)
                : choice.engine == sim::Engine::partitioned ? simulate_partitioned(formation, options)
                                                            : sim::simulate(formation, options);
  if (options.engine == sim::Engine::automatic) result.ran_on(std::move(choice));
  return result;
}
#endif

}  // namespace tfc
