#pragma once
/// \file
/// A piecewise-constant signal (tfc/sim/signals.hpp: steps, pulses, stairs) as a block:
/// no input, output port "y"; its changes are the block's scheduled events, and it is
/// linear (its output a constant between them), so it feeds a reference or a
/// disturbance into a diagram that still runs on the exact engine.

#include <utility>

#include "tfc/sim/block.hpp"

namespace tfc::sim {

class SignalSource final : public Block {
 public:
  explicit SignalSource(SignalPtr signal) : signal_(std::move(signal)) {
    if (!signal_) throw InputError(ErrorCode::invalid_argument, "signal source: no signal");
  }
  std::vector<PortInfo> output_ports() const override { return {{"y", 1}}; }
  bool feeds_through() const override { return false; }
  void output(const BlockContext& c, double* y) const override { y[0] = signal_->value(c.t); }
  double next_event(double t) const override { return signal_->next_change(t); }
  std::optional<LinearModel> linear() const override {
    return LinearModel{Eigen::MatrixXd(0, 0), Eigen::MatrixXd(0, 0), Eigen::MatrixXd(1, 0), Eigen::MatrixXd(1, 0)};
  }

 private:
  SignalPtr signal_;
};

}  // namespace tfc::sim
