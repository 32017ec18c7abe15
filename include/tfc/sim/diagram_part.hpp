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
#include <limits>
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
  const std::string& name() const { return d_->children_[items_[first_].block].name; }
  /// The synchronisation ahead, the whole's next scheduled time: the part stops there.
  void stop_at(double t) { horizon_ = t; }
  /// Whether a block evaluated with the part has scheduled events after t (a source's
  /// changes, ticks): the part must stop at the whole's events then; a part without any
  /// goes on through them unless they change its states.
  bool has_events(double t) const {
    return std::any_of(items_.begin(), items_.end(), [&](const Item& it) {
      return d_->children_[it.block].block->next_scheduled(t) < never;
    });
  }
  /// The whole applied an event: the sources' outputs are evaluated anew (at the same t too).
  void after_event() {
    sources_at_ = std::numeric_limits<double>::quiet_NaN();
    fresh_ = false;
  }
  /// For a part linear between its events (state_matrix()): its sources' outputs are then
  /// constants (Block::linear's c), evaluated once after each event, for all the parts of
  /// the split at once. That first evaluation after after_event() must not run beside
  /// another part's (the engines make it at the synchronisation).
  void hold_sources() { held_ = true; }
  /// The whole's states, where initial_state copies the part's from.
  void start_from(const double* whole) { start_ = whole; }

  /// x' = A x + b between events where every block evaluated with the part is linear
  /// (Block::linear), A composed from their matrices as Diagram::linear composes them;
  /// none otherwise. A block's matrices may change at its events: ask again after each.
  std::optional<Eigen::MatrixXd> state_matrix() const {
    if (!feedback_) {  // one block with states, its outputs read by none: its A; the others give b
      for (std::size_t k = 0; k < items_.size(); ++k)
        if (k != first_ && !block(k).linear()) return std::nullopt;
      auto m = block(first_).linear();
      if (!m) return std::nullopt;
      return std::move(m->A);
    }
    std::vector<LinearModel> models;
    models.reserve(items_.size());
    for (std::size_t k = 0; k < items_.size(); ++k) {
      auto m = block(k).linear();
      if (!m) return std::nullopt;
      models.push_back(std::move(*m));
    }
    return compose(models);
  }

  /// Moves whenever the matrices of a block evaluated with the part do (Block::linear_revision).
  unsigned long linear_revision() const {
    unsigned long r = 0;
    for (const auto& it : items_) r += d_->children_[it.block].block->linear_revision();
    return r;
  }

  std::size_t state_size() const override { return std::size_t(size_); }
  void initial_state(double* x) override {
    if (!start_) throw InputError(ErrorCode::invalid_argument, "diagram part: no whole state to start from");
    std::copy_n(start_ + offset_, size_, x);
  }
  void derivatives(double t, const double* x, double* dx) const override {
    evaluate(t, x);
    for (std::size_t k = 0; k < items_.size(); ++k)
      if (items_[k].states) block(k).derivatives(context(k, t, x), dx + items_[k].x);
  }
  int root_count() const override { return roots_; }
  void roots(double t, const double* x, double* g) const override {
    if (roots_ == 0) return;
    evaluate(t, x);
    for (std::size_t k = 0; k < items_.size(); ++k)
      if (items_[k].roots > 0) block(k).roots(context(k, t, x), g + items_[k].g);
  }
  std::vector<int> root_directions() const override {
    std::vector<int> d;
    for (std::size_t k = 0; k < items_.size(); ++k) {
      if (items_[k].roots == 0) continue;
      auto own = block(k).root_directions();
      own.resize(std::size_t(items_[k].roots), 0);
      d.insert(d.end(), own.begin(), own.end());
    }
    return d;
  }
  int on_roots(double t, double* x, const int* crossed) override {
    evaluate(t, x);
    int switches = 0;
    for (std::size_t k = 0; k < items_.size(); ++k) {
      const auto& it = items_[k];
      if (it.roots > 0 && std::any_of(crossed + it.g, crossed + it.g + it.roots, [](int c) { return c != 0; }))
        switches += d_->children_[it.block].block->on_roots(context(k, t, x), x + it.x, nullptr, crossed + it.g);
    }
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

  const Block& block(std::size_t k) const { return *d_->children_[items_[k].block].block; }
  BlockContext context(std::size_t k, double t, const double* x) const {
    return {t, x + items_[k].x, nullptr, u_.data() + items_[k].u};
  }
  /// The outputs of the part's blocks and of those that feed them, in the diagram's order;
  /// those of the sources (no inputs, no states: functions of t) once per t between events.
  void evaluate(double t, const double* x) const {
    if (held_) {
      if (!fresh_) {
        for (std::size_t k = 0; k < items_.size(); ++k) {
          const auto& it = items_[k];
          if (!it.source || !it.outputs) continue;
          auto& shared = shared_->at[it.block];
          auto& y = shared_->y[it.block];
          if (shared != t) {
            y.resize(std::size_t(total_size(d_->children_[it.block].out)));
            block(k).output(context(k, t, x), y.data());
            shared = t;
          }
          std::copy(y.begin(), y.end(), signals_.data() + it.y);
        }
        fresh_ = true;
      }
      for (std::size_t k = 0; k < items_.size(); ++k)
        if (items_[k].outputs && !items_[k].source) block(k).output(context(k, t, x), signals_.data() + items_[k].y);
      return;
    }
    const bool sources_known = t == sources_at_;
    for (std::size_t k = 0; k < items_.size(); ++k) {
      const auto& it = items_[k];
      if (it.outputs && !(it.source && sources_known)) block(k).output(context(k, t, x), signals_.data() + it.y);
    }
    sources_at_ = t;
  }
  /// A = Ab + Bb S M Cb, M = (I - Db S)^-1, over the part's own signals (Diagram::compose).
  Eigen::MatrixXd compose(const std::vector<LinearModel>& models) const {
    const auto ny = Eigen::Index(signals_.size());
    Eigen::Index nu = 0;
    for (const auto& m : models) nu += m.B.cols();
    Eigen::MatrixXd Ab = Eigen::MatrixXd::Zero(size_, size_), Bb = Eigen::MatrixXd::Zero(size_, nu),
                    Cb = Eigen::MatrixXd::Zero(ny, size_), Db = Eigen::MatrixXd::Zero(ny, nu), S = Eigen::MatrixXd::Zero(nu, ny);
    Eigen::Index ui = 0;
    for (std::size_t k = 0; k < items_.size(); ++k) {
      const auto& m = models[k];
      const auto& it = items_[k];
      const Eigen::Index n = block(k).state_size();
      Ab.block(it.x, it.x, n, n) = m.A;
      Bb.block(it.x, ui, n, m.B.cols()) = m.B;
      Cb.block(it.y, it.x, m.C.rows(), n) = m.C;
      Db.block(it.y, ui, m.D.rows(), m.D.cols()) = m.D;
      const auto& in = d_->children_[it.block].in;
      for (std::size_t p = 0; p < in.size(); ++p) {
        const auto source = u_[it.u + p] - signals_.data();
        for (Eigen::Index j = 0; j < in[p].size; ++j) S(ui + j, source + j) = 1;
        ui += in[p].size;
      }
    }
    const Eigen::MatrixXd M = (Eigen::MatrixXd::Identity(ny, ny) - Db * S).partialPivLu().inverse();
    return Ab + Bb * S * M * Cb;
  }

  /// A block evaluated with the part (in the diagram's order).
  struct Item {
    std::size_t block;   ///< its index in the diagram
    Eigen::Index x = 0;  ///< its states in the part's
    Eigen::Index y = 0;  ///< its outputs in signals_
    int g = 0, roots = 0;  ///< its roots: offset in the part's, count
    std::size_t u = 0;     ///< its input ports' pointers in u_
    bool states = false, outputs = false;
    bool source = false;  ///< no inputs and no states: its outputs a function of t
  };

  Diagram* d_ = nullptr;
  Eigen::Index offset_ = 0, size_ = 0;
  int roots_ = 0;
  std::size_t first_ = 0;  ///< the first block with states, in items_
  bool feedback_ = false;  ///< more than one block with states, or one whose outputs the part reads
  double horizon_ = never;
  const double* start_ = nullptr;
  std::vector<Item> items_;
  std::vector<const double*> u_;  ///< per input port of each item: where in signals_
  mutable std::vector<double> signals_;
  mutable double sources_at_ = std::numeric_limits<double>::quiet_NaN();  ///< the t of the sources' outputs
  /// The sources' outputs of a split's held parts, per diagram block, and their time.
  struct Held {
    std::vector<double> at;
    std::vector<std::vector<double>> y;
  };
  std::shared_ptr<Held> shared_;
  bool held_ = false;
  mutable bool fresh_ = false;  ///< held sources evaluated since the last event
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
  auto held = std::make_shared<Held>();
  held->at.assign(n, std::numeric_limits<double>::quiet_NaN());
  held->y.resize(n);
  std::vector<long> stamp(n, -1), local(n, 0);  // per block: the part that took it last, its place there
  Eigen::Index offset = 0;
  std::size_t next = 0;
  std::vector<std::size_t> todo, closure;  // kept from part to part: a formation has thousands
  parts.reserve(d.parts_.size());
  for (const int size : d.parts_) {
    std::unique_ptr<DiagramPart> p(new DiagramPart);
    p->d_ = &d;
    p->shared_ = held;
    p->offset_ = offset;
    p->size_ = size;
    const auto id = long(parts.size());
    todo.clear();
    while (next < stateful.size() && ch[stateful[next]].x < offset + size) {
      stamp[stateful[next]] = id;
      todo.push_back(stateful[next++]);
    }
    closure = todo;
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
    Eigen::Index y = 0;
    int g = 0, with_states = 0;
    std::size_t u = 0;
    p->items_.reserve(closure.size());
    for (std::size_t k = 0; k < closure.size(); ++k) {
      const auto& c = ch[closure[k]];
      local[closure[k]] = long(k);
      Item it;
      it.block = closure[k];
      it.states = c.block->state_size() > 0;
      it.x = it.states ? c.x - offset : 0;
      it.y = y;
      y += total_size(c.out);
      it.g = g;
      it.roots = c.roots;
      g += c.roots;
      it.u = u;
      u += c.in.size();
      it.outputs = !c.out.empty();
      it.source = c.in.empty() && !it.states;
      if (it.states && with_states++ == 0) p->first_ = k;
      p->items_.push_back(it);
    }
    p->roots_ = g;
    p->feedback_ = with_states > 1;
    p->signals_.assign(std::size_t(y), 0.0);
    p->u_.reserve(u);
    for (const auto& it : p->items_) {
      const auto& c = ch[it.block];
      for (const auto s : c.source) {
        const auto j = std::size_t(producer[std::size_t(s)]);
        if (stamp[j] != id)
          throw InputError(ErrorCode::invalid_argument,
                           "diagram parts: block '" + c.name + "' reads another part's block with states");
        if (j == p->items_[p->first_].block) p->feedback_ = true;  // its outputs read in the part: composed
        p->u_.push_back(p->signals_.data() + p->items_[std::size_t(local[j])].y + (s - ch[j].y));
      }
    }
    offset += size;
    parts.push_back(std::move(p));
  }
  return parts;
}

}  // namespace tfc::sim
