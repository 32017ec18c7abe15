#pragma once
/// \file
/// The unscented Kalman filter (Julier and Uhlmann; the scaled form of Wan and van der
/// Merwe, "The unscented Kalman filter for nonlinear estimation", 2000) as a block with a
/// period, on a discrete model given as functions: x[k+1] = f(x[k], u[k]) + G w[k] over one
/// period (QN: w's per-step covariance), y = h(x, u) + v. No Jacobian: 2n + 1 sigma points
/// x_hat +- columns of sqrt((n + lambda) P) (Cholesky), lambda = alpha^2 (n + kappa) - n,
/// carried through f and h and averaged with the weights W0m = lambda / (n + lambda),
/// W0c = W0m + 1 - alpha^2 + beta, Wi = 1 / (2 (n + lambda)). On a linear model the
/// transform is exact and the filter is the Kalman filter to rounding (test). Angle rows
/// average and subtract on the circle. The defaults alpha = 1, beta = 2, kappa = 0 keep every
/// weight of order one; a small alpha (1e-3, common in the literature) pulls the points in
/// and makes W0 large and negative.

#include <functional>

#include "tfc/estimation/kalman_filter.hpp"

namespace tfc {

struct UnscentedModel {
  Eigen::Index states = 0, inputs = 0, measurements = 0;
  /// x[k+1] from x[k] and the input held over the period.
  std::function<Eigen::VectorXd(const Eigen::VectorXd& x, const Eigen::VectorXd& u)> step;
  /// The measurements, all rows.
  std::function<Eigen::VectorXd(const Eigen::VectorXd& x, const Eigen::VectorXd& u)> measure;
};

struct UnscentedOptions {
  double alpha = 1, beta = 2, kappa = 0;
};

class UnscentedKalmanFilter final : public detail::KalmanFilterBase {
 public:
  UnscentedKalmanFilter(UnscentedModel model, FilterSpec spec, UnscentedOptions options = {})
      : KalmanFilterBase("tfc::UnscentedKalmanFilter", model.states, model.inputs, model.measurements, std::move(spec)),
        model_(std::move(model)) {
    if (n_ < 1 || !model_.step || !model_.measure)
      throw InputError(ErrorCode::invalid_argument, "tfc::UnscentedKalmanFilter: the model needs states, a step and a measure");
    const double n = double(n_);
    if (!(options.alpha > 0) || !(n + options.kappa > 0))
      throw InputError(ErrorCode::invalid_argument,
                       detail::concat("tfc::UnscentedKalmanFilter: needs alpha > 0 and n + kappa > 0, got ", options.alpha,
                                      " and ", n + options.kappa));
    lambda_ = options.alpha * options.alpha * (n + options.kappa) - n;
    wm_ = Eigen::VectorXd::Constant(2 * n_ + 1, 1 / (2 * (n + lambda_)));
    wc_ = wm_;
    wm_(0) = lambda_ / (n + lambda_);
    wc_(0) = wm_(0) + 1 - options.alpha * options.alpha + options.beta;
    const Eigen::VectorXd u0 = Eigen::VectorXd::Zero(m_);
    if (model_.step(spec_.x0, u0).size() != n_ || model_.measure(spec_.x0, u0).size() != p_)
      throw InputError(ErrorCode::dimension_mismatch,
                       detail::concat("tfc::UnscentedKalmanFilter: step must give ", n_, " values and measure ", p_));
  }

 private:
  /// The sigma points of (x, P), one a column.
  Eigen::MatrixXd sigma_points(const Eigen::VectorXd& x, const Eigen::MatrixXd& P, double t) const {
    const Eigen::LLT<Eigen::MatrixXd> llt((n_ + lambda_) * P);
    if (llt.info() != Eigen::Success)
      throw SolverError(ErrorCode::solver_failure, detail::concat(who_, ": P is not positive definite at t = ", t));
    const Eigen::MatrixXd L = llt.matrixL();
    Eigen::MatrixXd X(n_, 2 * n_ + 1);
    X.col(0) = x;
    for (Eigen::Index i = 0; i < n_; ++i) X.col(1 + i) = x + L.col(i), X.col(1 + n_ + i) = x - L.col(i);
    return X;
  }

  void predict(Eigen::VectorXd& x, Eigen::MatrixXd& P, const Eigen::VectorXd& u, double t, double /*dt*/) const override {
    Eigen::MatrixXd X = sigma_points(x, P, t);
    for (Eigen::Index i = 0; i < X.cols(); ++i) X.col(i) = model_.step(X.col(i), u);
    x = X * wm_;
    const Eigen::MatrixXd D = X.colwise() - x;
    P = D * wc_.asDiagonal() * D.transpose() + G_QN_Gt_;
    P = (P + P.transpose()) / 2;
  }
  void measure(const Eigen::VectorXd& x, const Eigen::VectorXd& u, double /*t*/, Eigen::VectorXd& z, Eigen::MatrixXd& H) const override {
    z = model_.measure(x, u);
    H.resize(0, 0);  // not used: correct() is the unscented one
  }
  double correct(Eigen::VectorXd& x, Eigen::MatrixXd& P, const Eigen::VectorXd& u, double t, const std::vector<Eigen::Index>& rows,
                 const Eigen::VectorXd& z, const Eigen::MatrixXd& R) const override {
    const Eigen::MatrixXd X = sigma_points(x, P, t);
    const auto k = Eigen::Index(rows.size());
    Eigen::MatrixXd Z(k, X.cols());
    for (Eigen::Index i = 0; i < X.cols(); ++i) {
      const Eigen::VectorXd all = model_.measure(X.col(i), u);
      for (Eigen::Index r = 0; r < k; ++r) Z(r, i) = all(rows[std::size_t(r)]);
    }
    // The mean and the spreads, an angle row's on the circle about the centre point's.
    Eigen::MatrixXd dZ = Z.colwise() - Eigen::VectorXd(Z.col(0));
    for (Eigen::Index r = 0; r < k; ++r)
      if (is_angle(rows[std::size_t(r)]))
        for (Eigen::Index i = 0; i < Z.cols(); ++i) dZ(r, i) = wrap_angle(dZ(r, i));
    const Eigen::VectorXd offset = dZ * wm_;
    dZ = dZ.colwise() - offset;
    Eigen::VectorXd nu = z - Z.col(0) - offset;
    for (Eigen::Index r = 0; r < k; ++r)
      if (is_angle(rows[std::size_t(r)])) nu(r) = wrap_angle(nu(r));
    const Eigen::MatrixXd dX = X.colwise() - x;
    const Eigen::LLT<Eigen::MatrixXd> S(dZ * wc_.asDiagonal() * dZ.transpose() + R);
    if (S.info() != Eigen::Success)
      throw SolverError(ErrorCode::solver_failure, detail::concat(who_, ": the innovation's covariance at t = ", t, " is not positive definite"));
    const Eigen::MatrixXd Pxz = dX * wc_.asDiagonal() * dZ.transpose();
    const Eigen::MatrixXd K = S.solve(Pxz.transpose()).transpose();
    x += K * nu;
    P -= K * Pxz.transpose();  // K S K^T = Pxz K^T
    P = (P + P.transpose()) / 2;
    return nu.dot(S.solve(nu));
  }

  UnscentedModel model_;
  double lambda_ = 0;
  Eigen::VectorXd wm_, wc_;
};

}  // namespace tfc
