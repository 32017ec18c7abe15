#pragma once
/// \file
/// A SUNLinearSolver for CVODE's Newton matrix when the Jacobian is block diagonal: the
/// subsystems of a formation (the virtual vehicle's 6 states, then 5 per link) depend on
/// their own states only. CVODE fills a band matrix (by its difference quotients); each
/// diagonal block is factored by its own LU with partial pivoting (Eigen) and solved on
/// its own: m small factorisations where a band LU would work through the whole band.

#include <sundials/sundials_linearsolver.h>
#include <sunmatrix/sunmatrix_band.h>

#include <Eigen/LU>
#include <memory>
#include <vector>

#include "tfc/core/error.hpp"
#include "tfc/sim/direct_solver.hpp"

namespace tfc::sim {

namespace detail {
struct BlockSolverContent {
  std::vector<int> sizes, offsets;
  std::vector<Eigen::PartialPivLU<Eigen::MatrixXd>> lu;
  std::vector<Eigen::MatrixXd> block;
};
inline BlockSolverContent& content(SUNLinearSolver s) { return content_of<BlockSolverContent>(s); }
/// Factors every diagonal block of the band matrix A.
inline int block_setup(SUNLinearSolver s, SUNMatrix A) {
  auto& c = content(s);
  for (std::size_t b = 0; b < c.sizes.size(); ++b) {
    const int o = c.offsets[b], n = c.sizes[b];
    for (int j = 0; j < n; ++j)
      for (int i = 0; i < n; ++i) c.block[b](i, j) = SM_ELEMENT_B(A, o + i, o + j);
    c.lu[b].compute(c.block[b]);
    if (!(c.lu[b].matrixLU().diagonal().array().abs() > 0).all()) return 1;  // singular: CVODE retries
  }
  return 0;
}
inline int block_solve(SUNLinearSolver s, SUNMatrix, N_Vector x, N_Vector b, sunrealtype) {
  auto& c = content(s);
  double* xd = N_VGetArrayPointer(x);
  const double* bd = N_VGetArrayPointer(b);
  for (std::size_t k = 0; k < c.sizes.size(); ++k) {
    const int o = c.offsets[k], n = c.sizes[k];
    Eigen::Map<Eigen::VectorXd>(xd + o, n) = c.lu[k].solve(Eigen::Map<const Eigen::VectorXd>(bd + o, n));
  }
  return 0;
}
}  // namespace detail

/// The solver for blocks of `sizes` along the diagonal (their sum: the system's size);
/// freed by SUNLinSolFree. The matrix given to CVODE beside it must be a band matrix whose
/// bandwidths cover the largest block (size - 1).
inline SUNLinearSolver block_diagonal_solver(const std::vector<int>& sizes, SUNContext ctx) {
  auto c = std::make_unique<detail::BlockSolverContent>();
  int offset = 0;
  for (int n : sizes) {
    c->sizes.push_back(n);
    c->offsets.push_back(offset);
    c->block.emplace_back(n, n);
    c->lu.emplace_back(n);
    offset += n;
  }
  return detail::direct_solver(ctx, std::move(c), detail::block_setup, detail::block_solve, "block-diagonal solver");
}

}  // namespace tfc::sim
