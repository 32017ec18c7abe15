#pragma once
/// \file
/// The tensegrity formation's chain: who hangs on whom (tfc/formation/link_tree.hpp), where
/// the vehicles are (chain_geometry.hpp), and the events that change it. Each acts on
/// several of the formation's blocks at once (tfc/formation/formation_blocks.hpp), so it is
/// the formation's, not one block's: a vehicle lost (its followers re-hung on its parent,
/// keeping their positions and forces), a vehicle re-joining its slot, a visitor joining at
/// the chain's end, the safe area's crossings (area_watch.hpp: rejected, or joining) and the
/// network's ticks (network.hpp: the samples each law sees, a diverged link stopped).

#include <functional>
#include <memory>
#include <optional>
#include <utility>
#include <vector>

#include "tfc/formation/area_watch.hpp"
#include "tfc/formation/chain_geometry.hpp"
#include "tfc/formation/formation_blocks.hpp"
#include "tfc/formation/formation_config.hpp"
#include "tfc/formation/link_tree.hpp"
#include "tfc/formation/network.hpp"

namespace tfc {

class FormationChain {
 public:
  /// The formation's links (index 2..m; blocks of its diagram, which outlives the chain)
  /// and where their states start in x (index 2..m + 1), and UV1's vehicle.
  FormationChain(const FormationConfig& c, std::vector<LinkBlock*> links, std::vector<std::size_t> offsets,
                 const VirtualVehicle& leader)
      : vehicles_(c.vehicles),
        visitors_(c.visitors),
        network_config_(c.network),
        links_(std::move(links)),
        offsets_(std::move(offsets)),
        leader_(&leader),
        geometry_(c) {
    if (c.safe_area) area_.emplace(*c.safe_area);
  }

  /// The chain at t = 0 on the states x (UV1's and the links' written): the visitors out of
  /// it where they wait, the network's clocks started, the area's first look, every law
  /// re-based to no force.
  void start(double* x, double setpoint) {
    geometry_.start(vehicles_);
    network_.reset();
    std::vector<int> visitors;
    for (const auto& v : visitors_) {  // out of the chain, waiting where they are
      visitors.push_back(v.vehicle);
      geometry_.freeze(v.vehicle, v.position);
    }
    if (area_) area_->start(vehicles_, visitors_);
    tree_.emplace(vehicles_, visitors);  // the chain skips the visitors
    if (network_config_) {  // every follower starts holding its link's true state
      network_ = std::make_unique<FormationNetwork>(*network_config_, vehicles_);
      network_->start([&](int i) { return std::pair{link(i, x)[0], link(i, x)[1]}; });
      for (int i = 2; i <= vehicles_; ++i) {
        if (parent(i) != i - 1) network_->rehang(i, parent(i), 0.0, link(i, x)[0], 0.0);
        network_->set_active(i, active(i));
      }
    }
    sync_links();  // the chain laid out, the network's measurements in place
    if (area_) {
      const auto q = positions(0.0, x);
      for (int i = 2; i <= vehicles_; ++i) area_->check_start(i, q[std::size_t(i)], active(i));
    }
    for (int i = 2; i <= vehicles_; ++i) law(i).rebase(0.0, setpoint, link(i, x), seen(i));
  }

  /// Whether vehicle i's link runs (it is in the chain, and its link has not stopped).
  bool active(int vehicle) const { return tree_->linked(vehicle); }
  int parent(int vehicle) const { return tree_->parent(vehicle); }
  /// Whether start() has laid out the chain (parent() is known).
  bool started() const { return tree_.has_value(); }
  /// The followers, every parent before its followers (the order positions are placed in).
  const std::vector<int>& order() const { return tree_->order(); }
  const ChainGeometry& geometry() const { return geometry_; }
  /// The network of the run (none without one).
  const FormationNetwork* network() const { return network_.get(); }
  /// What vehicle i's law sees through the network (null without one: its link itself).
  const LinkMeasurement* seen(int vehicle) const { return network_ ? &network_->measurement(vehicle) : nullptr; }
  /// The safe area's crossings, as acted on.
  const std::vector<AreaEvent>& area_events() const { return area_ ? area_->events() : no_area_events_; }
  /// True while vehicle i is out of the chain for being outside the safe area.
  bool outside(int vehicle) const { return area_ && area_->outside(vehicle); }

  /// Where fail and re-join read the vehicles' positions (index 1..m) at t from x: by
  /// default eq. 4.1's (positions); a host whose followers are vehicles gives theirs.
  using PositionSource = std::function<std::vector<Point3>(double t, const double* x)>;
  void use_positions(PositionSource source) { positions_source_ = std::move(source); }
  /// Positions of every vehicle (index 1..m) at time t from eq. 4.1 (in space: in the
  /// virtual vehicle's heading and flight-path angle).
  std::vector<Point3> positions(double t, const double* x) const {
    std::vector<Point3> q(std::size_t(vehicles_) + 1);
    const double gamma = leader_->flight_path(x);
    q[1] = leader_->position(x);
    for (int i : tree_->order())
      q[std::size_t(i)] = active(i) ? geometry_.place(i, q[std::size_t(parent(i))], link(i, x)[0], t, x[0], gamma)
                                    : geometry_.frozen(i);
    return q;
  }

  /// The safe area's root functions, one per follower (none without an area).
  int area_roots() const { return area_ ? vehicles_ - 1 : 0; }
  void area_functions(double t, const double* x, double* g) const {
    if (!area_) return;
    const auto q = event_positions(t, x);
    for (int i = 2; i <= vehicles_; ++i) g[i - 2] = area_->root(i, q[std::size_t(i)], active(i));
  }
  /// The area's located crossings (crossed[i - 2] for vehicle i: +1 entering, -1 leaving):
  /// leaving, a vehicle is rejected (as on a failure); entering from outside the chain, it
  /// joins at the end or in its old slot.
  void on_area_crossings(double t, double* x, double setpoint, const int* crossed) {
    for (int i = 2; i <= vehicles_; ++i)
      if (const int c = crossed[i - 2]) on_area_crossing(i, t, x, setpoint, c > 0);
  }

  /// The clocks that tick at t take, send and receive their samples; a link whose distance
  /// has left its filtered setpoint by the network's divergence bound is stopped there.
  void on_network_tick(double t, double* x) {
    if (!network_) return;
    const auto formation = [&] {
      std::vector<double> s(2 * std::size_t(vehicles_ - 1));
      for (int i = 2; i <= vehicles_; ++i) std::copy_n(link(i, x), 2, s.data() + 2 * std::size_t(i - 2));
      return s;
    };
    network_->tick(t, formation, [&](int i) { return std::pair{link(i, x)[0], link(i, x)[1]}; });
    for (int i = 2; i <= vehicles_; ++i) {
      double* l = link(i, x);
      if (active(i) && network_->diverges(i, t, l[0] - l[2])) {
        geometry_.freeze(i, positions(t, x)[std::size_t(i)]);
        tree_->stop(i);  // the vehicle is still there: it goes on relaying
        links_[std::size_t(i)]->set_active(false);
        l[1] = 0;  // the link stopped where it crossed the bound
      }
    }
  }
  /// Vehicle k leaves the chain: its followers hang on its parent, keeping their forces.
  void fail(int k, double t, double* x, double setpoint) {
    if (!tree_->in_chain(k)) return;
    const auto q = event_positions(t, x);
    geometry_.freeze(k, q[std::size_t(k)]);
    if (network_) network_->set_active(k, false);
    const auto moves = tree_->fail(k);
    sync_links();
    for (const auto& r : moves) attach(r.vehicle, r.parent, t, x, q, setpoint, force(r.vehicle, x, setpoint), false);
  }
  /// Vehicle k re-joins in its slot at rest (not with the force it failed with); whoever
  /// hung there goes onto it, keeping its force.
  void rejoin(int k, double t, double* x, double setpoint) {
    if (active(k)) return;
    const auto q = event_positions(t, x);
    const auto moves = tree_->rejoin(k);
    sync_links();
    if (network_) network_->set_active(k, true);
    for (const auto& r : moves)
      attach(r.vehicle, r.parent, t, x, q, setpoint, r.vehicle == k ? 0.0 : force(r.vehicle, x, setpoint), true);
  }

  /// The law's force on vehicle i's link at x.
  double force(int vehicle, const double* x, double setpoint) const {
    return links_[std::size_t(vehicle)]->link().force(setpoint, link(vehicle, x), seen(vehicle));
  }
  /// After a jump of the inputs (a scheduled event): each running link's relay in the state
  /// its signals ask for; the switches.
  int settle(double* x, double setpoint) {
    int switches = 0;
    for (int i = 2; i <= vehicles_; ++i)
      if (active(i)) switches += law(i).settle(setpoint, link(i, x), seen(i));
    return switches;
  }

 private:
  double* link(int vehicle, double* x) const { return x + offsets_[std::size_t(vehicle)]; }
  const double* link(int vehicle, const double* x) const { return x + offsets_[std::size_t(vehicle)]; }
  FormationLink& law(int vehicle) { return links_[std::size_t(vehicle)]->link(); }
  std::vector<Point3> event_positions(double t, const double* x) const {
    return positions_source_ ? positions_source_(t, x) : positions(t, x);
  }
  /// The links run as the chain says, and read through the network if there is one.
  void sync_links() {
    for (int i = 2; i <= vehicles_; ++i) {
      links_[std::size_t(i)]->set_active(active(i));
      links_[std::size_t(i)]->see(seen(i));
    }
  }

  void on_area_crossing(int vehicle, double t, double* x, double setpoint, bool entered) {
    const auto crossing = area_->crossed(vehicle, entered, active(vehicle));
    if (crossing == AreaWatch::Crossing::rejected) {
      fail(vehicle, t, x, setpoint);
      area_->record({t, vehicle, false, 0});
    } else if (crossing == AreaWatch::Crossing::joins) {
      if (area_->area().join() == SafeArea::Join::slot) {
        rejoin(vehicle, t, x, setpoint);
      } else {  // hung on the chain's last vehicle, at rest, at the bearing it joined at: coming
                // from afar, a turn to its designed one would sweep its point through the outside
        const auto q = event_positions(t, x);
        const auto joined = tree_->join_at_tail(vehicle);
        if (network_) network_->set_active(vehicle, true);
        sync_links();
        attach(vehicle, joined.parent, t, x, q, setpoint, 0.0, false);
      }
      area_->record({t, vehicle, true, parent(vehicle)});
    }
  }
  /// Gives `vehicle`, re-hung on `new_parent` at time t, keeping its position (d and theta
  /// from the geometry) and giving its link the force `force`; with `restore`, theta
  /// then returns to the designed one.
  void attach(int vehicle, int new_parent, double t, double* x, const std::vector<Point3>& q, double setpoint,
              double force, bool restore) {
    double* l = link(vehicle, x);
    l[0] = geometry_.rehang(vehicle, q[std::size_t(new_parent)], q[std::size_t(vehicle)], t, x[0],
                            leader_->flight_path(x), restore);
    l[1] = 0;
    // The setpoint filter restarts from the new distance, so the link walks to its
    // setpoint with the filter's time constant instead of seeing a step; the law is
    // re-based so that the force stays continuous.
    l[2] = l[0];
    if (network_) network_->rehang(vehicle, new_parent, t, l[0], l[1]);
    law(vehicle).rebase(force, setpoint, l, seen(vehicle));
  }

  int vehicles_;
  std::vector<Visitor> visitors_;
  std::optional<NetworkConfig> network_config_;
  std::vector<LinkBlock*> links_;
  std::vector<std::size_t> offsets_;
  const VirtualVehicle* leader_;
  std::optional<LinkTree> tree_;
  ChainGeometry geometry_;
  std::optional<AreaWatch> area_;
  std::unique_ptr<FormationNetwork> network_;  ///< on the heap: the links hold its measurements
  PositionSource positions_source_;
  inline static const std::vector<AreaEvent> no_area_events_{};
};

}  // namespace tfc
