#pragma once
/// \file
/// Pieces of summary.json shared by every kind of run.

#include <nlohmann/json.hpp>

#include <fstream>
#include <optional>
#include <sstream>

#include "tfc/io/output.hpp"
#include "tfc/sim/exact_simulator.hpp"
#include "tfc/sim/simulator.hpp"

namespace tfc::io {

inline nlohmann::json optional_number(const std::optional<double>& v) {
  return v ? nlohmann::json(*v) : nlohmann::json(nullptr);
}

inline nlohmann::json solver_json(const sim::SimulationStats& s) {
  return {{"steps", s.solver.steps},
          {"rhs_evaluations", s.solver.rhs_evaluations},
          {"root_function_evaluations", s.solver.root_evaluations},
          {"jacobian_setups", s.solver.jacobian_setups},
          {"error_test_failures", s.solver.error_test_failures},
          {"restarts", s.solver.restarts},
          {"events", s.root_events + s.scheduled_events},
          {"root_events", s.root_events},
          {"scheduled_events", s.scheduled_events},
          {"switches", s.switches},
          {"wall_time_s", s.wall_time_s}};
}

/// The fields every summary.json starts with; kind-specific fields are added after.
template <typename ScenarioT>
nlohmann::json summary_of(const ScenarioT& scenario, nlohmann::json metrics, const sim::SimulationStats& stats) {
  return {{"scenario", scenario.name},         {"description", scenario.description},
          {"kind", scenario.kind},             {"parameters", scenario.parameters},
          {"engine", sim::to_string(scenario.simulation.engine)},
          {"metrics", std::move(metrics)},     {"solver", solver_json(stats)}};
}

/// Writes the summary as DIR/summary.json through the output set.
inline void write_summary(const nlohmann::json& summary, OutputSet& out) {
  std::ofstream json(out.stage("summary.json"));
  json << summary.dump(2) << '\n';
  if (!json) throw Error(ErrorCode::invalid_argument, "cannot write summary.json in " + out.dir().string());
}

/// Runs the scenario (`run()` returns the sim::SimulationResult) and writes
/// DIR/timeseries.csv, DIR/summary.json and, if `plot`, the figures `draw(table, out)`
/// stages; every file appears together or none does. `metrics(result)` gives the kind's
/// metrics, `extra` more top-level fields.
template <typename ScenarioT, typename Run, typename Metrics, typename Draw>
nlohmann::json run_and_write(const ScenarioT& scenario, Run run, const std::filesystem::path& dir, bool plot,
                             Metrics metrics, Draw draw, const nlohmann::json& extra = nlohmann::json::object()) {
  OutputSet out(dir);  // before the run: a failed run removes an earlier run's output
  const auto result = run();
  auto summary = summary_of(scenario, metrics(result), result.stats);
  summary.update(extra);
  write_csv(result.table, out.stage("timeseries.csv"));
  write_summary(summary, out);
  if (plot) draw(result.table, out);
  out.commit();
  return summary;
}

/// run_and_write on `system` with the scenario's engine (the exact one refuses a system that
/// is not linear between its events).
template <typename ScenarioT, typename Metrics, typename Draw>
nlohmann::json simulate_and_write(const ScenarioT& scenario, sim::HybridSystem& system, const std::filesystem::path& dir,
                                  bool plot, Metrics metrics, Draw draw, const nlohmann::json& extra = nlohmann::json::object()) {
  const auto run = [&] {
    return scenario.simulation.engine == sim::Engine::exact ? sim::simulate_exact(system, scenario.simulation)
                                                            : sim::simulate(system, scenario.simulation);
  };
  return run_and_write(scenario, run, dir, plot, metrics, draw, extra);
}

}  // namespace tfc::io
