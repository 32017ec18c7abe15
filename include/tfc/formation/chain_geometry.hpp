#pragma once
/// \file
/// Where a formation's vehicles are (eq. 4.1; in space with the links' elevations,
/// tfc/formation/link_geometry.hpp): each follower at its link's distance d from its
/// reference vehicle, at the link's orientation theta (and elevation phi) relative to the
/// virtual vehicle's heading psi (and flight-path angle gamma). A re-hung link keeps the
/// follower where it is, its angles then returning to the designed ones as a first-order
/// lag (or staying, for a vehicle that joined at the tail); a vehicle out of the chain stays
/// where it left it.

#include <cmath>
#include <vector>

#include "tfc/core/angles.hpp"
#include "tfc/formation/formation_config.hpp"
#include "tfc/formation/link_geometry.hpp"

namespace tfc {

class ChainGeometry {
 public:
  explicit ChainGeometry(const FormationConfig& c)
      : theta0_(c.theta), phi0_(c.phi), tau_(c.orientation_time_constant), spatial_(in_space(c)) {}

  /// In space: an aircraft leads, or a link has an elevation.
  bool spatial() const { return spatial_; }
  /// Every link at its designed angles, nobody out of the chain.
  void start(int vehicles) {
    const auto n = std::size_t(vehicles) + 1;
    theta_.assign(n, Rebased{});
    phi_.assign(n, Rebased{});
    frozen_.assign(n, Point3{});
    for (int i = 2; i <= vehicles; ++i) {
      theta_[std::size_t(i)] = {designed_theta(i), designed_theta(i), 0.0};
      phi_[std::size_t(i)] = {designed_phi(i), designed_phi(i), 0.0};
    }
  }

  /// The orientation of vehicle i's link at t [rad], relative to the virtual vehicle's heading.
  double theta(int vehicle, double t) const { return theta_[std::size_t(vehicle)].at(t, tau_); }
  /// The elevation of vehicle i's link at t [rad].
  double phi(int vehicle, double t) const { return phi_[std::size_t(vehicle)].at(t, tau_); }
  /// Vehicle i's link as geometry at t, from its states l.
  LinkShape shape(int vehicle, double t, const double* l) const {
    const auto& angle = theta_[std::size_t(vehicle)];
    return {l[0], l[1], angle.at(t, tau_), angle.rate(t, tau_), phi(vehicle, t)};
  }

  /// Vehicle i, out of the chain, stays at q.
  void freeze(int vehicle, const Point3& q) { frozen_[std::size_t(vehicle)] = q; }
  const Point3& frozen(int vehicle) const { return frozen_[std::size_t(vehicle)]; }

  /// Vehicle i in the chain at t: d from its parent's position, psi and gamma the virtual
  /// vehicle's.
  Point3 place(int vehicle, const Point3& parent, double d, double t, double psi, double gamma) const {
    if (spatial_) return link_end(parent, d, theta(vehicle, t), phi(vehicle, t), psi, gamma);
    const Point p = link_end(Point{parent.x, parent.y}, d, theta(vehicle, t), psi);  // eq. 4.1 as written
    return {p.x, p.y, 0.0};
  }

  /// Vehicle i at v re-hung at t on a parent at p: its link's distance (returned) and
  /// angles from the geometry; with `restore`, the angles then return to the designed ones.
  double rehang(int vehicle, const Point3& p, const Point3& v, double t, double psi, double gamma, bool restore) {
    const double dx = v.x - p.x, dy = v.y - p.y, dz = v.z - p.z;
    double geometric = std::atan2(dy, dx) - psi, elevation = 0;
    if (spatial_) {  // the azimuth and elevation in the virtual vehicle's frame (link_direction inverted)
      const double px = dx * std::cos(psi) + dy * std::sin(psi), py = -dx * std::sin(psi) + dy * std::cos(psi);
      const double bx = px * std::cos(gamma) + dz * std::sin(gamma), bz = -px * std::sin(gamma) + dz * std::cos(gamma);
      geometric = std::atan2(py, bx);
      elevation = std::atan2(bz, std::hypot(bx, py));
    }
    theta_[std::size_t(vehicle)] = {geometric, restore ? designed_theta(vehicle) : geometric, t};
    if (spatial_) phi_[std::size_t(vehicle)] = {elevation, restore ? designed_phi(vehicle) : elevation, t};
    return spatial_ ? std::sqrt(dx * dx + dy * dy + dz * dz) : std::hypot(dx, dy);
  }

 private:
  /// An angle re-based at t0 from `from`, approaching `to` with the time constant tau.
  struct Rebased {
    double from = 0, to = 0, t0 = 0;
    double at(double t, double tau) const {
      return from == to ? to : to + wrap_angle(from - to) * std::exp(-(t - t0) / tau);
    }
    double rate(double t, double tau) const {
      return from == to ? 0.0 : -wrap_angle(from - to) * std::exp(-(t - t0) / tau) / tau;
    }
  };
  double designed_theta(int vehicle) const { return theta0_[std::size_t(vehicle - 2)]; }
  double designed_phi(int vehicle) const { return phi0_.empty() ? 0.0 : phi0_[std::size_t(vehicle - 2)]; }

  std::vector<double> theta0_, phi0_;  ///< the designed angles of the links of vehicles 2..m
  double tau_;                         ///< the orientation time constant [s]
  bool spatial_;
  std::vector<Rebased> theta_, phi_;  ///< index 2..m
  std::vector<Point3> frozen_;        ///< where each vehicle out of the chain stays
};

}  // namespace tfc
