#pragma once
/// \file
/// Who hangs on whom in a tensegrity formation: vehicle 1 (the virtual vehicle) is the
/// root, and every follower 2..m hangs on one parent by its link. The chain of chapter 4
/// is the tree of one branch; visitors joining at the end and re-joins make others. The
/// operations are pure graph operations: each says which vehicles it re-hung, and the
/// formation gives them their geometry (tfc/formation/formation.hpp). Invariant, held
/// after every operation: a vehicle in the chain hangs on the virtual vehicle or on a
/// vehicle in the chain (never on a failed or absent one), and every one reaches the
/// virtual vehicle (tests/test_link_tree.cpp).

#include <vector>

#include "tfc/core/error.hpp"

namespace tfc {

class LinkTree {
 public:
  /// A change of one vehicle's parent.
  struct Rehang {
    int vehicle, parent;
  };

  /// The chain 1 <- 2 <- ... <- m, the vehicles `absent` (visitors) out of it, skipped.
  explicit LinkTree(int vehicles, const std::vector<int>& absent = {})
      : parent_(std::size_t(vehicles) + 1, 0), state_(std::size_t(vehicles) + 1, State::linked) {
    if (vehicles < 2) throw InputError(ErrorCode::invalid_argument, "LinkTree: needs at least 2 vehicles");
    for (int v : absent) {
      check(v, "an absent vehicle");
      state_[std::size_t(v)] = State::out;
    }
    for (int i = 2, last = 1; i <= vehicles; ++i) {
      parent_[std::size_t(i)] = last;
      if (linked(i)) last = i;
    }
    reorder();
  }

  int vehicles() const { return int(parent_.size()) - 1; }
  int parent(int vehicle) const { return parent_[std::size_t(vehicle)]; }
  /// Its link runs: in the chain and not stopped.
  bool linked(int vehicle) const { return vehicle == 1 || state_[std::size_t(vehicle)] == State::linked; }
  /// In the chain: linked, or stopped where it is (still relaying to its followers).
  bool in_chain(int vehicle) const { return vehicle == 1 || state_[std::size_t(vehicle)] != State::out; }
  /// The followers of `vehicle` in the chain, in vehicle order.
  std::vector<int> followers(int vehicle) const {
    std::vector<int> out;
    for (int i = 2; i <= vehicles(); ++i)
      if (in_chain(i) && parent(i) == vehicle) out.push_back(i);
    return out;
  }
  /// Every vehicle after its parent: the chain breadth first from the virtual vehicle,
  /// then the vehicles out of it (placed where they are, not by their links).
  const std::vector<int>& order() const { return order_; }
  /// The chain's end: from the virtual vehicle down the first follower of each.
  int tail() const {
    int tail = 1;
    for (auto f = followers(tail); !f.empty(); f = followers(tail)) tail = f.front();
    return tail;
  }

  /// `vehicle` leaves the chain (lost, or rejected by the safe area): its followers hang
  /// on its parent. Nothing for a vehicle out of the chain already.
  std::vector<Rehang> fail(int vehicle) {
    check(vehicle, "a failing vehicle");
    std::vector<Rehang> done;
    if (!in_chain(vehicle)) return done;
    for (int f : followers(vehicle)) done.push_back(hang(f, parent(vehicle)));
    state_[std::size_t(vehicle)] = State::out;
    reorder();
    return done;
  }
  /// `vehicle`'s link stops where it is (it diverged): it stays in the chain, and its
  /// followers go on hanging on it.
  void stop(int vehicle) {
    check(vehicle, "a stopping vehicle");
    if (linked(vehicle)) state_[std::size_t(vehicle)] = State::stopped;
  }
  /// `vehicle` re-joins in its slot: on the nearest vehicle below it in the chain, and
  /// whoever hangs there goes onto it. A stopped vehicle re-joins where it hangs (its
  /// link to be restarted). Nothing for a linked one.
  std::vector<Rehang> rejoin(int vehicle) {
    check(vehicle, "a re-joining vehicle");
    std::vector<Rehang> done;
    if (linked(vehicle)) return done;
    if (state_[std::size_t(vehicle)] == State::stopped) {
      state_[std::size_t(vehicle)] = State::linked;
      return {{vehicle, parent(vehicle)}};
    }
    int p = vehicle - 1;
    while (p > 1 && !in_chain(p)) --p;
    const auto moved = followers(p);
    state_[std::size_t(vehicle)] = State::linked;
    done.push_back(hang(vehicle, p));
    for (int f : moved) done.push_back(hang(f, vehicle));
    reorder();
    return done;
  }
  /// `vehicle`, out of the chain, joins at its end.
  Rehang join_at_tail(int vehicle) {
    check(vehicle, "a joining vehicle");
    if (in_chain(vehicle))
      throw InputError(ErrorCode::invalid_argument,
                       detail::concat("LinkTree: vehicle ", vehicle, " joins at the chain's end but is in the chain"));
    const int end = tail();
    state_[std::size_t(vehicle)] = State::linked;
    const auto done = hang(vehicle, end);
    reorder();
    return done;
  }

 private:
  enum class State { linked, stopped, out };

  void check(int vehicle, const char* what) const {
    if (vehicle < 2 || vehicle > vehicles())
      throw InputError(ErrorCode::invalid_argument,
                       detail::concat("LinkTree: ", what, " must be a follower (2..", vehicles(), "), got ", vehicle));
  }
  Rehang hang(int vehicle, int parent) {
    parent_[std::size_t(vehicle)] = parent;
    return {vehicle, parent};
  }
  void reorder() {  // breadth first from the virtual vehicle: O(m)
    const int m = vehicles();
    std::vector<std::vector<int>> below(std::size_t(m) + 1);
    for (int i = 2; i <= m; ++i)
      if (in_chain(i)) below[std::size_t(parent(i))].push_back(i);
    order_.clear();
    order_.insert(order_.end(), below[1].begin(), below[1].end());
    for (std::size_t k = 0; k < order_.size(); ++k)
      for (int i : below[std::size_t(order_[k])]) order_.push_back(i);
    for (int i = 2; i <= m; ++i)
      if (!in_chain(i)) order_.push_back(i);
  }

  std::vector<int> parent_;
  std::vector<State> state_;
  std::vector<int> order_;
};

}  // namespace tfc
