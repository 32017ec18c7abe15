#pragma once
/// \file
/// A hybrid system: continuous states integrated by CVODE plus discrete states
/// that change only at located events — roots of g(t, x) (relay switching,
/// waypoint acceptance) or scheduled times (setpoint steps, signal edges,
/// sampled-data ticks).

#include <string>
#include <vector>

#include "tfc/sim/integrator.hpp"
#include "tfc/sim/signals.hpp"

namespace tfc::sim {

/// The most states whose state matrix the engines hold dense: the exact engine's ladder of
/// n x n products, a diagram's composed A. Past it a system that declares its Jacobian's
/// pattern runs on the exact engine by the action of its exponential on the state, A
/// sparse (tfc/sim/sparse_affine_flow.hpp): the ladder's products would dominate the run.
inline constexpr std::size_t dense_states = 128;

class HybridSystem {
 public:
  virtual ~HybridSystem() = default;

  virtual std::size_t state_size() const = 0;
  /// Writes the initial continuous state and initialises the discrete state.
  virtual void initial_state(double* x) = 0;
  /// x' = f(t, x; discrete state). Must be smooth between events.
  virtual void derivatives(double t, const double* x, double* dx) const = 0;

  virtual int root_count() const { return 0; }
  virtual void roots(double /*t*/, const double* /*x*/, double* /*g*/) const {}
  /// A root was located; `crossed[i]` is nonzero for the functions that crossed.
  /// Update the discrete state (and x, if it jumps). Returns the number of discrete
  /// switches it made, counted in the statistics.
  virtual int on_roots(double /*t*/, double* /*x*/, const int* /*crossed*/) { return 0; }
  /// Per root function: +1 if only rising crossings are events, -1 only falling, 0 both.
  /// Empty (the default): both directions for every function.
  virtual std::vector<int> root_directions() const { return {}; }

  /// The first scheduled event time > t (never if none).
  virtual double next_scheduled(double /*t*/) const { return never; }
  /// A scheduled time was reached; returns the discrete switches it caused.
  virtual int on_scheduled(double /*t*/, double* /*x*/) { return 0; }

  /// Sizes of diagonal blocks of the Jacobian, if it is block diagonal (independent
  /// subsystems), for CvodeOptions::jacobian = block; empty: not known.
  virtual std::vector<int> jacobian_blocks() const { return {}; }
  /// True when the system gives those blocks itself (jacobian_block): exact where they
  /// are known, else by differences of the subsystem alone, not of the whole system.
  virtual bool knows_jacobian_blocks() const { return false; }
  /// Block k of the Jacobian (jacobian_blocks()[k] square) at (t, x), column-major into J.
  virtual void jacobian_block(double /*t*/, const double* /*x*/, std::size_t /*block*/, double* /*J*/) const {}

  /// The Jacobian's pattern by groups of states (which groups' states each group's
  /// derivatives depend on), for CvodeOptions::jacobian = sparse; empty: not known. It may
  /// change at events (a link re-hung on another parent).
  virtual JacobianPattern jacobian_pattern() const { return {}; }

  /// True when, between events, x' = A x + b with A the same for the whole run and b
  /// constant (it changes only at events), and every root function is c x + g0 with c
  /// the same for the whole run: the exact engine (tfc/sim/exact_simulator.hpp) then
  /// propagates the system by its closed form.
  virtual bool affine() const { return false; }
  /// Where the system declares that A itself (an affine system built of blocks that give
  /// their matrices, tfc/sim/block_system.hpp): writes it, column-major, and returns true;
  /// false: an engine that needs A reads it off derivatives().
  virtual bool state_matrix(double* /*A*/) const { return false; }

  /// Names of the recorded signals, then their values at (t, x).
  virtual std::vector<std::string> output_names() const = 0;
  virtual void outputs(double t, const double* x, double* out) const = 0;
};

}  // namespace tfc::sim
