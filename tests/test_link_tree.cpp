// Who hangs on whom (tfc/formation/link_tree.hpp): fail, stop, re-join and a visitor's
// join as graph operations, never leaving a vehicle hung on a failed one.
#include <tfc/formation/link_tree.hpp>

#include <random>
#include <set>

#include "test_helpers.hpp"

namespace tfc_test_link_tree {

namespace {
/// Every vehicle of the chain hangs on the virtual vehicle or on one in the chain, reaches
/// the virtual vehicle, has at most one follower (it stays a chain), and comes after its
/// parent in order(), which names every vehicle once.
void check_invariants(const tfc::LinkTree& tree) {
  const int m = tree.vehicles();
  std::vector<int> place(std::size_t(m) + 1, -1);
  const auto& order = tree.order();
  REQUIRE(order.size() == std::size_t(m - 1));
  for (std::size_t k = 0; k < order.size(); ++k) {
    REQUIRE(place[std::size_t(order[k])] == -1);
    place[std::size_t(order[k])] = int(k);
  }
  for (int i = 2; i <= m; ++i) {
    if (!tree.in_chain(i)) continue;
    const int p = tree.parent(i);
    INFO("vehicle " << i << " hangs on " << p);
    REQUIRE(tree.in_chain(p));
    if (p != 1) REQUIRE(place[std::size_t(p)] < place[std::size_t(i)]);
    int steps = 0;
    for (int v = i; v != 1; v = tree.parent(v)) REQUIRE(++steps < m);
  }
  for (int i = 1; i <= m; ++i) REQUIRE(tree.followers(i).size() <= 1);
}
}  // namespace

TEST_CASE("link tree: the chain skips the vehicles absent at the start") {
  const tfc::LinkTree tree(6, {3, 5});
  CHECK(tree.parent(2) == 1);
  CHECK(tree.parent(4) == 2);
  CHECK(tree.parent(6) == 4);
  CHECK_FALSE(tree.in_chain(3));
  CHECK(tree.order() == std::vector<int>{2, 4, 6, 3, 5});
  CHECK(tree.tail() == 6);
  check_invariants(tree);
}

TEST_CASE("link tree: a failure re-hangs the follower on the failed vehicle's parent, a re-join takes its slot back") {
  tfc::LinkTree tree(5);
  const auto failed = tree.fail(3);
  REQUIRE(failed.size() == 1);
  CHECK(failed[0].vehicle == 4);
  CHECK(failed[0].parent == 2);
  CHECK(tree.fail(3).empty());  // out already
  const auto back = tree.rejoin(3);
  REQUIRE(back.size() == 2);
  CHECK((back[0].vehicle == 3 && back[0].parent == 2));
  CHECK((back[1].vehicle == 4 && back[1].parent == 3));
  CHECK(tree.rejoin(3).empty());  // linked already
  check_invariants(tree);
}

TEST_CASE("link tree: a stopped link relays, and a visitor joins past it at the chain's end") {
  // The review of b080d72: the end was sought through running links only, so a visitor
  // hung on UV2 beside the stopped UV3 (a tree), and a later failure of UV2 re-hung one
  // of its two followers.
  tfc::LinkTree tree(5, {5});
  tree.stop(3);
  CHECK(tree.in_chain(3));
  CHECK_FALSE(tree.linked(3));
  CHECK(tree.tail() == 4);
  const auto joined = tree.join_at_tail(5);
  CHECK(joined.parent == 4);
  const auto failed = tree.fail(2);
  REQUIRE(failed.size() == 1);
  CHECK((failed[0].vehicle == 3 && failed[0].parent == 1));
  check_invariants(tree);
  // A stopped vehicle re-joins where it hangs, its link restarted.
  tfc::LinkTree other(4);
  other.stop(3);
  const auto restarted = other.rejoin(3);
  REQUIRE(restarted.size() == 1);
  CHECK((restarted[0].vehicle == 3 && restarted[0].parent == 2));
  CHECK(other.linked(3));
  CHECK_THROWS_WITH(other.join_at_tail(3), Catch::Contains("vehicle 3 joins at the chain's end but is in the chain"));
  CHECK_THROWS_WITH(other.fail(5), Catch::Contains("a failing vehicle must be a follower (2..4), got 5"));
}

TEST_CASE("link tree: random failures, stops, re-joins and joins keep every vehicle hung on the chain") {
  for (unsigned seed = 1; seed <= 200; ++seed) {
    std::mt19937 random(seed);
    const int m = 2 + int(random() % 9);
    std::vector<int> absent;
    for (int i = 2; i <= m; ++i)
      if (random() % 4 == 0) absent.push_back(i);
    tfc::LinkTree tree(m, absent);
    check_invariants(tree);
    for (int step = 0; step < 60; ++step) {
      const int v = 2 + int(random() % unsigned(m - 1));
      INFO("seed " << seed << ", step " << step << ", vehicle " << v);
      switch (random() % 4) {
        case 0: tree.fail(v); break;
        case 1: tree.stop(v); break;
        case 2: tree.rejoin(v); break;
        default:
          if (!tree.in_chain(v)) tree.join_at_tail(v);
      }
      check_invariants(tree);
    }
  }
}

}  // namespace tfc_test_link_tree
