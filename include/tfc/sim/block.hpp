#pragma once
/// \file
/// The block concept: a part of a model that declares its ports, its states and its
/// events, so that a diagram (tfc/sim/diagram.hpp) can compose it with others and an
/// engine can run the whole without knowing what the parts are. A block has
///  - input and output ports, each a vector of fixed size;
///  - continuous states x (x' = f) and discrete states xd, updated at the ticks of its
///    period (a sampled law, a zero-order hold) or at its events;
///  - root functions g(t, x, u) with directions, and scheduled times, with their handlers;
///  - whether its outputs feed through from its inputs (an algebraic loop is found from it);
///  - where it is linear between its events, its A, B, C, D: x' = A x + B u + b,
///    y = C x + D u + c, with b and c constant between events, so that no engine probes f
///    (the matrices may change at the block's events, with linear_revision());
///    where it is not, optionally its linearisation about a point.
/// Signals are doubles; the ports' sizes are runtime values that a block may fix at compile
/// time (tfc::StateSpace does).

#include <Eigen/Core>
#include <cmath>
#include <optional>
#include <string>
#include <vector>

#include "tfc/core/error.hpp"
#include "tfc/sim/signals.hpp"

namespace tfc::sim {

struct PortInfo {
  std::string name;
  Eigen::Index size = 0;
};

/// What a block is evaluated at: the time, its own states and its input ports' values.
struct BlockContext {
  double t = 0;
  const double* x = nullptr;   ///< continuous states (state_size())
  const double* xd = nullptr;  ///< discrete states (discrete_size())
  const double* const* u = nullptr;  ///< u[k]: input port k's values
};

/// x' = A x + B u + b, y = C x + D u + c between events; B and D over the input ports
/// concatenated, C and D over the output ports concatenated.
struct LinearModel {
  Eigen::MatrixXd A, B, C, D;
};

class Block {
 public:
  virtual ~Block() = default;

  virtual std::vector<PortInfo> input_ports() const { return {}; }
  virtual std::vector<PortInfo> output_ports() const = 0;
  virtual Eigen::Index state_size() const { return 0; }
  virtual Eigen::Index discrete_size() const { return 0; }
  /// The discrete states' period: update() at t = k period (0: no ticks).
  virtual double period() const { return 0; }

  /// Writes the initial continuous and discrete states (zeros by default).
  virtual void initial_state(double* x, double* xd) const {
    std::fill(x, x + state_size(), 0.0);
    std::fill(xd, xd + discrete_size(), 0.0);
  }
  /// Whether any output depends on an input at the same instant (false: the outputs are
  /// functions of t and the states alone).
  virtual bool feeds_through() const { return !input_ports().empty(); }
  /// The output ports' values, concatenated, into y.
  virtual void output(const BlockContext& c, double* y) const = 0;
  virtual void derivatives(const BlockContext& /*c*/, double* /*dx*/) const {}
  /// At a tick of period(): the new discrete states from the present ones and the inputs.
  virtual void update(const BlockContext& c, double* xd_next) const {
    std::copy(c.xd, c.xd + discrete_size(), xd_next);
  }

  /// The ticks at c.t: xd becomes update()'s (a block whose period divides c.t; a
  /// diagram: all its blocks that tick then, together).
  virtual void sample(const BlockContext& c, double* xd) {
    if (discrete_size() == 0 || !ticks_at(c.t)) return;
    std::vector<double> next(static_cast<std::size_t>(discrete_size()));
    update(c, next.data());
    std::copy(next.begin(), next.end(), xd);
  }

  virtual int root_count() const { return 0; }
  virtual void roots(const BlockContext& /*c*/, double* /*g*/) const {}
  /// Per root function: +1 only rising crossings, -1 only falling, 0 both (empty: 0 for all).
  virtual std::vector<int> root_directions() const { return {}; }
  /// A root was located (crossed[i] != 0 for those that crossed): update xd (and x, if it
  /// jumps); returns the discrete switches made.
  virtual int on_roots(const BlockContext& /*c*/, double* /*x*/, double* /*xd*/, const int* /*crossed*/) { return 0; }
  /// The first scheduled time > t of the block's own (besides its ticks); never if none.
  virtual double next_event(double /*t*/) const { return never; }
  /// That time was reached: the switches it made.
  virtual int on_event(const BlockContext& /*c*/, double* /*x*/, double* /*xd*/) { return 0; }

  /// Its A, B, C, D where the block is linear between its events (its derivatives, outputs
  /// and root functions affine in its states and inputs, with matrices fixed for the run);
  /// none: it is not.
  virtual std::optional<LinearModel> linear() const { return std::nullopt; }
  /// A count that changes whenever linear()'s matrices do (at the block's events: a link
  /// held still, a law switched to another design); an engine that keeps A from event to
  /// event reads it again only when some block's count moved.
  virtual unsigned long linear_revision() const { return 0; }
  /// Its linearisation about the point c (its states c.x, its inputs c.u):
  /// dx' = A dx + B du, dy = C dx + D du. By default linear()'s matrices; a nonlinear block
  /// that knows its Jacobians gives them (tfc/models/model_blocks.hpp); none: the caller
  /// takes differences (tfc/sim/linearise.hpp).
  virtual std::optional<LinearModel> linearisation(const BlockContext& /*c*/) const { return linear(); }

  /// The first time > t at which the block acts: a tick or an event of its own.
  double next_scheduled(double t) const {
    double next = next_event(t);
    const double p = period();
    if (p > 0) {
      double k = std::floor(t / p) + 1;
      if (same_instant(k * p, t)) k += 1;  // t itself was a tick
      next = std::min(next, k * p);
    }
    return next;
  }
  /// Whether t is one of the block's ticks.
  bool ticks_at(double t) const {
    const double p = period();
    return p > 0 && same_instant(std::round(t / p) * p, t);
  }
};

/// The total size of ports.
inline Eigen::Index total_size(const std::vector<PortInfo>& ports) {
  Eigen::Index n = 0;
  for (const auto& p : ports) n += p.size;
  return n;
}

}  // namespace tfc::sim
