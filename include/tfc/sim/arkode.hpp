#pragma once
/// \file
/// RAII wrapper over SUNDIALS ARKODE's explicit Runge-Kutta stepper (ERKStep), with the
/// Dormand-Prince 5(4) pair (the method of MATLAB's ode45 and scipy's RK45), behind the
/// Integrator interface. A one-step method keeps no history: a restart after an event
/// (ERKStepReset) keeps the step size and costs nothing, where CVODE starts again at order
/// 1 with a small step. That is what a sampled-data system with hundreds of events per
/// second needs (the NXT experiment, tfc/nxt/experiment.hpp). Explicit: for non-stiff
/// systems only.

#include <arkode/arkode_erkstep.h>
#include <nvector/nvector_serial.h>

#include <exception>
#include <memory>
#include <string>
#include <vector>

#include "tfc/core/error.hpp"
#include "tfc/sim/integrator.hpp"
#include "tfc/sim/sundials_callbacks.hpp"
#include "tfc/sim/sundials_compat.hpp"

// SUNDIALS 7.1 renamed the functions every ARKODE stepper shares from ERKStep* to ARKode*.
#if SUNDIALS_VERSION_MAJOR > 7 || (SUNDIALS_VERSION_MAJOR == 7 && SUNDIALS_VERSION_MINOR >= 1)
#define TFC_ARKODE(name) ARKode##name
#else
#define TFC_ARKODE(name) ERKStep##name
#endif

namespace tfc::sim {

class Arkode final : public Integrator {
 public:
  Arkode(std::size_t size, Rhs rhs, int root_count, Roots roots, const CvodeOptions& options = {})
      : callbacks_(std::move(rhs), std::move(roots)), state_(size, "ARKODE"), root_count_(root_count) {
    SUNContext ctx = state_.context();
    memory_.reset(ERKStepCreate(&detail::SundialsCallbacks::rhs_trampoline, 0.0, state_.vector(), ctx));
    if (!memory_) throw SolverError(ErrorCode::solver_failure, "ARKODE: allocation failed");
    void* mem = memory_.get();
#if SUNDIALS_VERSION_MAJOR >= 7
    sundials::set_error_sink(ctx, mem, &detail::SundialsCallbacks::error_handler, &callbacks_, sink_);
#else
    sink_ = {&detail::SundialsCallbacks::error_handler, &callbacks_};
    check(ERKStepSetErrHandlerFn(mem, &sundials::detail::forward, &sink_), "ERKStepSetErrHandlerFn", 0.0);
#endif
    check(TFC_ARKODE(SetUserData)(mem, &callbacks_), "SetUserData", 0.0);
    check(ERKStepSetTableNum(mem, ARKODE_DORMAND_PRINCE_7_4_5), "ERKStepSetTableNum", 0.0);
    check(TFC_ARKODE(SStolerances)(mem, options.relative_tolerance, options.absolute_tolerance), "SStolerances", 0.0);
    check(TFC_ARKODE(SetMaxNumSteps)(mem, options.max_steps), "SetMaxNumSteps", 0.0);
    if (options.max_step > 0) check(TFC_ARKODE(SetMaxStep)(mem, options.max_step), "SetMaxStep", 0.0);
    if (root_count_ > 0) {
      check(TFC_ARKODE(RootInit)(mem, root_count_, &detail::SundialsCallbacks::root_trampoline), "RootInit", 0.0);
      TFC_ARKODE(SetNoInactiveRootWarn)(mem);
      root_info_.assign(static_cast<std::size_t>(root_count_), 0);
      if (!options.root_directions.empty()) {
        if (int(options.root_directions.size()) != root_count_)
          throw InputError(ErrorCode::dimension_mismatch,
                           tfc::detail::concat("ARKODE: ", options.root_directions.size(), " root directions for ",
                                               root_count_, " root functions"));
        std::vector<int> directions = options.root_directions;
        check(TFC_ARKODE(SetRootDirection)(mem, directions.data()), "SetRootDirection", 0.0);
      }
    }
  }

  Arkode(const Arkode&) = delete;
  Arkode& operator=(const Arkode&) = delete;

  std::size_t size() const override { return state_.size(); }
  double* state() override { return state_.data(); }
  const double* state() const override { return state_.data(); }
  double time() const override { return time_; }

  /// At a discontinuity: the stepper goes on from (t, state()) with the step size it had.
  void reset(double t) override {
    if (started_) ++restarts_;
    callbacks_.last_message.clear();
    check(TFC_ARKODE(Reset)(memory_.get(), t, state_.vector()), "Reset", t);
    time_ = t;
    started_ = true;
  }

  Status advance(double tout, double tstop) override {
    callbacks_.last_message.clear();
    check(TFC_ARKODE(SetStopTime)(memory_.get(), tstop), "SetStopTime", time_);
    double t = time_;
    const int flag = TFC_ARKODE(Evolve)(memory_.get(), tout, state_.vector(), &t, ARK_NORMAL);
    time_ = t;
    callbacks_.rethrow_pending();
    check(flag, "Evolve", t);
    if (flag == ARK_ROOT_RETURN) {
      check(TFC_ARKODE(GetRootInfo)(memory_.get(), root_info_.data()), "GetRootInfo", t);
      return Status::root;
    }
    return Status::reached;
  }

  const std::vector<int>& root_info() const override { return root_info_; }

  /// Steps and error-test failures from ARKODE; the function evaluations counted here
  /// (their counters' names differ between SUNDIALS versions).
  SolverStats stats() const override {
    SolverStats s;
    s.rhs_evaluations = callbacks_.rhs_evaluations;
    s.root_evaluations = callbacks_.root_evaluations;
    s.restarts = restarts_;
    if (!started_) return s;
    TFC_ARKODE(GetNumSteps)(memory_.get(), &s.steps);
    TFC_ARKODE(GetNumErrTestFails)(memory_.get(), &s.error_test_failures);
    return s;
  }

 private:
  void check(int flag, const char* call, double t) const {
    if (flag >= 0) return;
    throw SolverError(ErrorCode::solver_failure,
                      tfc::detail::concat("ARKODE ", call, " failed at t = ", t, " s with flag ", flag,
                                          callbacks_.last_message.empty() ? "" : ": ", callbacks_.last_message));
  }

  struct MemoryFree { void operator()(void* m) const { TFC_ARKODE(Free)(&m); } };

  detail::SundialsCallbacks callbacks_;
  detail::SerialState state_;  // before the memory: it goes after it
  int root_count_;
  std::vector<int> root_info_;
  double time_ = 0;
  bool started_ = false;
  long restarts_ = 0;
  sundials::detail::SinkData sink_{};
  std::unique_ptr<void, MemoryFree> memory_;
};

}  // namespace tfc::sim
