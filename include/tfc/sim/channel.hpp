#pragma once
/// \file
/// A message channel between two vehicles (issue 15, SPEC section 8: "a message is a
/// timestamped state sample; receivers hold the last value"). A sender offers a sample
/// every period; the channel carries it after a latency, with an optional normal jitter
/// (messages keep their order: one that would overtake waits for the one before); it
/// loses messages independently, or in bursts (the Gilbert model: a good state that loses
/// nothing and a bad state that loses everything, with the stationary loss and the mean
/// burst length asked for); and it carries at most `bandwidth` messages per second: while
/// the channel is busy, a newer sample replaces the one waiting, as only the newest is
/// worth sending to a receiver that holds the last value. The receiver is a zero-order
/// hold of the newest sample delivered, with the time it was taken.

#include <cmath>
#include <deque>
#include <limits>
#include <optional>

#include "tfc/core/error.hpp"
#include "tfc/sim/random.hpp"

namespace tfc::sim {

struct ChannelConfig {
  double period = 0.1;            ///< [s] between a sender's samples
  double latency = 0;             ///< [s]
  double jitter = 0;              ///< [s], standard deviation of a normal added to the latency (cut at 0)
  double loss_probability = 0;    ///< the share of messages lost, in [0, 1]
  double burst_length = 0;        ///< mean length of a loss burst [messages], >= 1; 0: independent losses
  double bandwidth = std::numeric_limits<double>::infinity();  ///< [messages/s]

  /// Throws InputError naming the first value out of range.
  /// The largest loss rate bursts of mean length L can give: L / (L + 1).
  static double max_burst_loss(double burst_length) { return burst_length / (burst_length + 1); }
  void check() const {
    const auto fail = [](const char* what, double v) {
      throw InputError(ErrorCode::invalid_argument, tfc::detail::concat("channel: ", what, ", got ", v));
    };
    if (!(period > 0) || !std::isfinite(period)) fail("period must be > 0", period);
    if (!(latency >= 0) || !std::isfinite(latency)) fail("latency must be >= 0", latency);
    if (!(jitter >= 0) || !std::isfinite(jitter)) fail("jitter must be >= 0", jitter);
    if (!(loss_probability >= 0 && loss_probability <= 1)) fail("loss_probability must lie in [0, 1]", loss_probability);
    if (!(burst_length == 0 || burst_length >= 1) || !std::isfinite(burst_length))
      fail("burst_length must be 0 (independent losses) or >= 1 message", burst_length);
    if (burst_length > 0 && loss_probability >= 1) fail("bursts need a loss_probability below 1", loss_probability);
    // Gilbert: entering the bad state w.p. p r / (1 - p) (r = 1 / L) is a probability only
    // for p <= L / (L + 1); past it the loss rate would be 1 / (1 + r), not p.
    if (burst_length > 0 && loss_probability > max_burst_loss(burst_length))
      throw InputError(ErrorCode::invalid_argument,
                       tfc::detail::concat("channel: loss_probability ", loss_probability, " with burst_length ", burst_length,
                                      ": bursts of mean length L lose at most L / (L + 1) = ", max_burst_loss(burst_length),
                                      " of the messages"));
    if (!(bandwidth > 0)) fail("bandwidth must be > 0", bandwidth);
  }
};

/// A sample as sent: the time it was taken and its value.
template <typename Value>
struct Sample {
  double t;
  Value value;
};

template <typename Value>
class Channel {
 public:
  explicit Channel(ChannelConfig config) : c_(config) {
    c_.check();
    if (c_.burst_length > 0) {  // Gilbert: leave the bad state w.p. r, enter it w.p. p = L r / (1 - L)
      leave_bad_ = 1 / c_.burst_length;
      enter_bad_ = c_.loss_probability * leave_bad_ / (1 - c_.loss_probability);
    }
  }
  const ChannelConfig& config() const { return c_; }

  /// The sender offers the sample taken at t.
  void send(double t, const Value& value, Random& random) { send(t, Sample<Value>{t, value}, random); }
  /// The sender offers at t a sample taken at sample.t <= t (one it forwards).
  void send(double t, const Sample<Value>& sample, Random& random) {
    ++sent_;
    if (lost(random)) {
      ++lost_;
      return;
    }
    const double spacing = 1 / c_.bandwidth;
    if (t < free_at_ && !in_flight_.empty() && in_flight_.back().start > t) {
      in_flight_.back().sample = sample;  // still waiting for the channel: the newer one goes instead
      ++replaced_;
      return;
    }
    const double start = std::max(t, free_at_);
    free_at_ = start + spacing;
    double delay = c_.latency;
    if (c_.jitter > 0) delay = std::max(0.0, delay + c_.jitter * random.normal());
    const double arrival = std::max(start + delay, in_flight_.empty() ? 0.0 : in_flight_.back().arrival);
    in_flight_.push_back({start, arrival, sample});
  }
  /// When the next message arrives (infinity if none is in flight).
  double next_delivery() const {
    return in_flight_.empty() ? std::numeric_limits<double>::infinity() : in_flight_.front().arrival;
  }
  /// Delivers every message due by t into the hold; true if one arrived.
  bool receive(double t) {
    bool arrived = false;
    const double tolerance = 1e-9 * std::max(1.0, std::abs(t));
    while (!in_flight_.empty() && in_flight_.front().arrival <= t + tolerance) {
      held_ = in_flight_.front().sample;
      in_flight_.pop_front();
      ++received_;
      arrived = true;
    }
    return arrived;
  }
  /// The newest sample delivered (none before the first).
  const std::optional<Sample<Value>>& held() const { return held_; }

  long sent() const { return sent_; }
  long lost() const { return lost_; }
  long replaced() const { return replaced_; }  ///< superseded while waiting for the bandwidth
  long received() const { return received_; }

 private:
  struct Message {
    double start, arrival;
    Sample<Value> sample;
  };
  bool lost(Random& random) {
    if (c_.burst_length == 0) return random.bernoulli(c_.loss_probability);
    bad_ = bad_ ? !random.bernoulli(leave_bad_) : random.bernoulli(enter_bad_);
    return bad_;
  }

  ChannelConfig c_;
  double enter_bad_ = 0, leave_bad_ = 1;
  bool bad_ = false;
  double free_at_ = -std::numeric_limits<double>::infinity();
  std::deque<Message> in_flight_;
  std::optional<Sample<Value>> held_;
  long sent_ = 0, lost_ = 0, replaced_ = 0, received_ = 0;
};

}  // namespace tfc::sim
