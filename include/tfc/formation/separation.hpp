#pragma once
/// \file
/// The separation between every pair of vehicles over a run, sample by sample. Every
/// vehicle has a size: the radius of the disc (the ball, in space) that holds it. Two
/// vehicles are in contact while their clearance, the distance between their centres less
/// the sum of their sizes, is negative. The monitor keeps the least clearance (its pair,
/// when, the distance) and the time any pair is in contact. Each sample is one query of a
/// neighbour grid (tfc/formation/neighbour_grid.hpp) with h = the least clearance so far
/// (or 0) + twice the largest size: a pair that is closer, or in contact, lies within h;
/// so a sample costs O(m), not O(m^2). Between samples a contact can be missed: the monitor
/// sees what the output interval shows.

#include <algorithm>
#include <limits>
#include <set>
#include <utility>
#include <vector>

#include "tfc/formation/neighbour_grid.hpp"

namespace tfc {

class SeparationMonitor {
 public:
  struct Report {
    double least_clearance = std::numeric_limits<double>::infinity();  ///< [m]; < 0: in contact
    double distance = std::numeric_limits<double>::infinity();         ///< between the pair's centres [m]
    double contact_distance = 0;  ///< the pair's sizes summed [m]
    int first = 0, second = 0;    ///< the pair, as vehicle numbers 1..m; 0: fewer than two vehicles
    double t = 0;                 ///< when [s]
    double contact_time = 0;      ///< while any pair is in contact [s], each sample held to the next
    std::size_t pairs_in_contact = 0;  ///< the pairs that ever touched
    bool collision() const { return least_clearance < 0; }
  };

  /// radius[k]: vehicle k + 1's size [m], > 0.
  SeparationMonitor(std::vector<double> radius, bool spatial) : radius_(std::move(radius)), spatial_(spatial) {
    for (std::size_t k = 0; k < radius_.size(); ++k)
      if (!(radius_[k] > 0) || !std::isfinite(radius_[k]))
        throw InputError(ErrorCode::invalid_argument,
                         detail::concat("separation: vehicle ", k + 1, "'s size must be > 0 m, got ", radius_[k]));
    largest_ = radius_.empty() ? 0.0 : *std::max_element(radius_.begin(), radius_.end());
  }

  /// The vehicles at time t (positions[k]: vehicle k + 1), times increasing.
  void add(double t, const std::vector<Point3>& positions) {
    if (positions.size() != radius_.size())
      throw InputError(ErrorCode::invalid_argument,
                       detail::concat("separation: ", positions.size(), " positions for ", radius_.size(), " vehicles"));
    if (positions.size() < 2) return;
    if (!started_) {  // the least clearance is at most the closest pair's
      const auto p = grid_.closest(positions, spatial_);
      consider(t, p.i, p.j, p.distance);
    }
    bool contact = false;
    grid_.pairs_within(positions, std::max(r_.least_clearance, 0.0) + 2 * largest_, spatial_,
                       [&](int i, int j, double d) { contact = consider(t, i, j, d) || contact; });
    if (contact_now_) r_.contact_time += t - last_t_;
    contact_now_ = contact;
    started_ = true;
    last_t_ = t;
  }

  const Report& report() const { return r_; }

 private:
  /// Vehicles i < j (0-based) at distance d; true when in contact.
  bool consider(double t, int i, int j, double d) {
    const double reach = radius_[std::size_t(i)] + radius_[std::size_t(j)], clearance = d - reach;
    if (clearance < r_.least_clearance) {
      r_.least_clearance = clearance;
      r_.distance = d;
      r_.contact_distance = reach;
      r_.first = i + 1;
      r_.second = j + 1;
      r_.t = t;
    }
    if (clearance >= 0) return false;
    touched_.insert({i, j});
    r_.pairs_in_contact = touched_.size();
    return true;
  }

  std::vector<double> radius_;
  bool spatial_;
  double largest_ = 0;
  NeighbourGrid grid_;
  Report r_;
  std::set<std::pair<int, int>> touched_;
  bool started_ = false, contact_now_ = false;
  double last_t_ = 0;
};

}  // namespace tfc
