#pragma once
/// \file
/// What sim::Simulation asks of an integrator: x' = f(t, x) advanced to an output time,
/// never past a stop time, stopping at located roots, restarted after each
/// discontinuity. Implemented on SUNDIALS by CVODE (BDF, Adams; tfc/sim/cvode.hpp) and by
/// ARKODE's explicit Runge-Kutta (tfc/sim/arkode.hpp).

#include <functional>
#include <vector>

namespace tfc::sim {

/// bdf, adams: CVODE's multistep methods (BDF for stiff systems). rk45: ARKODE's explicit
/// Dormand-Prince 5(4) pair, a one-step method: it keeps no history, so a restart after an
/// event costs nothing and keeps its step size; for non-stiff systems with many events.
enum class Method { bdf, adams, rk45 };
/// The Newton matrix of BDF: dense, banded, block diagonal (blocks named by the system,
/// HybridSystem::jacobian_blocks; each factored on its own, tfc/sim/block_solver.hpp) or
/// sparse (a pattern the system declares, HybridSystem::jacobian_pattern; coloured
/// differences and a sparse LU, tfc/sim/sparse_jacobian.hpp); automatic: block where the
/// system names blocks, sparse where it declares a pattern, else dense.
enum class Jacobian { dense, band, block, sparse, automatic };

/// A Jacobian's pattern by groups of states: group k is the states offsets[k] to
/// offsets[k + 1] - 1, and its derivatives depend on the states of the groups depends[k]
/// (and its own). Empty: not known.
struct JacobianPattern {
  std::vector<int> offsets;
  std::vector<std::vector<int>> depends;
  bool empty() const { return depends.empty(); }
  bool operator==(const JacobianPattern& o) const { return offsets == o.offsets && depends == o.depends; }
  bool operator!=(const JacobianPattern& o) const { return !(*this == o); }
};

/// Block k of a block-diagonal Jacobian at (t, x), column-major into J.
using BlockJacobian = std::function<void(double t, const double* x, std::size_t block, double* J)>;

struct CvodeOptions {
  Method method = Method::bdf;
  Jacobian jacobian = Jacobian::automatic;
  long upper_bandwidth = 0, lower_bandwidth = 0;  ///< for Jacobian::band
  std::vector<int> blocks;  ///< for Jacobian::block: the blocks' sizes along the diagonal
  /// For Jacobian::block: the blocks' values, where the system gives them
  /// (HybridSystem::jacobian_block); empty: CVODE's difference quotients of the whole
  /// right-hand side (one evaluation per column of the band).
  BlockJacobian block_jacobian;
  /// For Jacobian::sparse: the pattern at present (asked again at every Jacobian, as events
  /// may change it).
  std::function<JacobianPattern()> pattern;
  double relative_tolerance = 1e-8;
  double absolute_tolerance = 1e-10;
  double max_step = 0;  ///< 0: unlimited
  long max_steps = 50000;  ///< between two outputs
  /// Per root function: +1 only rising crossings count, -1 only falling, 0 both
  /// (CVodeSetRootDirection). Empty: both, for all.
  std::vector<int> root_directions;
};

struct SolverStats {
  long steps = 0, rhs_evaluations = 0, root_evaluations = 0, jacobian_setups = 0;
  long error_test_failures = 0, nonlinear_failures = 0;
  long restarts = 0;

  /// The counters of two runs (or of one run's stretches) together.
  SolverStats& operator+=(const SolverStats& b) {
    steps += b.steps;
    rhs_evaluations += b.rhs_evaluations;
    root_evaluations += b.root_evaluations;
    jacobian_setups += b.jacobian_setups;
    error_test_failures += b.error_test_failures;
    nonlinear_failures += b.nonlinear_failures;
    restarts += b.restarts;
    return *this;
  }
};

class Integrator {
 public:
  using Rhs = std::function<void(double t, const double* x, double* dx)>;
  using Roots = std::function<void(double t, const double* x, double* g)>;
  enum class Status { reached, root };

  virtual ~Integrator() = default;
  virtual std::size_t size() const = 0;
  /// The integrator's state vector (valid after reset/advance).
  virtual double* state() = 0;
  virtual const double* state() const = 0;
  virtual double time() const = 0;
  /// (Re)starts the integration at (t, state()): after initialisation or a discontinuity.
  virtual void reset(double t) = 0;
  /// Integrates towards tout, never past tstop (a discontinuity or the end). Returns
  /// Status::root at a located root (time() is the root's time).
  virtual Status advance(double tout, double tstop) = 0;
  /// For each root function, +1/-1 if it crossed zero rising/falling at the last root return.
  virtual const std::vector<int>& root_info() const = 0;
  /// Totals since construction, across restarts.
  virtual SolverStats stats() const = 0;
};

}  // namespace tfc::sim
