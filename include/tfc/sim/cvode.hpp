#pragma once
/// \file
/// RAII wrapper over SUNDIALS 6 or 7 CVODE: owns the SUNContext, the N_Vector over
/// storage it owns, the solver memory, and the matrix and linear solver. Supports
/// BDF or Adams, dense, banded, block-diagonal or sparse Jacobians, root functions, stop times and restarts
/// (CVodeReInit keeps every allocation) after discontinuities; a restart begins again
/// at order 1 with a small step (keeping the last step instead made the NXT runs take
/// 7 % more steps and twice the error-test failures).

#include <cvode/cvode.h>
#include <nvector/nvector_serial.h>
#include <sunlinsol/sunlinsol_band.h>
#include <sunlinsol/sunlinsol_dense.h>
#include <sunmatrix/sunmatrix_band.h>
#include <sunmatrix/sunmatrix_dense.h>
#include <sunnonlinsol/sunnonlinsol_fixedpoint.h>

#include <algorithm>
#include <cstdlib>
#include <exception>
#include <functional>
#include <limits>
#include <memory>
#include <string>
#include <vector>

#include "tfc/core/error.hpp"
#include "tfc/sim/block_solver.hpp"
#include "tfc/sim/integrator.hpp"
#include "tfc/sim/sundials_callbacks.hpp"
#include "tfc/sim/sundials_compat.hpp"

namespace tfc::sim {

/// x' = f(t, x) with optional root functions g(t, x), by BDF or Adams.
class Cvode final : public Integrator {
 public:
  Cvode(std::size_t size, Rhs rhs, int root_count, Roots roots, const CvodeOptions& options = {})
      : callbacks_(std::move(rhs), std::move(roots)), state_(size, "CVODE"), root_count_(root_count) {
    SUNContext ctx = state_.context();
    memory_.reset(CVodeCreate(options.method == Method::bdf ? CV_BDF : CV_ADAMS, ctx));
    if (!memory_) throw SolverError(ErrorCode::solver_failure, "CVODE: allocation failed");
    void* mem = memory_.get();
    sundials::set_error_sink(ctx, mem, &detail::SundialsCallbacks::error_handler, &callbacks_, sink_);
    check(CVodeInit(mem, &detail::SundialsCallbacks::rhs_trampoline, 0.0, state_.vector()), "CVodeInit", 0.0);
    check(CVodeSetUserData(mem, &callbacks_), "CVodeSetUserData", 0.0);
    check(CVodeSStolerances(mem, options.relative_tolerance, options.absolute_tolerance),
          "CVodeSStolerances", 0.0);
    check(CVodeSetMaxNumSteps(mem, options.max_steps), "CVodeSetMaxNumSteps", 0.0);
    if (options.max_step > 0) check(CVodeSetMaxStep(mem, options.max_step), "CVodeSetMaxStep", 0.0);
    if (root_count_ > 0) {
      check(CVodeRootInit(mem, root_count_, &detail::SundialsCallbacks::root_trampoline), "CVodeRootInit", 0.0);
      CVodeSetNoInactiveRootWarn(mem);
      root_info_.assign(static_cast<std::size_t>(root_count_), 0);
      if (!options.root_directions.empty()) {
        if (int(options.root_directions.size()) != root_count_)
          throw InputError(ErrorCode::dimension_mismatch,
                           tfc::detail::concat("CVODE: ", options.root_directions.size(), " root directions for ",
                                               root_count_, " root functions"));
        std::vector<int> directions = options.root_directions;
        check(CVodeSetRootDirection(mem, directions.data()), "CVodeSetRootDirection", 0.0);
      }
    }
    if (options.method == Method::adams) {
      nonlinear_.reset(SUNNonlinSol_FixedPoint(state_.vector(), 0, ctx));
      check(CVodeSetNonlinearSolver(mem, nonlinear_.get()), "CVodeSetNonlinearSolver", 0.0);
    } else {
      const auto n = static_cast<sunindextype>(size);
      if (options.jacobian == Jacobian::block) {
        long largest = 0, total = 0;
        for (int b : options.blocks) {
          if (b < 1) throw InputError(ErrorCode::invalid_argument, "CVODE: a Jacobian block of size < 1");
          largest = std::max<long>(largest, b);
          total += b;
        }
        if (total != long(size))
          throw InputError(ErrorCode::dimension_mismatch,
                           tfc::detail::concat("CVODE: Jacobian blocks of ", total, " states for a system of ", size));
        matrix_.reset(SUNBandMatrix(n, largest - 1, largest - 1, ctx));
        linear_.reset(block_diagonal_solver(options.blocks, ctx));
      } else if (options.jacobian == Jacobian::sparse) {
        if (!options.pattern)
          throw InputError(ErrorCode::invalid_argument, "CVODE: a sparse Jacobian without a pattern");
        callbacks_.use_pattern(options.pattern(), size);  // the first Jacobian's structure, sizing the matrix
        const auto nonzeros = std::max<std::size_t>(callbacks_.sparse.nonzeros(), 1);
        matrix_.reset(SUNSparseMatrix(n, n, sunindextype(nonzeros), CSC_MAT, ctx));
        linear_.reset(sparse_lu_solver(ctx));
      } else if (options.jacobian == Jacobian::band) {
        matrix_.reset(SUNBandMatrix(n, options.upper_bandwidth, options.lower_bandwidth, ctx));
        linear_.reset(SUNLinSol_Band(state_.vector(), matrix_.get(), ctx));
      } else {
        matrix_.reset(SUNDenseMatrix(n, n, ctx));
        linear_.reset(SUNLinSol_Dense(state_.vector(), matrix_.get(), ctx));
      }
      if (!matrix_ || !linear_) throw SolverError(ErrorCode::solver_failure, "CVODE: linear solver allocation failed");
      check(CVodeSetLinearSolver(mem, linear_.get(), matrix_.get()), "CVodeSetLinearSolver", 0.0);
      if (options.jacobian == Jacobian::block && options.block_jacobian) {
        callbacks_.block_jacobian = options.block_jacobian;
        callbacks_.block_sizes = options.blocks;
        check(CVodeSetJacFn(mem, &detail::SundialsCallbacks::block_jacobian_trampoline), "CVodeSetJacFn", 0.0);
      }
      if (options.jacobian == Jacobian::sparse) {
        callbacks_.pattern = options.pattern;
        check(CVodeSetJacFn(mem, &detail::SundialsCallbacks::sparse_jacobian_trampoline), "CVodeSetJacFn", 0.0);
      }
    }
  }

  Cvode(const Cvode&) = delete;
  Cvode& operator=(const Cvode&) = delete;

  std::size_t size() const override { return state_.size(); }
  double* state() override { return state_.data(); }
  const double* state() const override { return state_.data(); }
  double time() const override { return time_; }

  void reset(double t) override {
    if (started_) {
      totals_ += counters();  // CVodeReInit zeroes CVODE's own counters
      ++totals_.restarts;
    }
    callbacks_.last_message.clear();
    check(CVodeReInit(memory_.get(), t, state_.vector()), "CVodeReInit", t);
    time_ = t;
    started_ = true;
  }

  Status advance(double tout, double tstop) override {
    callbacks_.last_message.clear();  // a message belongs to the call that failed
    check(CVodeSetStopTime(memory_.get(), tstop), "CVodeSetStopTime", time_);
    double t = time_;
    const int flag = CVode(memory_.get(), tout, state_.vector(), &t, CV_NORMAL);
    time_ = t;
    callbacks_.rethrow_pending();
    check(flag, "CVode", t);
    if (flag == CV_ROOT_RETURN) {
      check(CVodeGetRootInfo(memory_.get(), root_info_.data()), "CVodeGetRootInfo", t);
      return Status::root;
    }
    return Status::reached;
  }

  const std::vector<int>& root_info() const override { return root_info_; }
  SolverStats stats() const override {
    SolverStats s = totals_;
    return s += counters();
  }

 private:
  SolverStats counters() const {
    SolverStats s;
    if (!started_) return s;
    void* mem = memory_.get();
    CVodeGetNumSteps(mem, &s.steps);
    CVodeGetNumRhsEvals(mem, &s.rhs_evaluations);
    if (root_count_ > 0) CVodeGetNumGEvals(mem, &s.root_evaluations);
    if (linear_) CVodeGetNumLinSolvSetups(mem, &s.jacobian_setups);
    CVodeGetNumErrTestFails(mem, &s.error_test_failures);
    CVodeGetNumNonlinSolvConvFails(mem, &s.nonlinear_failures);
    return s;
  }


  void check(int flag, const char* call, double t) const {
    if (flag >= 0) return;
    char* name = CVodeGetReturnFlagName(flag);
    const std::string flag_name = name ? name : "unknown";
    std::free(name);
    throw SolverError(ErrorCode::solver_failure,
                      tfc::detail::concat(call, " failed at t = ", t, " s with ", flag_name, " (", flag,
                                     ")", callbacks_.last_message.empty() ? "" : ": ", callbacks_.last_message));
  }

  struct MemoryFree { void operator()(void* m) const { CVodeFree(&m); } };
  struct MatrixFree { void operator()(SUNMatrix m) const { SUNMatDestroy(m); } };
  struct LinearFree { void operator()(SUNLinearSolver s) const { SUNLinSolFree(s); } };
  struct NonlinearFree { void operator()(SUNNonlinearSolver s) const { SUNNonlinSolFree(s); } };

  detail::SundialsCallbacks callbacks_;
  detail::SerialState state_;  // before the memory and the solvers: it goes after them
  int root_count_;
  std::vector<int> root_info_;
  double time_ = 0;
  bool started_ = false;
  SolverStats totals_;
  sundials::detail::SinkData sink_{};
  std::unique_ptr<void, MemoryFree> memory_;
  std::unique_ptr<std::remove_pointer_t<SUNMatrix>, MatrixFree> matrix_;
  std::unique_ptr<std::remove_pointer_t<SUNLinearSolver>, LinearFree> linear_;
  std::unique_ptr<std::remove_pointer_t<SUNNonlinearSolver>, NonlinearFree> nonlinear_;
};

}  // namespace tfc::sim
