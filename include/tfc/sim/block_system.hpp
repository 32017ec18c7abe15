#pragma once
/// \file
/// A closed block (a diagram with no inputs left) as a HybridSystem, so that every engine
/// runs it: CVODE BDF or Adams and ARKODE (tfc/sim/simulator.hpp), the exact engine
/// (tfc/sim/exact_simulator.hpp) where every block is linear between its events, with the
/// A the blocks declare. The recorded signals are the block's output ports: a port of one
/// value under its name, a port of n as name_1 ... name_n. The independent parts of a
/// diagram are the Jacobian's diagonal blocks (CvodeOptions::jacobian = block).

#include <memory>
#include <string>
#include <type_traits>
#include <vector>

#include "tfc/sim/diagram.hpp"
#include "tfc/sim/hybrid_system.hpp"

namespace tfc::sim {

class BlockSystem final : public HybridSystem {
 public:
  /// Takes the block (a Diagram, a StateSpace, ...) over; it must have no input ports.
  template <typename B, typename = std::enable_if_t<std::is_base_of_v<Block, std::decay_t<B>>>>
  explicit BlockSystem(B&& block) : BlockSystem(std::unique_ptr<Block>(new std::decay_t<B>(std::forward<B>(block)))) {}

  explicit BlockSystem(std::unique_ptr<Block> block) : block_(std::move(block)) {
    if (!block_) throw InputError(ErrorCode::invalid_argument, "block system: no block");
    const auto inputs = block_->input_ports();
    if (!inputs.empty())
      throw InputError(ErrorCode::invalid_argument,
                       "block system: the block has the input '" + inputs.front().name +
                           "' left open; a system to simulate takes no inputs (connect it to a source)");
    xd_.assign(std::size_t(block_->discrete_size()), 0.0);
    for (const auto& p : block_->output_ports()) {
      if (p.size == 1) names_.push_back(p.name);
      else
        for (Eigen::Index j = 1; j <= p.size; ++j) names_.push_back(p.name + "_" + std::to_string(j));
    }
    const auto* d = dynamic_cast<const Diagram*>(block_.get());
    if (d && std::size_t(d->state_size()) > dense_states) {
      // Too large to compose dense (sim::dense_states): affine when every block is linear;
      // the exact engine reads A through the Jacobian's pattern instead.
      affine_ = true;
      for (std::size_t i = 0; i < d->block_count() && affine_; ++i) affine_ = d->block(i).linear().has_value();
    } else {
      linear_ = block_->linear();
      affine_ = linear_.has_value();
    }
    if (linear_ && linear_->A.rows() != block_->state_size())
      throw InputError(ErrorCode::dimension_mismatch,
                       tfc::detail::concat("block system: the block declares an A of ", linear_->A.rows(),
                                           " rows for ", block_->state_size(), " states"));
    if (d && d->independent_parts().size() > 1) parts_ = d->independent_parts();
  }


  Block& block() { return *block_; }
  const Block& block() const { return *block_; }

  std::size_t state_size() const override { return std::size_t(block_->state_size()); }
  /// The blocks' initial states, then their samples at t = 0 (a sampled law's first).
  void initial_state(double* x) override {
    block_->initial_state(x, xd_.data());
    block_->sample(at(0.0, x), xd_.data());
  }
  void derivatives(double t, const double* x, double* dx) const override { block_->derivatives(at(t, x), dx); }

  int root_count() const override { return block_->root_count(); }
  void roots(double t, const double* x, double* g) const override { block_->roots(at(t, x), g); }
  std::vector<int> root_directions() const override { return block_->root_directions(); }
  int on_roots(double t, double* x, const int* crossed) override {
    return block_->on_roots(at(t, x), x, xd_.data(), crossed);
  }
  double next_scheduled(double t) const override { return block_->next_scheduled(t); }
  int on_scheduled(double t, double* x) override {
    int switches = 0;  // a tick is no switch
    block_->sample(at(t, x), xd_.data());
    if (same_instant(block_->next_event(t - 2 * time_tolerance(t)), t)) switches += block_->on_event(at(t, x), x, xd_.data());
    return switches;
  }

  std::vector<int> jacobian_blocks() const override { return parts_; }
  /// A diagram's: each block with states depends on the blocks it reads, through the
  /// blocks without states between them (sim::jacobian_pattern).
  JacobianPattern jacobian_pattern() const override {
    const auto* d = dynamic_cast<const Diagram*>(block_.get());
    return d ? sim::jacobian_pattern(*d) : JacobianPattern{};
  }
  bool affine() const override { return affine_; }
  bool state_matrix(double* A) const override {
    if (!linear_) return false;
    Eigen::Map<Eigen::MatrixXd>(A, linear_->A.rows(), linear_->A.cols()) = linear_->A;
    return true;
  }

  std::vector<std::string> output_names() const override { return names_; }
  void outputs(double t, const double* x, double* out) const override { block_->output(at(t, x), out); }

 private:
  BlockContext at(double t, const double* x) const { return {t, x, xd_.data(), nullptr}; }

  std::unique_ptr<Block> block_;
  std::vector<double> xd_;
  std::vector<std::string> names_;
  std::optional<LinearModel> linear_;
  bool affine_ = false;
  std::vector<int> parts_;
};

}  // namespace tfc::sim
