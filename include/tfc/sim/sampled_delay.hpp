#pragma once
/// \file
/// A transport delay as a block: its input u (m values) sampled every `period`, and its
/// output the sample taken `samples` periods before, held: y(t) = u(t_k - samples period)
/// on [t_k, t_k + period). The delay it realises lies in [samples period, (samples + 1)
/// period): samples + 1/2 periods on average. Before the start the input is taken to have
/// been `history`. The samples are its discrete states, in a ring (a tick writes one and
/// moves the ring's head: no copy of the others), so every engine that runs sampled blocks
/// runs it: the exact engine too (its output is constant between ticks).

#include <algorithm>
#include <optional>
#include <vector>

#include "tfc/core/error.hpp"
#include "tfc/sim/block.hpp"

namespace tfc::sim {

class SampledDelay final : public Block {
 public:
  SampledDelay(Eigen::Index size, double period, int samples, std::vector<double> history)
      : m_(size), period_(period), samples_(samples), history_(std::move(history)) {
    if (!(period > 0) || samples < 1)
      throw InputError(ErrorCode::invalid_argument,
                       tfc::detail::concat("sampled delay: needs a period > 0 and samples >= 1, not ", period, " and ", samples));
    if (Eigen::Index(history_.size()) != m_)
      throw InputError(ErrorCode::dimension_mismatch,
                       tfc::detail::concat("sampled delay: a history of ", history_.size(), " values for ", m_));
  }

  std::vector<PortInfo> input_ports() const override { return {{"u", m_}}; }
  std::vector<PortInfo> output_ports() const override { return {{"y", m_}}; }
  bool feeds_through() const override { return false; }
  /// The head, then samples + 1 slots: after a tick, the last samples + 1 samples.
  Eigen::Index discrete_size() const override { return 1 + slots() * m_; }
  double period() const override { return period_; }

  void initial_state(double* /*x*/, double* xd) const override {
    xd[0] = 0;
    for (Eigen::Index k = 0; k < slots(); ++k) std::copy(history_.begin(), history_.end(), xd + 1 + k * m_);
  }
  /// The oldest sample (at the head).
  void output(const BlockContext& c, double* y) const override {
    const double* oldest = c.xd + 1 + Eigen::Index(c.xd[0]) * m_;
    std::copy(oldest, oldest + m_, y);
  }
  /// The new sample over the oldest; the head moves to the next oldest.
  void sample(const BlockContext& c, double* xd) override {
    if (!ticks_at(c.t)) return;
    const auto head = Eigen::Index(xd[0]);
    std::copy(c.u[0], c.u[0] + m_, xd + 1 + head * m_);
    xd[0] = double((head + 1) % slots());
  }
  void update(const BlockContext& c, double* next) const override {  // as sample(), for a caller that asks
    std::copy(c.xd, c.xd + discrete_size(), next);
    const auto head = Eigen::Index(next[0]);
    std::copy(c.u[0], c.u[0] + m_, next + 1 + head * m_);
    next[0] = double((head + 1) % slots());
  }
  /// y = the held sample: a constant between ticks.
  std::optional<LinearModel> linear() const override {
    return LinearModel{Eigen::MatrixXd(0, 0), Eigen::MatrixXd(0, m_), Eigen::MatrixXd(m_, 0), Eigen::MatrixXd::Zero(m_, m_)};
  }

 private:
  Eigen::Index slots() const { return samples_ + 1; }
  Eigen::Index m_;
  double period_;
  int samples_;
  std::vector<double> history_;
};

}  // namespace tfc::sim
