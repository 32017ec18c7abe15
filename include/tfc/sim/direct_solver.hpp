#pragma once
/// \file
/// A SUNLinearSolver of tfc's own (a direct solver of the matrix CVODE forms): the
/// SUNDIALS object around a content, its setup (factor) and solve, the content freed with it.

#include <sundials/sundials_linearsolver.h>

#include <memory>
#include <string>

#include "tfc/core/error.hpp"

namespace tfc::sim::detail {

inline SUNLinearSolver_Type direct_type(SUNLinearSolver) { return SUNLINEARSOLVER_DIRECT; }
inline SUNLinearSolver_ID custom_id(SUNLinearSolver) { return SUNLINEARSOLVER_CUSTOM; }
inline int no_initialize(SUNLinearSolver) { return 0; }
template <typename Content>
int free_direct(SUNLinearSolver s) {
  if (!s) return 0;
  delete static_cast<Content*>(s->content);
  s->content = nullptr;
  SUNLinSolFreeEmpty(s);
  return 0;
}
template <typename Content>
Content& content_of(SUNLinearSolver s) {
  return *static_cast<Content*>(s->content);
}

using DirectSetup = int (*)(SUNLinearSolver, SUNMatrix);
using DirectSolve = int (*)(SUNLinearSolver, SUNMatrix, N_Vector, N_Vector, sunrealtype);

/// The solver owning `content`; freed by SUNLinSolFree. `who` names it in the error.
template <typename Content>
SUNLinearSolver direct_solver(SUNContext ctx, std::unique_ptr<Content> content, DirectSetup setup, DirectSolve solve,
                              const char* who) {
  SUNLinearSolver s = SUNLinSolNewEmpty(ctx);
  if (!s) throw SolverError(ErrorCode::solver_failure, std::string(who) + ": allocation failed");
  s->content = content.release();
  s->ops->gettype = direct_type;
  s->ops->getid = custom_id;
  s->ops->initialize = no_initialize;
  s->ops->setup = setup;
  s->ops->solve = solve;
  s->ops->free = free_direct<Content>;
  return s;
}

}  // namespace tfc::sim::detail
