#pragma once
/// \file
/// What CVODE and ARKODE call back into (tfc/sim/cvode.hpp, tfc/sim/arkode.hpp): the
/// right-hand side and the root functions, their exceptions held until the C library has
/// returned (they must not cross it), their evaluations counted, and the library's last
/// error message. Its address is the solvers' user data. Also the context and the state
/// vector every integrator starts from.

#include <nvector/nvector_serial.h>
#include <sundials/sundials_context.h>
#include <sunmatrix/sunmatrix_band.h>

#include <exception>
#include <functional>
#include <memory>
#include <string>
#include <type_traits>
#include <vector>

#include "tfc/core/error.hpp"
#include "tfc/sim/integrator.hpp"
#include "tfc/sim/sparse_jacobian.hpp"
#include "tfc/sim/sundials_compat.hpp"

namespace tfc::sim::detail {

struct SundialsCallbacks {
  SundialsCallbacks(Integrator::Rhs f, Integrator::Roots g) : rhs(std::move(f)), roots(std::move(g)) {}
  Integrator::Rhs rhs;
  Integrator::Roots roots;
  std::exception_ptr pending;
  std::string last_message;
  long rhs_evaluations = 0, root_evaluations = 0;
  BlockJacobian block_jacobian;  ///< with the blocks' sizes, for a block-diagonal band matrix
  std::vector<int> block_sizes;
  std::vector<double> block;  ///< the block being written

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
  /// CVLsJacFn: the system's diagonal blocks into the band matrix J (CVODE zeroed it).
  static int block_jacobian_trampoline(sunrealtype t, N_Vector x, N_Vector, SUNMatrix J, void* data, N_Vector,
                                       N_Vector, N_Vector) {
    auto* self = static_cast<SundialsCallbacks*>(data);
    try {
      const double* xd = N_VGetArrayPointer(x);
      sunindextype o = 0;
      for (std::size_t k = 0; k < self->block_sizes.size(); ++k) {
        const int n = self->block_sizes[k];
        self->block.assign(std::size_t(n) * std::size_t(n), 0.0);
        self->block_jacobian(t, xd, k, self->block.data());
        for (int j = 0; j < n; ++j)
          for (int i = 0; i < n; ++i) SM_ELEMENT_B(J, o + i, o + j) = self->block[std::size_t(i + n * j)];
        o += n;
      }
      return 0;
    } catch (...) {
      self->pending = std::current_exception();
      return -1;
    }
  }
  std::function<JacobianPattern()> pattern;  ///< for a sparse matrix
  std::vector<double> sparse_work;
  SparseStructure sparse;
  JacobianPattern sparse_of;  ///< the pattern `sparse` was built from
  /// The sparse structure of `pattern` (coloured again only when the pattern changed).
  void use_pattern(JacobianPattern now, std::size_t size) {
    if (!sparse.column_starts.empty() && now == sparse_of) return;
    sparse = SparseStructure::of(now, size);
    sparse_of = std::move(now);
  }
  /// CVLsJacFn: J by coloured difference quotients on the pattern at present.
  static int sparse_jacobian_trampoline(sunrealtype t, N_Vector x, N_Vector fx, SUNMatrix J, void* data, N_Vector,
                                        N_Vector, N_Vector) {
    auto* self = static_cast<SundialsCallbacks*>(data);
    try {
      self->use_pattern(self->pattern(), std::size_t(N_VGetLength(x)));
      coloured_jacobian(self->sparse, self->rhs, t, N_VGetArrayPointer(x), N_VGetArrayPointer(fx), J, self->sparse_work);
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

/// A SUNContext and a serial N_Vector over storage of its own; `who` names the integrator
/// in the errors. Declared before the solver memory that uses it, so it goes last.
class SerialState {
 public:
  SerialState(std::size_t size, const char* who) : data_(size, 0.0) {
    if (size == 0) throw InputError(ErrorCode::invalid_argument, tfc::detail::concat(who, ": the system has no states"));
    SUNContext ctx = nullptr;
    if (sundials::create_context(&ctx) != 0) throw SolverError(ErrorCode::solver_failure, "SUNContext_Create failed");
    context_.reset(ctx);
    vector_.reset(N_VMake_Serial(static_cast<sunindextype>(size), data_.data(), ctx));
    if (!vector_) throw SolverError(ErrorCode::solver_failure, tfc::detail::concat(who, ": allocation failed"));
  }
  SUNContext context() const { return context_.get(); }
  N_Vector vector() const { return vector_.get(); }
  std::size_t size() const { return data_.size(); }
  double* data() { return data_.data(); }
  const double* data() const { return data_.data(); }

 private:
  std::vector<double> data_;
  ContextOwner context_;  // declaration order = reverse destruction order: the context last
  VectorOwner vector_;
};

}  // namespace tfc::sim::detail
