#pragma once
/// \file
/// One HybridSystem on CVODE or ARKODE, advanced from one synchronisation time to the next
/// (sim::Simulation): integrates between events, stops exactly at scheduled events, locates
/// roots, applies the discrete updates and restarts the integrator after each
/// discontinuity. The engines drive it (tfc/sim/simulator.hpp, tfc/formation/run_by_parts.hpp).

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <memory>
#include <vector>

#include "tfc/sim/arkode.hpp"
#include "tfc/sim/cvode.hpp"
#include "tfc/sim/hybrid_system.hpp"
#include "tfc/sim/simulation_options.hpp"

namespace tfc::sim {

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

}  // namespace tfc::sim
