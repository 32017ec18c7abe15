#pragma once
/// \file
/// The state feedback u = -K x as a block (tfc/sim/block.hpp): input port "x", output
/// port "u", K of any shape (an LQR's, tfc::lqr, or a pole placement's), declared linear.

#include <string>
#include <vector>

#include "tfc/core/checks.hpp"
#include "tfc/core/types.hpp"
#include "tfc/sim/block.hpp"

namespace tfc {

template <int Nu, int Nx>
class StateFeedback final : public sim::Block {
 public:
  explicit StateFeedback(Matrix<double, Nu, Nx> K) : K_(std::move(K)) {
    detail::require_finite("K", K_);
    if (K_.size() == 0) throw InputError(ErrorCode::dimension_mismatch, "state feedback: K is empty");
  }
  const Matrix<double, Nu, Nx>& gain() const { return K_; }

  std::vector<sim::PortInfo> input_ports() const override { return {{"x", K_.cols()}}; }
  std::vector<sim::PortInfo> output_ports() const override { return {{"u", K_.rows()}}; }
  void output(const sim::BlockContext& c, double* u) const override {
    Eigen::Map<Vector<double, Nu>>(u, K_.rows()).noalias() = -K_ * Eigen::Map<const Vector<double, Nx>>(c.u[0], K_.cols());
  }
  std::optional<sim::LinearModel> linear() const override {
    return sim::LinearModel{Eigen::MatrixXd(0, 0), Eigen::MatrixXd(0, K_.cols()), Eigen::MatrixXd(K_.rows(), 0), -K_};
  }

 private:
  Matrix<double, Nu, Nx> K_;
};

/// u = -K x: state_feedback(lqr(A, B, Q, R).K).
template <typename Derived>
auto state_feedback(const Eigen::MatrixBase<Derived>& K) {
  return StateFeedback<Derived::RowsAtCompileTime, Derived::ColsAtCompileTime>(K);
}

}  // namespace tfc
