#pragma once
/// \file
/// The extended Kalman filter as a block with a period, on a model that is itself a block:
/// its derivatives are x' = f(x, u) (+ G w), its first output port gives the measurements
/// h(x, u) (a StateSpace's "y"). The Jacobians are the model's own (Block::linearisation: a model block's exact
/// ones, or a user's), or central differences of its derivatives and outputs where it has
/// none or where `Jacobians::differences` asks (tfc/sim/linearise.hpp).
///
/// The prediction over a period T is the local linearisation (Ozaki's), exact on a linear
/// model: with F = df/dx at x_k and the input held,
///   exp([F f(x_k, u); 0 0] T) = [Phi d; 0 1],  x_k+1 = x_k + d,
///   P_k+1 = Phi P_k Phi^T + Qd(F),  Qd by Van Loan's integral,
/// so on a linear model the filter is the Kalman filter (tfc/estimation/kalman_filter.hpp)
/// to rounding. The update is the Kalman filter's, with H = dh/dx at the prediction.

#include <memory>
#include <type_traits>

#include "tfc/estimation/kalman_filter.hpp"
#include "tfc/sim/linearise.hpp"

namespace tfc {

enum class Jacobians { own, differences };

class ExtendedKalmanFilter final : public detail::KalmanFilterBase {
 public:
  /// The model: a block with states, at most one input port (u), no discrete states, and
  /// the measurements as its first output port.
  /// Refuses a linearisation at x0 that is not detectable, naming the mode.
  template <typename B, typename = std::enable_if_t<std::is_base_of_v<sim::Block, std::decay_t<B>>>>
  ExtendedKalmanFilter(B&& model, FilterSpec spec, Jacobians jacobians = Jacobians::own)
      : ExtendedKalmanFilter(std::shared_ptr<const sim::Block>(new std::decay_t<B>(std::forward<B>(model))), std::move(spec),
                             jacobians) {}

  ExtendedKalmanFilter(std::shared_ptr<const sim::Block> model, FilterSpec spec, Jacobians jacobians = Jacobians::own)
      : KalmanFilterBase("tfc::ExtendedKalmanFilter", checked(model)->state_size(), total_size(model->input_ports()),
                         checked(model)->output_ports().front().size, std::move(spec)),
        model_(std::move(model)),
        jacobians_(jacobians) {
    const auto L = linearise_at(spec_.x0, m_ > 0 ? Eigen::VectorXd::Zero(m_) : Eigen::VectorXd(), 0);
    detail::require_detectable(Eigen::MatrixXd(sample_hold(L.A, Eigen::MatrixXd(n_, 0), spec_.period).Phi),
                               Eigen::MatrixXd(L.C.topRows(p_)), true,
                               "tfc::ExtendedKalmanFilter (linearised at x0)");
  }

  const sim::Block& model() const { return *model_; }

 private:
  static const sim::Block* checked(const std::shared_ptr<const sim::Block>& model) {
    const auto refuse = [](const std::string& why) {
      throw InputError(ErrorCode::invalid_argument, "tfc::ExtendedKalmanFilter: the model " + why);
    };
    if (!model) refuse("is missing");
    if (model->state_size() < 1) refuse("has no states");
    if (model->input_ports().size() > 1) refuse("has more than one input port (u)");
    if (model->discrete_size() > 0) refuse("has discrete states");
    if (model->output_ports().empty() || model->output_ports().front().size < 1) refuse("has no outputs (the measurements)");
    return model.get();
  }
  sim::OperatingPoint point(const Eigen::VectorXd& x, const Eigen::VectorXd& u, double t) const {
    return {t, x, Eigen::VectorXd(), u};
  }
  sim::LinearModel linearise_at(const Eigen::VectorXd& x, const Eigen::VectorXd& u, double t) const {
    const auto p = point(x, u, t);
    return jacobians_ == Jacobians::own ? sim::linearise(*model_, p) : sim::difference_linearisation(*model_, p);
  }

  void predict(Eigen::VectorXd& x, Eigen::MatrixXd& P, const Eigen::VectorXd& u, double t, double dt) const override {
    const double t0 = t - dt;
    const auto L = linearise_at(x, u, t0);
    Eigen::VectorXd f(n_);
    const auto p = point(x, u, t0);
    sim::at_point(*model_, p, [&](const sim::BlockContext& c) {
      model_->derivatives(c, f.data());
      return 0;
    });
    const auto step = sample_hold(L.A, f, dt);  // exp([F f; 0 0] dt) = [Phi d; 0 1]
    x += step.Gamma;
    P = step.Phi * P * step.Phi.transpose() + sampled_noise(L.A, G_QN_Gt_, dt);
    P = (P + P.transpose()) / 2;
  }
  void measure(const Eigen::VectorXd& x, const Eigen::VectorXd& u, double t, Eigen::VectorXd& z, Eigen::MatrixXd& H) const override {
    Eigen::VectorXd all(total_size(model_->output_ports()));
    const auto p = point(x, u, t);
    sim::at_point(*model_, p, [&](const sim::BlockContext& c) {
      model_->output(c, all.data());
      return 0;
    });
    z = all.head(p_);
    H = linearise_at(x, u, t).C.topRows(p_);
  }

  std::shared_ptr<const sim::Block> model_;
  Jacobians jacobians_;
};

}  // namespace tfc
