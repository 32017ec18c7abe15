#pragma once
/// \file
/// One independent part of a closed diagram (Diagram::independent_parts) as a system of its
/// own: its blocks' states, derivatives and roots, evaluated with the blocks without states
/// that feed it (sources, gains) and nothing else, in signals of its own. An engine so runs
/// a diagram's parts apart, each on its own integrator or exact flow, on threads of its own
/// (tfc/sim/run_by_parts.hpp): a step or a switch of one part costs that part alone. The
/// blocks are the diagram's (a switch located on the part updates the diagram's block); a
/// block without states that feeds several parts is evaluated by each, perhaps on several
/// threads at once, so its const functions must not write shared state. The scheduled
/// events are the whole system's: a part stops at the next one (stop_at), and the engine
/// applies it to the whole.

#include <Eigen/LU>
#include <algorithm>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "tfc/sim/diagram.hpp"
#include "tfc/sim/hybrid_system.hpp"

namespace tfc::sim {

class DiagramPart final : public HybridSystem {
 public:
  /// Every independent part of `d`, in the order of the states. The diagram must be closed
  /// and of continuous states only; refused naming the input or the block otherwise.
  static std::vector<std::unique_ptr<DiagramPart>> split(Diagram& d);

  /// Where the part's states start in the diagram's.
  Eigen::Index offset() const { return offset_; }
  /// The name of the part's first block with states (for messages).
  const std::string& name() const { return d_->children_[closure_[first_]].name; }
  /// The synchronisation ahead, the whole's next scheduled time: the part stops there.
  void stop_at(double t) { horizon_ = t; }
  /// The whole's states, where initial_state copies the part's from.
  void start_from(const double* whole) { start_ = whole; }

  /// x' = A x + b between events where every block evaluated with the part is linear
  /// (Block::linear), A composed from their matrices as Diagram::linear composes them;
  /// none otherwise. A block's matrices may change at its events: ask again after each.
  std::optional<Eigen::MatrixXd> state_matrix() const {
    std::vector<LinearModel> models;
    models.reserve(closure_.size());
    for (const std::size_t i : closure_) {
      auto m = d_->children_[i].block->linear();
      if (!m) return std::nullopt;
      models.push_back(std::move(*m));
    }
    if (!feedback_) return std::move(models[first_].A);  // one block with states, nothing fed back
    return compose(models);
  }

  std::size_t state_size() const override { return std::size_t(size_); }
  void initial_state(double* x) override {
    if (!start_) throw InputError(ErrorCode::invalid_argument, "diagram part: no whole state to start from");
    std::copy_n(start_ + offset_, size_, x);
  }
  void derivatives(double t, const double* x, double* dx) const override {
    evaluate(t, x);
    for (std::size_t k = 0; k < closure_.size(); ++k)
      if (size_of(k) > 0) block(k).derivatives(context(k, t, x), dx + x_[k]);
  }
  int root_count() const override { return roots_; }
  void roots(double t, const double* x, double* g) const override {
    if (roots_ == 0) return;
    evaluate(t, x);
    for (std::size_t k = 0; k < closure_.size(); ++k)
      if (count_[k] > 0) block(k).roots(context(k, t, x), g + g_[k]);
  }
  std::vector<int> root_directions() const override {
    std::vector<int> d;
    for (std::size_t k = 0; k < closure_.size(); ++k) {
      if (count_[k] == 0) continue;
      auto own = block(k).root_directions();
      own.resize(std::size_t(count_[k]), 0);
      d.insert(d.end(), own.begin(), own.end());
    }
    return d;
  }
  int on_roots(double t, double* x, const int* crossed) override {
    evaluate(t, x);
    int switches = 0;
    for (std::size_t k = 0; k < closure_.size(); ++k)
      if (count_[k] > 0 && std::any_of(crossed + g_[k], crossed + g_[k] + count_[k], [](int c) { return c != 0; }))
        switches += d_->children_[closure_[k]].block->on_roots(context(k, t, x), x + x_[k], nullptr, crossed + g_[k]);
    return switches;
  }
  double next_scheduled(double) const override { return horizon_; }
  bool affine() const override { return state_matrix().has_value(); }
  bool state_matrix(double* A) const override {
    const auto m = state_matrix();
    if (m) Eigen::Map<Eigen::MatrixXd>(A, size_, size_) = *m;
    return m.has_value();
  }
  std::vector<std::string> output_names() const override { return {}; }
  void outputs(double, const double*, double*) const override {}

 private:
  DiagramPart() = default;

  const Block& block(std::size_t k) const { return *d_->children_[closure_[k]].block; }
  Eigen::Index size_of(std::size_t k) const { return d_->children_[closure_[k]].block->state_size(); }
  BlockContext context(std::size_t k, double t, const double* x) const { return {t, x + x_[k], nullptr, u_[k].data()}; }
  /// The outputs of the part's blocks and of those that feed them, in the diagram's order.
  void evaluate(double t, const double* x) const {
    for (std::size_t k = 0; k < closure_.size(); ++k)
      if (has_outputs_[k]) block(k).output(context(k, t, x), signals_.data() + y_[k]);
  }
  /// A = Ab + Bb S M Cb, M = (I - Db S)^-1, over the part's own signals (Diagram::compose).
  Eigen::MatrixXd compose(const std::vector<LinearModel>& models) const {
    const auto ny = Eigen::Index(signals_.size());
    Eigen::Index nu = 0;
    for (const auto& m : models) nu += m.B.cols();
    Eigen::MatrixXd Ab = Eigen::MatrixXd::Zero(size_, size_), Bb = Eigen::MatrixXd::Zero(size_, nu),
                    Cb = Eigen::MatrixXd::Zero(ny, size_), Db = Eigen::MatrixXd::Zero(ny, nu), S = Eigen::MatrixXd::Zero(nu, ny);
    Eigen::Index ui = 0;
    for (std::size_t k = 0; k < closure_.size(); ++k) {
      const auto& m = models[k];
      const Eigen::Index n = size_of(k);
      Ab.block(x_[k], x_[k], n, n) = m.A;
      Bb.block(x_[k], ui, n, m.B.cols()) = m.B;
      Cb.block(y_[k], x_[k], m.C.rows(), n) = m.C;
      Db.block(y_[k], ui, m.D.rows(), m.D.cols()) = m.D;
      for (std::size_t p = 0; p < source_[k].size(); ++p) {
        const Eigen::Index size = d_->children_[closure_[k]].in[p].size;
        for (Eigen::Index j = 0; j < size; ++j) S(ui + j, source_[k][p] + j) = 1;
        ui += size;
      }
    }
    const Eigen::MatrixXd M = (Eigen::MatrixXd::Identity(ny, ny) - Db * S).partialPivLu().inverse();
    return Ab + Bb * S * M * Cb;
  }

  Diagram* d_ = nullptr;
  Eigen::Index offset_ = 0, size_ = 0;
  int roots_ = 0;
  std::size_t first_ = 0;  ///< the first block with states, in closure_
  bool feedback_ = false;  ///< more than one block with states, or one feeding a block without
  double horizon_ = never;
  const double* start_ = nullptr;
  // Per block evaluated with the part (closure_[k], a diagram index, in the diagram's order):
  std::vector<std::size_t> closure_;
  std::vector<Eigen::Index> x_, y_;             ///< its states in the part's, its outputs in signals_
  std::vector<int> g_, count_;                  ///< its roots: offset in the part's, and count
  std::vector<char> has_outputs_;
  std::vector<std::vector<Eigen::Index>> source_;  ///< per input port: where in signals_
  std::vector<std::vector<const double*>> u_;      ///< per input port: a pointer there
  mutable std::vector<double> signals_;
};

inline std::vector<std::unique_ptr<DiagramPart>> DiagramPart::split(Diagram& d) {
  if (const auto in = d.input_ports(); !in.empty())
    throw InputError(ErrorCode::invalid_argument, "diagram parts: the input '" + in.front().name +
                                                      "' is left open; parts are run of a closed diagram");
  const auto& ch = d.children_;
  const std::size_t n = ch.size();
  for (const auto& c : ch)
    if (c.block->discrete_size() > 0 || c.block->period() > 0)
      throw InputError(ErrorCode::invalid_argument,
                       tfc::detail::concat("diagram parts: block '", c.name, "' has discrete states (", c.block->discrete_size(),
                                           ", period ", c.block->period(),
                                           " s), which the engines by parts do not run: run it on the engine 'monolithic'"));
  // Which block writes each signal, each block's place in the order of evaluation.
  std::vector<int> producer(d.signals_.size(), -1);
  for (std::size_t i = 0; i < n; ++i)
    for (Eigen::Index s = ch[i].y; s < ch[i].y + total_size(ch[i].out); ++s) producer[std::size_t(s)] = int(i);
  std::vector<std::size_t> rank(n);
  for (std::size_t k = 0; k < d.order_.size(); ++k) rank[d.order_[k]] = k;
  std::vector<std::size_t> stateful;
  for (std::size_t i = 0; i < n; ++i)
    if (ch[i].block->state_size() > 0) stateful.push_back(i);
  std::sort(stateful.begin(), stateful.end(), [&](std::size_t a, std::size_t b) { return ch[a].x < ch[b].x; });

  std::vector<std::unique_ptr<DiagramPart>> parts;
  std::vector<long> stamp(n, -1), local(n, 0);  // per block: the part that took it last, its place there
  Eigen::Index offset = 0;
  std::size_t next = 0;
  for (const int size : d.parts_) {
    std::unique_ptr<DiagramPart> p(new DiagramPart);
    p->d_ = &d;
    p->offset_ = offset;
    p->size_ = size;
    const auto id = long(parts.size());
    std::vector<std::size_t> todo;
    while (next < stateful.size() && ch[stateful[next]].x < offset + size) {
      stamp[stateful[next]] = id;
      todo.push_back(stateful[next++]);
    }
    std::vector<std::size_t> closure = todo;
    while (!todo.empty()) {  // the blocks without states that feed the part, through each other
      const std::size_t i = todo.back();
      todo.pop_back();
      for (const auto s : ch[i].source) {
        const auto j = std::size_t(producer[std::size_t(s)]);
        if (stamp[j] == id) continue;
        if (ch[j].block->state_size() > 0) continue;  // another part's feeds through no state: not a dependency
        stamp[j] = id;
        closure.push_back(j);
        todo.push_back(j);
      }
    }
    std::sort(closure.begin(), closure.end(), [&](std::size_t a, std::size_t b) { return rank[a] < rank[b]; });
    p->closure_ = closure;
    Eigen::Index y = 0;
    int g = 0, with_states = 0;
    for (std::size_t k = 0; k < closure.size(); ++k) {
      const auto& c = ch[closure[k]];
      local[closure[k]] = long(k);
      p->x_.push_back(c.block->state_size() > 0 ? c.x - offset : 0);
      p->y_.push_back(y);
      y += total_size(c.out);
      p->g_.push_back(g);
      p->count_.push_back(c.roots);
      g += c.roots;
      p->has_outputs_.push_back(!c.out.empty());
      if (c.block->state_size() > 0 && with_states++ == 0) p->first_ = k;
    }
    p->roots_ = g;
    p->feedback_ = with_states > 1;
    p->signals_.assign(std::size_t(y), 0.0);
    for (std::size_t k = 0; k < closure.size(); ++k) {
      const auto& c = ch[closure[k]];
      std::vector<Eigen::Index> sources;
      std::vector<const double*> u;
      for (const auto s : c.source) {
        const auto j = std::size_t(producer[std::size_t(s)]);
        if (j == closure[p->first_]) p->feedback_ = true;  // its outputs read in the part: composed
        if (stamp[j] != id) continue;  // another part's: refused below
        sources.push_back(p->y_[std::size_t(local[j])] + (s - ch[j].y));
        u.push_back(p->signals_.data() + sources.back());
      }
      if (sources.size() != c.source.size())
        throw InputError(ErrorCode::invalid_argument,
                         "diagram parts: block '" + c.name + "' reads another part's block with states");
      p->source_.push_back(std::move(sources));
      p->u_.push_back(std::move(u));
    }
    offset += size;
    parts.push_back(std::move(p));
  }
  return parts;
}

}  // namespace tfc::sim
