#pragma once
/// \file
/// Band-limited white noise as a block, as Simulink's block of that name: a Gaussian
/// sample held over each period h, of covariance W / h, approximates white noise of
/// intensity W (E[w(t) w(s)^T] = W delta(t - s)) for dynamics slow beside h. Its samples
/// are counter-based (sim::counter_normal of the seed, the component and the tick), so a
/// run is reproducible from its seed on every engine. The output is held between ticks: a
/// constant there, so the exact engine runs a plant it drives.

#include <Eigen/Cholesky>
#include <cmath>
#include <cstdint>
#include <optional>

#include "tfc/core/checks.hpp"
#include "tfc/sim/block.hpp"
#include "tfc/sim/random.hpp"

namespace tfc::sim {

class WhiteNoise final : public Block {
 public:
  /// W: the intensity (positive semidefinite); h: the period [s], > 0.
  WhiteNoise(const Eigen::MatrixXd& W, double period, std::uint64_t seed) : period_(period), seed_(seed) {
    tfc::detail::require_finite("W", W);
    tfc::detail::require_shape("W", W, W.rows(), W.rows(), "the noise's intensity is square");
    tfc::detail::require_psd("white noise: W", W);
    if (!(period > 0) || !std::isfinite(period))
      throw InputError(ErrorCode::invalid_argument, tfc::detail::concat("white noise: the period must be > 0, got ", period));
    // A square root of W / h that a semidefinite W has too: L D^1/2 of the pivoted LDL^T.
    const Eigen::LDLT<Eigen::MatrixXd> ldlt(W / period);
    const Eigen::VectorXd d = ldlt.vectorD().cwiseMax(0).cwiseSqrt();
    const Eigen::MatrixXd L = ldlt.matrixL();
    root_ = ldlt.transpositionsP().transpose() * (L * d.asDiagonal());
  }

  std::vector<PortInfo> output_ports() const override { return {{"w", root_.rows()}}; }
  bool feeds_through() const override { return false; }
  Eigen::Index discrete_size() const override { return root_.rows(); }
  double period() const override { return period_; }
  void output(const BlockContext& c, double* y) const override { std::copy_n(c.xd, root_.rows(), y); }
  void update(const BlockContext& c, double* next) const override {
    const auto k = std::int64_t(std::llround(c.t / period_));
    Eigen::VectorXd z(root_.rows());
    for (Eigen::Index i = 0; i < z.size(); ++i) z(i) = counter_normal(seed_, std::uint64_t(i), k);
    Eigen::Map<Eigen::VectorXd>(next, z.size()) = root_ * z;
  }
  std::optional<LinearModel> linear() const override {
    return LinearModel{Eigen::MatrixXd(0, 0), Eigen::MatrixXd(0, 0), Eigen::MatrixXd(root_.rows(), 0),
                       Eigen::MatrixXd(root_.rows(), 0)};
  }

 private:
  Eigen::MatrixXd root_;  ///< root_ root_^T = W / h
  double period_;
  std::uint64_t seed_;
};

}  // namespace tfc::sim
