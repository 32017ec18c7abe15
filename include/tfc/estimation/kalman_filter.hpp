#pragma once
/// \file
/// The discrete Kalman filter as a block with a period, on a continuous (or discrete)
/// linear model x' = A x + B u + G w, y = C x + D u + v, sampled exactly every period
/// (tfc/linalg/discretise.hpp: the input held, the white noise of intensity QN by Van
/// Loan's integral). At each tick it predicts over the period just ended, with the input
/// held over it, then takes the measurements delivered since its last tick:
///   S = H P H^T + R,  K = P H^T S^-1,  x += K nu,
///   P = (I - K H) P (I - K H)^T + K R K^T  (Joseph's form: symmetric and positive
///   semidefinite in rounding, whatever the gain).
/// Time-varying by default; `steady_state` keeps P at the DARE's (tfc::dlqe) and the gain
/// fixed, and predicts alone at a tick where some measurement is missing.
///
/// The measurements come in groups, one per sensor (tfc/estimation/sensor.hpp): a group
/// "gps" of 2 rows has the input ports "gps" and "gps_taken" (the time the reading was
/// taken); a group is used once per new reading, so sensors of any rate and with dropouts
/// feed one filter. Angle rows wrap their innovation to (-pi, pi].
/// Ports: "u" (where the model has inputs), the groups'; outputs "x_hat", "P" (its n^2 entries),
/// "nis" (the innovation's normalised square at the last update, 0 if none) and "nis_dof"
/// (the rows it had). The outputs are held between ticks, so the exact engine runs a loop
/// of plant, sensors, filter and law where the plant is linear.
/// The extended filter (tfc/estimation/extended_kalman_filter.hpp) shares all but the
/// model.

#include <Eigen/Cholesky>
#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <limits>
#include <optional>
#include <string>
#include <vector>

#include "tfc/control/lqe.hpp"
#include "tfc/core/angles.hpp"
#include "tfc/core/checks.hpp"
#include "tfc/linalg/discretise.hpp"
#include "tfc/sim/block.hpp"

namespace tfc {

struct MeasurementGroup {
  std::string name = "y";
  Eigen::Index size = 0;
};

/// What every filter is told besides its model.
struct FilterSpec {
  double period = 0;                        ///< [s], > 0
  Eigen::MatrixXd G;                        ///< where w enters, states x noises (empty: the identity)
  Eigen::MatrixXd QN;                       ///< w's intensity (a continuous model) or per-step covariance (a discrete one)
  Eigen::MatrixXd RN;                       ///< v's covariance per sample, measurement rows squared
  Eigen::VectorXd x0;                       ///< the initial estimate
  Eigen::MatrixXd P0;                       ///< its covariance
  std::vector<MeasurementGroup> groups;     ///< empty: one group "y" of every row
  std::vector<Eigen::Index> angle_rows;     ///< measurement rows that are angles
};

namespace detail {

/// The steady-state filter's: P before and after an update, the gain, S^-1.
struct SteadyGain {
  Eigen::MatrixXd P_prior, P_posterior, K, S_inverse;
};

/// The filter's frame: ports, states, the tick (predict, then update with what is new);
/// the model's part is predict() and measure().
class KalmanFilterBase : public sim::Block {
 public:
  std::vector<sim::PortInfo> input_ports() const override {
    std::vector<sim::PortInfo> ports;
    if (m_ > 0) ports.push_back({"u", m_});
    for (const auto& g : spec_.groups) ports.push_back({g.name, g.size}), ports.push_back({g.name + "_taken", 1});
    return ports;
  }
  std::vector<sim::PortInfo> output_ports() const override { return {{"x_hat", n_}, {"P", n_ * n_}, {"nis", 1}, {"nis_dof", 1}}; }
  bool feeds_through() const override { return false; }
  double period() const override { return spec_.period; }
  /// x_hat, P, nis, nis_dof, the last tick's time, each group's last reading's time.
  Eigen::Index discrete_size() const override { return n_ + n_ * n_ + 3 + Eigen::Index(spec_.groups.size()); }
  void initial_state(double* /*x*/, double* xd) const override {
    Eigen::Map<Eigen::VectorXd>(xd, n_) = spec_.x0;
    Eigen::Map<Eigen::MatrixXd>(xd + n_, n_, n_) = spec_.P0;
    const auto none = -std::numeric_limits<double>::infinity();
    std::fill(xd + n_ + n_ * n_, xd + discrete_size(), none);
    xd[n_ + n_ * n_] = xd[n_ + n_ * n_ + 1] = 0;
  }
  void output(const sim::BlockContext& c, double* y) const override { std::copy_n(c.xd, n_ + n_ * n_ + 2, y); }
  void update(const sim::BlockContext& c, double* next) const override;
  std::optional<sim::LinearModel> linear() const override {
    const Eigen::Index in = total_size(input_ports()), out = n_ + n_ * n_ + 2;
    return sim::LinearModel{Eigen::MatrixXd(0, 0), Eigen::MatrixXd(0, in), Eigen::MatrixXd(out, 0), Eigen::MatrixXd::Zero(out, in)};
  }

  Eigen::Index state_count() const { return n_; }
  const FilterSpec& spec() const { return spec_; }

 protected:
  KalmanFilterBase(std::string who, Eigen::Index n, Eigen::Index m, Eigen::Index p, FilterSpec spec)
      : who_(std::move(who)), n_(n), m_(m), p_(p), spec_(std::move(spec)) {
    auto& s = spec_;
    if (!(s.period > 0) || !std::isfinite(s.period))
      throw InputError(ErrorCode::invalid_argument, concat(who_, ": the period must be > 0 s, got ", s.period));
    if (s.G.size() == 0 && s.QN.rows() == n) s.G = Eigen::MatrixXd::Identity(n, n);
    const auto shape_of = [&](const char* name, const Eigen::MatrixXd& M, Eigen::Index r, Eigen::Index c, const char* why) {
      if (M.rows() != r || M.cols() != c)
        throw InputError(ErrorCode::dimension_mismatch,
                         concat(who_, ": ", name, " is ", shape(M.rows(), M.cols()), " but must be ", shape(r, c), " (", why, ")"));
    };
    shape_of("G", s.G, n, s.G.cols(), "one row per state");
    shape_of("QN", s.QN, s.G.cols(), s.G.cols(), "G's columns squared");
    shape_of("RN", s.RN, p, p, "the measurement rows squared");
    shape_of("x0", s.x0, n, 1, "one per state");
    shape_of("P0", s.P0, n, n, "states squared");
    try {
      require_finite("G", s.G, "QN", s.QN, "RN", s.RN, "x0", s.x0, "P0", s.P0);
      require_psd("QN", s.QN);
      require_spd("RN", s.RN);
      require_psd("P0", s.P0);
    } catch (const InputError& e) {
      throw InputError(e.code(), concat(who_, ": ", e.what()));
    }
    if (s.groups.empty()) s.groups.push_back({"y", p});
    Eigen::Index rows = 0;
    for (const auto& g : s.groups) {
      if (g.size < 1) throw InputError(ErrorCode::invalid_argument, concat(who_, ": the group '", g.name, "' has no rows"));
      rows += g.size;
    }
    if (rows != p)
      throw InputError(ErrorCode::dimension_mismatch,
                       concat(who_, ": the groups have ", rows, " rows, the model's measurements ", p));
    for (const auto r : s.angle_rows)
      if (r < 0 || r >= p) throw InputError(ErrorCode::invalid_argument, concat(who_, ": the angle row ", r, " is not among the ", p, " rows"));
    G_QN_Gt_ = s.G * s.QN * s.G.transpose();
  }

  /// x and P from the last tick to dt later, the input u held over it.
  virtual void predict(Eigen::VectorXd& x, Eigen::MatrixXd& P, const Eigen::VectorXd& u, double t, double dt) const = 0;
  /// The predicted measurement at x (all p rows) and its Jacobian.
  virtual void measure(const Eigen::VectorXd& x, const Eigen::VectorXd& u, double t, Eigen::VectorXd& z, Eigen::MatrixXd& H) const = 0;
  /// The steady-state filter's fixed gain and covariances: none (the time-varying filter).
  virtual const SteadyGain* steady() const { return nullptr; }
  /// The update with the readings z of the measurement rows `rows` (R their covariance):
  /// x and P corrected; returns the NIS. By default the Kalman filter's on measure()'s
  /// Jacobian, in Joseph's form (the steady-state filter: its fixed gain).
  virtual double correct(Eigen::VectorXd& x, Eigen::MatrixXd& P, const Eigen::VectorXd& u, double t,
                         const std::vector<Eigen::Index>& rows, const Eigen::VectorXd& z, const Eigen::MatrixXd& R) const;
  bool is_angle(Eigen::Index row) const;

  std::string who_;
  Eigen::Index n_, m_, p_;
  FilterSpec spec_;
  Eigen::MatrixXd G_QN_Gt_;
};

inline void KalmanFilterBase::update(const sim::BlockContext& c, double* next) const {
  std::copy_n(c.xd, discrete_size(), next);
  Eigen::VectorXd x = Eigen::Map<const Eigen::VectorXd>(c.xd, n_);
  Eigen::MatrixXd P = Eigen::Map<const Eigen::MatrixXd>(c.xd + n_, n_, n_);
  double* last_tick = next + n_ + n_ * n_ + 2;
  double* last_taken = last_tick + 1;
  Eigen::VectorXd u = m_ > 0 ? Eigen::VectorXd(Eigen::Map<const Eigen::VectorXd>(c.u[0], m_)) : Eigen::VectorXd();
  const SteadyGain* ss = steady();
  if (std::isfinite(*last_tick)) {
    predict(x, P, u, c.t, c.t - *last_tick);
    if (ss) P = ss->P_prior;
  }
  *last_tick = c.t;
  // The rows of the groups with a reading new to the filter.
  std::vector<Eigen::Index> rows;
  std::vector<double> readings;
  Eigen::Index row = 0;
  const int first_group = m_ > 0 ? 1 : 0;
  for (std::size_t g = 0; g < spec_.groups.size(); ++g) {
    const Eigen::Index size = spec_.groups[g].size;
    const double taken = c.u[first_group + 2 * int(g) + 1][0];
    if (taken > last_taken[g]) {
      last_taken[g] = taken;
      for (Eigen::Index i = 0; i < size; ++i) rows.push_back(row + i), readings.push_back(c.u[first_group + 2 * int(g)][i]);
    }
    row += size;
  }
  double nis = 0;
  if (ss && Eigen::Index(rows.size()) < p_) rows.clear();  // the fixed gain needs every row
  if (!rows.empty()) {
    const auto k = Eigen::Index(rows.size());
    Eigen::VectorXd z(k);
    Eigen::MatrixXd R(k, k);
    for (Eigen::Index i = 0; i < k; ++i) {
      z(i) = readings[std::size_t(i)];
      for (Eigen::Index j = 0; j < k; ++j) R(i, j) = spec_.RN(rows[std::size_t(i)], rows[std::size_t(j)]);
    }
    nis = correct(x, P, u, c.t, rows, z, R);
  }
  Eigen::Map<Eigen::VectorXd>(next, n_) = x;
  Eigen::Map<Eigen::MatrixXd>(next + n_, n_, n_) = P;
  next[n_ + n_ * n_] = nis;
  next[n_ + n_ * n_ + 1] = double(rows.size());
}

inline bool KalmanFilterBase::is_angle(Eigen::Index row) const {
  return std::find(spec_.angle_rows.begin(), spec_.angle_rows.end(), row) != spec_.angle_rows.end();
}

inline double KalmanFilterBase::correct(Eigen::VectorXd& x, Eigen::MatrixXd& P, const Eigen::VectorXd& u, double t,
                                        const std::vector<Eigen::Index>& rows, const Eigen::VectorXd& z,
                                        const Eigen::MatrixXd& R) const {
  Eigen::VectorXd predicted;
  Eigen::MatrixXd H;
  measure(x, u, t, predicted, H);
  const auto k = Eigen::Index(rows.size());
  Eigen::VectorXd nu(k);
  Eigen::MatrixXd Hs(k, n_);
  for (Eigen::Index i = 0; i < k; ++i) {
    const Eigen::Index row = rows[std::size_t(i)];
    nu(i) = z(i) - predicted(row);
    if (is_angle(row)) nu(i) = wrap_angle(nu(i));
    Hs.row(i) = H.row(row);
  }
  if (const SteadyGain* ss = steady()) {
    x += ss->K * nu;
    P = ss->P_posterior;
    return nu.dot(ss->S_inverse * nu);
  }
  const Eigen::MatrixXd PHt = P * Hs.transpose();
  const Eigen::LLT<Eigen::MatrixXd> S(Hs * PHt + R);
  if (S.info() != Eigen::Success)
    throw SolverError(ErrorCode::solver_failure, concat(who_, ": the innovation's covariance at t = ", t, " is not positive definite"));
  const Eigen::MatrixXd K = S.solve(PHt.transpose()).transpose();
  x += K * nu;
  const Eigen::MatrixXd I_KH = Eigen::MatrixXd::Identity(n_, n_) - K * Hs;
  P = I_KH * P * I_KH.transpose() + K * R * K.transpose();
  P = (P + P.transpose()) / 2;
  return nu.dot(S.solve(nu));
}

}  // namespace detail

/// The linear model the filter runs: continuous (sampled exactly at the filter's period)
/// or discrete (x[k+1] = A x[k] + B u[k] + G w[k], at the filter's period, QN w's per-step
/// covariance).
struct KalmanModel {
  Eigen::MatrixXd A, B, C, D;
  bool discrete = false;
};

class KalmanFilter final : public detail::KalmanFilterBase {
 public:
  /// Refuses an undetectable (Phi, C), naming the mode no measurement sees; a model, noise or
  /// start whose sizes or covariances are wrong, naming the matrix.
  KalmanFilter(KalmanModel model, FilterSpec spec, bool steady_state = false)
      : KalmanFilterBase("tfc::KalmanFilter", model.A.rows(), model.B.cols(), model.C.rows(), std::move(spec)),
        C_(std::move(model.C)), D_(std::move(model.D)) {
    const Eigen::Index n = n_;
    detail::require_shape("A", model.A, n, n, "A must be square");
    detail::require_shape("B", model.B, n, m_, "B needs one row per state");
    detail::require_shape("C", C_, p_, n, "C needs one column per state");
    if (D_.size() == 0) D_ = Eigen::MatrixXd::Zero(p_, m_);
    detail::require_shape("D", D_, p_, m_, "D is measurements x inputs");
    detail::require_finite("A", model.A, "B", model.B, "C", C_, "D", D_);
    if (model.discrete) {
      Phi_ = model.A, Gamma_ = model.B, Qd_ = G_QN_Gt_;
    } else {
      auto sampled = sample_hold(model.A, model.B, spec_.period);
      Phi_ = std::move(sampled.Phi), Gamma_ = std::move(sampled.Gamma);
      Qd_ = sampled_noise(model.A, G_QN_Gt_, spec_.period);
    }
    detail::require_detectable(Phi_, C_, true, who_.c_str());
    if (steady_state) {
      const auto design = dlqe(Phi_, Eigen::MatrixXd::Identity(n, n), C_, Qd_, spec_.RN);
      detail::SteadyGain s;
      s.P_prior = design.P;
      const Eigen::MatrixXd S = C_ * design.P * C_.transpose() + spec_.RN;
      s.S_inverse = S.llt().solve(Eigen::MatrixXd::Identity(p_, p_));
      s.K = design.P * C_.transpose() * s.S_inverse;
      const Eigen::MatrixXd I_KC = Eigen::MatrixXd::Identity(n, n) - s.K * C_;
      s.P_posterior = I_KC * design.P * I_KC.transpose() + s.K * spec_.RN * s.K.transpose();
      steady_ = std::move(s);
    }
  }

  const Eigen::MatrixXd& Phi() const { return Phi_; }
  const Eigen::MatrixXd& Gamma() const { return Gamma_; }
  /// The process noise's covariance over a period.
  const Eigen::MatrixXd& Qd() const { return Qd_; }
  /// The steady-state gain (filter form), where the filter was made with it.
  const detail::SteadyGain* steady_gain() const { return steady(); }

 private:
  void predict(Eigen::VectorXd& x, Eigen::MatrixXd& P, const Eigen::VectorXd& u, double /*t*/, double dt) const override {
    if (std::abs(dt - spec_.period) > 1e-9 * spec_.period)
      throw SolverError(ErrorCode::solver_failure, detail::concat(who_, ": a tick ", dt, " s after the last, not one period"));
    x = Phi_ * x;
    if (m_ > 0) x += Gamma_ * u;
    P = Phi_ * P * Phi_.transpose() + Qd_;
    P = (P + P.transpose()) / 2;
  }
  void measure(const Eigen::VectorXd& x, const Eigen::VectorXd& u, double /*t*/, Eigen::VectorXd& z, Eigen::MatrixXd& H) const override {
    z = C_ * x;
    if (m_ > 0) z += D_ * u;
    H = C_;
  }
  const detail::SteadyGain* steady() const override { return steady_ ? &*steady_ : nullptr; }

  Eigen::MatrixXd C_, D_, Phi_, Gamma_, Qd_;
  std::optional<detail::SteadyGain> steady_;
};

}  // namespace tfc
