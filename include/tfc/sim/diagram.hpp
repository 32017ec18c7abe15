#pragma once
/// \file
/// Blocks composed into a diagram, in the spirit of Drake's DiagramBuilder: add blocks
/// under names, connect an output port to an input port by name ("plant.y" to "law.x"),
/// export the ports the outside sees, build. The build checks every size where the
/// connection is made, refuses an input left unconnected and an algebraic loop (naming its
/// blocks), orders the evaluation by the blocks' feedthrough, lays out the states (the
/// independent parts contiguous, so that an engine can take them apart) and derives
/// which blocks' states each block's derivatives depend on. A diagram is itself a block,
/// so diagrams nest; where every block is linear between its events, so is the diagram,
/// with its A, B, C, D composed from theirs.

#include <Eigen/LU>
#include <algorithm>
#include <cctype>
#include <memory>
#include <numeric>
#include <string>
#include <type_traits>
#include <unordered_map>
#include <utility>
#include <vector>

#include "tfc/sim/block.hpp"
#include "tfc/sim/integrator.hpp"

namespace tfc::sim {

class DiagramBuilder;

class Diagram final : public Block {
 public:
  Diagram(Diagram&&) = default;  // the signals' storage moves with its pointers into it
  Diagram& operator=(Diagram&&) = default;
  Diagram(const Diagram&) = delete;
  Diagram& operator=(const Diagram&) = delete;

  std::vector<PortInfo> input_ports() const override { return inputs_; }
  std::vector<PortInfo> output_ports() const override { return outputs_; }
  Eigen::Index state_size() const override { return states_; }
  Eigen::Index discrete_size() const override { return discrete_; }
  bool feeds_through() const override { return feeds_through_; }

  std::size_t block_count() const { return children_.size(); }
  const std::string& block_name(std::size_t i) const { return children_[i].name; }
  const Block& block(std::size_t i) const { return *children_[i].block; }
  Block& block(std::size_t i) { return *children_[i].block; }
  /// The index of the block called `name`; throws if there is none.
  std::size_t index_of(const std::string& name) const {
    if (const auto it = names_.find(name); it != names_.end()) return std::size_t(it->second);
    throw InputError(ErrorCode::invalid_argument, "diagram: no block '" + name + "'");
  }
  /// Where block i's continuous states start in the diagram's.
  Eigen::Index state_offset(std::size_t i) const { return children_[i].x; }
  /// Per block, the blocks whose continuous states its derivatives depend on (itself
  /// among them), from the connections: the Jacobian's block pattern.
  const std::vector<std::vector<int>>& dependencies() const { return dependencies_; }
  /// The state sizes of the independent parts, in the order of the states: each part's
  /// states are contiguous, and no part's derivatives depend on another's states.
  const std::vector<int>& independent_parts() const { return parts_; }
  /// A connection as it was made: "block.port" to "block.port" (an exported input's
  /// source, an exported output's target: its name alone).
  struct Connection {
    std::string from, to;
    Eigen::Index size = 0;
  };
  const std::vector<Connection>& connections() const { return connections_; }

  /// Re-points each input port `to` ("block.port") at its output port `from`, between
  /// events (a follower re-hung on another vehicle), all at once: the order of evaluation
  /// and the dependencies are derived anew. The states keep the layout of the build, so a
  /// change that would join two independent parts is refused, as are a size that differs
  /// and an algebraic loop; a refused change leaves the diagram as it was. A split taken
  /// before (DiagramPart::split) is stale after it.
  void reconnect(const std::vector<Connection>& changes) {
    struct Was {
      std::size_t block, port;
      int feeder;
      Eigen::Index source;
    };
    std::vector<Was> was;
    const auto point = [&](std::size_t b, std::size_t p, int feeder, Eigen::Index source) {
      auto& c = children_[b];
      c.feeder[p] = feeder;
      c.source[p] = source;
      c.u[p] = signals_.data() + source;
    };
    const auto restore = [&] {
      for (auto w = was.rbegin(); w != was.rend(); ++w) point(w->block, w->port, w->feeder, w->source);
    };
    try {
      for (const auto& change : changes) {
        const auto [fb, fp] = port_of(change.from, false);
        const auto [tb, tp] = port_of(change.to, true);
        const auto& in = children_[tb].in[tp];
        if (children_[fb].out[fp].size != in.size)
          throw InputError(ErrorCode::dimension_mismatch,
                           tfc::detail::concat("diagram: '", change.from, "' gives ", children_[fb].out[fp].size,
                                               " values, '", change.to, "' takes ", in.size));
        was.push_back({tb, tp, children_[tb].feeder[tp], children_[tb].source[tp]});
        Eigen::Index at = children_[fb].y;
        for (std::size_t k = 0; k < fp; ++k) at += children_[fb].out[k].size;
        point(tb, tp, int(fb), at);
      }
      derive_order();
      derive_dependencies();
      for (std::size_t i = 0; i < children_.size(); ++i)
        for (const int j : dependencies_[i])
          if (children_[std::size_t(j)].part != children_[i].part)
            throw InputError(ErrorCode::invalid_argument,
                             "diagram: the connections join the independent parts of '" + children_[std::size_t(j)].name +
                                 "' and '" + children_[i].name + "' (the states keep the layout of the build)");
    } catch (...) {
      restore();
      derive_order();
      derive_dependencies();
      throw;
    }
    for (const auto& change : changes)
      for (auto& c : connections_)
        if (c.to == change.to) c.from = change.from;
  }

  /// Output port `port` of block i as the last evaluation left it (a host reading a
  /// signal of its diagram after derivatives() or output()).
  const double* last_output(std::size_t i, std::size_t port = 0) const {
    Eigen::Index at = children_[i].y;
    for (std::size_t k = 0; k < port; ++k) at += children_[i].out[k].size;
    return signals_.data() + at;
  }

  void initial_state(double* x, double* xd) const override {
    for (const auto& c : children_) c.block->initial_state(x + c.x, xd + c.xd);
  }

  void output(const BlockContext& c, double* y) const override {
    evaluate(c);
    for (std::size_t k = 0; k < outputs_.size(); ++k)
      std::copy_n(signals_.data() + exported_[k], outputs_[k].size, y + output_offsets_[k]);
  }

  void derivatives(const BlockContext& c, double* dx) const override {
    evaluate(c);
    for (const auto& b : children_)
      if (b.block->state_size() > 0) b.block->derivatives(context_of(b, c), dx + b.x);
  }

  int root_count() const override { return roots_; }
  void roots(const BlockContext& c, double* g) const override {
    if (roots_ == 0) return;
    evaluate(c, root_order_);  // what the root functions read, not every block
    for (const auto& b : children_)
      if (b.roots > 0) b.block->roots(context_of(b, c), g + b.g);
  }
  std::vector<int> root_directions() const override {
    std::vector<int> d;
    d.reserve(std::size_t(roots_));
    for (const auto& b : children_) {
      auto own = b.block->root_directions();
      if (own.empty()) own.assign(std::size_t(b.roots), 0);
      if (int(own.size()) != b.roots)
        throw InputError(ErrorCode::dimension_mismatch,
                         tfc::detail::concat("diagram: block '", b.name, "' gives ", own.size(), " root directions for ",
                                             b.roots, " root functions"));
      d.insert(d.end(), own.begin(), own.end());
    }
    return d;
  }
  int on_roots(const BlockContext& c, double* x, double* xd, const int* crossed) override {
    evaluate(c);
    int switches = 0;
    for (auto& b : children_)
      if (std::any_of(crossed + b.g, crossed + b.g + b.roots, [](int k) { return k != 0; }))
        switches += b.block->on_roots(context_of(b, c), x + b.x, xd + b.xd, crossed + b.g);
    return switches;
  }

  double next_event(double t) const override {
    double next = never;
    for (const auto& b : children_) next = std::min(next, b.block->next_scheduled(t));
    return next;
  }
  /// The blocks with an event of their own at t apply it (their ticks: sample()).
  int on_event(const BlockContext& c, double* x, double* xd) override {
    int switches = 0;
    const double before = c.t - 2 * time_tolerance(c.t);
    for (auto& b : children_)
      if (same_instant(b.block->next_event(before), c.t)) {
        evaluate(c);
        switches += b.block->on_event(context_of(b, c), x + b.x, xd + b.xd);
      }
    return switches;
  }

  /// The blocks that tick at c.t update together, from the signals before any of them did.
  void sample(const BlockContext& c, double* xd) override {
    if (discrete_ == 0) return;
    evaluate(c);
    next_xd_.assign(c.xd, c.xd + discrete_);
    for (auto& b : children_)
      if (b.block->discrete_size() > 0) b.block->sample(context_of(b, c), next_xd_.data() + b.xd);
    std::copy(next_xd_.begin(), next_xd_.end(), xd);
  }

  /// x' = A x + B w, z = C x + D w over the exported ports, where every block is linear:
  /// with the blocks' outputs Y = M (Cb x + Db E w), M = (I - Db S)^-1 (S the connections,
  /// E the exported inputs; I - Db S is invertible as no loop is algebraic).
  std::optional<LinearModel> linear() const override {
    std::vector<LinearModel> parts;
    for (const auto& b : children_) {
      auto model = b.block->linear();
      if (!model) return std::nullopt;
      parts.push_back(std::move(*model));
    }
    return compose(parts);
  }
  /// The same composition of the blocks' linearisations about c (each at its own states
  /// and inputs there); none where a block has none.
  std::optional<LinearModel> linearisation(const BlockContext& c) const override {
    evaluate(c);
    std::vector<LinearModel> parts;
    for (const auto& b : children_) {
      auto model = b.block->linearisation(context_of(b, c));
      if (!model) return std::nullopt;
      parts.push_back(std::move(*model));
    }
    return compose(parts);
  }

 private:
  friend class DiagramBuilder;
  friend class DiagramPart;
  Diagram() = default;

  /// "block.port" -> (block, port), of the inputs or of the outputs.
  std::pair<std::size_t, std::size_t> port_of(const std::string& ref, bool input) const {
    const auto dot = ref.find('.');
    const std::size_t b = index_of(ref.substr(0, dot == std::string::npos ? ref.size() : dot));
    const auto& ports = input ? children_[b].in : children_[b].out;
    if (dot != std::string::npos)
      for (std::size_t k = 0; k < ports.size(); ++k)
        if (ports[k].name == ref.substr(dot + 1)) return {b, k};
    throw InputError(ErrorCode::invalid_argument,
                     std::string("diagram: '") + ref + "' names no " + (input ? "input" : "output") + " port");
  }
  /// The blocks that feed block i (its inputs' sources; the diagram's own inputs aside).
  std::vector<int> feeders(std::size_t i) const {
    std::vector<int> f;
    for (const int s : children_[i].feeder)
      if (s >= 0) f.push_back(s);
    std::sort(f.begin(), f.end());
    f.erase(std::unique(f.begin(), f.end()), f.end());
    return f;
  }
  /// Kahn's order over the edges into blocks that feed through; what remains is a loop.
  void derive_order() {
    const auto& ch = children_;
    const std::size_t n = ch.size();
    std::vector<std::vector<int>> after(n);
    std::vector<int> pending(n, 0);
    for (std::size_t i = 0; i < n; ++i)
      if (ch[i].block->feeds_through())
        for (int f : feeders(i)) after[std::size_t(f)].push_back(int(i)), ++pending[i];
    std::vector<std::size_t> ready;
    for (std::size_t i = 0; i < n; ++i)
      if (pending[i] == 0) ready.push_back(i);
    order_.clear();
    while (!ready.empty()) {
      const std::size_t i = ready.back();
      ready.pop_back();
      order_.push_back(i);
      for (int j : after[i])
        if (--pending[std::size_t(j)] == 0) ready.push_back(std::size_t(j));
    }
    if (order_.size() == n) {
      // The blocks the root functions read: those with roots, what feeds them, and what
      // feeds those through.
      std::vector<char> needed(n, 0);
      std::vector<std::size_t> todo;
      for (std::size_t i = 0; i < n; ++i)
        if (ch[i].block->root_count() > 0) needed[i] = 1, todo.push_back(i);
      while (!todo.empty()) {
        const std::size_t i = todo.back();
        todo.pop_back();
        if (ch[i].block->root_count() == 0 && !ch[i].block->feeds_through()) continue;
        for (const int f : feeders(i))
          if (!needed[std::size_t(f)]) needed[std::size_t(f)] = 1, todo.push_back(std::size_t(f));
      }
      root_order_.clear();
      for (const std::size_t i : order_)
        if (needed[i]) root_order_.push_back(i);
      return;
    }
    // Name one loop: from a block left over, walk back through left-over feeders.
    std::size_t at = 0;
    while (pending[at] == 0) ++at;
    std::vector<std::size_t> path;
    std::vector<int> seen(n, -1);
    while (seen[at] < 0) {
      seen[at] = int(path.size());
      path.push_back(at);
      for (int f : feeders(at))
        if (pending[std::size_t(f)] > 0) {
          at = std::size_t(f);
          break;
        }
    }
    std::string loop;
    for (auto k = path.size(); k-- > std::size_t(seen[at]);) loop += "'" + ch[path[k]].name + "' -> ";
    throw InputError(ErrorCode::invalid_argument,
                     "diagram: an algebraic loop (every block on it feeds its input through to its output): " + loop +
                         "'" + ch[path.back()].name + "'");
  }
  /// Which blocks' states reach each block's derivatives (through blocks that feed through).
  void derive_dependencies() {
    const auto& ch = children_;
    const std::size_t n = ch.size();
    std::vector<std::vector<int>> reach(n);  // the blocks whose states block i's outputs depend on
    for (const std::size_t i : order_) {
      if (ch[i].block->state_size() > 0) reach[i].push_back(int(i));
      if (ch[i].block->feeds_through())
        for (int f : feeders(i)) reach[i].insert(reach[i].end(), reach[std::size_t(f)].begin(), reach[std::size_t(f)].end());
      std::sort(reach[i].begin(), reach[i].end());
      reach[i].erase(std::unique(reach[i].begin(), reach[i].end()), reach[i].end());
    }
    dependencies_.assign(n, {});
    for (std::size_t i = 0; i < n; ++i) {
      if (ch[i].block->state_size() == 0) continue;
      auto& d = dependencies_[i];
      d.push_back(int(i));
      for (int f : feeders(i)) d.insert(d.end(), reach[std::size_t(f)].begin(), reach[std::size_t(f)].end());
      std::sort(d.begin(), d.end());
      d.erase(std::unique(d.begin(), d.end()), d.end());
    }
  }

  /// The diagram's A, B, C, D from its blocks' (parts[i]: block i's).
  LinearModel compose(const std::vector<LinearModel>& parts) const {
    Eigen::Index nu = 0, ny = 0;
    for (const auto& m : parts) nu += m.B.cols(), ny += m.C.rows();
    const Eigen::Index nw = total_size(inputs_), nz = total_size(outputs_);
    Eigen::MatrixXd Ab = Eigen::MatrixXd::Zero(states_, states_), Bb = Eigen::MatrixXd::Zero(states_, nu),
                    Cb = Eigen::MatrixXd::Zero(ny, states_), Db = Eigen::MatrixXd::Zero(ny, nu),
                    S = Eigen::MatrixXd::Zero(nu, ny), E = Eigen::MatrixXd::Zero(nu, nw), P = Eigen::MatrixXd::Zero(nz, ny);
    // Rows of Y and U: the blocks' ports in block order; the signals hold Y after the
    // exported inputs, so that a signal offset s is row s - nw of Y.
    Eigen::Index ui = 0;
    for (std::size_t i = 0; i < children_.size(); ++i) {
      const auto& b = children_[i];
      const auto& m = parts[i];
      const Eigen::Index n = b.block->state_size(), yi = b.y - nw;
      Ab.block(b.x, b.x, n, n) = m.A;
      Bb.block(b.x, ui, n, m.B.cols()) = m.B;
      Cb.block(yi, b.x, m.C.rows(), n) = m.C;
      Db.block(yi, ui, m.D.rows(), m.D.cols()) = m.D;
      for (std::size_t k = 0; k < b.in.size(); ++k) {
        const Eigen::Index size = b.in[k].size, source = b.source[k];
        for (Eigen::Index j = 0; j < size; ++j) {
          if (source < nw) E(ui + j, source + j) = 1;
          else S(ui + j, source - nw + j) = 1;
        }
        ui += size;
      }
    }
    for (std::size_t k = 0; k < outputs_.size(); ++k)
      for (Eigen::Index j = 0; j < outputs_[k].size; ++j) P(output_offsets_[k] + j, exported_[k] - nw + j) = 1;
    const Eigen::MatrixXd M = (Eigen::MatrixXd::Identity(ny, ny) - Db * S).partialPivLu().inverse();
    LinearModel d;
    d.A = Ab + Bb * S * M * Cb;
    d.B = Bb * (S * M * Db * E + E);
    d.C = P * M * Cb;
    d.D = P * M * Db * E;
    return d;
  }

  struct Child {
    std::string name;
    std::unique_ptr<Block> block;
    std::vector<PortInfo> in, out;
    Eigen::Index x = 0, xd = 0, y = 0;  ///< offsets: states, discrete states, outputs in the signals
    int g = 0, roots = 0;               ///< offset and count of its root functions
    std::vector<Eigen::Index> source;   ///< per input port: where its values are in the signals (build())
    std::vector<const double*> u;       ///< per input port: a pointer to them
    std::vector<int> feeder;            ///< per input port: the block whose output it reads (-1: the diagram's input)
    int part = -1;                      ///< its independent part (blocks with states)
  };

  BlockContext context_of(const Child& b, const BlockContext& c) const {
    return {c.t, c.x + b.x, c.xd + b.xd, b.u.data()};
  }
  /// Every block's outputs at c (or those of `order`), in the order of their feedthrough.
  void evaluate(const BlockContext& c) const { evaluate(c, order_); }
  void evaluate(const BlockContext& c, const std::vector<std::size_t>& order) const {
    for (std::size_t k = 0; k < inputs_.size(); ++k) std::copy_n(c.u[k], inputs_[k].size, signals_.data() + input_offsets_[k]);
    for (const std::size_t i : order) {
      const auto& b = children_[i];
      if (!b.out.empty()) b.block->output(context_of(b, c), signals_.data() + b.y);
    }
  }

  std::vector<Child> children_;
  std::vector<std::size_t> order_, root_order_;  ///< every block's; those the root functions read
  std::vector<PortInfo> inputs_, outputs_;
  std::vector<Eigen::Index> input_offsets_, exported_, output_offsets_;
  Eigen::Index states_ = 0, discrete_ = 0;
  int roots_ = 0;
  bool feeds_through_ = false;
  std::vector<std::vector<int>> dependencies_;
  std::vector<int> parts_;
  std::vector<Connection> connections_;
  std::unordered_map<std::string, int> names_;  ///< the blocks by name
  mutable std::vector<double> signals_, next_xd_;
};

/// Builds a Diagram; every mistake is refused where it is made, naming the ports.
class DiagramBuilder {
 public:
  /// Adds `block` under `name` (letters, digits, '_' and '-'; unique); returns it.
  template <typename B, typename = std::enable_if_t<std::is_base_of_v<Block, std::decay_t<B>>>>
  std::decay_t<B>& add(const std::string& name, B&& block) {
    return static_cast<std::decay_t<B>&>(add(name, std::make_unique<std::decay_t<B>>(std::forward<B>(block))));
  }
  Block& add(const std::string& name, std::unique_ptr<Block> block) {
    if (!block) throw InputError(ErrorCode::invalid_argument, "diagram: block '" + name + "' is null");
    if (name.empty() || !std::all_of(name.begin(), name.end(), [](char ch) {
          return std::isalnum(static_cast<unsigned char>(ch)) || ch == '_' || ch == '-';
        }))
      throw InputError(ErrorCode::invalid_argument,
                       "diagram: the block name '" + name + "' must be letters, digits, '_' or '-'");
    if (find(name) >= 0) throw InputError(ErrorCode::invalid_argument, "diagram: two blocks named '" + name + "'");
    Diagram::Child c;
    c.name = name;
    c.in = block->input_ports();
    c.out = block->output_ports();
    c.block = std::move(block);
    sources_.emplace_back(c.in.size());
    const int index = int(d_.children_.size());
    names_.emplace(name, index);
    for (std::size_t k = 0; k < c.in.size(); ++k) inputs_by_ref_.emplace(name + "." + c.in[k].name, std::pair{index, k});
    for (std::size_t k = 0; k < c.out.size(); ++k) outputs_by_ref_.emplace(name + "." + c.out[k].name, std::pair{index, k});
    d_.children_.push_back(std::move(c));
    return *d_.children_.back().block;
  }

  /// The blocks added so far (the index the next one will have).
  std::size_t size() const { return d_.children_.size(); }

  /// Connects output port `from` ("block.port") to input port `to`.
  void connect(const std::string& from, const std::string& to) {
    const auto [fb, fp] = port(from, false);
    const auto [tb, tp] = port(to, true);
    const auto& out = d_.children_[fb].out[fp];
    const auto& in = d_.children_[tb].in[tp];
    if (out.size != in.size)
      throw InputError(ErrorCode::dimension_mismatch,
                       tfc::detail::concat("diagram: '", from, "' gives ", out.size, " values, '", to, "' takes ",
                                           in.size));
    feed(tb, tp, to, Source{int(fb), fp, -1});
    d_.connections_.push_back({from, to, in.size});
  }

  /// Makes input port `to` ("block.port") an input of the diagram called `name`; several
  /// inputs exported under one name share it.
  void export_input(const std::string& to, const std::string& name) {
    const auto [tb, tp] = port(to, true);
    const auto size = d_.children_[tb].in[tp].size;
    int k = 0;
    while (k < int(d_.inputs_.size()) && d_.inputs_[std::size_t(k)].name != name) ++k;
    if (k == int(d_.inputs_.size())) d_.inputs_.push_back({name, size});
    else if (d_.inputs_[std::size_t(k)].size != size)
      throw InputError(ErrorCode::dimension_mismatch,
                       tfc::detail::concat("diagram: the input '", name, "' has ", d_.inputs_[std::size_t(k)].size,
                                           " values, '", to, "' takes ", size));
    feed(tb, tp, to, Source{-1, 0, k});
    d_.connections_.push_back({name, to, size});
  }

  /// Makes output port `from` ("block.port") an output of the diagram called `name`.
  void export_output(const std::string& from, const std::string& name) {
    const auto [fb, fp] = port(from, false);
    for (const auto& o : d_.outputs_)
      if (o.name == name) throw InputError(ErrorCode::invalid_argument, "diagram: two outputs named '" + name + "'");
    d_.outputs_.push_back({name, d_.children_[fb].out[fp].size});
    exports_.push_back({int(fb), fp, -1});
    d_.connections_.push_back({from, name, d_.outputs_.back().size});
  }

  /// The diagram; refuses an input connected to nothing and an algebraic loop.
  Diagram build() {
    auto& ch = d_.children_;
    for (std::size_t i = 0; i < ch.size(); ++i)
      for (std::size_t k = 0; k < ch[i].in.size(); ++k)
        if (!sources_[i][k].connected())
          throw InputError(ErrorCode::invalid_argument,
                           "diagram: the input '" + ch[i].name + "." + ch[i].in[k].name + "' is connected to nothing");
    // Signals: the exported inputs, then each block's outputs.
    Eigen::Index s = 0;
    for (const auto& p : d_.inputs_) d_.input_offsets_.push_back(s), s += p.size;
    std::vector<std::vector<Eigen::Index>> port_offset(ch.size());
    for (std::size_t i = 0; i < ch.size(); ++i) {
      ch[i].y = s;
      for (const auto& p : ch[i].out) port_offset[i].push_back(s), s += p.size;
    }
    d_.signals_.assign(std::size_t(s), 0.0);
    const auto offset_of = [&](const Source& src) {
      return src.input >= 0 ? d_.input_offsets_[std::size_t(src.input)] : port_offset[std::size_t(src.block)][src.port];
    };
    for (std::size_t i = 0; i < ch.size(); ++i)
      for (std::size_t k = 0; k < ch[i].in.size(); ++k) {
        ch[i].source.push_back(offset_of(sources_[i][k]));
        ch[i].u.push_back(d_.signals_.data() + ch[i].source[k]);
        ch[i].feeder.push_back(sources_[i][k].block);
      }
    Eigen::Index y = 0;
    for (const auto& e : exports_) {
      d_.exported_.push_back(offset_of(e));
      d_.output_offsets_.push_back(y);
      y += d_.children_[std::size_t(e.block)].out[e.port].size;
    }
    d_.derive_order();
    d_.derive_dependencies();
    lay_out_parts();
    Eigen::Index xd = 0;
    int g = 0;
    for (auto& c : ch) {
      c.xd = xd, xd += c.block->discrete_size();
      c.roots = c.block->root_count(), c.g = g, g += c.roots;
    }
    d_.discrete_ = xd;
    d_.roots_ = g;
    d_.next_xd_.resize(std::size_t(xd));
    d_.names_ = names_;
    return std::move(d_);
  }

 private:
  /// Where an input port's values come from (neither block nor input: not connected yet).
  struct Source {
    int block = -1;         ///< the block whose output it is, or -1 for an exported input
    std::size_t port = 0;   ///< its output port
    int input = -1;         ///< the diagram's input, if block is -1
    bool connected() const { return block >= 0 || input >= 0; }
  };

  int find(const std::string& name) const {
    const auto it = names_.find(name);
    return it == names_.end() ? -1 : it->second;
  }
  /// "block.port" -> (block, port), of the inputs or of the outputs.
  std::pair<std::size_t, std::size_t> port(const std::string& ref, bool input) const {
    const auto& known_refs = input ? inputs_by_ref_ : outputs_by_ref_;
    if (const auto it = known_refs.find(ref); it != known_refs.end()) return {std::size_t(it->second.first), it->second.second};
    const auto dot = ref.find('.');
    const char* kind = input ? "input" : "output";
    if (dot == std::string::npos)
      throw InputError(ErrorCode::invalid_argument,
                       std::string("diagram: '") + ref + "' names no port (an " + kind + " is 'block.port')");
    const int b = find(ref.substr(0, dot));
    if (b < 0) throw InputError(ErrorCode::invalid_argument, "diagram: no block '" + ref.substr(0, dot) + "' for '" + ref + "'");
    const auto& ports = input ? d_.children_[std::size_t(b)].in : d_.children_[std::size_t(b)].out;
    const std::string name = ref.substr(dot + 1);
    for (std::size_t k = 0; k < ports.size(); ++k)
      if (ports[k].name == name) return {std::size_t(b), k};
    std::string known;
    for (const auto& p : ports) known += (known.empty() ? "'" : ", '") + p.name + "'";
    throw InputError(ErrorCode::invalid_argument,
                     std::string("diagram: block '") + ref.substr(0, dot) + "' has no " + kind + " port '" + name +
                         "' (its " + kind + "s: " + (known.empty() ? "none" : known) + ")");
  }
  void feed(std::size_t block, std::size_t port, const std::string& to, Source src) {
    auto& c = d_.children_[block];
    auto& s = sources_[block][port];
    if (s.connected()) throw InputError(ErrorCode::invalid_argument, "diagram: '" + to + "' is connected twice");
    s = src;
    // Conservative: an exported input into a block that feeds through may reach an output.
    if (src.input >= 0 && c.block->feeds_through()) d_.feeds_through_ = true;
  }
  /// The independent parts (blocks joined by a dependency), and the states laid out part by part.
  void lay_out_parts() {
    auto& ch = d_.children_;
    const std::size_t n = ch.size();
    const auto& deps = d_.dependencies_;
    std::vector<int> part(n);
    std::iota(part.begin(), part.end(), 0);
    const auto root = [&](int i) {
      while (part[std::size_t(i)] != i) i = part[std::size_t(i)] = part[std::size_t(part[std::size_t(i)])];
      return i;
    };
    for (std::size_t i = 0; i < n; ++i) {
      for (int j : deps[i]) part[std::size_t(root(j))] = root(int(i));
    }
    // The states part by part, in the order of each part's first block (one pass: a
    // formation has thousands of parts).
    std::vector<std::vector<std::size_t>> members(n);
    std::vector<std::size_t> firsts;  // each part's root, in the order of its first block
    for (std::size_t i = 0; i < n; ++i) {
      if (ch[i].block->state_size() == 0) continue;
      const auto r = std::size_t(root(int(i)));
      if (members[r].empty()) firsts.push_back(r);
      members[r].push_back(i);
    }
    Eigen::Index x = 0;
    for (const std::size_t r : firsts) {
      Eigen::Index size = 0;
      for (const std::size_t j : members[r]) {
        ch[j].x = x, x += ch[j].block->state_size(), size += ch[j].block->state_size();
        ch[j].part = int(d_.parts_.size());
      }
      d_.parts_.push_back(int(size));
    }
    d_.states_ = x;
  }

  Diagram d_;
  std::vector<std::vector<Source>> sources_;
  std::vector<Source> exports_;
  // Blocks and ports by name: a formation has thousands.
  std::unordered_map<std::string, int> names_;
  std::unordered_map<std::string, std::pair<int, std::size_t>> inputs_by_ref_, outputs_by_ref_;  ///< "block.port"
};

/// The Jacobian's block pattern of a closed diagram, from its connections at present: a
/// group per block with states, in the order of the states, depending on the groups of
/// Diagram::dependencies.
inline JacobianPattern jacobian_pattern(const Diagram& d) {
  std::vector<std::size_t> stateful;
  for (std::size_t i = 0; i < d.block_count(); ++i)
    if (d.block(i).state_size() > 0) stateful.push_back(i);
  std::sort(stateful.begin(), stateful.end(), [&](std::size_t a, std::size_t b) { return d.state_offset(a) < d.state_offset(b); });
  std::vector<int> group(d.block_count(), -1);
  JacobianPattern p;
  for (std::size_t k = 0; k < stateful.size(); ++k) {
    group[stateful[k]] = int(k);
    p.offsets.push_back(int(d.state_offset(stateful[k])));
  }
  p.offsets.push_back(int(d.state_size()));
  p.depends.resize(stateful.size());
  for (std::size_t k = 0; k < stateful.size(); ++k) {
    for (const int j : d.dependencies()[stateful[k]]) p.depends[k].push_back(group[std::size_t(j)]);
    std::sort(p.depends[k].begin(), p.depends[k].end());
  }
  return p;
}

}  // namespace tfc::sim
