// The formation and guidance headers through the installed package: a chapter 4 chain of
// three links in a safe area, every follower model and the safety filter compiled in,
// simulated for 60 s; the links walk to their 26 m setpoint.
#include <cmath>
#include <iostream>
#include <tfc/formation/follower.hpp>
#include <tfc/formation/formation.hpp>
#include <tfc/formation/link_geometry.hpp>
#include <tfc/formation/mariner_follower.hpp>
#include <tfc/formation/network.hpp>
#include <tfc/formation/point_mass_follower.hpp>
#include <tfc/formation/robot_follower.hpp>
#include <tfc/formation/run_by_parts.hpp>
#include <tfc/formation/safe_area.hpp>
#include <tfc/formation/ship_follower.hpp>
#include <tfc/formation/vehicle_formation.hpp>
#include <tfc/guidance/safety_filter.hpp>
#include <tfc/sim/simulator.hpp>

int main() {
  tfc::FormationConfig c;
  c.vehicles = 4;
  c.theta = {tfc::deg2rad(135), tfc::deg2rad(225), tfc::deg2rad(315)};
  c.leader.route.waypoints = {{1000, 0}};
  c.setpoints = std::make_shared<tfc::sim::StepSequence>(std::vector<double>{0}, std::vector<double>{26});
  c.safe_area = tfc::SafeArea({{-100, -60}, {2000, -60}, {2000, 60}, {-100, 60}});
  tfc::Formation formation(c);
  const auto result = tfc::sim::simulate(formation, {0, 60, 1});
  const double d = result.table.column("link2_d_m").back();
  std::cout << "d2(60 s) = " << d << " m, outside: " << formation.chain().outside(2) << "\n";
  return std::abs(d - 26) < 0.5 && !formation.chain().outside(2) ? 0 : 1;
}
