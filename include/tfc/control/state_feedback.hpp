#pragma once
/// \file
/// The state feedback u = -K x as a block (tfc/sim/block.hpp): input port "x", output
/// port "u", K of any shape (an LQR's, tfc::lqr, or a pole placement's), declared linear;
/// and its sampled form, u_k = -K x(t_k) held over a period (a discrete LQR's, tfc::dlqr).

#include <cmath>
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

/// The sampled state feedback u_k = -K x(t_k), held between the samples (a zero-order
/// hold): discrete states u, ticks every `period` s; K from tfc::dlqr on the plant
/// discretised at that period. Input port "x", output port "u"; linear between its ticks
/// (its output is its discrete state), so a loop of it on a StateSpace runs on the exact
/// engine. Its first sample is the one at t = 0 (BlockSystem samples at the start).
template <int Nu, int Nx>
class SampledStateFeedback final : public sim::Block {
 public:
  SampledStateFeedback(Matrix<double, Nu, Nx> K, double period) : K_(std::move(K)), period_(period) {
    detail::require_finite("K", K_);
    if (K_.size() == 0) throw InputError(ErrorCode::dimension_mismatch, "sampled state feedback: K is empty");
    if (!(period > 0) || !std::isfinite(period))
      throw InputError(ErrorCode::invalid_argument, detail::concat("sampled state feedback: the period must be > 0, got ", period));
  }
  const Matrix<double, Nu, Nx>& gain() const { return K_; }

  std::vector<sim::PortInfo> input_ports() const override { return {{"x", K_.cols()}}; }
  std::vector<sim::PortInfo> output_ports() const override { return {{"u", K_.rows()}}; }
  Eigen::Index discrete_size() const override { return K_.rows(); }
  double period() const override { return period_; }
  bool feeds_through() const override { return false; }
  void output(const sim::BlockContext& c, double* u) const override { std::copy_n(c.xd, K_.rows(), u); }
  void update(const sim::BlockContext& c, double* u) const override {
    Eigen::Map<Vector<double, Nu>>(u, K_.rows()).noalias() = -K_ * Eigen::Map<const Vector<double, Nx>>(c.u[0], K_.cols());
  }
  std::optional<sim::LinearModel> linear() const override {
    return sim::LinearModel{Eigen::MatrixXd(0, 0), Eigen::MatrixXd(0, K_.cols()), Eigen::MatrixXd(K_.rows(), 0),
                            Eigen::MatrixXd::Zero(K_.rows(), K_.cols())};
  }

 private:
  Matrix<double, Nu, Nx> K_;
  double period_;
};

/// u = -K x: state_feedback(lqr(A, B, Q, R).K).
template <typename Derived>
auto state_feedback(const Eigen::MatrixBase<Derived>& K) {
  return StateFeedback<Derived::RowsAtCompileTime, Derived::ColsAtCompileTime>(K);
}

}  // namespace tfc

namespace tfc {
/// u_k = -K x(t_k) every `period` s: sampled_state_feedback(dlqr(Ad, Bd, Q, R).K, T).
template <typename Derived>
auto sampled_state_feedback(const Eigen::MatrixBase<Derived>& K, double period) {
  return SampledStateFeedback<Derived::RowsAtCompileTime, Derived::ColsAtCompileTime>(K, period);
}
}  // namespace tfc
