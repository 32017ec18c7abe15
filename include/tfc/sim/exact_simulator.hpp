#pragma once
/// \file
/// The exact engine for one HybridSystem that is affine between its events
/// (HybridSystem::affine): x' = A x + b, root functions g = C x + g0, with b and g0
/// changing only at events. The system is propagated by its closed form
/// (tfc/sim/affine_flow.hpp) and its roots are located on it: no integrator, no step-size
/// control, no restart at an event, so a relay switch costs one root search. A is the one
/// the system declares (HybridSystem::state_matrix: a diagram of linear blocks), else it
/// and C, b and g0 are read off the system's own functions (tfc/sim/affine_map.hpp). At
/// every event A (unless declared) and C are read again and f and g compared with the
/// model at the state of the moment: a system that is not affine after all stops the run
/// rather than being answered wrongly. Same table and statistics as simulate()
/// (the solver's counters stay zero).

#include "tfc/sim/simulator.hpp"
#ifndef TFC_ENGINES_DECLARED
#include <algorithm>
#include <chrono>
#include <limits>
#include <optional>
#include <type_traits>
#include <vector>

#include "tfc/sim/affine_flow.hpp"
#include "tfc/sim/affine_map.hpp"
#include "tfc/sim/simulation.hpp"
#include "tfc/sim/sparse_affine_flow.hpp"
#include "tfc/sim/sparse_jacobian.hpp"
#endif

namespace tfc::sim {

/// Whether simulate_exact runs `system` by the action of its exponential on the state
/// (detail::SparseExactRun) rather than by the dense ladder: more than sim::dense_states,
/// no root functions, a Jacobian's pattern declared (a diagram's).
inline bool exact_runs_sparse(const HybridSystem& system) {
  return system.state_size() > dense_states && system.root_count() == 0 && !system.jacobian_pattern().empty();
}

#ifndef TFC_ENGINES_DECLARED

namespace detail {

/// The loop of an exact run: from t to the end, the outputs at their times (the left
/// limit, before an event at the same time) and the scheduled events where they fall.
/// `propagate(target, scheduled)` takes t to `target` (true: it applied the scheduled
/// event at a root on the way), `on_scheduled()` applies the one at t, `state()` is x.
template <typename State, typename Propagate, typename OnScheduled>
SimulationResult run_exactly(HybridSystem& system, const SimulationOptions& options, double& t, double& applied,
                             const SimulationStats& stats, State state, Propagate propagate, OnScheduled on_scheduled) {
  SimulationResult result{output_table(system.output_names(), options), {}};
  Sampler sampler(result.table, options);
  const auto record = [&] { sampler.take(t, [&](double* out) { system.outputs(t, state(), out); }); };
  record();
  for (long k = 1; !reached(t, options.t_end);) {
    const double t_out = output_time(options, k);
    const double scheduled = next_unapplied(system, t, applied);
    const double target = std::min(t_out, scheduled);
    const bool at_root = propagate(target, scheduled);
    if (close_in_time(t, t_out) || t >= t_out) {
      record();
      ++k;
    }
    if (!at_root && scheduled <= options.t_end && close_in_time(t, scheduled)) on_scheduled();
  }
  result.stats = stats;
  return result;
}

/// The exact run of a system padded to N states, or at its own size (N = Eigen::Dynamic).
template <int N>
class ExactRun {
  using Flow = AffineFlow<N>;
  using Vector = typename Flow::Vector;
  using RootMatrix = Eigen::Matrix<double, Eigen::Dynamic, N>;

 public:
  ExactRun(HybridSystem& system, const SimulationOptions& options)
      : system_(system),
        options_(options),
        roots_(system.root_count()),
        n_(N == Eigen::Dynamic ? Eigen::Index(system.state_size()) : N),
        t_(options.t_start),
        x_(initial_state(system)),
        declared_(declared_matrix(system)),
        A_(declared_ ? *declared_ : linear_part<N, N>(derivatives(), n_, n_)),
        C_(linear_part<Eigen::Dynamic, N>(root_functions(), roots_, n_)),
        flow_(A_, options.output_interval),
        directions_(system.root_directions()),
        crossed_(std::size_t(roots_), 0),
        guard_(options.max_event_rate, options.event_window) {
    if (directions_.empty()) directions_.assign(std::size_t(roots_), 0);
    refresh();
  }

  SimulationResult run() {
    return run_exactly(system_, options_, t_, applied_, stats_, [&] { return x_.data(); },
                       [&](double target, double scheduled) { return propagate(target, scheduled); },
                       [&] { on_scheduled(); });
  }

 private:
  /// A as the system declares it (its blocks' matrices), padded; none: read off f.
  std::optional<typename Flow::Matrix> declared_matrix(const HybridSystem& system) const {
    const auto n = Eigen::Index(system.state_size());
    Eigen::MatrixXd A(n, n);
    if (!system.state_matrix(A.data())) return std::nullopt;
    typename Flow::Matrix padded = Flow::Matrix::Zero(n_, n_);
    padded.topLeftCorner(n, n) = A;
    return padded;
  }
  Vector initial_state(HybridSystem& system) const {
    Vector x = Vector::Zero(n_);
    system.initial_state(x.data());
    return x;
  }
  // A system of fewer states than N runs padded: its functions see the first states, the
  // padding's derivatives are zero, so those states stay at zero.
  auto derivatives() const {
    return [this](const double* x, double* dx) {
      std::fill(dx, dx + n_, 0.0);
      system_.derivatives(t_, x, dx);
    };
  }
  auto root_functions() const {
    return [this](const double* x, double* g) { system_.roots(t_, x, g); };
  }

  /// After an event: b and g0 anew, and the affine model checked: A and C as at the start,
  /// and f and g at the state of the moment as the model gives them.
  void refresh() {
    b_ = constant_part<N, N>(derivatives(), n_, n_);
    g0_ = constant_part<Eigen::Dynamic, N>(root_functions(), roots_, n_);
    const auto changed = [](const auto& now, const auto& then) {  // beyond the probe's rounding
      return then.size() > 0 && (now - then).cwiseAbs().maxCoeff() > 1e-9 * then.cwiseAbs().maxCoeff();
    };
    const auto off_model = [](const auto& value, const auto& M, const Vector& x, const auto& m) {
      if (m.size() == 0) return false;  // no root functions: nothing to compare (nor a max of nothing)
      const double scale = (M.cwiseAbs() * x.cwiseAbs() + m.cwiseAbs()).maxCoeff();
      std::decay_t<decltype(m)> model = m;  // m's own type: fixed-size for f's, nothing allocated at an event
      model.noalias() += M * x;  // apart, not M x + m: GCC 12 misreads its temporaries as a use after free
      return (value - model).cwiseAbs().maxCoeff() > 1e-8 * scale;
    };
    Vector f(n_);
    derivatives()(x_.data(), f.data());
    Eigen::VectorXd g(roots_);
    system_.roots(t_, x_.data(), g.data());
    if ((!declared_ && changed(linear_part<N, N>(derivatives(), n_, n_), A_)) ||
        changed(linear_part<Eigen::Dynamic, N>(root_functions(), roots_, n_), C_) ||
        off_model(f, A_, x_, b_) || off_model(g, C_, x_, g0_))
      throw SolverError(ErrorCode::solver_failure,
                        tfc::detail::concat("simulate: at t = ", t_, " s the system is not affine in its states with "
                                            "fixed matrices, as HybridSystem::affine claims (its derivatives or root "
                                            "functions differ from x' = A x + b, g = C x + g0); use the engine "
                                            "'monolithic'"));
  }

  /// From t_ to `target` (no scheduled event before it), through the roots on the way.
  /// Returns true when a root fell on the `scheduled` time and its event was applied there.
  bool propagate(double target, double scheduled) {
    while (t_ < target && !close_in_time(t_, target)) {
      const double span = target - t_;
      int first = -1;
      typename Flow::Stop earliest{span, false}, last{0, false};
      Vector at_first = x_, y = x_;
      for (int r = 0; r < roots_; ++r) {
        if (C_.row(r).isZero(0.0)) continue;  // a constant: it never crosses
        y = x_;
        last = flow_.advance_to_root(y, b_, C_.row(r), g0_(r), earliest.elapsed);
        if (last.root) first = r, earliest = last, at_first = y;
      }
      if (first < 0) {  // y reached x(t + last.elapsed), the whole span but for rounding
        flow_.advance(y, b_, std::max(0.0, span - last.elapsed));
        x_ = y;
        t_ = target;
        return false;
      }
      // A crossing against its root function's direction is no event: on from there.
      const double g_start = C_.row(first).dot(x_) + g0_(first);
      x_ = at_first;
      t_ += earliest.elapsed;
      if (!counts(first, g_start)) continue;
      ++stats_.root_events;
      guard_.check(t_, first);
      std::fill(crossed_.begin(), crossed_.end(), 0);
      crossed_[std::size_t(first)] = 1;
      stats_.switches += system_.on_roots(t_, x_.data(), crossed_.data());
      const bool at_scheduled = scheduled <= options_.t_end && same_instant(scheduled, t_);
      if (at_scheduled) {  // as simulate() does
        stats_.switches += system_.on_scheduled(t_, x_.data());
        ++stats_.scheduled_events;
        applied_ = scheduled;
      }
      refresh();
      if (at_scheduled) return true;
    }
    return false;
  }

  /// Whether root function r, at `g_start` before its crossing, crosses in its direction.
  bool counts(int r, double g_start) const {
    const int d = directions_[std::size_t(r)];
    return d == 0 || (d > 0 ? g_start < 0 : g_start > 0);
  }

  void on_scheduled() {
    guard_.check(t_, EventGuard::scheduled);
    stats_.switches += system_.on_scheduled(t_, x_.data());
    ++stats_.scheduled_events;
    refresh();
  }

  HybridSystem& system_;
  const SimulationOptions& options_;
  int roots_;
  Eigen::Index n_;  ///< the states run: N, or the system's own at run-time size
  double t_;
  Vector x_;  ///< set before A_ and C_: the system's functions are probed only once it is initialised
  std::optional<typename Flow::Matrix> declared_;
  typename Flow::Matrix A_;
  RootMatrix C_;
  Flow flow_;
  std::vector<int> directions_, crossed_;
  EventGuard guard_;
  Vector b_;
  Eigen::VectorXd g0_;
  SimulationStats stats_;
  double applied_ = -std::numeric_limits<double>::infinity();  ///< a scheduled time applied at a root
};

/// The exact engine's padded size: every system of up to this many states runs padded to
/// it, in registers, so that the flow's code is compiled once for them (each size costs a
/// unit some 6 s of compile time; it is a formation link's size, whose flow the formation's
/// engine compiles anyway); a larger one runs at its own size (Eigen::Dynamic).
constexpr int exact_states = 5;

/// The exact run of a large system without root functions whose Jacobian's pattern is
/// declared (a consensus formation of thousands): A read off f by the pattern's colours
/// (tfc/sim/sparse_affine_flow.hpp), never held dense, and the state advanced by the
/// action of its exponential; b = f(0) anew at every scheduled event, where the model is
/// checked against f as ExactRun checks it.
class SparseExactRun {
 public:
  SparseExactRun(HybridSystem& system, const SimulationOptions& options)
      : system_(system), options_(options), n_(Eigen::Index(system.state_size())), t_(options.t_start),
        x_(initial_state(system)), flow_(read_matrix()) {  // probed once the system is initialised
    refresh();
  }

  SimulationResult run() {
    return run_exactly(
        system_, options_, t_, applied_, stats_, [&] { return x_.data(); },
        [&](double target, double) {
          if (!close_in_time(t_, target)) flow_.advance(x_, b_, target - t_);
          t_ = target;
          return false;  // no roots
        },
        [&] {
          stats_.switches += system_.on_scheduled(t_, x_.data());
          ++stats_.scheduled_events;
          refresh();
        });
  }

 private:
  static Eigen::VectorXd initial_state(HybridSystem& system) {
    Eigen::VectorXd x = Eigen::VectorXd::Zero(Eigen::Index(system.state_size()));
    system.initial_state(x.data());
    return x;
  }
  SparseAffineFlow::Matrix read_matrix() {
    const auto structure = SparseStructure::of(system_.jacobian_pattern(), std::size_t(n_));
    return SparseAffineFlow::probe(
        n_, structure.colour, structure.colours, [&](const double* x, double* dx) { f(x, dx); },
        [&](Eigen::Index j) {
          return std::vector<Eigen::Index>(structure.rows.begin() + structure.column_starts[std::size_t(j)],
                                           structure.rows.begin() + structure.column_starts[std::size_t(j) + 1]);
        });
  }
  void f(const double* x, double* dx) const {
    std::fill(dx, dx + n_, 0.0);
    system_.derivatives(t_, x, dx);
  }
  /// b = f(0), and f at the state of the moment against A x + b (a pattern that missed an
  /// entry, or a system that is not affine, stops the run rather than being answered wrongly).
  void refresh() {
    const Eigen::VectorXd zero = Eigen::VectorXd::Zero(n_);
    b_.resize(n_);
    f(zero.data(), b_.data());
    Eigen::VectorXd fx(n_);
    f(x_.data(), fx.data());
    const Eigen::VectorXd model = flow_.A() * x_ + b_;
    const double scale = (flow_.A().cwiseAbs() * x_.cwiseAbs()).maxCoeff() + b_.cwiseAbs().maxCoeff();
    if ((fx - model).cwiseAbs().maxCoeff() > 1e-8 * scale)
      throw SolverError(ErrorCode::solver_failure,
                        tfc::detail::concat("simulate: at t = ", t_, " s the system is not x' = A x + b with the A its "
                                            "Jacobian's pattern gives (the pattern misses an entry, or the system is not "
                                            "affine); use the engine 'monolithic'"));
  }

  HybridSystem& system_;
  const SimulationOptions& options_;
  Eigen::Index n_;
  double t_;
  Eigen::VectorXd x_, b_;
  SparseAffineFlow flow_;
  SimulationStats stats_;
  double applied_ = -std::numeric_limits<double>::infinity();
};

}  // namespace detail
#endif

/// Runs `system`, affine between its events (HybridSystem::affine), by its exact flow: the
/// same table and statistics as simulate(system, options) to the integration tolerance,
/// without the integrator; any number of states. Throws InputError for a system that is
/// not affine, naming the engine to use instead.
TFC_ENGINE_FUNCTION SimulationResult simulate_exact(HybridSystem& system, const SimulationOptions& options);

#ifndef TFC_ENGINES_DECLARED
TFC_ENGINE_FUNCTION SimulationResult simulate_exact(HybridSystem& system, const SimulationOptions& options) {
  detail::require_span(options);
  if (!system.affine())
    throw InputError(ErrorCode::invalid_argument,
                     "simulate: the engine 'exact' needs a system that is linear between its events, with a "
                     "constant input (e.g. a Nomoto ship under the bare relay SMC); this one is not: use the "
                     "engine 'monolithic'");
  const auto wall_start = std::chrono::steady_clock::now();
  auto result = system.state_size() <= std::size_t(detail::exact_states)
                    ? detail::ExactRun<detail::exact_states>(system, options).run()
                : exact_runs_sparse(system) ? detail::SparseExactRun(system, options).run()
                                            : detail::ExactRun<Eigen::Dynamic>(system, options).run();
  result.stats.wall_time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start).count();
  return result;
}
#endif

}  // namespace tfc::sim
