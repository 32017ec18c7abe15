#pragma once
/// \file
/// The exact engine for a tfc::Formation: the virtual vehicle on an integrator of its own
/// (six states, its own steps and waypoint events), every link propagated by the exact
/// flow of its affine dynamics (tfc/sim/affine_flow.hpp), its relay switches located on
/// the closed form. Nothing in a link depends on another link or on the virtual vehicle,
/// so one switch costs one link a root search, not every link a restart. The vehicles
/// meet only at the scheduled events (setpoint and disturbance steps, a vehicle lost or
/// re-joining) and at the samples, where the geometry of eq. 4.1 is assembled.
/// Same output table and statistics as sim::simulate on the whole formation (the
/// monolithic engine), to the integration tolerance (tests/test_exact_engine.cpp).

#include <chrono>
#include <cmath>
#include <vector>

#include "tfc/formation/formation.hpp"
#include "tfc/sim/affine_flow.hpp"
#include "tfc/sim/affine_map.hpp"
#include "tfc/sim/parallel_for.hpp"
#include "tfc/sim/simulator.hpp"

namespace tfc {

namespace detail {

/// The virtual vehicle of a formation as a system of its own: its six states, the
/// waypoint root. Its initial state is the formation's.
class FormationLeader final : public sim::HybridSystem {
 public:
  FormationLeader(Formation& f, const double* x0) : f_(f), x0_(x0, x0 + Formation::leader_states) {}
  std::size_t state_size() const override { return Formation::leader_states; }
  void initial_state(double* x) override { std::copy(x0_.begin(), x0_.end(), x); }
  void derivatives(double, const double* x, double* dx) const override { f_.leader_derivatives(x, dx); }
  int root_count() const override { return 1; }
  void roots(double, const double* x, double* g) const override { g[0] = f_.waypoint_function(x); }
  std::vector<int> root_directions() const override { return {WaypointGuidance::acceptance_direction}; }
  int on_roots(double t, double* x, const int*) override {
    f_.on_waypoint(t, x);
    return 0;
  }
  std::vector<std::string> output_names() const override { return {}; }
  void outputs(double, const double*, double*) const override {}

 private:
  Formation& f_;
  std::vector<double> x0_;
};

/// One link as x' = A x + b between events, b from the setpoint, the disturbance and the
/// relay's level; its switching function g(x) = c x + g0. All four are read off the link's
/// own functions, which are affine (tfc/sim/affine_map.hpp).
class AffineLink {
 public:
  using Flow = sim::AffineFlow<Formation::link_states>;
  using Vector = Flow::Vector;
  static constexpr int n = Formation::link_states;

  static Flow::Matrix dynamics(const Formation& f, int vehicle) {
    return sim::linear_part<n, n>([&](const double* l, double* dl) { f.link_derivatives(vehicle, 0.0, 0.0, l, dl); });
  }
  /// b at the inputs of the moment (the relay's level included).
  static Vector constant(const Formation& f, int vehicle, double setpoint, double w) {
    return sim::constant_part<n, n>([&](const double* l, double* dl) { f.link_derivatives(vehicle, setpoint, w, l, dl); });
  }
  static Flow::RowVector switching_row(const Formation& f, int vehicle) {
    return sim::linear_part<1, n>([&](const double* l, double* g) { *g = f.link_switching_function(vehicle, 0.0, l); });
  }
  static double switching_constant(const Formation& f, int vehicle, double setpoint) {
    return sim::constant_part<1, n>([&](const double* l, double* g) { *g = f.link_switching_function(vehicle, setpoint, l); })(0);
  }
};

}  // namespace detail

/// Runs the formation on the exact engine: the same table and statistics as
/// sim::simulate(formation, options). The links run on options.threads threads (0: up to one
/// per hardware thread, where there are links enough), with bit-identical results for any
/// count. Needs links whose law is affine between events
/// (Law::affine: an LQR servo or PID without a limit, the relay SMC with or without its
/// filter); throws InputError otherwise, naming the engine to use instead.
inline sim::SimulationResult simulate_exact(Formation& formation, const sim::SimulationOptions& options) {
  sim::detail::require_span(options);
  if (!formation.link_law().affine())
    throw InputError(ErrorCode::invalid_argument,
                     "simulate: the engine 'exact' needs links that are linear between events (an LQR servo or PID "
                     "without a force limit, or the relay SMC); this law is not (boundary layer or super-twisting): "
                     "use the engine 'monolithic'");
  const auto wall_start = std::chrono::steady_clock::now();
  sim::SimulationResult result{sim::output_table(formation.output_names(), options), {}};
  std::vector<double> x(formation.state_size());
  formation.initial_state(x.data());
  detail::FormationLeader leader_system(formation, x.data());
  sim::Simulation leader(leader_system, options);

  const int m = formation.config().vehicles;
  const bool relay = formation.link_law().switching();
  // Every link's law is a copy of one design, so its A (and c) is the same; the flow is
  // built once.
  using Flow = detail::AffineLink::Flow;
  using Vector = Flow::Vector;
  const Flow flow(detail::AffineLink::dynamics(formation, 2), options.output_interval);
  const Flow::RowVector c = relay ? detail::AffineLink::switching_row(formation, 2) : Flow::RowVector::Zero();
  std::vector<Vector> b(std::size_t(m) + 1);
  std::vector<double> g0(std::size_t(m) + 1, 0.0);
  long scheduled_events = 0, link_switches = 0;
  // The links in chunks on the pool; each link counts its own roots and switches.
  // A wake-up of the pool costs some 100 us at every synchronisation: by default threads
  // only for relay links, eight or more per thread (a relay link costs 20 us per 0.1 s; a
  // linear one 0.2 us, which no wake-up pays for: the 10 000-link LQR chain ran in 0.30 s
  // on one thread, 0.41 s on two); an explicit count is taken as it is.
  const int automatic = relay ? std::clamp((m - 1) / 8, 1, sim::thread_count(0)) : 1;
  sim::ParallelFor pool(std::min(options.threads > 0 ? options.threads : automatic, std::max(1, m - 1)));
  std::vector<long> link_roots(std::size_t(m) + 1, 0), switches_of(std::size_t(m) + 1, 0);
  double t = options.t_start;
  const auto refresh = [&] {  // after a change of the inputs or of a relay: b and g0 anew
    const double setpoint = formation.setpoint(t), w = formation.disturbance(t);
    for (int i = 2; i <= m; ++i) {
      b[std::size_t(i)] = detail::AffineLink::constant(formation, i, setpoint, w);
      if (relay) g0[std::size_t(i)] = detail::AffineLink::switching_constant(formation, i, setpoint);
    }
  };
  refresh();

  const auto take_leader_state = [&] { std::copy(leader.state(), leader.state() + Formation::leader_states, x.begin()); };
  sim::detail::Sampler sampler(result.table, options);
  const auto record = [&] {
    take_leader_state();
    sampler.take(t, [&](double* out) { formation.outputs(t, x.data(), out); });
  };
  // Links from t to `target` (no scheduled event between): each on its own, relays
  // switching where their closed form crosses; a relay switching faster than the event
  // guard allows (a cascade) stops the run, as on the monolithic engine.
  const auto propagate_link = [&](int i, double target, double setpoint, double w) {
    double* l = x.data() + Formation::link_offset(i);
    Vector state = Eigen::Map<const Vector>(l);
    Vector& bi = b[std::size_t(i)];
    if (!relay) {
      flow.advance(state, bi, target - t);
    } else {
      double now = t;
      const double allowed = std::max(double(options.event_window), options.max_event_rate * (target - t));
      long roots = 0;
      while (now < target) {
        const auto stop = flow.advance_to_root(state, bi, c, g0[std::size_t(i)], std::max(0.0, target - now));
        if (!stop.root) break;
        now += stop.elapsed;
        if (++roots > allowed)
          throw SolverError(ErrorCode::solver_failure,
                            detail::concat("simulate: link ", i - 1, " switched ", roots, " times between t = ", t,
                                           " and ", now, " s, faster than ", options.max_event_rate,
                                           " per second: a cascade of events (Zeno)"));
        switches_of[std::size_t(i)] += formation.switch_link(i);
        bi = detail::AffineLink::constant(formation, i, setpoint, w);
        g0[std::size_t(i)] = detail::AffineLink::switching_constant(formation, i, setpoint);
      }
      link_roots[std::size_t(i)] += roots;
    }
    Eigen::Map<Vector>{l} = state;
  };
  const auto propagate_links = [&](double target) {
    const double setpoint = formation.setpoint(t), w = formation.disturbance(t);
    pool.run(std::size_t(m - 1), [&](std::size_t begin, std::size_t end) {
      for (std::size_t k = begin; k < end; ++k) {
        const int i = int(k) + 2;
        if (formation.active(i)) propagate_link(i, target, setpoint, w);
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
    const bool at_output = sim::detail::close_in_time(t, t_out);
    if (at_output) {
      record();  // the left limit, before an event at the same time
      ++k;
    }
    if (scheduled <= options.t_end && sim::detail::close_in_time(t, scheduled)) {
      take_leader_state();
      link_switches += formation.on_scheduled(t, x.data());
      ++scheduled_events;
      refresh();
    }
  }
  leader.finish();
  result.stats = leader.stats();
  for (int i = 2; i <= m; ++i) {
    result.stats.root_events += link_roots[std::size_t(i)];
    link_switches += switches_of[std::size_t(i)];
  }
  result.stats.switches += link_switches;
  result.stats.scheduled_events += scheduled_events;
  result.stats.wall_time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start).count();
  return result;
}

}  // namespace tfc
