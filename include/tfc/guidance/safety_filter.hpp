#pragma once
/// \file
/// Obstacle avoidance as a safety filter on a vehicle's tracking command (issue 15, SPEC
/// section 8): a control-barrier-function filter after the Robotarium's barrier
/// certificates (Wang, Ames, Egerstedt 2017), for vehicles commanded by an acceleration
/// (double integrators), so with the second-order (exponential) barrier
///   h'' + k1 h' + k0 h >= 0,  h = |p - p_o|^2 - R^2,
/// for every obstacle (R its radius and the margin) and every other vehicle (R the
/// separation; a vehicle that filters too takes half of the pair's constraint, as the
/// Robotarium's do, one that does not is taken as not accelerating). If h(0) >= 0 and
/// s^2 + k1 s + k0 is Hurwitz with h'(0) + k1' h(0) >= 0, h stays >= 0. The filter changes
/// the command as little as possible:
///   minimise |a - a_track|^2  subject to the barriers and |a| within the bound,
/// a small QP (tfc/linalg/small_qp.hpp). The bound, a ball, enters as a polytope inscribed
/// in it (a 16-gon, within 2 % of the ball; in space 32 faces, within 10 %). Where the
/// barriers and the bound cannot all hold, one slack variable relaxes the barriers under an
/// exact penalty (zero wherever they can hold), and the result says it was infeasible, by
/// how much: never silently.
///
/// Obstacles are circles (spheres in space) and polygons (in space vertical prisms); for
/// a polygon the barrier is taken on its nearest boundary point: on an edge h'' uses the
/// velocity across the edge only, at a vertex all of it.

#include <algorithm>
#include <cmath>
#include <limits>
#include <memory>
#include <vector>

#include "tfc/core/angles.hpp"
#include "tfc/core/error.hpp"
#include "tfc/formation/safe_area.hpp"
#include "tfc/linalg/small_qp.hpp"

namespace tfc {

struct Obstacle {
  Point3 center;  ///< a circle's (a sphere's in space)
  double radius = 0;
  std::shared_ptr<const SafeArea> polygon;  ///< a polygon's geometry instead (Boost.Geometry's, as the safe area's)
  std::vector<Point> vertices;             ///< its vertices, closed

  static Obstacle circle(Point3 c, double r) {
    if (!(r > 0)) throw InputError(ErrorCode::invalid_argument, detail::concat("obstacle: a radius must be > 0, got ", r));
    Obstacle o;
    o.center = c;
    o.radius = r;
    return o;
  }
  static Obstacle polygon_of(const std::vector<Point>& vertices) {
    Obstacle o;
    o.polygon = std::make_shared<const SafeArea>(vertices);
    o.vertices = o.polygon->vertices();
    return o;
  }

  /// The nearest point of the obstacle's surface to p, and whether p is inside it; in the
  /// plane of p (a polygon is a vertical prism).
  struct Nearest {
    Point3 point;
    bool inside = false;
    bool at_vertex = false;  ///< a polygon's vertex (or a circle: its h'' takes all the velocity)
  };
  Nearest nearest(const Point3& p, bool spatial) const {
    if (!polygon) {
      const Point3 d = p - center;
      const double n = norm(d);
      const Point3 u = n > 0 ? (1 / n) * d : Point3{1, 0, 0};
      return {center + radius * u, n < radius, true};
    }
    Nearest best;
    double best_d2 = std::numeric_limits<double>::infinity();
    for (std::size_t k = 0; k + 1 < vertices.size(); ++k) {
      const Point a = vertices[k], b = vertices[k + 1];
      const double ex = b.x - a.x, ey = b.y - a.y, len2 = ex * ex + ey * ey;
      double s = len2 > 0 ? ((p.x - a.x) * ex + (p.y - a.y) * ey) / len2 : 0.0;
      const bool vertex = s <= 0 || s >= 1;
      s = std::clamp(s, 0.0, 1.0);
      const Point3 q{a.x + s * ex, a.y + s * ey, p.z};
      const double d2 = (p.x - q.x) * (p.x - q.x) + (p.y - q.y) * (p.y - q.y);
      if (d2 < best_d2) {
        best_d2 = d2;
        best = {q, false, vertex};
      }
    }
    best.inside = polygon->contains(p);
    (void)spatial;
    return best;
  }
  /// The distance from p to the obstacle's surface, negative inside.
  double clearance(const Point3& p, bool spatial) const {
    const auto n = nearest(p, spatial);
    const double d = norm(p - n.point);
    return n.inside ? -d : d;
  }
};

struct SafetyFilterConfig {
  std::vector<Obstacle> obstacles;
  double margin = 2;      ///< [m] kept from every obstacle's surface
  double separation = 5;  ///< [m] kept between any two vehicles
  /// The barrier's gains: the roots of s^2 + k1 s + k0 (both -1/s here: critically damped
  /// at 1 rad/s by default).
  double k1 = 2, k0 = 1;
  void check() const {
    const auto fail = [](const char* what, double v) {
      throw InputError(ErrorCode::invalid_argument, detail::concat("safety filter: ", what, ", got ", v));
    };
    if (!(margin >= 0) || !std::isfinite(margin)) fail("the margin must be >= 0", margin);
    if (!(separation >= 0) || !std::isfinite(separation)) fail("the separation must be >= 0", separation);
    if (!(k1 > 0) || !std::isfinite(k1)) fail("k1 must be > 0", k1);
    if (!(k0 > 0) || !std::isfinite(k0)) fail("k0 must be > 0", k0);
  }
};

/// Another vehicle, as the filter of one vehicle sees it.
struct Neighbour {
  Point3 position, velocity;
  bool filters = false;  ///< it runs the filter too (it takes half of the pair's barrier)
};

struct FilterResult {
  Point3 acceleration;
  int active = 0;           ///< barriers active at the optimum
  bool modified = false;    ///< the command was changed
  double slack = 0;         ///< > 0: the barriers could not all hold within the bound, by this much
  bool infeasible() const { return slack > 0; }
};

class SafetyFilter {
 public:
  explicit SafetyFilter(SafetyFilterConfig c) : c_(std::move(c)) { c_.check(); }
  const SafetyFilterConfig& config() const { return c_; }

  /// The least clearance from p to any obstacle's surface (infinite without obstacles).
  double clearance(const Point3& p, bool spatial) const {
    double least = std::numeric_limits<double>::infinity();
    for (const auto& o : c_.obstacles) least = std::min(least, o.clearance(p, spatial));
    return least;
  }

  /// The filtered command of a vehicle at (p, v) tracking with a_track, its acceleration
  /// bounded by a_max, among `others`.
  FilterResult filter(const Point3& p, const Point3& v, const Point3& a_track, double a_max,
                      const std::vector<Neighbour>& others, bool spatial) const;

 private:
  /// The bound's polytope: the unit normals of its faces, and the distance of the faces
  /// that puts its vertices on the unit sphere (inscribed: every command within it is
  /// within the bound). In the plane a regular 16-gon; in space the 32 directions of the
  /// icosahedron's vertices and the dodecahedron's, the faces' distance found from the
  /// polytope's vertices (every feasible intersection of three faces).
  struct Polytope {
    std::vector<Eigen::Vector3d> normals;
    double inscribed = 1;
  };
  static const Polytope& bound_polytope(bool spatial);

  SafetyFilterConfig c_;
};

}  // namespace tfc

// Compiled once with the safe area's geometry (TFC_PRECOMPILED_GEOMETRY, src/geometry.cpp).
#if !defined(TFC_PRECOMPILED_GEOMETRY) || defined(TFC_INSTANTIATE_GEOMETRY)
#ifdef TFC_INSTANTIATE_GEOMETRY
#define TFC_FILTER_INLINE
#else
#define TFC_FILTER_INLINE inline
#endif
namespace tfc {

TFC_FILTER_INLINE FilterResult SafetyFilter::filter(const Point3& p, const Point3& v, const Point3& a_track, double a_max,
                                                 const std::vector<Neighbour>& others, bool spatial) const {
  const int n = spatial ? 3 : 2;
  std::vector<Eigen::Vector3d> rows;  // barrier rows: g . a >= c
  std::vector<double> rhs;
  const auto barrier = [&](const Point3& delta, double h, double h_dot, double velocity_term, double share) {
    // h'' = velocity_term + 2 delta . a  >=  -k1 h' - k0 h, scaled by `share` of the pair
    rows.emplace_back(2 * delta.x, 2 * delta.y, 2 * delta.z);
    rhs.push_back(share * (-velocity_term - c_.k1 * h_dot - c_.k0 * h));
  };
  const auto planar = [&](Point3 q) { return spatial ? q : Point3{q.x, q.y, 0.0}; };
  for (const auto& o : c_.obstacles) {
    if (!o.polygon) {  // about the centre: |p - c|^2 - (r + margin)^2
      const Point3 d = planar(p - o.center);
      const double Rc = o.radius + c_.margin;
      barrier(d, dot(d, d) - Rc * Rc, 2 * dot(d, v), 2 * dot(planar(v), planar(v)), 1.0);
      continue;
    }
    // A polygon: the squared distance to its nearest boundary point q (in the plane: a
    // prism). q slides along an edge, so h' = 2 (p - q) . v; h'' takes the velocity across
    // the edge, or all of it at a vertex.
    const auto near = o.nearest(p, spatial);
    const Point3 delta{p.x - near.point.x, p.y - near.point.y, 0.0}, vh{v.x, v.y, 0.0};
    const double d2 = dot(delta, delta), R = c_.margin;
    const double moving = near.at_vertex ? dot(vh, vh) : (d2 > 0 ? dot(delta, vh) * dot(delta, vh) / d2 : 0.0);
    if (!near.inside)
      barrier(delta, d2 - R * R, 2 * dot(delta, vh), 2 * moving, 1.0);
    else  // inside (never from a safe start): h = -d^2 - R^2, pushed out towards q
      barrier(-1.0 * delta, -d2 - R * R, -2 * dot(delta, vh), -2 * moving, 1.0);
  }
  for (const auto& other : others) {
    const Point3 d = planar(p - other.position), dv = planar(v - other.velocity);
    const double S = c_.separation;
    barrier(d, dot(d, d) - S * S, 2 * dot(d, dv), 2 * dot(dv, dv), other.filters ? 0.5 : 1.0);
  }
  // The bound's polytope inscribed in the ball: its faces n . a <= c a_max.
  const auto& bound = bound_polytope(spatial);
  const int barriers = int(rows.size()), limits = int(bound.normals.size());
  // Variables [a; s], the slack s >= 0 on every barrier, at the exact penalty
  // |a - a_track|^2 + (s + rho)^2: its slope 2 rho at s = 0 passes any barrier's
  // multiplier, so s stays 0 wherever the barriers can hold.
  const double rho = 1e6;
  Eigen::MatrixXd A = Eigen::MatrixXd::Zero(barriers + limits + 1, n + 1);
  Eigen::VectorXd b(barriers + limits + 1), x0 = Eigen::VectorXd::Zero(n + 1);
  for (int k = 0; k < barriers; ++k) {
    A.row(k).head(n) = rows[std::size_t(k)].head(n).transpose();
    A(k, n) = 1;
    b(k) = rhs[std::size_t(k)];
  }
  for (int k = 0; k < limits; ++k) {
    A.row(barriers + k).head(n) = -bound.normals[std::size_t(k)].head(n).transpose();
    b(barriers + k) = -bound.inscribed * a_max;
  }
  A(barriers + limits, n) = 1;  // s >= 0
  b(barriers + limits) = 0;
  // The tracking command, brought into the bound's polygon first (as the vehicle would
  // clip it), is the point to stay nearest to.
  Eigen::Vector3d track(a_track.x, a_track.y, spatial ? a_track.z : 0.0);
  x0.head(n) = track.head(n);
  x0(n) = -rho;
  const auto qp = solve_small_qp(x0, A, b);
  FilterResult r;
  if (qp.status != SmallQpResult::Status::solved)  // the bound alone is always feasible: never here
    throw SolverError(ErrorCode::solver_failure, "safety filter: the relaxed program has no solution");
  r.acceleration = {qp.x(0), qp.x(1), spatial ? qp.x(2) : 0.0};
  const double scale = barriers > 0 ? 1 + b.head(barriers).cwiseAbs().maxCoeff() : 1.0;
  r.slack = qp.x(n) > 1e-8 * scale ? qp.x(n) : 0.0;  // past the rounding of s + rho (1e-10)
  for (int k : qp.active) r.active += k < barriers ? 1 : 0;
  r.modified = r.active > 0;  // a barrier binds (not the bound's own facets)
  return r;
}

TFC_FILTER_INLINE const SafetyFilter::Polytope& SafetyFilter::bound_polytope(bool spatial) {
  static const Polytope plane = [] {
    Polytope p;
    const int sides = 16;
    for (int k = 0; k < sides; ++k) p.normals.emplace_back(std::cos(2 * pi * k / sides), std::sin(2 * pi * k / sides), 0);
    p.inscribed = std::cos(pi / sides);
    return p;
  }();
  static const Polytope space = [] {
    Polytope p;
    const double g = (1 + std::sqrt(5.0)) / 2;
    for (double s1 : {1.0, -1.0})
      for (double s2 : {1.0, -1.0}) {
        for (const Eigen::Vector3d& v : {Eigen::Vector3d(0, s1, s2 * g), Eigen::Vector3d(s1, s2 * g, 0), Eigen::Vector3d(s2 * g, 0, s1),
                                        Eigen::Vector3d(0, s1 / g, s2 * g), Eigen::Vector3d(s1 / g, s2 * g, 0),
                                        Eigen::Vector3d(s2 * g, 0, s1 / g)})
          p.normals.push_back(v.normalized());
        for (double s3 : {1.0, -1.0}) p.normals.push_back(Eigen::Vector3d(s1, s2, s3).normalized());
      }
    double farthest = 1;  // of the faces at distance 1
    const auto m = p.normals.size();
    for (std::size_t i = 0; i < m; ++i)
      for (std::size_t j = i + 1; j < m; ++j)
        for (std::size_t k = j + 1; k < m; ++k) {
          Eigen::Matrix3d M;
          M << p.normals[i].transpose(), p.normals[j].transpose(), p.normals[k].transpose();
          if (std::abs(M.determinant()) < 1e-9) continue;
          const Eigen::Vector3d x = M.partialPivLu().solve(Eigen::Vector3d::Ones());
          bool inside = true;
          for (const auto& nrm : p.normals) inside = inside && nrm.dot(x) <= 1 + 1e-9;
          if (inside) farthest = std::max(farthest, x.norm());
        }
    p.inscribed = 1 / farthest;
    return p;
  }();
  return spatial ? space : plane;
}

}  // namespace tfc
#undef TFC_FILTER_INLINE
#endif
