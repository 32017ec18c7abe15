#pragma once
/// \file
/// Runs a HybridSystem on CVODE: integrates between events, stops exactly at
/// scheduled events, locates roots, applies the discrete updates, restarts the
/// integrator after each discontinuity and samples the outputs at a fixed interval.

#include <chrono>
#include <cmath>

#include "tfc/sim/cvode.hpp"
#include "tfc/sim/hybrid_system.hpp"
#include "tfc/sim/recorder.hpp"

namespace tfc::sim {

struct SimulationOptions {
  double t_start = 0;
  double t_end = 100;
  double output_interval = 0.1;
  CvodeOptions solver;
};

struct SimulationStats {
  SolverStats solver;
  long root_events = 0;       ///< located root returns
  long switches = 0;          ///< discrete switches reported by the system
  long scheduled_events = 0;
  double wall_time_s = 0;
};

struct SimulationResult {
  Recorder table;
  SimulationStats stats;
};

inline SimulationResult simulate(HybridSystem& system, const SimulationOptions& options) {
  if (!(options.t_end > options.t_start) || !(options.output_interval > 0))
    throw Error(ErrorCode::invalid_argument, "simulate: need t_end > t_start and output_interval > 0");
  const auto wall_start = std::chrono::steady_clock::now();
  const int nroots = system.root_count();
  Cvode solver(
      system.state_size(),
      [&system](double t, const double* x, double* dx) { system.derivatives(t, x, dx); }, nroots,
      [&system](double t, const double* x, double* g) { system.roots(t, x, g); }, options.solver);

  std::vector<std::string> names{"t"};
  for (auto& n : system.output_names()) names.push_back(std::move(n));
  SimulationResult result{Recorder(names), {}};
  std::vector<double> row(names.size());
  const auto record = [&](double t) {
    row[0] = t;
    system.outputs(t, solver.state(), row.data() + 1);
    result.table.append(row);
  };

  double t = options.t_start;
  system.initial_state(solver.state());
  solver.reset(t);
  long output_index = 0;
  const auto output_time = [&](long k) {
    return std::min(options.t_end, options.t_start + double(k) * options.output_interval);
  };
  record(t);
  ++output_index;
  const auto close = [](double a, double b) { return std::abs(a - b) <= 1e-12 * std::max(1.0, std::abs(a)); };
  while (t < options.t_end) {
    // An event may land on (or within rounding of) a sample time: sample it there.
    while (output_time(output_index) <= t || close(output_time(output_index), t)) {
      if (output_time(output_index) > result.table.at(result.table.rows() - 1, 0)) record(t);
      ++output_index;
    }
    const double scheduled = system.next_scheduled(t);
    const double tstop = std::min(scheduled, options.t_end);
    const double tout = std::min(output_time(output_index), tstop);
    const auto status = solver.advance(tout, tstop);
    t = solver.time();
    if (status == Cvode::Status::root) {
      ++result.stats.root_events;
      result.stats.switches += system.on_roots(t, solver.state(), solver.root_info().data());
      solver.reset(t);
      continue;
    }
    // Reached tout (an output time, the stop time, or both).
    const bool at_output = close(t, output_time(output_index));
    const bool at_stop = t >= tstop || close(t, tstop);
    if (at_stop && scheduled <= options.t_end && (t >= scheduled || close(t, scheduled))) {
      // Sample the left limit first when an output falls on the event.
      if (at_output) {
        record(t);
        ++output_index;
      }
      result.stats.switches += system.on_scheduled(t, solver.state());
      ++result.stats.scheduled_events;
      solver.reset(t);
      continue;
    }
    if (at_output) {
      record(t);
      ++output_index;
    }
  }
  result.stats.solver = solver.stats();
  result.stats.wall_time_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start).count();
  return result;
}

}  // namespace tfc::sim
