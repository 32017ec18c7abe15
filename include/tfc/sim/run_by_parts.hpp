#pragma once
/// \file
/// The engines by parts: a system made of a diagram of blocks run by the diagram's
/// independent parts (tfc/sim/diagram_part.hpp), which meet only at the samples and at the
/// whole's scheduled events. On the partitioned engine every part is on an integrator of
/// its own; on the exact engine every part linear between its events (its blocks declare
/// their matrices, Block::linear) is propagated by its exact flow (tfc/sim/affine_flow.hpp),
/// its one root (a relay's switching function) located on the closed form, and the other
/// parts (a nonlinear vehicle) are each on an integrator of their own. Parts that share an
/// A share one flow, and those without roots advance together, by one matrix product per
/// ladder step. One part's switch costs that part a root search or a restart, never every
/// part a restart. The whole gives the states at the start, the scheduled events (applied
/// to its states at the synchronisation, after which every part goes on from there) and
/// the outputs: the same table and statistics as simulate() on the whole, to the
/// integration tolerance (tests/test_exact_engine.cpp).

#include "tfc/sim/diagram.hpp"
#include "tfc/sim/hybrid_system.hpp"
#include "tfc/sim/simulation_options.hpp"
#ifndef TFC_ENGINES_DECLARED
#include <chrono>
#include <memory>
#include <vector>

#include "tfc/sim/affine_flow.hpp"
#include "tfc/sim/affine_map.hpp"
#include "tfc/sim/diagram_part.hpp"
#include "tfc/sim/parallel_for.hpp"
#include "tfc/sim/simulation.hpp"
#endif

namespace tfc::sim {

/// Runs `whole`, whose states, derivatives and roots are those of `diagram` (the whole's
/// own: its scheduled events and outputs), by the diagram's parts: `engine` is
/// Engine::partitioned or Engine::exact (above). The parts run on options.threads threads
/// (0: up to one per hardware thread where there are parts enough and a part costs a
/// thread's wake-up), with bit-identical results for any count. Refused naming what: a
/// whole with root functions beyond its blocks', a block with discrete states.
TFC_ENGINE_FUNCTION SimulationResult simulate_by_parts(HybridSystem& whole, Diagram& diagram,
                                                       const SimulationOptions& options, Engine engine);

#ifndef TFC_ENGINES_DECLARED
namespace detail {

/// A run by parts, the exact parts' flows of N states (padded: a part of fewer states runs
/// with states that stay zero, the steps N x N products in registers) or Eigen::Dynamic.
template <int N>
class PartsRun {
  using Flow = AffineFlow<N>;
  using Vector = typename Flow::Vector;
  using RowVector = typename Flow::RowVector;
  using Matrix = typename Flow::Matrix;

  /// A part on its flow: its b and its root's c x + g0 since the last event.
  struct Exact {
    DiagramPart* part;
    std::size_t flow = 0;
    Vector b;
    RowVector c;
    double g0 = 0;
    long roots = 0, switches = 0;
    unsigned long revision = ~0ul;  ///< the part's linear_revision when its A was read
  };
  /// The parts without roots that share a flow: their states and b as the columns of one
  /// matrix (kept from event to event: the flow's steps of b are large for many parts).
  struct Batch {
    explicit Batch(const Flow& flow) : flow(flow) {}
    typename Flow::Batch flow;
    std::vector<std::size_t> members;  ///< into exact_
    typename Flow::Batch::Columns states;
    Eigen::Index contiguous = -1;  ///< where the members' states start, one after the other, if they do
  };

 public:
  PartsRun(HybridSystem& whole, std::vector<std::unique_ptr<DiagramPart>> parts, std::vector<char> exact,
           const SimulationOptions& options)
      : whole_(whole), options_(options), parts_(std::move(parts)) {
    integrated_options_ = options;  // the parts are small: a dense Newton matrix each, whatever the whole's
    integrated_options_.solver.jacobian = Jacobian::dense;
    integrated_options_.solver.blocks.clear();
    for (std::size_t p = 0; p < parts_.size(); ++p) {
      if (exact[p]) {
        parts_[p]->hold_sources();
        exact_.push_back({parts_[p].get(), 0, Vector::Zero(padded(*parts_[p])), RowVector::Zero(padded(*parts_[p])), 0, 0, 0});
        if (parts_[p]->root_count() > 0) units_.push_back({-1, long(exact_.size() - 1)});
      } else {
        integrated_.push_back(parts_[p].get());
        units_.push_back({long(integrated_.size() - 1), -1});
      }
    }
  }

  SimulationResult run() {
    const auto wall_start = std::chrono::steady_clock::now();
    SimulationResult result{output_table(whole_.output_names(), options_), {}};
    x_.assign(whole_.state_size(), 0.0);
    whole_.initial_state(x_.data());
    for (auto* p : integrated_) {
      p->start_from(x_.data());
      runs_.push_back(std::make_unique<Simulation>(*p, integrated_options_));
      stops_.push_back(p->has_events(options_.t_start));
    }
    // Units (an integrated part, an exact part with a root) in contiguous chunks on the
    // pool, eight or more per thread by default, where one costs a thread's wake-up (an
    // integrator, a root search: microseconds per synchronisation; a linear part without a
    // root 0.2 us, which no wake-up pays for: the batches run on the caller's thread).
    const int automatic = std::clamp(int(units_.size()) / 8, 1, thread_count(0));
    ParallelFor pool(std::min(options_.threads > 0 ? options_.threads : automatic, std::max(1, int(units_.size()))));
    t_ = options_.t_start;
    resume(false);
    long scheduled_events = 0, scheduled_switches = 0;
    detail::Sampler sampler(result.table, options_);
    const auto record = [&] { sampler.take(t_, [&](double* out) { whole_.outputs(t_, x_.data(), out); }); };
    record();
    long k = 1;
    while (t_ < options_.t_end) {
      const double t_out = detail::output_time(options_, k);
      const double scheduled = whole_.next_scheduled(t_);
      const double target = std::min(t_out, scheduled);
      for (std::size_t i = 0; i < integrated_.size(); ++i)
        if (stops_[i]) integrated_[i]->stop_at(scheduled);
      for (auto& b : batches_) advance(*b, target);
      pool.run(units_.size(), [&](std::size_t begin, std::size_t end) {
        for (std::size_t u = begin; u < end; ++u) advance(units_[u], target);
      });
      t_ = target;
      if (detail::close_in_time(t_, t_out)) {
        record();  // the left limit, before an event at the same time
        ++k;
      }
      if (scheduled <= options_.t_end && detail::close_in_time(t_, scheduled)) {
        scheduled_switches += whole_.on_scheduled(t_, x_.data());
        ++scheduled_events;
        resume(true);
      }
    }
    for (auto& run : runs_) run->finish();
    for (const auto& run : runs_) {  // the integrated parts' counters (their stops at the whole's events are not events)
      const auto r = run->stats();
      result.stats.root_events += r.root_events;
      result.stats.switches += r.switches;
      result.stats.solver += r.solver;
    }
    for (const auto& e : exact_) result.stats.root_events += e.roots, result.stats.switches += e.switches;
    result.stats.switches += scheduled_switches;
    result.stats.scheduled_events += scheduled_events;
    result.stats.wall_time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start).count();
    return result;
  }

 private:
  /// An integrated part (index into integrated_) or an exact part with a root (into exact_).
  struct Unit {
    long integrated, exact;
  };

  static Eigen::Index padded(const DiagramPart& p) { return N == Eigen::Dynamic ? Eigen::Index(p.state_size()) : N; }

  /// At the start and after a scheduled event at t_ (inputs, a relay, a part's matrices
  /// may have changed; a part's states too): every exact part's A, b and root anew, the
  /// integrated parts restarted from the whole's states.
  void resume(bool restart) {
    for (auto& e : exact_) {
      auto& p = *e.part;
      p.after_event();
      if (const auto revision = p.linear_revision(); revision != e.revision) {  // A read again only where it moved
        const Eigen::Index n = Eigen::Index(p.state_size()), size = padded(p);
        const auto A = p.state_matrix();
        if (!A)
          throw SolverError(ErrorCode::solver_failure,
                            tfc::detail::concat("simulate: the part of block '", p.name(), "' is no longer linear at t = ",
                                                t_, " s, on the engine 'exact': run it on the engine 'partitioned'"));
        Matrix padded_A = Matrix::Zero(size, size);
        padded_A.topLeftCorner(n, n) = *A;
        e.flow = flow_for(padded_A);
        if (p.root_count() > 0) e.c = linear_part<1, N>([&](const double* l, double* g) { p.roots(t_, l, g); }, 1, size);
        e.revision = revision;
      }
      refresh(e);
    }
    rebatch();
    if (!restart) return;
    for (std::size_t i = 0; i < integrated_.size(); ++i) {
      auto& p = *integrated_[i];
      auto& run = *runs_[i];
      const double* now = x_.data() + p.offset();
      // A part without events of its own goes on through the whole's (its integrator's
      // history intact), unless they changed its states.
      if (!stops_[i] && std::equal(now, now + p.state_size(), run.state())) continue;
      p.after_event();
      std::copy_n(now, p.state_size(), run.state());
      run.restart(t_);
    }
  }
  /// b, and the root's constant g0, at the inputs and switches of the moment: the part's
  /// affine functions at zero states.
  void refresh(Exact& e) const {
    const auto& p = *e.part;
    const Eigen::Index size = padded(p);
    e.b = constant_part<N, N>([&](const double* l, double* dl) { p.derivatives(t_, l, dl); }, size, size);
    if (p.root_count() > 0) e.g0 = constant_part<1, N>([&](const double* l, double* g) { p.roots(t_, l, g); }, 1, size)(0);
  }
  /// The flow of A, built the first time A is seen (the parts of one design share it).
  std::size_t flow_for(const Matrix& A) {
    for (std::size_t f = 0; f < flows_.size(); ++f)
      if (flows_[f]->first.rows() == A.rows() && flows_[f]->first == A) return f;
    flows_.push_back(std::make_unique<std::pair<Matrix, Flow>>(A, Flow(A, options_.output_interval)));
    batches_.push_back(std::make_unique<Batch>(flows_.back()->second));
    return flows_.size() - 1;
  }
  /// The exact parts without roots, by flow, each batch's b its inputs.
  void rebatch() {
    for (auto& b : batches_) b->members.clear();
    for (std::size_t j = 0; j < exact_.size(); ++j)
      if (exact_[j].part->root_count() == 0) batches_[exact_[j].flow]->members.push_back(j);
    for (std::size_t f = 0; f < flows_.size(); ++f) {
      auto& b = *batches_[f];
      const Eigen::Index rows = flows_[f]->first.rows(), cols = Eigen::Index(b.members.size());
      auto& B = b.flow.inputs();
      B.resize(rows, cols);
      for (Eigen::Index j = 0; j < cols; ++j) B.col(j) = exact_[b.members[std::size_t(j)]].b;
      if (b.states.cols() != cols) b.states = Flow::Batch::Columns::Zero(rows, cols);
      b.contiguous = cols > 0 ? exact_[b.members[0]].part->offset() : -1;
      for (std::size_t j = 0; j < b.members.size() && b.contiguous >= 0; ++j) {
        const auto& p = *exact_[b.members[j]].part;
        if (p.offset() != b.contiguous + Eigen::Index(j) * Eigen::Index(p.state_size()) ||
            p.state_size() != exact_[b.members[0]].part->state_size())
          b.contiguous = -1;
      }
    }
  }
  /// The parts of one batch from t_ to target at once, their states the columns (padded
  /// rows stay zero: A and b are zero there).
  void advance(Batch& b, double target) {
    if (b.members.empty()) return;
    const auto n = Eigen::Index(exact_[b.members[0]].part->state_size()), k = Eigen::Index(b.members.size());
    if (b.contiguous >= 0) {
      Eigen::Map<Eigen::MatrixXd> states(x_.data() + b.contiguous, n, k);
      b.states.topRows(n) = states;
      b.flow.advance(b.states, target - t_);
      states = b.states.topRows(n);
      return;
    }
    for (Eigen::Index j = 0; j < k; ++j) {
      const auto& p = *exact_[b.members[std::size_t(j)]].part;
      b.states.col(j).head(Eigen::Index(p.state_size())) =
          Eigen::Map<const Eigen::VectorXd>(x_.data() + p.offset(), Eigen::Index(p.state_size()));
    }
    b.flow.advance(b.states, target - t_);
    for (Eigen::Index j = 0; j < k; ++j) {
      const auto& p = *exact_[b.members[std::size_t(j)]].part;
      Eigen::Map<Eigen::VectorXd>(x_.data() + p.offset(), Eigen::Index(p.state_size())) =
          b.states.col(j).head(Eigen::Index(p.state_size()));
    }
  }
  void advance(const Unit& u, double target) {
    if (u.integrated >= 0) {
      auto& run = *runs_[std::size_t(u.integrated)];
      const auto& p = *integrated_[std::size_t(u.integrated)];
      run.advance_to(target);
      std::copy_n(run.state(), p.state_size(), x_.data() + p.offset());
      return;
    }
    advance_to_roots(exact_[std::size_t(u.exact)], target);
  }
  /// An exact part with a root from t_ to target (no scheduled event between): switching
  /// where its closed form crosses; a part switching faster than the event guard allows (a
  /// cascade) stops the run, as on the monolithic engine.
  void advance_to_roots(Exact& e, double target) {
    auto& p = *e.part;
    const Eigen::Index n = Eigen::Index(p.state_size());
    Vector state = Vector::Zero(padded(p));
    state.head(n) = Eigen::Map<const Eigen::VectorXd>(x_.data() + p.offset(), n);
    const Flow& flow = flows_[e.flow]->second;
    double now = t_;
    const double allowed = std::max(double(options_.event_window), options_.max_event_rate * (target - t_));
    long roots = 0;
    const int crossed = 1;
    while (now < target) {
      const auto stop = flow.advance_to_root(state, e.b, e.c, e.g0, std::max(0.0, target - now));
      if (!stop.root) break;
      now += stop.elapsed;
      if (++roots > allowed)
        throw SolverError(ErrorCode::solver_failure,
                          tfc::detail::concat("simulate: block '", p.name(), "' switched ", roots, " times between t = ", t_,
                                              " and ", now, " s, faster than ", options_.max_event_rate,
                                              " per second: a cascade of events (Zeno)"));
      e.switches += p.on_roots(now, state.data(), &crossed);
      refresh(e);
    }
    e.roots += roots;
    Eigen::Map<Eigen::VectorXd>(x_.data() + p.offset(), n) = state.head(n);
  }

  HybridSystem& whole_;
  const SimulationOptions& options_;
  SimulationOptions integrated_options_;
  std::vector<std::unique_ptr<DiagramPart>> parts_;
  std::vector<DiagramPart*> integrated_;
  std::vector<std::unique_ptr<Simulation>> runs_;  ///< integrated_'s integrators
  std::vector<char> stops_;                        ///< whether it stops at the whole's events
  std::vector<Exact> exact_;
  std::vector<Unit> units_;
  std::vector<std::unique_ptr<std::pair<Matrix, Flow>>> flows_;  ///< by A
  std::vector<std::unique_ptr<Batch>> batches_;                   ///< by flow
  std::vector<double> x_;
  double t_ = 0;
};

}  // namespace detail

TFC_ENGINE_FUNCTION SimulationResult simulate_by_parts(HybridSystem& whole, Diagram& diagram,
                                                       const SimulationOptions& options, Engine engine) {
  detail::require_span(options);
  const char* name = engine == Engine::exact ? "exact" : "partitioned";
  if (engine != Engine::exact && engine != Engine::partitioned)
    throw InputError(ErrorCode::invalid_argument, "simulate_by_parts: the engine is 'exact' or 'partitioned'");
  if (whole.state_size() != std::size_t(diagram.state_size()) || whole.root_count() != diagram.root_count())
    throw InputError(ErrorCode::invalid_argument,
                     tfc::detail::concat("simulate: the engine '", name, "' runs the diagram's parts apart, and this system has ",
                                         whole.state_size(), " states and ", whole.root_count(),
                                         " root functions where its blocks have ", diagram.state_size(), " and ",
                                         diagram.root_count(), ": run it on the engine 'monolithic'"));
  auto parts = DiagramPart::split(diagram);
  // On the exact engine: the parts linear between their events, of one root at most
  // located both ways (a relay's), by their flow; the others integrated.
  std::vector<char> exact(parts.size(), 0);
  Eigen::Index largest = 0;
  for (std::size_t p = 0; p < parts.size(); ++p) {
    const auto& part = *parts[p];
    const auto d = part.root_directions();
    exact[p] = engine == Engine::exact && part.root_count() <= 1 &&
               std::all_of(d.begin(), d.end(), [](int k) { return k == 0; }) && part.state_matrix().has_value();
    if (exact[p]) largest = std::max(largest, Eigen::Index(part.state_size()));
  }
  constexpr int registers = 5;  // every link law of the library's, padded; past that at run-time size
  if (largest <= registers) return detail::PartsRun<registers>(whole, std::move(parts), exact, options).run();
  return detail::PartsRun<Eigen::Dynamic>(whole, std::move(parts), exact, options).run();
}
#endif

}  // namespace tfc::sim
