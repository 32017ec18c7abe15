#pragma once
/// \file
/// The safe area as an event source of a formation (tfc/formation/safe_area.hpp): one root
/// function per follower, its signed distance to the boundary while it is in the chain
/// (zero as it leaves: it is rejected), and past the join margin while it is out of the
/// chain for being outside (zero as it enters: it joins); a vehicle out of the chain for
/// another reason has none to act on. It keeps who is outside and the crossings acted on.

#include <vector>

#include "tfc/core/error.hpp"
#include "tfc/formation/formation_config.hpp"

namespace tfc {

class AreaWatch {
 public:
  explicit AreaWatch(const SafeArea& area) : area_(area) {}

  /// The visitors start outside, everyone else inside the chain.
  void start(int vehicles, const std::vector<Visitor>& visitors) {
    outside_.assign(std::size_t(vehicles) + 1, false);
    events_.clear();
    for (const auto& v : visitors) outside_[std::size_t(v.vehicle)] = true;
  }
  /// Throws unless vehicle i starts where it should: in the chain inside, a visitor outside
  /// by at least the join margin.
  void check_start(int vehicle, const Point3& q, bool in_chain) const {
    const double d = area_.signed_distance(q);
    if (in_chain && !(d > 0))
      throw InputError(ErrorCode::invalid_argument,
                       detail::concat("formation: vehicle ", vehicle, " starts ", -d, " m outside the safe area"));
    if (outside(vehicle) && !(d < area_.join_margin()))
      throw InputError(ErrorCode::invalid_argument,
                       detail::concat("formation: visitor ", vehicle, " starts ", d,
                                      " m inside the safe area (it would join at once): start it outside"));
  }

  /// Vehicle i's root function at its position q.
  double root(int vehicle, const Point3& q, bool in_chain) const {
    if (in_chain) return area_.signed_distance(q);
    return outside(vehicle) ? area_.signed_distance(q) - area_.join_margin() : 1.0;
  }

  /// What a located crossing of vehicle i asks of the chain.
  enum class Crossing { none, rejected, joins };
  Crossing crossed(int vehicle, bool entered, bool in_chain) {
    auto&& out = outside_[std::size_t(vehicle)];
    if (!entered && in_chain) {
      out = true;
      return Crossing::rejected;
    }
    if (entered && out) {
      out = false;
      return Crossing::joins;
    }
    return Crossing::none;
  }
  /// A crossing as acted on.
  void record(const AreaEvent& e) { events_.push_back(e); }

  const SafeArea& area() const { return area_; }
  /// True while vehicle i is out of the chain for being outside (rejected, or a visitor
  /// not yet joined).
  bool outside(int vehicle) const { return outside_[std::size_t(vehicle)]; }
  const std::vector<AreaEvent>& events() const { return events_; }

 private:
  SafeArea area_;
  std::vector<bool> outside_;  ///< index 1..m
  std::vector<AreaEvent> events_;
};

}  // namespace tfc
