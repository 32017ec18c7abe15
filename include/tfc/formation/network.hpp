#pragma once
/// \file
/// The network between a formation's vehicles (issue 15, SPEC section 8): what each
/// follower's link law sees of its link, and when. Every vehicle has a clock of the same
/// period, with a phase of its own (or all together); at its ticks a vehicle takes or
/// receives samples, and its law uses the newest sample it holds until its next tick
/// (a zero-order hold). A sample is a timestamped state: every link's distance and rate,
/// with the measurement noise of whoever takes it. Three architectures:
/// - `sensor`: each follower measures its own link at its ticks (as the NXT's ultrasonic
///   sensor does), through a channel that is the sensor's latency;
/// - `broadcast`: the leader (the virtual vehicle, which holds the formation's state)
///   sends its sample to every follower, one hop each;
/// - `relay`: the leader sends to its followers, and each vehicle forwards what it last
///   received to its own, at its ticks: the link at depth j waits for j hops.
/// Each hop is a sim::Channel (latency, jitter, losses, bandwidth). A follower whose link
/// is re-hung takes no sample older than the re-hanging.

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <memory>
#include <vector>

#include "tfc/sim/channel.hpp"
#include "tfc/sim/signals.hpp"

namespace tfc {

enum class NetworkArchitecture { sensor, broadcast, relay };
inline const char* to_string(NetworkArchitecture a) {
  return a == NetworkArchitecture::sensor ? "sensor" : a == NetworkArchitecture::broadcast ? "broadcast" : "relay";
}

struct NetworkConfig {
  NetworkArchitecture architecture = NetworkArchitecture::broadcast;
  sim::ChannelConfig channel;  ///< every hop's; its period is every vehicle's clock period
  bool own_clocks = true;      ///< each vehicle's clock has its own phase (uniform in a period); false: one clock
  double distance_noise = 0;   ///< [m], standard deviation of a sample's distance
  double rate_noise = 0;       ///< [m/s], of its rate
  /// [m]: a link whose distance leaves its filtered setpoint by more is declared diverged
  /// (and stopped, so that the run goes on and every link's fate is seen).
  double divergence = 100;
  std::uint64_t seed = 1;

  void check() const {
    channel.check();
    const auto fail = [](const char* what, double v) {
      throw InputError(ErrorCode::invalid_argument, detail::concat("network: ", what, ", got ", v));
    };
    if (!(distance_noise >= 0) || !std::isfinite(distance_noise)) fail("distance_noise must be >= 0", distance_noise);
    if (!(rate_noise >= 0) || !std::isfinite(rate_noise)) fail("rate_noise must be >= 0", rate_noise);
    if (!(divergence > 0)) fail("divergence must be > 0", divergence);
  }
};

/// What a follower's law sees of its link: the distance and rate of the sample it holds,
/// and when that sample was taken.
struct LinkMeasurement {
  double distance = 0, rate = 0, taken = 0;
};

/// The counts of a run's messages, over every channel.
struct NetworkStats {
  long sent = 0, lost = 0, replaced = 0, received = 0;
  long ticks = 0;
  double max_age = 0;  ///< the oldest sample a law used [s]
};

class FormationNetwork {
 public:
  /// Every link's [distance, rate], the link of vehicle i at 2 (i - 2); shared, as every
  /// follower of a broadcast receives the same one.
  using Snapshot = std::shared_ptr<const std::vector<double>>;

  FormationNetwork(NetworkConfig config, int vehicles) : c_(config), m_(vehicles), random_(config.seed) {
    c_.check();
  }
  const NetworkConfig& config() const { return c_; }

  /// At t = 0 on the chain 1 <- 2 <- ... <- m: follower i holds its link's true state
  /// `truth(i)` (a pair: distance, rate), and the clocks' phases are drawn.
  template <typename Truth>
  void start(Truth&& truth) {
    const auto n = std::size_t(m_) + 1;
    channels_.assign(n, sim::Channel<Snapshot>(c_.channel));
    measured_.assign(n, LinkMeasurement{});
    rehung_.assign(n, 0.0);
    forwarded_.assign(n, -std::numeric_limits<double>::infinity());
    parent_.assign(n, 0);
    active_.assign(n, true);
    diverged_at_.assign(n, std::numeric_limits<double>::quiet_NaN());
    peak_error_.assign(n, 0.0);
    for (int i = 2; i <= m_; ++i) {
      parent_[std::size_t(i)] = i - 1;
      const auto [d, rate] = truth(i);
      measured_[std::size_t(i)] = {d, rate, 0.0};
    }
    std::vector<double> phase(n, 0.0);  // the leader's clock at 0
    if (c_.own_clocks)
      for (int i = 2; i <= m_; ++i) phase[std::size_t(i)] = c_.channel.period * random_.uniform();
    clocks_.clear();
    for (int i = 1; i <= m_; ++i) clocks_.push_back({phase[std::size_t(i)], i});
    phase_ = phase;
    std::stable_sort(clocks_.begin(), clocks_.end(), [](const Clock& a, const Clock& b) { return a.phase < b.phase; });
    stats_ = {};
  }

  /// The first tick of any clock after t.
  double next_tick(double t) const {
    const double T = c_.channel.period;
    for (double k = std::floor(t / T) - 1;; ++k) {  // from the period before, for rounding
      auto it = std::upper_bound(clocks_.begin(), clocks_.end(), t - k * T - T * 1e-6,
                                 [](double r, const Clock& c) { return r < c.phase; });
      for (; it != clocks_.end(); ++it)
        if (const double tick = k * T + it->phase; tick > t && !sim::same_instant(tick, t)) return tick;
    }
  }

  /// Every clock that ticks at t, in the order of their phases (the leader first): the
  /// leader sends its sample of the formation, `formation()` (every link's state, as a
  /// Snapshot's vector); a follower takes its sensor's sample of its own link `truth(i)`,
  /// receives, uses the newest sample and (relay) forwards it. Returns the followers
  /// whose measurement changed.
  template <typename Formation, typename Truth>
  std::vector<int> tick(double t, Formation&& formation, Truth&& truth) {
    std::vector<int> changed;
    for (const Clock& clock : ticking(t)) {
      ++stats_.ticks;
      const int i = clock.vehicle;
      if (i == 1) {
        if (c_.architecture != NetworkArchitecture::sensor) {
          auto s = formation();
          for (std::size_t k = 0; k < s.size(); k += 2) add_noise(s[k], s[k + 1]);
          send_from(1, t, {t, std::make_shared<const std::vector<double>>(std::move(s))});
        }
        continue;
      }
      if (!active_[std::size_t(i)]) continue;
      auto& channel = channels_[std::size_t(i)];
      if (c_.architecture == NetworkArchitecture::sensor) {
        auto [d, rate] = truth(i);
        add_noise(d, rate);
        std::vector<double> own(index(i) + 2, 0.0);  // only its own link's entries are read
        own[index(i)] = d;
        own[index(i) + 1] = rate;
        channel.send(t, std::make_shared<const std::vector<double>>(std::move(own)), random_);
      }
      if (channel.receive(t) && use(i, *channel.held())) changed.push_back(i);
      stats_.max_age = std::max(stats_.max_age, t - measured_[std::size_t(i)].taken);
      const auto& held = channel.held();
      if (c_.architecture == NetworkArchitecture::relay && held && held->t > forwarded_[std::size_t(i)]) {
        forwarded_[std::size_t(i)] = held->t;
        send_from(i, t, *held);
      }
    }
    return changed;
  }

  const LinkMeasurement& measurement(int vehicle) const { return measured_[std::size_t(vehicle)]; }

  /// Vehicle i's link was re-hung on `parent` at t with the state (distance, rate): its
  /// law starts from it, and takes no sample taken before t.
  void rehang(int vehicle, int parent, double t, double distance, double rate) {
    parent_[std::size_t(vehicle)] = parent;
    rehung_[std::size_t(vehicle)] = t;
    measured_[std::size_t(vehicle)] = {distance, rate, t};
  }
  /// Vehicle i stops (fails, or its link diverged): it neither receives nor forwards.
  void set_active(int vehicle, bool active) { active_[std::size_t(vehicle)] = active; }

  /// At a tick: vehicle i's link is `error` from its filtered setpoint. True when this
  /// passes the divergence bound, the first time: the link diverged at t.
  bool diverges(int vehicle, double t, double error) {
    auto& peak = peak_error_[std::size_t(vehicle)];
    peak = std::max(peak, std::abs(error));
    if (!(peak > c_.divergence) || !std::isnan(diverged_at_[std::size_t(vehicle)])) return false;
    diverged_at_[std::size_t(vehicle)] = t;
    return true;
  }
  /// When vehicle i's link diverged (NaN: it did not).
  double diverged_at(int vehicle) const { return diverged_at_[std::size_t(vehicle)]; }
  /// The largest distance from its filtered setpoint vehicle i's link reached at a tick [m].
  double peak_error(int vehicle) const { return peak_error_[std::size_t(vehicle)]; }

  /// The counts over every channel.
  NetworkStats stats() const {
    NetworkStats s = stats_;
    for (const auto& ch : channels_) {
      s.sent += ch.sent();
      s.lost += ch.lost();
      s.replaced += ch.replaced();
      s.received += ch.received();
    }
    return s;
  }

  /// The delay of the samples vehicle i's law uses, as the clocks' phases make it (without
  /// jitter): every hop's latency and the wait from the sample's arrival to the receiver's
  /// next tick, and half a period for the law's hold. The nominal delay takes every wait
  /// as half a period; this one is the run's own, link by link. Against the link's delay
  /// margin it predicts which links diverge.
  double realised_delay(int vehicle) const {
    const double T = c_.channel.period, L = c_.channel.latency;
    const auto hop = [&](int from, int to) {
      const double wait = std::fmod(phase_[std::size_t(to)] - phase_[std::size_t(from)] - L, T);
      return L + (wait < 0 ? wait + T : wait);
    };
    double d = T / 2;
    switch (c_.architecture) {
      case NetworkArchitecture::sensor: return d + hop(vehicle, vehicle);  // its own sample, back to itself
      case NetworkArchitecture::broadcast: return d + hop(1, vehicle);
      case NetworkArchitecture::relay:
        for (int v = vehicle; v > 1; v = parent_[std::size_t(v)]) d += hop(parent_[std::size_t(v)], v);
        return d;
    }
    return d;
  }

  /// How deep vehicle i hangs in the current chain (the leader's followers: 1).
  int depth(int vehicle) const {
    int d = 0;
    for (int v = vehicle; v > 1; v = parent_[std::size_t(v)]) ++d;
    return d;
  }

 private:
  struct Clock {
    double phase;
    int vehicle;
  };
  /// The clocks that tick at t, by phase: those within rounding of t's place in the
  /// period (and across the period's edge).
  std::vector<Clock> ticking(double t) const {
    const double T = c_.channel.period, tolerance = sim::time_tolerance(t);
    const double r = t - std::floor(t / T) * T;
    std::vector<Clock> out;
    const auto near = [&](double phase) {
      auto it = std::lower_bound(clocks_.begin(), clocks_.end(), phase - tolerance,
                                 [](const Clock& c, double p) { return c.phase < p; });
      for (; it != clocks_.end() && it->phase <= phase + tolerance; ++it) out.push_back(*it);
    };
    if (r > T - tolerance) near(r - T);  // r just below the edge: the phases just above 0
    near(r);
    if (r < tolerance) near(r + T);
    return out;
  }
  static std::size_t index(int vehicle) { return 2 * std::size_t(vehicle - 2); }

  void add_noise(double& d, double& rate) {
    if (c_.distance_noise > 0) d += c_.distance_noise * random_.normal();
    if (c_.rate_noise > 0) rate += c_.rate_noise * random_.normal();
  }
  /// Vehicle `from` sends at t the sample s (relay: as it was taken): the leader of a
  /// broadcast to every follower, else to its own followers.
  void send_from(int from, double t, const sim::Sample<Snapshot>& s) {
    const bool everyone = from == 1 && c_.architecture == NetworkArchitecture::broadcast;
    for (int j = 2; j <= m_; ++j)
      if (active_[std::size_t(j)] && (everyone || parent_[std::size_t(j)] == from))
        channels_[std::size_t(j)].send(t, s, random_);
  }
  bool use(int vehicle, const sim::Sample<Snapshot>& s) {
    auto& m = measured_[std::size_t(vehicle)];
    if (s.t < rehung_[std::size_t(vehicle)] || s.t <= m.taken) return false;  // of the old link, or not newer
    m = {(*s.value)[index(vehicle)], (*s.value)[index(vehicle) + 1], s.t};
    return true;
  }

  NetworkConfig c_;
  int m_;
  sim::Random random_;
  std::vector<sim::Channel<Snapshot>> channels_;  ///< into each follower (index 2..m)
  std::vector<LinkMeasurement> measured_;
  std::vector<double> rehung_, forwarded_, diverged_at_, peak_error_;
  std::vector<int> parent_;
  std::vector<double> phase_;  ///< each vehicle's clock phase in [0, period) (the leader's: 0)
  std::vector<bool> active_;
  std::vector<Clock> clocks_;  ///< by phase
  NetworkStats stats_;
};

}  // namespace tfc
