#pragma once
/// \file
/// CVODE's Newton matrix for a system whose Jacobian is sparse with a known pattern (the
/// blocks of a diagram, each depending on a few others: a vehicle formation, where each
/// follower couples only to its link, its parent and the virtual vehicle). The pattern is
/// given by groups of states (HybridSystem::jacobian_pattern); the Jacobian is taken by
/// difference quotients of columns grouped so that no two in a group share a row (greedy
/// colouring, Curtis-Powell-Reid): one evaluation of f per colour, a number that does not
/// grow with the system. The Newton matrix I - gamma J is factored by Eigen's sparse LU
/// (COLAMD ordering, the ordering analysed again only when the pattern changes). A pattern
/// that misses an entry costs Newton iterations, never accuracy: the corrector's
/// residual is f itself.

#include <sundials/sundials_linearsolver.h>
#include <sunmatrix/sunmatrix_sparse.h>

#include <Eigen/OrderingMethods>
#include <Eigen/SparseCore>
#include <Eigen/SparseLU>
#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>
#include <memory>
#include <vector>

#include "tfc/core/error.hpp"
#include "tfc/sim/direct_solver.hpp"
#include "tfc/sim/integrator.hpp"

namespace tfc::sim {

/// The structure of a sparse Jacobian in compressed columns, with the columns coloured.
struct SparseStructure {
  std::vector<sunindextype> column_starts, rows;  ///< CSC: column j's rows are rows[column_starts[j] ...]
  std::vector<int> colour;                        ///< per column
  int colours = 0;

  /// From groups of states: group k (states offsets[k] to offsets[k + 1]) depends on the
  /// groups depends[k] (itself always).
  static SparseStructure of(const JacobianPattern& p, std::size_t size) {
    const std::size_t groups = p.depends.size();
    if (p.offsets.size() != groups + 1 || p.offsets.front() != 0 || std::size_t(p.offsets.back()) != size)
      throw InputError(ErrorCode::dimension_mismatch,
                       tfc::detail::concat("sparse Jacobian: the pattern's groups cover ", p.offsets.empty() ? 0 : p.offsets.back(),
                                           " states of ", size));
    std::vector<std::vector<int>> readers(groups);  // per column group, the row groups that depend on it
    for (std::size_t k = 0; k < groups; ++k) {
      auto deps = p.depends[k];
      deps.push_back(int(k));
      std::sort(deps.begin(), deps.end());
      deps.erase(std::unique(deps.begin(), deps.end()), deps.end());
      for (int j : deps) {
        if (j < 0 || std::size_t(j) >= groups)
          throw InputError(ErrorCode::invalid_argument, tfc::detail::concat("sparse Jacobian: group ", k, " depends on group ", j, " of ", groups));
        readers[std::size_t(j)].push_back(int(k));
      }
    }
    SparseStructure s;
    s.column_starts.reserve(size + 1);
    s.column_starts.push_back(0);
    std::vector<sunindextype> group_of(size);
    for (std::size_t j = 0; j < groups; ++j) {
      for (int c = p.offsets[j]; c < p.offsets[j + 1]; ++c) {
        group_of[std::size_t(c)] = sunindextype(j);
        for (int k : readers[j])
          for (int r = p.offsets[std::size_t(k)]; r < p.offsets[std::size_t(k) + 1]; ++r) s.rows.push_back(r);
        s.column_starts.push_back(sunindextype(s.rows.size()));
      }
    }
    // Colour the columns: two columns that share a row take different colours. Columns of
    // a group share its rows, so colour by group: a group's columns take the first run of
    // colours that no group read by a common row group holds.
    std::vector<std::vector<int>> conflicts(groups);  // per column group, the column groups sharing a row group
    {
      std::vector<std::vector<int>> depends_on(groups);
      for (std::size_t j = 0; j < groups; ++j)
        for (int k : readers[j]) depends_on[std::size_t(k)].push_back(int(j));
      for (std::size_t k = 0; k < groups; ++k)
        for (int a : depends_on[k])
          for (int b : depends_on[k])
            if (a != b) conflicts[std::size_t(a)].push_back(b);
    }
    std::vector<int> first(groups, -1);  // each group's first colour
    s.colour.assign(size, 0);
    std::vector<char> taken;
    for (std::size_t j = 0; j < groups; ++j) {
      const int width = p.offsets[j + 1] - p.offsets[j];
      if (width == 0) continue;
      taken.assign(std::size_t(s.colours + width), 0);
      for (int b : conflicts[j])
        if (first[std::size_t(b)] >= 0)
          for (int c = 0; c < p.offsets[std::size_t(b) + 1] - p.offsets[std::size_t(b)]; ++c) taken[std::size_t(first[std::size_t(b)] + c)] = 1;
      int start = 0;
      while (std::any_of(taken.begin() + start, taken.begin() + start + width, [](char t) { return t != 0; })) ++start;
      first[j] = start;
      for (int c = 0; c < width; ++c) s.colour[std::size_t(p.offsets[j] + c)] = start + c;
      s.colours = std::max(s.colours, start + width);
    }
    return s;
  }
  std::size_t nonzeros() const { return rows.size(); }
};

namespace detail {

/// The Jacobian by coloured difference quotients, into the CSC matrix J (structure
/// written too, J reallocated if the pattern grew): f(t, y) = fy given.
inline void coloured_jacobian(const SparseStructure& s, const std::function<void(double, const double*, double*)>& f,
                              double t, const double* y, const double* fy, SUNMatrix J, std::vector<double>& work) {
  const auto n = std::size_t(s.column_starts.size() - 1);
  if (SUNSparseMatrix_NNZ(J) < sunindextype(s.nonzeros()) && SUNSparseMatrix_Reallocate(J, sunindextype(s.nonzeros())) != 0)
    throw SolverError(ErrorCode::solver_failure, "sparse Jacobian: reallocation failed");
  std::copy(s.column_starts.begin(), s.column_starts.end(), SUNSparseMatrix_IndexPointers(J));
  std::copy(s.rows.begin(), s.rows.end(), SUNSparseMatrix_IndexValues(J));
  double* values = SUNSparseMatrix_Data(J);
  work.resize(3 * n);
  double* moved = work.data();
  double* fmoved = moved + n;
  double* increment = fmoved + n;
  const double root_eps = std::sqrt(std::numeric_limits<double>::epsilon());
  for (int c = 0; c < s.colours; ++c) {
    std::copy(y, y + n, moved);
    bool any = false;
    for (std::size_t j = 0; j < n; ++j)
      if (s.colour[j] == c) {
        increment[j] = root_eps * std::max(std::abs(y[j]), 1.0);
        moved[j] = y[j] + increment[j];
        any = true;
      }
    if (!any) continue;
    f(t, moved, fmoved);
    for (std::size_t j = 0; j < n; ++j)
      if (s.colour[j] == c)
        for (auto k = s.column_starts[j]; k < s.column_starts[j + 1]; ++k) {
          const auto r = std::size_t(s.rows[std::size_t(k)]);
          values[k] = (fmoved[r] - fy[r]) / increment[j];
        }
  }
}

struct SparseSolverContent {
  using Matrix = Eigen::SparseMatrix<double, Eigen::ColMajor, sunindextype>;
  Eigen::SparseLU<Matrix, Eigen::COLAMDOrdering<sunindextype>> lu;
  Matrix matrix;
  std::vector<sunindextype> analysed_starts, analysed_rows;  ///< the pattern the ordering is for
};
inline SparseSolverContent& sparse_content(SUNLinearSolver s) { return content_of<SparseSolverContent>(s); }
/// Factors the CSC matrix A (I - gamma J, formed by CVODE).
inline int sparse_setup(SUNLinearSolver s, SUNMatrix A) {
  auto& c = sparse_content(s);
  const sunindextype n = SUNSparseMatrix_Columns(A);
  const sunindextype* starts = SUNSparseMatrix_IndexPointers(A);
  const sunindextype* rows = SUNSparseMatrix_IndexValues(A);
  const sunindextype nnz = starts[n];
  const bool same = sunindextype(c.analysed_starts.size()) == n + 1 && std::equal(starts, starts + n + 1, c.analysed_starts.begin()) &&
                    std::equal(rows, rows + nnz, c.analysed_rows.begin(), c.analysed_rows.end());
  if (same) {  // the values alone, in place: a new matrix per setup churned the heap (a page fault per page)
    std::copy_n(SUNSparseMatrix_Data(A), nnz, c.matrix.valuePtr());
  } else {
    c.matrix = Eigen::Map<const SparseSolverContent::Matrix>(n, n, nnz, starts, rows, SUNSparseMatrix_Data(A));
    c.lu.analyzePattern(c.matrix);
    c.analysed_starts.assign(starts, starts + n + 1);
    c.analysed_rows.assign(rows, rows + nnz);
  }
  c.lu.factorize(c.matrix);
  return c.lu.info() == Eigen::Success ? 0 : 1;  // singular: CVODE retries with a smaller step
}
inline int sparse_solve(SUNLinearSolver s, SUNMatrix A, N_Vector x, N_Vector b, sunrealtype) {
  auto& c = sparse_content(s);
  const sunindextype n = SUNSparseMatrix_Columns(A);
  Eigen::Map<Eigen::VectorXd>(N_VGetArrayPointer(x), n) = c.lu.solve(Eigen::Map<const Eigen::VectorXd>(N_VGetArrayPointer(b), n));
  return c.lu.info() == Eigen::Success ? 0 : 1;
}
}  // namespace detail

/// A direct solver of a CSC SUNSparseMatrix by Eigen's sparse LU; freed by SUNLinSolFree.
inline SUNLinearSolver sparse_lu_solver(SUNContext ctx) {
  return detail::direct_solver(ctx, std::make_unique<detail::SparseSolverContent>(), detail::sparse_setup,
                               detail::sparse_solve, "sparse LU solver");
}

}  // namespace tfc::sim
