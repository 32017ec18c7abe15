// Where a link puts its follower (tfc/formation/link_geometry.hpp): eq. 4.1, and in space
// against rotations built independently (Eigen's AngleAxis), its reduction to the plane.
#include <tfc/formation/link_geometry.hpp>

#include <Eigen/Geometry>

#include "test_helpers.hpp"

// A namespace of its own: the test programs compile their files as unity builds.
namespace tfc_test_geometry {

TEST_CASE("link geometry: eq. 4.1 in the plane") {
  const tfc::Point p{10, -5};
  const auto q = tfc::link_end(p, 26, tfc::deg2rad(135), tfc::deg2rad(30));  // theta + psi = 165 deg
  CHECK(q.x == Approx(10 + 26 * std::cos(tfc::deg2rad(165))));
  CHECK(q.y == Approx(-5 + 26 * std::sin(tfc::deg2rad(165))));
}

TEST_CASE("link geometry: azimuth and elevation in the frame of heading and flight-path angle") {
  using Eigen::AngleAxisd, Eigen::Vector3d;
  for (double theta : {0.0, 135.0, 225.0, 315.0})
    for (double phi : {-20.0, 0.0, 15.0})
      for (double psi : {0.0, 30.0, -100.0})
        for (double gamma : {-8.0, 0.0, 10.0}) {
          const double t = tfc::deg2rad(theta), f = tfc::deg2rad(phi), s = tfc::deg2rad(psi), g = tfc::deg2rad(gamma);
          // Body axes: x along the velocity, z up; nose up by gamma is a rotation of -gamma
          // about the body's y (left) axis, then the heading about the vertical.
          const Vector3d body(std::cos(f) * std::cos(t), std::cos(f) * std::sin(t), std::sin(f));
          const Vector3d expected = AngleAxisd(s, Vector3d::UnitZ()) * (AngleAxisd(-g, Vector3d::UnitY()) * body);
          const tfc::Point3 p{1, 2, 3};
          const auto q = tfc::link_end(p, 40, t, f, s, g);
          CHECK(q.x == Approx(1 + 40 * expected.x()).margin(1e-12));
          CHECK(q.y == Approx(2 + 40 * expected.y()).margin(1e-12));
          CHECK(q.z == Approx(3 + 40 * expected.z()).margin(1e-12));
          const auto u = tfc::link_direction(t, f, s, g);
          CHECK(std::hypot(u.x, u.y, u.z) == Approx(1).epsilon(1e-15));
          if (phi == 0 && gamma == 0) {  // level flight, no elevation: eq. 4.1, at the parent's height
            const auto planar = tfc::link_end(tfc::Point{1, 2}, 40, t, s);
            CHECK(q.x == Approx(planar.x).margin(1e-12));
            CHECK(q.y == Approx(planar.y).margin(1e-12));
            CHECK(q.z == 3);
          }
        }
  // A link straight ahead of a climbing leader heading north points north and up.
  const auto u = tfc::link_direction(0, 0, tfc::deg2rad(90), tfc::deg2rad(30));
  CHECK(u.x == Approx(0).margin(1e-15));
  CHECK(u.y == Approx(std::cos(tfc::deg2rad(30))));
  CHECK(u.z == Approx(0.5));
}

TEST_CASE("link geometry: the tensegrity point's velocity is the derivative of its position") {
  // A parent moving along a curve, a frame turning and pitching, a link stretching and
  // swinging: link_target's velocity against central differences of its position.
  const auto at = [](double t) {
    tfc::VehiclePose parent, frame;
    parent.position = {3 * t, std::sin(t), 0.5 * t * t};
    parent.velocity = {3, std::cos(t), t};
    frame.heading = 0.3 * t;
    frame.heading_rate = 0.3;
    frame.flight_path = 0.1 * std::sin(t);
    frame.flight_path_rate = 0.1 * std::cos(t);
    const tfc::LinkShape link{26 + 4 * t, 4, 2.3 + 0.2 * t, 0.2, tfc::deg2rad(10)};
    return tfc::link_target(parent, frame, link);
  };
  for (double t : {0.0, 0.7, 2.0}) {
    const double h = 1e-5;
    const auto a = at(t + h).position, b = at(t - h).position, v = at(t).velocity;
    CHECK(v.x == Approx((a.x - b.x) / (2 * h)).epsilon(1e-6));
    CHECK(v.y == Approx((a.y - b.y) / (2 * h)).epsilon(1e-6));
    CHECK(v.z == Approx((a.z - b.z) / (2 * h)).epsilon(1e-6));
  }
}

}  // namespace tfc_test_geometry
