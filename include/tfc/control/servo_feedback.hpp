#pragma once
/// \file
/// The LQR servo of eq. 3.22-3.23 as blocks, MIMO: integrators of the tracking errors
/// and state feedback, u = -Ki xi - Kx x. Input ports "r" (the p references) and "x" (the
/// plant's n states), output port "u" (m); declared linear, so a loop of it on a
/// StateSpace runs on the exact engine.
///   - ServoFeedback: continuous, xi' = r - C x (gains from tfc::lqr_servo);
///   - SampledServoFeedback: every T s, u[k] = -Ki xi[k] - Kx x(kT) held over the period
///     and xi[k+1] = xi[k] + T (r(kT) - C x(kT)) (gains from tfc::dlqr_servo on the plant
///     discretised at T, tfc::dare underneath).
/// On dynamic matrices: a servo's sizes are the user's, and one instantiation serves all.

#include <cmath>

#include "tfc/core/checks.hpp"
#include "tfc/sim/block.hpp"

namespace tfc {

namespace detail {
/// Ki m x p, Kx m x n, C p x n, checked against each other.
inline void check_servo(const char* who, const Eigen::MatrixXd& Ki, const Eigen::MatrixXd& Kx, const Eigen::MatrixXd& C) {
  require_finite("Ki", Ki, "Kx", Kx, "C", C);
  if (Ki.size() == 0 || Kx.size() == 0 || Ki.rows() != Kx.rows() || C.rows() != Ki.cols() || C.cols() != Kx.cols())
    throw InputError(ErrorCode::dimension_mismatch,
                     concat(who, ": Ki is ", Ki.rows(), " x ", Ki.cols(), ", Kx ", Kx.rows(), " x ", Kx.cols(), " and C ",
                            C.rows(), " x ", C.cols(), "; they must be m x p, m x n and p x n"));
}
}  // namespace detail

class ServoFeedback final : public sim::Block {
 public:
  ServoFeedback(Eigen::MatrixXd Ki, Eigen::MatrixXd Kx, Eigen::MatrixXd C)
      : Ki_(std::move(Ki)), Kx_(std::move(Kx)), C_(std::move(C)) {
    detail::check_servo("servo feedback", Ki_, Kx_, C_);
  }
  std::vector<sim::PortInfo> input_ports() const override { return {{"r", C_.rows()}, {"x", C_.cols()}}; }
  std::vector<sim::PortInfo> output_ports() const override { return {{"u", Ki_.rows()}}; }
  Eigen::Index state_size() const override { return C_.rows(); }
  void output(const sim::BlockContext& c, double* u) const override {
    Eigen::Map<Eigen::VectorXd>(u, Ki_.rows()).noalias() =
        -Ki_ * Eigen::Map<const Eigen::VectorXd>(c.x, Ki_.cols()) - Kx_ * Eigen::Map<const Eigen::VectorXd>(c.u[1], Kx_.cols());
  }
  void derivatives(const sim::BlockContext& c, double* dxi) const override {
    Eigen::Map<Eigen::VectorXd>(dxi, C_.rows()).noalias() =
        Eigen::Map<const Eigen::VectorXd>(c.u[0], C_.rows()) - C_ * Eigen::Map<const Eigen::VectorXd>(c.u[1], C_.cols());
  }
  std::optional<sim::LinearModel> linear() const override {
    const Eigen::Index p = C_.rows(), n = C_.cols(), m = Ki_.rows();
    sim::LinearModel model{Eigen::MatrixXd::Zero(p, p), Eigen::MatrixXd(p, p + n), -Ki_, Eigen::MatrixXd::Zero(m, p + n)};
    model.B << Eigen::MatrixXd::Identity(p, p), -C_;
    model.D.rightCols(n) = -Kx_;
    return model;
  }

 private:
  Eigen::MatrixXd Ki_, Kx_, C_;
};

class SampledServoFeedback final : public sim::Block {
 public:
  SampledServoFeedback(Eigen::MatrixXd Ki, Eigen::MatrixXd Kx, Eigen::MatrixXd C, double period)
      : Ki_(std::move(Ki)), Kx_(std::move(Kx)), C_(std::move(C)), period_(period) {
    detail::check_servo("sampled servo feedback", Ki_, Kx_, C_);
    if (!(period > 0) || !std::isfinite(period))
      throw InputError(ErrorCode::invalid_argument, detail::concat("sampled servo feedback: the period must be > 0, got ", period));
  }
  std::vector<sim::PortInfo> input_ports() const override { return {{"r", C_.rows()}, {"x", C_.cols()}}; }
  std::vector<sim::PortInfo> output_ports() const override { return {{"u", Ki_.rows()}}; }
  /// [xi (p), the held u (m)].
  Eigen::Index discrete_size() const override { return C_.rows() + Ki_.rows(); }
  double period() const override { return period_; }
  bool feeds_through() const override { return false; }
  void output(const sim::BlockContext& c, double* u) const override { std::copy_n(c.xd + C_.rows(), Ki_.rows(), u); }
  void update(const sim::BlockContext& c, double* next) const override {
    const Eigen::Index p = C_.rows();
    const Eigen::Map<const Eigen::VectorXd> xi(c.xd, p), r(c.u[0], p), x(c.u[1], C_.cols());
    Eigen::Map<Eigen::VectorXd>(next + p, Ki_.rows()).noalias() = -Ki_ * xi - Kx_ * x;
    Eigen::Map<Eigen::VectorXd>(next, p).noalias() = xi + period_ * (r - C_ * x);
  }
  /// Its output is its discrete state: a constant between its ticks.
  std::optional<sim::LinearModel> linear() const override {
    const Eigen::Index p = C_.rows(), n = C_.cols(), m = Ki_.rows();
    return sim::LinearModel{Eigen::MatrixXd(0, 0), Eigen::MatrixXd(0, p + n), Eigen::MatrixXd(m, 0),
                            Eigen::MatrixXd::Zero(m, p + n)};
  }

 private:
  Eigen::MatrixXd Ki_, Kx_, C_;
  double period_;
};

/// The continuous servo of a tfc::lqr_servo design for outputs C x.
template <typename Design, typename DC>
ServoFeedback servo_feedback(const Design& design, const Eigen::MatrixBase<DC>& C) {
  return {Eigen::MatrixXd(design.Ki), Eigen::MatrixXd(design.Kx), Eigen::MatrixXd(C)};
}
/// The sampled servo of a tfc::dlqr_servo design at period T for outputs C x.
template <typename Design, typename DC>
SampledServoFeedback sampled_servo_feedback(const Design& design, const Eigen::MatrixBase<DC>& C, double period) {
  return {Eigen::MatrixXd(design.Ki), Eigen::MatrixXd(design.Kx), Eigen::MatrixXd(C), period};
}

}  // namespace tfc
