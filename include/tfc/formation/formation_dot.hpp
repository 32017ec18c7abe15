#pragma once
/// \file
/// A formation's parts drawn as Graphviz DOT text (`dot -Tpng`), from the formation
/// itself once it has laid out its chain (Formation::initial_state): the virtual vehicle,
/// a box per follower's link with its states and whether its law is linear between events,
/// an arrow from each link's reference vehicle as the chain hangs (tfc::LinkTree), the
/// signal sources every link reads (the setpoints, the disturbance), and the event sources
/// with dashed arrows to what they act on (failures and re-joins, gusts, the safe area, the
/// network's clocks). `formation_sim --scenario FILE --dot` prints it; scripts/figures.sh
/// renders docs/figures/*_formation.png with it.

#include <set>
#include <sstream>
#include <string>

#include "tfc/formation/formation.hpp"
#include "tfc/sim/diagram_dot.hpp"

namespace tfc {

/// `followers`: what a follower is beyond its link (a vehicle model's name; empty: the
/// kinematic chain of eq. 4.1).
inline std::string to_dot(const Formation& f, const std::string& title, const std::string& followers = "") {
  if (!f.chain().started())
    throw InputError(ErrorCode::invalid_argument, "formation diagram: lay out the chain first (initial_state)");
  using sim::detail::dot_quoted;
  const auto& c = f.config();
  const auto uv = [](int i) { return "UV" + std::to_string(i); };
  const auto label = [](std::initializer_list<std::string> lines) {  // each line quoted as text
    std::string joined;
    for (const auto& line : lines) {
      const auto quoted = dot_quoted(line);
      if (!joined.empty()) joined += "\\n";
      joined += quoted.substr(1, quoted.size() - 2);
    }
    return "\"" + joined + "\"";
  };
  std::ostringstream out;
  out << "digraph " << dot_quoted(title) << " {\n  rankdir=LR;\n  label=" << dot_quoted(title)
      << ";\n  node [shape=box, style=rounded, fontname=Helvetica];\n  edge [fontname=Helvetica, fontsize=10];\n";
  out << "  UV1 [label="
      << label({"UV1 virtual vehicle", std::string(c.leader.aircraft ? "fixed wing" : "Nomoto ship") + ", LQR servo autopilot",
                std::to_string(Formation::leader_states) + " states, waypoint root"})
      << "];\n";
  const Law& law = f.link_law();
  const std::string kind = law.switching() ? "switching (located roots)" : law.affine() ? "linear between events" : "nonlinear";
  for (int i = 2; i <= c.vehicles; ++i) {
    const bool in_chain = f.chain().active(i);
    out << "  " << uv(i) << " [label="
        << label({uv(i) + " link: spring-mass-damper + law", std::to_string(f.link_size()) + " states, " + kind,
                  followers.empty() ? "eq. 4.1 position" : "follower: " + followers, in_chain ? "in the chain" : "out of the chain"})
        << (in_chain ? "" : ", style=\"rounded,dashed\"") << "];\n";
    if (in_chain) out << "  " << uv(f.chain().parent(i)) << " -> " << uv(i) << " [label=\"reference vehicle\"];\n";
  }
  const auto source = [&](const std::string& id, const std::string& label, bool event) {
    out << "  " << id << " [shape=" << (event ? "diamond" : "ellipse") << ", label=" << dot_quoted(label) << "];\n";
  };
  const auto to_links = [&](const std::string& id, const std::string& label, bool dashed) {
    for (int i = 2; i <= c.vehicles; ++i)
      out << "  " << id << " -> " << uv(i) << " [label=" << dot_quoted(label) << (dashed ? ", style=dashed" : "") << "];\n";
  };
  source("setpoints", "setpoint steps", false);
  to_links("setpoints", "d*", false);
  if (c.disturbance) {
    source("disturbance", "disturbance w(t)", false);
    to_links("disturbance", "w", false);
  }
  if (!c.events.empty()) {
    source("events", "failures, re-joins", true);
    std::set<int> hit;
    for (const auto& e : c.events) hit.insert(e.vehicle);
    for (int i : hit) out << "  events -> " << uv(i) << " [style=dashed];\n";
  }
  if (!c.gusts.empty()) {
    source("gusts", "gusts", true);
    std::set<int> hit;
    for (const auto& g : c.gusts) hit.insert(g.vehicle);
    for (int i : hit) out << "  gusts -> " << uv(i) << " [style=dashed, label=\"force\"];\n";
  }
  if (c.safe_area) {
    source("area", "safe area (a root per follower)", true);
    to_links("area", "reject / join", true);
  }
  if (c.network) {
    source("network", "network clocks and channels", true);
    to_links("network", "(d, d') as received", true);
  }
  out << "}\n";
  return out.str();
}

}  // namespace tfc
