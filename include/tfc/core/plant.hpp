#pragma once
/// \file
/// The plant concept of a single-input feedback loop (tfc::sim::feedback, the hosts):
///   int    states() const;                                  number of continuous states
///   void   derivatives(const double* x, double u, double* dx) const;    x' = f(x, u)
///   double output(const double* x) const;                   the controlled output y
///   double output_rate(const double* x) const;              y', as the loop's e' = r' - y'
/// Strictly proper: y does not depend on u. A StateSpace with one input and one output
/// is a plant through tfc::LinearPlant; the Nomoto ships, the Mariner and the
/// spring-mass-damper are plants as they are.

#include "tfc/core/state_space.hpp"

namespace tfc {

/// x' = A x + B u, y = C x of a single-input, single-output StateSpace of any size.
/// y' = C A x: exact when C B = 0 (relative degree 2 or more), the rate a sliding
/// surface needs; without it a law that uses e' sees C A x alone.
template <typename Scalar, int Nx>
struct LinearPlant {
  StateSpace<Scalar, Nx, 1, 1> model;

  explicit LinearPlant(StateSpace<Scalar, Nx, 1, 1> m) : model(std::move(m)) {
    if (model.D(0, 0) != Scalar(0))
      throw InputError(ErrorCode::invalid_argument, "linear plant: D must be 0 (a loop needs a strictly proper plant)");
  }
  int states() const { return int(model.states()); }
  void derivatives(const Scalar* x, Scalar u, Scalar* dx) const {
    Eigen::Map<Vector<Scalar, Nx>>(dx, model.states()) =
        model.A * Eigen::Map<const Vector<Scalar, Nx>>(x, model.states()) + model.B.col(0) * u;
  }
  Scalar output(const Scalar* x) const { return model.C.row(0).dot(Eigen::Map<const Vector<Scalar, Nx>>(x, model.states())); }
  Scalar output_rate(const Scalar* x) const {
    return (model.C.row(0) * model.A).dot(Eigen::Map<const Vector<Scalar, Nx>>(x, model.states()));
  }
};

/// A plant from the matrices of x' = A x + B u, y = C x (sizes deduced).
template <typename DA, typename DB, typename DC>
auto linear_plant(const Eigen::MatrixBase<DA>& A, const Eigen::MatrixBase<DB>& B, const Eigen::MatrixBase<DC>& C) {
  using Scalar = typename DA::Scalar;
  constexpr int Nx = DA::RowsAtCompileTime;
  detail::require_shape("B", B, A.rows(), 1, "a loop's plant has one input: B is n x 1");
  detail::require_shape("C", C, 1, A.cols(), "a loop's plant has one output: C is 1 x n");
  return LinearPlant<Scalar, Nx>(StateSpace<Scalar, Nx, 1, 1>(A, B, C, Matrix<Scalar, 1, 1>::Zero()));
}

}  // namespace tfc
