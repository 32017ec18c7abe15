#pragma once
/// \file
/// The pairs of m points closer than a distance h, found in O(m) by a uniform grid of cells
/// of side h (a spatial hash): a point is compared only with the points of its own cell and
/// of the cells around it (3 x 3 in the plane, 3 x 3 x 3 in space), since a pair closer than
/// h lies in neighbouring cells. The cells live in a hash table of linked lists, built again
/// per query and keeping its storage, so that a query allocates nothing once warm. The
/// closest pair is found by queries of growing h. The separation monitor of the vehicle
/// formation is built on it (tfc/formation/separation.hpp).

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <unordered_map>
#include <vector>

#include "tfc/core/angles.hpp"
#include "tfc/core/error.hpp"

namespace tfc {

class NeighbourGrid {
 public:
  struct Pair {
    int i = -1, j = -1;  ///< i < j; -1: none
    double distance = std::numeric_limits<double>::infinity();
  };

  /// Calls visit(i, j, distance) for every pair i < j of `points` closer than h (> 0).
  /// `spatial`: the z coordinates count (else the points are taken in the plane).
  template <class Visit>
  void pairs_within(const std::vector<Point3>& points, double h, bool spatial, Visit&& visit) {
    if (!(h > 0) || !std::isfinite(h))
      throw InputError(ErrorCode::invalid_argument, detail::concat("neighbour grid: the cell size must be > 0, got ", h));
    const int n = int(points.size());
    head_.clear();
    next_.assign(std::size_t(n), -1);
    const int dz = spatial ? 1 : 0;
    for (int k = 0; k < n; ++k) {
      const Point3& p = points[std::size_t(k)];
      const Cell c = cell_of(p, h, spatial);
      for (std::int64_t a = -1; a <= 1; ++a)
        for (std::int64_t b = -1; b <= 1; ++b)
          for (std::int64_t e = -dz; e <= dz; ++e) {
            const auto found = head_.find(key({c.x + a, c.y + b, c.z + e}));
            if (found == head_.end()) continue;
            for (int j = found->second; j >= 0; j = next_[std::size_t(j)]) {
              const Point3 d = points[std::size_t(j)] - p;
              const double dist = spatial ? norm(d) : std::hypot(d.x, d.y);
              if (dist < h) visit(j, k, dist);
            }
          }
      // Into its own cell's list (hashed keys that collide share a list: more candidates,
      // never fewer).
      auto [slot, inserted] = head_.try_emplace(key(c), k);
      if (!inserted) {
        next_[std::size_t(k)] = slot->second;
        slot->second = k;
      }
    }
  }

  /// The closest pair of `points` (at least two): queries of h = extent / sqrt(m), doubled
  /// until a pair is found; the nearest pair of a query is the closest of all.
  Pair closest(const std::vector<Point3>& points, bool spatial) {
    if (points.size() < 2) return {};
    Point3 lo = points[0], hi = points[0];
    for (const auto& p : points) {
      lo = {std::min(lo.x, p.x), std::min(lo.y, p.y), std::min(lo.z, p.z)};
      hi = {std::max(hi.x, p.x), std::max(hi.y, p.y), std::max(hi.z, p.z)};
    }
    const double extent = std::max({hi.x - lo.x, hi.y - lo.y, spatial ? hi.z - lo.z : 0.0});
    if (!std::isfinite(extent))
      throw InputError(ErrorCode::invalid_argument, "neighbour grid: a point is not finite");
    if (extent == 0) return {0, 1, 0.0};  // all at one point
    const double m = double(points.size());
    for (double h = extent / (spatial ? std::cbrt(m) : std::sqrt(m));; h *= 2) {
      Pair best;
      pairs_within(points, h, spatial, [&](int i, int j, double d) {
        if (d < best.distance) best = {i, j, d};
      });
      if (best.i >= 0) return best;
    }
  }

 private:
  struct Cell {
    std::int64_t x, y, z;
  };
  static Cell cell_of(const Point3& p, double h, bool spatial) {
    // Clamped so that a far point (or a tiny h) cannot overflow the cell index.
    const auto index = [h](double v) {
      return std::int64_t(std::clamp(std::floor(v / h), -4e18, 4e18));
    };
    return {index(p.x), index(p.y), spatial ? index(p.z) : 0};
  }
  static std::uint64_t key(const Cell& c) {
    // The cells' coordinates, mixed (splitmix64's constants).
    std::uint64_t k = std::uint64_t(c.x) * 0x9E3779B97F4A7C15ULL;
    k ^= std::uint64_t(c.y) + 0xBF58476D1CE4E5B9ULL + (k << 6) + (k >> 2);
    k ^= std::uint64_t(c.z) + 0x94D049BB133111EBULL + (k << 6) + (k >> 2);
    return k;
  }

  std::unordered_map<std::uint64_t, int> head_;  ///< a cell's first point
  std::vector<int> next_;                        ///< the next point of the same cell; -1: none
};

}  // namespace tfc
