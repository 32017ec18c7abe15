#pragma once
/// \file
/// Runs a HybridSystem on CVODE or ARKODE: integrates between events, stops exactly at
/// scheduled events, locates roots, applies the discrete updates, restarts the
/// integrator after each discontinuity and samples the outputs at a fixed interval.

#include <algorithm>
#include <chrono>
#include <cmath>
#include <functional>
#include <limits>
#include <memory>
#include <string>
#include <vector>

#include "tfc/sim/arkode.hpp"
#include "tfc/sim/cvode.hpp"
#include "tfc/sim/hybrid_system.hpp"
#include "tfc/sim/recorder.hpp"

namespace tfc::sim {

/// How a system is integrated: as one system on one integrator; a formation by its parts,
/// the links each on an integrator of its own (partitioned) or by their exact flow; or a
/// system linear between events by its exact flow (tfc/formation/run_by_parts.hpp,
/// tfc/sim/exact_simulator.hpp).
/// automatic: the fastest engine that runs the system exactly, from what it declares
/// (tfc/sim/engine.hpp, tfc/formation/run_by_parts.hpp).
enum class Engine { monolithic, exact, partitioned, automatic };
inline const char* to_string(Engine e) {
  return e == Engine::exact         ? "exact"
         : e == Engine::partitioned ? "partitioned"
         : e == Engine::automatic   ? "automatic"
                                    : "monolithic";
}

/// The engine chosen for a system, and why (summary.json says both).
struct EngineChoice {
  Engine engine = Engine::monolithic;
  std::string reason;
};

struct SimulationOptions {
  double t_start = 0;
  double t_end = 100;
  double output_interval = 0.1;
  CvodeOptions solver;
  Engine engine = Engine::monolithic;  ///< read by the systems that have another engine
  int threads = 0;  ///< the exact engine's threads for the links (0: automatic)
  /// Zeno guard: a run whose events come faster than this many per simulated second
  /// (over any `event_window` consecutive events) is stopped with a SolverError.
  double max_event_rate = 1e6;
  long event_window = 1000;
  /// A run whose samples would exceed this many values (rows x columns) is refused
  /// before it starts.
  double max_output_values = 1e8;
  /// Called at every sample with (t, t_end), e.g. to show progress (tfc/io/progress.hpp).
  std::function<void(double, double)> progress;
  /// Called with every sample: the row (t, then the outputs) and its length; e.g. to
  /// stream it to a file or to feed metrics that are taken as the run goes.
  std::function<void(const double* row, std::size_t size)> on_sample;
  /// false: the samples go to on_sample only and the result's table keeps the columns but
  /// no rows (a run too large to hold; max_output_values then does not apply).
  bool keep_table = true;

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
  /// The engine that ran, where it was chosen (Engine::automatic), and why; empty otherwise.
  std::string engine, engine_reason;
};

struct SimulationResult {
  Recorder table;
  SimulationStats stats;
  /// Records the engine an automatic choice ran, and why (summary.json's engine, engine_reason).
  void ran_on(EngineChoice choice) {
    stats.engine = to_string(choice.engine);
    stats.engine_reason = std::move(choice.reason);
  }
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

inline bool close_in_time(double a, double b) { return std::abs(a - b) <= 1e-12 * std::max(1.0, std::abs(a)); }
/// A run has reached t_end at t: past it, or within rounding of it (a root located just
/// before t_end ends the run there, where the engines would not move again).
inline bool reached(double t, double t_end) { return t >= t_end || close_in_time(t, t_end); }

inline void require_span(const SimulationOptions& options) {
  if (!(options.t_end > options.t_start) || !(options.output_interval > 0))
    throw InputError(ErrorCode::invalid_argument, "simulate: need t_end > t_start and output_interval > 0");
}

/// The sample times t_start + k interval, the last one t_end.
inline double output_time(const SimulationOptions& options, long k) {
  return std::min(options.t_end, options.t_start + double(k) * options.output_interval);
}
}  // namespace detail

/// The integrator of options.method: CVODE for BDF and Adams, ARKODE for rk45.
inline std::unique_ptr<Integrator> make_integrator(std::size_t size, Integrator::Rhs rhs, int root_count,
                                                   Integrator::Roots roots, const CvodeOptions& options) {
  if (options.method == Method::rk45)
    return std::make_unique<Arkode>(size, std::move(rhs), root_count, std::move(roots), options);
  return std::make_unique<Cvode>(size, std::move(rhs), root_count, std::move(roots), options);
}

namespace detail {
/// The system's next scheduled time after t, past `applied`, one already applied early at a
/// root within the signals' tolerance of it (from just before it, next_scheduled may still
/// name it).
inline double next_unapplied(const HybridSystem& system, double t, double applied) {
  const double next = system.next_scheduled(t);
  return next == applied ? system.next_scheduled(next) : next;
}
}  // namespace detail

/// One HybridSystem on its own integrator (CVODE or ARKODE, by options.solver.method), advanced from one synchronisation time to
/// the next: it stops exactly at scheduled events, locates roots, applies the discrete
/// updates and restarts the integrator after each. simulate() drives one over the output
/// grid; a partitioned run (tfc/formation/run_by_parts.hpp) drives one per subsystem.
class Simulation {
 public:
  Simulation(HybridSystem& system, const SimulationOptions& options)
      : system_(system),
        options_(options),
        solver_(make_integrator(
            system.state_size(), [&system](double t, const double* x, double* dx) { system.derivatives(t, x, dx); },
            system.root_count(), [&system](double t, const double* x, double* g) { system.roots(t, x, g); },
            with_directions(options.solver, system))),
        guard_(options.max_event_rate, options.event_window),
        t_(options.t_start) {
    detail::require_span(options);
    system_.initial_state(solver_->state());
    solver_->reset(t_);
  }

  double time() const { return t_; }
  const double* state() const { return solver_->state(); }
  double* state() { return solver_->state(); }

  /// Integrates to `target` (<= t_end), through every event before it. A scheduled event at
  /// `target` itself is applied at the start of the next advance, so that a sample taken
  /// at `target` is its left limit. Stops early, at the root, when a root lands within
  /// rounding of `target`.
  void advance_to(double target) {
    while (true) {
      if (pending_ && t_ < target && !detail::close_in_time(t_, target)) apply_scheduled();
      if (t_ >= target || detail::close_in_time(t_, target)) return;
      const double scheduled = next_scheduled();
      const double tstop = std::min(scheduled, options_.t_end);
      const double tout = std::min(target, tstop);
      const auto status = solver_->advance(tout, tstop);
      t_ = solver_->time();
      if (status == Integrator::Status::root) {
        ++stats_.root_events;
        const auto& crossed = solver_->root_info();
        guard_.check(t_, int(std::find_if(crossed.begin(), crossed.end(), [](int c) { return c != 0; }) - crossed.begin()));
        stats_.switches += system_.on_roots(t_, solver_->state(), crossed.data());
        // A root on a scheduled time, within the signals' tolerance: the scheduled event
        // happens there too, as next_scheduled would look past it from here.
        if (scheduled <= options_.t_end && same_instant(scheduled, t_)) {
          stats_.switches += system_.on_scheduled(t_, solver_->state());
          ++stats_.scheduled_events;
          applied_ = scheduled;
        }
        solver_->reset(t_);
        continue;
      }
      const bool at_stop = t_ >= tstop || detail::close_in_time(t_, tstop);
      if (at_stop && scheduled <= options_.t_end && (t_ >= scheduled || detail::close_in_time(t_, scheduled))) {
        pending_ = true;
        if (!(t_ >= target || detail::close_in_time(t_, target))) apply_scheduled();
      }
    }
  }

  /// Goes on from (t, state()) after the state was changed from outside, at a
  /// synchronisation with other subsystems that applied the event there: a scheduled
  /// event pending at t is taken as applied.
  void restart(double t) {
    pending_ = false;
    t_ = t;
    solver_->reset(t);
  }

  /// At the end of a run: a scheduled event left pending at the last sample is applied
  /// (it counts in the statistics, as every event does).
  void finish() {
    if (pending_) apply_scheduled();
  }

  /// The solver's counters and the events so far (wall time is the caller's).
  SimulationStats stats() const {
    SimulationStats s = stats_;
    s.solver = solver_->stats();
    return s;
  }

 private:
  double next_scheduled() const { return detail::next_unapplied(system_, t_, applied_); }
  /// The options completed by the system: its root directions, its Jacobian's blocks.
  static CvodeOptions with_directions(CvodeOptions o, const HybridSystem& system) {
    if (o.root_directions.empty()) o.root_directions = system.root_directions();
    o.jacobian = resolved(o.jacobian, system);
    if (o.jacobian == Jacobian::sparse && !o.pattern) {
      if (system.jacobian_pattern().empty())
        throw InputError(ErrorCode::invalid_argument,
                         "simulate: a sparse Jacobian for a system that declares no pattern (jacobian_pattern)");
      o.pattern = [&system] { return system.jacobian_pattern(); };
    }
    if (o.jacobian == Jacobian::band)  // a band covers the system's largest block, whatever was asked
      for (int size : system.jacobian_blocks()) {
        o.upper_bandwidth = std::max(o.upper_bandwidth, long(size) - 1);
        o.lower_bandwidth = std::max(o.lower_bandwidth, long(size) - 1);
      }
    if (o.jacobian == Jacobian::block && o.blocks.empty()) o.blocks = system.jacobian_blocks();
    if (o.jacobian == Jacobian::block && o.blocks.empty())
      throw InputError(ErrorCode::invalid_argument,
                       "simulate: a block-diagonal Jacobian for a system that names no blocks (jacobian_blocks)");
    if (o.jacobian == Jacobian::block && !o.block_jacobian && system.knows_jacobian_blocks())
      o.block_jacobian = [&system](double t, const double* x, std::size_t k, double* J) {
        system.jacobian_block(t, x, k, J);
      };
    return o;
  }
  /// Jacobian::automatic: block where the system names blocks, sparse where it declares a
  /// pattern and is large enough for it to pay (a dense LU of 50 states costs less than the
  /// colouring), else dense.
  static Jacobian resolved(Jacobian j, const HybridSystem& system) {
    if (j != Jacobian::automatic) return j;
    if (!system.jacobian_blocks().empty()) return Jacobian::block;
    if (system.state_size() > 50 && !system.jacobian_pattern().empty()) return Jacobian::sparse;
    return Jacobian::dense;
  }
  void apply_scheduled() {
    pending_ = false;
    guard_.check(t_, detail::EventGuard::scheduled);
    stats_.switches += system_.on_scheduled(t_, solver_->state());
    ++stats_.scheduled_events;
    solver_->reset(t_);
  }

  HybridSystem& system_;
  SimulationOptions options_;
  std::unique_ptr<Integrator> solver_;
  detail::EventGuard guard_;
  double t_;
  bool pending_ = false;  ///< a scheduled event reached at t_, not yet applied
  double applied_ = -std::numeric_limits<double>::infinity();  ///< a scheduled time applied at a root
  SimulationStats stats_;
};

/// Refuses, before the run, samples of `columns` values each that would pass
/// options.max_output_values (rows x columns), whether they are kept or written.
inline void require_output_size(std::size_t columns, const SimulationOptions& options) {
  const double rows = std::floor((options.t_end - options.t_start) / options.output_interval) + 2;
  if (rows * double(columns) > options.max_output_values)
    throw InputError(ErrorCode::invalid_argument,
                     tfc::detail::concat("simulate: the output would hold ", rows, " samples x ", columns,
                                         " columns = ", rows * double(columns), " values, past the limit of ",
                                         options.max_output_values, "; sample less often (a larger output interval), "
                                         "simulate a shorter span or fewer vehicles, record fewer links, or raise the "
                                         "limit (max_output_values)"));
}

/// The output table of a run: its columns ("t", then `names`), refused before the run when
/// it is kept and would pass options.max_output_values.
inline Recorder output_table(const std::vector<std::string>& names, const SimulationOptions& options) {
  std::vector<std::string> columns{"t"};
  columns.insert(columns.end(), names.begin(), names.end());
  if (options.keep_table) require_output_size(columns.size(), options);
  return Recorder(columns);
}

namespace detail {
/// Takes the samples of a run, for every engine: the row into the table (when it is
/// kept), to on_sample and to progress.
class Sampler {
 public:
  Sampler(Recorder& table, const SimulationOptions& options)
      : table_(table), options_(options), row_(table.columns().size()) {}
  /// outputs(row + 1) writes the outputs at t.
  template <typename Outputs>
  void take(double t, Outputs&& outputs) {
    row_[0] = t;
    outputs(row_.data() + 1);
    if (options_.keep_table) table_.append(row_);
    if (options_.on_sample) options_.on_sample(row_.data(), row_.size());
    if (options_.progress) options_.progress(t, options_.t_end);
    last_ = t;
  }
  /// The time of the last sample taken.
  double last() const { return last_; }

 private:
  Recorder& table_;
  const SimulationOptions& options_;
  std::vector<double> row_;
  double last_ = -std::numeric_limits<double>::infinity();
};
}  // namespace detail

/// Runs `system` from t_start to t_end on one integrator (the monolithic engine), sampling
/// its outputs every output_interval.
inline SimulationResult simulate(HybridSystem& system, const SimulationOptions& options) {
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

}  // namespace tfc::sim
