#pragma once
/// \file
/// The safe area of a formation (issue 15, SPEC section 8): a polygon in the plane, in
/// space with an altitude band, and the signed distance to its boundary (positive inside),
/// whose zero is the located event of a vehicle leaving or entering. The geometry is
/// Boost.Geometry's: the polygon is checked valid (closed, not self-intersecting, some
/// area) and its orientation corrected.
///
/// Header-only by default. tfc's own programs compile the geometry once (CMake target
/// tfc_geometry, src/geometry.cpp, which defines TFC_PRECOMPILED_GEOMETRY for its users):
/// Boost.Geometry's instantiations cost seconds in every unit that sees them.

#include <algorithm>
#include <limits>
#include <memory>
#include <string>
#include <vector>

#include "tfc/core/angles.hpp"
#include "tfc/core/error.hpp"

namespace tfc {

class SafeArea {
 public:
  /// Where a vehicle that enters joins the chain: hung on the chain's last vehicle, or in
  /// its old slot (as a re-join).
  enum class Join { end, slot };

  /// `vertices` in order (closed or not); the altitude band [floor, ceiling] in space; a
  /// vehicle joins once `join_margin` inside (a hysteresis: one just joined is not
  /// rejected at once by the velocity it came in with).
  SafeArea(const std::vector<Point>& vertices, double floor = -std::numeric_limits<double>::infinity(),
           double ceiling = std::numeric_limits<double>::infinity(), Join join = Join::end, double join_margin = 1);

  Join join() const { return join_; }
  double join_margin() const { return join_margin_; }
  bool has_band() const { return floor_ > -std::numeric_limits<double>::infinity() || ceiling_ < std::numeric_limits<double>::infinity(); }

  /// The distance from p to the area's boundary, positive inside, negative outside: in
  /// the plane the polygon's; in space also the band's (the nearer of the two limits).
  double signed_distance(const Point3& p) const {
    double d = polygon_signed_distance(p.x, p.y);
    if (has_band()) d = std::min({d, p.z - floor_, ceiling_ - p.z});
    return d;
  }
  bool contains(const Point3& p) const { return signed_distance(p) > 0; }
  /// The polygon's vertices, closed (the first again at the end).
  std::vector<Point> vertices() const;

 private:
  struct Geometry;  // Boost.Geometry's polygon and its boundary
  double polygon_signed_distance(double x, double y) const;

  std::shared_ptr<const Geometry> geometry_;
  double floor_ = -std::numeric_limits<double>::infinity(), ceiling_ = std::numeric_limits<double>::infinity();
  Join join_ = Join::end;
  double join_margin_ = 1;
};

}  // namespace tfc

#if !defined(TFC_PRECOMPILED_GEOMETRY) || defined(TFC_INSTANTIATE_GEOMETRY)
#if defined(__GNUC__)
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"  // inside Boost.Geometry's rescaling, at -O3
#endif
#include <boost/geometry.hpp>  // the algorithms with their default strategies
#include <boost/geometry/geometries/linestring.hpp>
#include <boost/geometry/geometries/point_xy.hpp>
#include <boost/geometry/geometries/polygon.hpp>
#include <cmath>

#ifdef TFC_INSTANTIATE_GEOMETRY
#define TFC_GEOMETRY_INLINE
#else
#define TFC_GEOMETRY_INLINE inline
#endif

namespace tfc {

struct SafeArea::Geometry {
  using XY = boost::geometry::model::d2::point_xy<double>;
  boost::geometry::model::polygon<XY> polygon;
  boost::geometry::model::linestring<XY> boundary;
};

TFC_GEOMETRY_INLINE SafeArea::SafeArea(const std::vector<Point>& vertices, double floor, double ceiling, Join join,
                                       double join_margin)
    : floor_(floor), ceiling_(ceiling), join_(join), join_margin_(join_margin) {
  if (!(join_margin >= 0) || !std::isfinite(join_margin))
    throw InputError(ErrorCode::invalid_argument, detail::concat("safe area: the join margin must be >= 0, got ", join_margin));
  if (vertices.size() < 3)
    throw InputError(ErrorCode::invalid_argument,
                     detail::concat("safe area: a polygon needs at least 3 vertices, got ", vertices.size()));
  auto g = std::make_shared<Geometry>();
  for (const auto& v : vertices) {
    if (!std::isfinite(v.x) || !std::isfinite(v.y))
      throw InputError(ErrorCode::invalid_argument, "safe area: a vertex is not finite");
    boost::geometry::append(g->polygon.outer(), Geometry::XY(v.x, v.y));
  }
  boost::geometry::correct(g->polygon);  // closes the ring, orders it as the type wants
  if (boost::geometry::intersects(g->polygon))  // a crossing ring has no orientation to correct
    throw InputError(ErrorCode::invalid_argument, "safe area: the polygon intersects itself");
  std::string why;
  if (!boost::geometry::is_valid(g->polygon, why))
    throw InputError(ErrorCode::invalid_argument, "safe area: the polygon is not valid: " + why);
  if (!(floor < ceiling))
    throw InputError(ErrorCode::invalid_argument,
                     detail::concat("safe area: the altitude band needs floor < ceiling, got [", floor, ", ", ceiling, "]"));
  g->boundary.assign(g->polygon.outer().begin(), g->polygon.outer().end());
  geometry_ = std::move(g);
}

TFC_GEOMETRY_INLINE std::vector<Point> SafeArea::vertices() const {
  std::vector<Point> out;
  for (const auto& v : geometry_->polygon.outer()) out.push_back({v.x(), v.y()});
  return out;
}

TFC_GEOMETRY_INLINE double SafeArea::polygon_signed_distance(double x, double y) const {
  const Geometry::XY q(x, y);
  const double to_edge = boost::geometry::distance(q, geometry_->boundary);
  return boost::geometry::within(q, geometry_->polygon) ? to_edge : -to_edge;
}

}  // namespace tfc

#undef TFC_GEOMETRY_INLINE
#if defined(__GNUC__)
#pragma GCC diagnostic pop
#endif
#endif
