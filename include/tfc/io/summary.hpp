#pragma once
/// \file
/// Pieces of summary.json shared by every kind of run.

#include <nlohmann/json.hpp>

#include <cmath>
#include <fstream>
#include <optional>
#include <sstream>

#include "tfc/io/gnuplot_process.hpp"
#include "tfc/io/hdf5_writer.hpp"
#include "tfc/io/output.hpp"
#include "tfc/io/part_readers.hpp"
#include "tfc/io/scenario.hpp"
#include "tfc/sim/engine.hpp"

namespace tfc::io {

/// A number, or null where it is not finite (an unbounded speed, a margin never reached).
inline nlohmann::json finite_or_null(double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(); }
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
          {"engine", stats.engine.empty() ? sim::to_string(scenario.simulation.engine) : stats.engine},
          {"engine_reason", stats.engine_reason.empty() ? "as the scenario's simulation.engine names" : stats.engine_reason},
          {"metrics", std::move(metrics)},     {"solver", solver_json(stats)}};
}

/// Whether figures can be drawn: without gnuplot on PATH, `plot` is turned off and the
/// warning returned (for summary.json's "warnings"): the run's data is written all the same.
inline nlohmann::json figures_possible(bool& plot) {
  if (!plot || find_on_path("gnuplot")) return nlohmann::json::array();
  plot = false;
  return {"--plot: gnuplot is not on PATH, so no figures were drawn (install gnuplot-nox)"};
}

/// Writes the summary as DIR/summary.json through the output set.
inline void write_summary(const nlohmann::json& summary, OutputSet& out) {
  std::ofstream json(out.stage("summary.json"));
  json << summary.dump(2) << '\n';
  json.close();
  if (!json) throw OutputError(ErrorCode::invalid_argument, "cannot write " + out.stage("summary.json").string());
}

/// The writer of a run's samples: DIR/timeseries.csv, or DIR/timeseries.h5 (HDF5), and the
/// options' capture in memory when there is one.
inline std::unique_ptr<TableWriter> open_table(const OutputOptions& options, OutputSet& out,
                                               const std::vector<std::string>& columns, std::vector<std::size_t> kept) {
  std::unique_ptr<TableWriter> file;
  if (options.write_table || !options.capture) {
    if (options.format == OutputOptions::Format::hdf5)
      file = std::make_unique<Hdf5Writer>(out.stage("timeseries.h5"), columns, kept);
    else
      file = std::make_unique<CsvWriter>(out.stage("timeseries.csv"), columns, kept);
  }
  if (!options.capture) return file;
  return std::make_unique<ColumnCapture>(*options.capture, columns, std::move(kept), std::move(file));
}

/// What run_and_write writes of the samples and keeps of them.
struct TableOutput {
  std::vector<std::string> outputs;  ///< the system's output names (after "t")
  std::vector<std::size_t> kept;     ///< the columns written (empty: all)
  /// The kind's metrics read the kept table (else they are taken as the run goes, and the
  /// samples are kept only for the figures).
  bool metrics_read_table = true;
};

/// Runs the scenario and writes DIR/timeseries.csv (or .h5), DIR/summary.json and, if
/// `plot`, the figures `draw(table, out)` stages; every file appears together or none
/// does. The samples are streamed to the file as the run takes them; `run(options)`
/// returns the sim::SimulationResult of a run with these options (the scenario's, with
/// the sample stream). `metrics(result)` gives the kind's metrics, `extra` more top-level
/// fields.
template <typename Run, typename Metrics, typename Draw>
nlohmann::json run_and_write(const Scenario& scenario, const TableOutput& table, Run run, const std::filesystem::path& dir,
                             bool plot, Metrics metrics, Draw draw, const nlohmann::json& extra = nlohmann::json::object()) {
  OutputSet out(dir);  // before the run: a folder that is not tfc's to replace is refused at once
  const auto warnings = figures_possible(plot);
  std::vector<std::string> columns{"t"};
  columns.insert(columns.end(), table.outputs.begin(), table.outputs.end());
  sim::require_output_size(table.kept.empty() ? columns.size() : table.kept.size(), scenario.simulation);
  const auto writer = open_table(scenario.output, out, columns, table.kept);
  sim::SimulationOptions options = scenario.simulation;
  options.keep_table = plot || table.metrics_read_table;
  options.on_sample = [&](const double* row, std::size_t) { writer->write(row); };
  const auto result = run(options);
  writer->close();
  auto summary = summary_of(scenario, metrics(result), result.stats);
  summary.update(extra);
  if (!warnings.empty()) summary["warnings"] = warnings;
  write_summary(summary, out);
  if (plot) draw(result.table, out);
  out.commit();
  return summary;
}

/// run_and_write on `system` with the scenario's engine (the exact one refuses a system that
/// is not linear between its events).
template <typename Metrics, typename Draw>
nlohmann::json simulate_and_write(const Scenario& scenario, sim::HybridSystem& system, const std::filesystem::path& dir,
                                  bool plot, Metrics metrics, Draw draw, const nlohmann::json& extra = nlohmann::json::object()) {
  const auto run = [&](const sim::SimulationOptions& options) {
    return sim::simulate_on_engine(system, options);
  };
  return run_and_write(scenario, {system.output_names(), {}, true}, run, dir, plot, metrics, draw, extra);
}

}  // namespace tfc::io
