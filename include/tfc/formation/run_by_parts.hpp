#pragma once
/// \file
/// A tfc::Formation by its parts: the virtual vehicle on an integrator of its own (six
/// states, its own steps and waypoint events), and every link either by the exact flow of
/// its affine dynamics (tfc/sim/affine_flow.hpp), its relay switches located on the closed
/// form (the exact engine), or on an integrator of its own (the partitioned engine, any
/// law). Nothing in a link depends on another link or on the virtual vehicle, so one switch
/// costs one link a root search or a restart, not every link a restart. The vehicles meet
/// only at the scheduled events (setpoint and disturbance steps, a vehicle lost or
/// re-joining) and at the samples, where the geometry of eq. 4.1 is assembled. Same output
/// table and statistics as sim::simulate on the whole formation (the monolithic engine),
/// to the integration tolerance (tests/test_exact_engine.cpp).

#include "tfc/formation/formation.hpp"
#include "tfc/sim/simulator.hpp"
#ifndef TFC_ENGINES_DECLARED
#include <chrono>
#include <cmath>
#include <memory>
#include <string>
#include <vector>

#include "tfc/sim/affine_flow.hpp"
#include "tfc/sim/affine_map.hpp"
#include "tfc/sim/parallel_for.hpp"
#include "tfc/sim/simulation.hpp"
#endif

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
namespace detail {

/// The virtual vehicle of a formation as a system of its own: its six states, the
/// waypoint root. Its initial state is the formation's.
class FormationLeader final : public sim::HybridSystem {
 public:
  FormationLeader(VirtualVehicle& v, const double* x0) : v_(v), x0_(x0, x0 + VirtualVehicle::states) {}
  std::size_t state_size() const override { return VirtualVehicle::states; }
  void initial_state(double* x) override { std::copy(x0_.begin(), x0_.end(), x); }
  void derivatives(double, const double* x, double* dx) const override { v_.derivatives(x, dx); }
  int root_count() const override { return 1; }
  void roots(double, const double* x, double* g) const override { g[0] = v_.waypoint_function(x); }
  std::vector<int> root_directions() const override { return {WaypointGuidance::acceptance_direction}; }
  int on_roots(double t, double* x, const int*) override {
    v_.on_waypoint(t, x);
    return 0;
  }
  std::vector<std::string> output_names() const override { return {}; }
  void outputs(double, const double*, double*) const override {}

 private:
  VirtualVehicle& v_;
  std::vector<double> x0_;
};

/// One link as x' = A x + b between events, b from the setpoint, the disturbance and the
/// relay's level; its switching function g(x) = c x + g0. All four are read off the link's
/// own functions, which are affine (tfc/sim/affine_map.hpp). N: the flow's size, fixed
/// (a link of fewer states runs padded with states that stay zero: the steps stay N x N
/// products in registers) or Eigen::Dynamic (a link of any size).
template <int N>
class AffineLink {
 public:
  using Flow = sim::AffineFlow<N>;
  using Vector = typename Flow::Vector;
  using RowVector = typename Flow::RowVector;

  /// The flow's size for a link of n states.
  static Eigen::Index size(int n) { return N == Eigen::Dynamic ? n : N; }
  /// The links' A (Formation::link_matrix), where their law is affine, padded.
  static typename Flow::Matrix dynamics(const Formation& f) {
    if (!f.link_law().affine())
      throw InputError(ErrorCode::invalid_argument,
                       "simulate: the engine 'exact' needs links that are linear between events (an LQR servo or PID "
                       "without a force limit, or the relay SMC); this law is not (boundary layer or super-twisting): "
                       "use the engine 'partitioned' or 'monolithic'");
    const int n = f.link_size();
    typename Flow::Matrix A = Flow::Matrix::Zero(size(n), size(n));
    A.topLeftCorner(n, n) = f.link_matrix();
    return A;
  }
  /// b at the inputs of the moment (the relay's level included).
  static Vector constant(const Formation& f, int vehicle, double setpoint, double w) {
    const Eigen::Index n = size(f.link_size());
    return sim::constant_part<N, N>([&](const double* l, double* dl) { f.link_derivatives(vehicle, setpoint, w, l, dl); },
                                    n, n);
  }
  static RowVector switching_row(const Formation& f, int vehicle) {
    const Eigen::Index n = size(f.link_size());
    return sim::linear_part<1, N>([&](const double* l, double* g) { *g = f.link_switching_function(vehicle, 0.0, l); },
                                  1, n);
  }
  static double switching_constant(const Formation& f, int vehicle, double setpoint) {
    return sim::constant_part<1, N>([&](const double* l, double* g) { *g = f.link_switching_function(vehicle, setpoint, l); },
                                    1, size(f.link_size()))(0);
  }
};

/// The links by the exact flow of their affine dynamics (the exact engine), N as AffineLink.
template <int N>
class ExactLinks {
 public:
  using Link = AffineLink<N>;
  using Flow = typename Link::Flow;
  using Vector = typename Flow::Vector;

  // Every link's law is a copy of one design, so its A (and c) is the same; the flow is
  // built once, from the formation's A (after its initial_state).
  ExactLinks(Formation& f, const sim::SimulationOptions& options, const std::vector<double>&)
      : f_(f),
        options_(options),
        m_(f.config().vehicles),
        n_(f.link_size()),
        relay_(f.link_law().switching()),
        flow_(Link::dynamics(f), options.output_interval),
        batch_(flow_),
        columns_(Flow::Batch::Columns::Zero(Link::size(n_), m_ - 1)),
        c_(relay_ ? Link::switching_row(f, 2) : Flow::RowVector::Zero(Link::size(n_))),
        w_(std::size_t(m_) + 1, 0.0),
        b_(std::size_t(m_) + 1),
        g0_(std::size_t(m_) + 1, 0.0),
        roots_(std::size_t(m_) + 1, 0),
        switches_(std::size_t(m_) + 1, 0) {}
  /// A relay link costs 20 us per 0.1 s, worth a thread's wake-up (some 100 us at every
  /// synchronisation); a linear one 0.2 us, which no wake-up pays for (the 10 000-link LQR
  /// chain ran in 0.30 s on one thread, 0.41 s on two).
  bool worth_threads() const { return relay_; }

  /// At the start and after a scheduled event at t (the inputs, a gust or a relay
  /// changed): every link's b and g0 anew.
  void resume(double t, const std::vector<double>&) {
    setpoint_ = f_.setpoint(t);
    const double w = f_.disturbance(t);
    for (int i = 2; i <= m_; ++i) {
      w_[std::size_t(i)] = w + f_.gust(i, t);
      b_[std::size_t(i)] = Link::constant(f_, i, setpoint_, w_[std::size_t(i)]);
      if (relay_) g0_[std::size_t(i)] = Link::switching_constant(f_, i, setpoint_);
    }
    if (!relay_) {
      auto& B = batch_.inputs();
      B.resize(Link::size(n_), m_ - 1);
      for (int i = 2; i <= m_; ++i) B.col(i - 2) = b_[std::size_t(i)];
    }
  }

  /// Every link from t to `target` at once, where none switches (no relay): the links'
  /// states are the columns of one N x (m - 1) matrix, advanced by one matrix product per
  /// ladder step; a lost link keeps its states. False: link by link (propagate).
  bool propagate_all(double t, double target, double* x) {
    if (relay_) return false;
    Eigen::Map<Eigen::MatrixXd> links(x + f_.link_offset(2), n_, m_ - 1);
    columns_.topRows(n_) = links;  // the padding's rows stay zero: A and b are zero there
    batch_.advance(columns_, target - t);
    for (int i = 2; i <= m_; ++i)
      if (f_.active(i)) links.col(i - 2) = columns_.col(i - 2).head(n_);
    return true;
  }

  /// Relay link i from t to `target` (no scheduled event between), l its states: on its
  /// own, switching where its closed form crosses; a relay switching faster than the event
  /// guard allows (a cascade) stops the run, as on the monolithic engine.
  void propagate(int i, double t, double target, double* l) {
    Vector state = Vector::Zero(Link::size(n_));
    state.head(n_) = Eigen::Map<const Eigen::VectorXd>(l, n_);
    Vector& bi = b_[std::size_t(i)];
    double now = t;
    const double allowed = std::max(double(options_.event_window), options_.max_event_rate * (target - t));
    long roots = 0;
    while (now < target) {
      const auto stop = flow_.advance_to_root(state, bi, c_, g0_[std::size_t(i)], std::max(0.0, target - now));
      if (!stop.root) break;
      now += stop.elapsed;
      if (++roots > allowed)
        throw SolverError(ErrorCode::solver_failure,
                          detail::concat("simulate: link ", i - 1, " switched ", roots, " times between t = ", t, " and ",
                                         now, " s, faster than ", options_.max_event_rate,
                                         " per second: a cascade of events (Zeno)"));
      switches_[std::size_t(i)] += f_.switch_link(i);
      bi = Link::constant(f_, i, setpoint_, w_[std::size_t(i)]);
      g0_[std::size_t(i)] = Link::switching_constant(f_, i, setpoint_);
    }
    roots_[std::size_t(i)] += roots;
    Eigen::Map<Eigen::VectorXd>(l, n_) = state.head(n_);
  }

  /// The links' roots and switches into `s`.
  void add_stats(sim::SimulationStats& s) const {
    for (int i = 2; i <= m_; ++i) {
      s.root_events += roots_[std::size_t(i)];
      s.switches += switches_[std::size_t(i)];
    }
  }

 private:
  Formation& f_;
  const sim::SimulationOptions& options_;
  int m_, n_;  ///< vehicles, a link's states
  bool relay_;
  Flow flow_;
  typename Flow::Batch batch_;  ///< the links' b as its inputs
  typename Flow::Batch::Columns columns_;  ///< the links' states, padded (zero rows), for propagate_all
  typename Flow::RowVector c_;
  double setpoint_ = 0;  ///< the setpoint since the last event
  std::vector<double> w_;  ///< each link's disturbance since the last event
  std::vector<Vector> b_;
  std::vector<double> g0_;
  std::vector<long> roots_, switches_;  // each link counts its own
};

/// One link as a system of its own, on an integrator of its own (the partitioned engine):
/// its states, its relay's root; it stops at the formation's scheduled times, whose
/// events the formation applies to every link at once (run_by_parts).
class IntegratedLink final : public sim::HybridSystem {
 public:
  IntegratedLink(Formation& f, int vehicle, const double* l0)
      : f_(f), vehicle_(vehicle), l0_(l0, l0 + f.link_size()) {}
  std::size_t state_size() const override { return l0_.size(); }
  void initial_state(double* l) override { std::copy(l0_.begin(), l0_.end(), l); }
  void derivatives(double t, const double* l, double* dl) const override {
    f_.link_derivatives(vehicle_, f_.setpoint(t), f_.disturbance(t) + f_.gust(vehicle_, t), l, dl);
  }
  int root_count() const override { return f_.link_law().switching() ? 1 : 0; }
  void roots(double t, const double* l, double* g) const override {
    g[0] = f_.link_switching_function(vehicle_, f_.setpoint(t), l);
  }
  int on_roots(double, double*, const int*) override { return f_.switch_link(vehicle_); }
  double next_scheduled(double t) const override { return f_.next_scheduled(t); }
  std::vector<std::string> output_names() const override { return {}; }
  void outputs(double, const double*, double*) const override {}

 private:
  Formation& f_;
  int vehicle_;
  std::vector<double> l0_;
};

/// The links each on an integrator of its own (the partitioned engine): any law.
class IntegratedLinks {
 public:
  IntegratedLinks(Formation& f, const sim::SimulationOptions& options, const std::vector<double>& x)
      : f_(f), m_(f.config().vehicles) {
    for (int i = 2; i <= m_; ++i) {
      systems_.push_back(std::make_unique<IntegratedLink>(f, i, x.data() + f.link_offset(i)));
      runs_.push_back(std::make_unique<sim::Simulation>(*systems_.back(), options));
    }
  }
  /// An integrator per link costs microseconds per synchronisation: worth threads.
  bool worth_threads() const { return true; }
  /// After a scheduled event at t, which may have changed any link's states (a re-join)
  /// or its relay: every link goes on from there (at the start, nothing to do).
  void resume(double t, const std::vector<double>& x) {
    if (!started_) {  // the integrators began at the initial state
      started_ = true;
      return;
    }
    for (int i = 2; i <= m_; ++i) {
      auto& run = *runs_[std::size_t(i - 2)];
      std::copy_n(x.data() + f_.link_offset(i), f_.link_size(), run.state());
      run.restart(t);
    }
  }
  bool propagate_all(double, double, double*) { return false; }
  void propagate(int i, double, double target, double* l) {
    auto& run = *runs_[std::size_t(i - 2)];
    run.advance_to(target);
    std::copy_n(run.state(), f_.link_size(), l);
  }
  void add_stats(sim::SimulationStats& s) const {
    for (const auto& run : runs_) {
      const auto r = run->stats();
      s.root_events += r.root_events;
      s.switches += r.switches;
      s.solver.steps += r.solver.steps;
      s.solver.rhs_evaluations += r.solver.rhs_evaluations;
      s.solver.root_evaluations += r.solver.root_evaluations;
      s.solver.jacobian_setups += r.solver.jacobian_setups;
      s.solver.error_test_failures += r.solver.error_test_failures;
      s.solver.nonlinear_failures += r.solver.nonlinear_failures;
      s.solver.restarts += r.solver.restarts;
    }
  }

 private:
  const Formation& f_;
  int m_;
  bool started_ = false;
  std::vector<std::unique_ptr<IntegratedLink>> systems_;
  std::vector<std::unique_ptr<sim::Simulation>> runs_;
};

/// The formation by its parts: the virtual vehicle on an integrator of its own, the links
/// by `Links` (ExactLinks, IntegratedLinks), each on its own between the synchronisations:
/// the samples, where the geometry is assembled, and the scheduled events.
template <typename Links>
sim::SimulationResult run_by_parts(Formation& formation, const sim::SimulationOptions& options) {
  sim::detail::require_span(options);
  const auto wall_start = std::chrono::steady_clock::now();
  sim::SimulationResult result{sim::output_table(formation.output_names(), options), {}};
  std::vector<double> x(formation.state_size());
  formation.initial_state(x.data());
  // The parts are small (6 states, and a link's few): a dense Newton matrix each, whatever the whole's.
  sim::SimulationOptions parts = options;
  parts.solver.jacobian = sim::Jacobian::dense;
  parts.solver.blocks.clear();
  FormationLeader leader_system(formation.leader(), x.data());
  sim::Simulation leader(leader_system, parts);
  Links links(formation, parts, x);

  const int m = formation.config().vehicles;
  long scheduled_events = 0, scheduled_switches = 0;
  // The links in contiguous chunks on the pool, results bit-identical for any count. By
  // default eight links or more per thread, and only where Links says a thread's wake-up
  // pays; an explicit count is taken as it is.
  const int automatic = links.worth_threads() ? std::clamp((m - 1) / 8, 1, sim::thread_count(0)) : 1;
  sim::ParallelFor pool(std::min(options.threads > 0 ? options.threads : automatic, std::max(1, m - 1)));
  double t = options.t_start;
  links.resume(t, x);

  const auto take_leader_state = [&] { std::copy(leader.state(), leader.state() + Formation::leader_states, x.begin()); };
  sim::detail::Sampler sampler(result.table, options);
  const auto record = [&] {
    take_leader_state();
    sampler.take(t, [&](double* out) { formation.outputs(t, x.data(), out); });
  };
  const auto propagate_links = [&](double target) {
    if (links.propagate_all(t, target, x.data())) return;
    pool.run(std::size_t(m - 1), [&](std::size_t begin, std::size_t end) {
      for (std::size_t k = begin; k < end; ++k) {
        const int i = int(k) + 2;
        if (formation.active(i)) links.propagate(i, t, target, x.data() + formation.link_offset(i));
      }
    });
  };

  record();
  long k = 1;
  while (t < options.t_end) {
    const double t_out = sim::detail::output_time(options, k);
    const double scheduled = formation.next_scheduled(t);
    const double target = std::min(t_out, scheduled);
    leader.advance_to(target);
    propagate_links(target);
    t = target;
    if (sim::detail::close_in_time(t, t_out)) {
      record();  // the left limit, before an event at the same time
      ++k;
    }
    if (scheduled <= options.t_end && sim::detail::close_in_time(t, scheduled)) {
      take_leader_state();
      scheduled_switches += formation.on_scheduled(t, x.data());
      ++scheduled_events;
      links.resume(t, x);
    }
  }
  leader.finish();
  result.stats = leader.stats();
  links.add_stats(result.stats);
  result.stats.switches += scheduled_switches;
  result.stats.scheduled_events += scheduled_events;
  result.stats.wall_time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start).count();
  return result;
}

}  // namespace detail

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
  // Up to 5 link states (every law of the library's) in registers, padded; past that at
  // run-time size.
  constexpr int registers = 5;
  if (formation.link_size() <= registers) return detail::run_by_parts<detail::ExactLinks<registers>>(formation, options);
  return detail::run_by_parts<detail::ExactLinks<Eigen::Dynamic>>(formation, options);
}

TFC_ENGINE_FUNCTION sim::SimulationResult simulate_partitioned(Formation& formation, const sim::SimulationOptions& options) {
  require_by_parts(formation, "partitioned");
  return detail::run_by_parts<detail::IntegratedLinks>(formation, options);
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
