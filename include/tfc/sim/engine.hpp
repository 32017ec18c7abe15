#pragma once
/// \file
/// Runs a system on the engine its options name; Engine::automatic, the scenarios'
/// default, picks the fastest engine that runs it exactly: the exact engine where the
/// system is linear between its events (HybridSystem::affine), of any size, else CVODE;
/// Engine::partitioned runs a diagram of blocks by its independent parts
/// (tfc/sim/run_by_parts.hpp).
/// The result's statistics say which engine ran and why. Formations have a choice of their
/// own (tfc/formation/run_by_parts.hpp: simulate_formation).

#include "tfc/sim/block_system.hpp"
#include "tfc/sim/exact_simulator.hpp"
#include "tfc/sim/run_by_parts.hpp"
#include "tfc/sim/simulator.hpp"

namespace tfc::sim {

/// What Engine::automatic picks for `system`.
inline EngineChoice choose_engine(const HybridSystem& system) {
  if (!system.affine()) return {Engine::monolithic, "not linear between its events: CVODE"};
  return {Engine::exact, "linear between its events: its exact flow, the switches located on it"};
}

/// simulate() or simulate_exact() as options.engine says (automatic: choose_engine).
inline SimulationResult simulate_on_engine(HybridSystem& system, const SimulationOptions& options) {
  EngineChoice choice{options.engine, ""};
  if (options.engine == Engine::automatic) choice = choose_engine(system);
  if (choice.engine == Engine::partitioned) {
    auto* blocks = dynamic_cast<BlockSystem*>(&system);
    auto* diagram = blocks ? dynamic_cast<Diagram*>(&blocks->block()) : nullptr;
    if (!diagram)
      throw InputError(ErrorCode::invalid_argument,
                       "simulate: the engine 'partitioned' runs a diagram's independent parts apart: this system is "
                       "not a diagram of blocks (sim::BlockSystem of a sim::Diagram)");
    return simulate_by_parts(system, *diagram, options, Engine::partitioned);
  }
  auto result = choice.engine == Engine::exact ? simulate_exact(system, options) : simulate(system, options);
  if (options.engine == Engine::automatic) result.ran_on(std::move(choice));
  return result;
}

}  // namespace tfc::sim
