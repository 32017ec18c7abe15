#pragma once
/// \file
/// Runs a HybridSystem on CVODE: integrates between events, stops exactly at
/// scheduled events, locates roots, applies the discrete updates, restarts the
/// integrator after each discontinuity and samples the outputs at a fixed interval.

#include <algorithm>
#include <chrono>
#include <functional>
#include <cmath>
#include <string>
#include <vector>

#include "tfc/sim/cvode.hpp"
#include "tfc/sim/hybrid_system.hpp"
#include "tfc/sim/recorder.hpp"

namespace tfc::sim {

struct SimulationOptions {
  double t_start = 0;
  double t_end = 100;
  double output_interval = 0.1;
  CvodeOptions solver;
  /// Zeno guard: a run whose events come faster than this many per simulated second
  /// (over any `event_window` consecutive events) is stopped with a SolverError.
  double max_event_rate = 1e6;
  long event_window = 1000;
  /// A run whose samples would exceed this many values (rows x columns) is refused
  /// before it starts.
  double max_output_values = 1e8;
  /// Called at every sample with (t, t_end), e.g. to show progress (tfc/io/progress.hpp).
  std::function<void(double, double)> progress;

  SimulationOptions() = default;
  /// simulate(system, {0, 20, 0.01}): from t_start to t_end, sampled every output_interval.
  SimulationOptions(double start, double end, double interval, CvodeOptions s = {})
      : t_start(start), t_end(end), output_interval(interval), solver(s) {}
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

namespace detail {
/// Refuses a cascade of events (Zeno behaviour): `window` events in less than
/// window / rate of simulated time.
class EventGuard {
 public:
  static constexpr int scheduled = -1;  ///< the event of check(): a root function's index, or this
  EventGuard(double rate, long window) : rate_(rate), times_(std::size_t(std::max(1L, window))) {}
  void check(double t, int event) {
    const double oldest = times_[next_];
    times_[next_] = t;
    next_ = (next_ + 1) % times_.size();
    if (++count_ < long(times_.size())) return;
    if (t - oldest < double(times_.size()) / rate_)
      throw SolverError(ErrorCode::solver_failure,
                        tfc::detail::concat("simulate: ", times_.size(), " events in ", t - oldest, " s up to t = ", t,
                                            " s (the last: ",
                                            event == scheduled ? std::string("a scheduled event")
                                                               : "root function " + std::to_string(event),
                                            "), faster than ", rate_,
                                            " per second: a cascade of events (Zeno), e.g. a relay without hysteresis"));
  }

 private:
  double rate_;
  std::vector<double> times_;
  std::size_t next_ = 0;
  long count_ = 0;
};
}  // namespace detail

inline SimulationResult simulate(HybridSystem& system, const SimulationOptions& options) {
  if (!(options.t_end > options.t_start) || !(options.output_interval > 0))
    throw InputError(ErrorCode::invalid_argument, "simulate: need t_end > t_start and output_interval > 0");
  const auto wall_start = std::chrono::steady_clock::now();
  const int nroots = system.root_count();
  CvodeOptions solver_options = options.solver;
  if (solver_options.root_directions.empty()) solver_options.root_directions = system.root_directions();
  Cvode solver(
      system.state_size(),
      [&system](double t, const double* x, double* dx) { system.derivatives(t, x, dx); }, nroots,
      [&system](double t, const double* x, double* g) { system.roots(t, x, g); }, solver_options);
  detail::EventGuard guard(options.max_event_rate, options.event_window);

  std::vector<std::string> names{"t"};
  for (auto& n : system.output_names()) names.push_back(std::move(n));
  const double rows = std::floor((options.t_end - options.t_start) / options.output_interval) + 2;
  if (rows * double(names.size()) > options.max_output_values)
    throw InputError(ErrorCode::invalid_argument,
                     tfc::detail::concat("simulate: the output would hold ", rows, " samples x ", names.size(),
                                         " columns = ", rows * double(names.size()), " values, past the limit of ",
                                         options.max_output_values, "; sample less often (a larger output interval), "
                                         "simulate a shorter span or fewer vehicles, or raise the limit (max_output_values)"));
  SimulationResult result{Recorder(names), {}};
  std::vector<double> row(names.size());
  const auto record = [&](double t) {
    row[0] = t;
    system.outputs(t, solver.state(), row.data() + 1);
    result.table.append(row);
    if (options.progress) options.progress(t, options.t_end);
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
      const auto& crossed = solver.root_info();
      guard.check(t, int(std::find_if(crossed.begin(), crossed.end(), [](int c) { return c != 0; }) - crossed.begin()));
      result.stats.switches += system.on_roots(t, solver.state(), crossed.data());
      // A root on a scheduled time, within the signals' tolerance: the scheduled event
      // happens there too, as next_scheduled would look past it from here.
      if (scheduled <= options.t_end && same_instant(scheduled, t)) {
        result.stats.switches += system.on_scheduled(t, solver.state());
        ++result.stats.scheduled_events;
      }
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
      guard.check(t, detail::EventGuard::scheduled);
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
