#pragma once
/// \file
/// What CVODE and ARKODE call back into (tfc/sim/cvode.hpp, tfc/sim/arkode.hpp): the
/// right-hand side and the root functions, their exceptions held until the C library has
/// returned (they must not cross it), their evaluations counted, and the library's last
/// error message. Its address is the solvers' user data. Also the owners of a context and
/// of a vector.

#include <nvector/nvector_serial.h>
#include <sundials/sundials_context.h>

#include <exception>
#include <memory>
#include <string>
#include <type_traits>

#include "tfc/sim/integrator.hpp"

namespace tfc::sim::detail {

struct SundialsCallbacks {
  Integrator::Rhs rhs;
  Integrator::Roots roots;
  std::exception_ptr pending;
  std::string last_message;
  long rhs_evaluations = 0, root_evaluations = 0;

  static int rhs_trampoline(sunrealtype t, N_Vector x, N_Vector dx, void* data) {
    auto* self = static_cast<SundialsCallbacks*>(data);
    ++self->rhs_evaluations;
    try {
      self->rhs(t, N_VGetArrayPointer(x), N_VGetArrayPointer(dx));
      return 0;
    } catch (...) {
      self->pending = std::current_exception();
      return -1;
    }
  }
  static int root_trampoline(sunrealtype t, N_Vector x, sunrealtype* g, void* data) {
    auto* self = static_cast<SundialsCallbacks*>(data);
    ++self->root_evaluations;
    try {
      self->roots(t, N_VGetArrayPointer(x), g);
      return 0;
    } catch (...) {
      self->pending = std::current_exception();
      return -1;
    }
  }
  /// Called inside the library: stores the message for the error thrown after the call.
  static void error_handler(const char* function, const char* message, void* data) noexcept {
    auto* self = static_cast<SundialsCallbacks*>(data);
    try {
      self->last_message = std::string(function ? function : "SUNDIALS") + ": " + (message ? message : "");
    } catch (...) {
      self->last_message.clear();  // out of memory: the flag alone is reported
    }
  }
  /// After a call into the library: the model's exception, if it threw.
  void rethrow_pending() {
    if (!pending) return;
    auto e = pending;
    pending = nullptr;
    std::rethrow_exception(e);
  }
};

struct ContextFree {
  void operator()(SUNContext c) const { SUNContext_Free(&c); }
};
struct VectorFree {
  void operator()(N_Vector v) const { N_VDestroy(v); }
};
using ContextOwner = std::unique_ptr<std::remove_pointer_t<SUNContext>, ContextFree>;
using VectorOwner = std::unique_ptr<std::remove_pointer_t<N_Vector>, VectorFree>;

}  // namespace tfc::sim::detail
