#pragma once
/// \file
/// The Bluetooth link from the leader's NXT to the follower's (SPEC section 5): the
/// leader sends the formation distance every `period`; each message arrives after
/// `latency` unless it is lost (probability `loss_probability`, or every message once
/// the link drops at `lost_after`). NXT messages carry at most 64 bytes; the payload
/// is text, as the NXT's string mailboxes hold. The follower keeps the last value.

#include <cstdio>
#include <deque>
#include <optional>
#include <string>

#include "tfc/core/error.hpp"
#include "tfc/sim/random.hpp"
#include "tfc/sim/signals.hpp"

namespace tfc::nxt {

struct BluetoothConfig {
  bool enabled = true;
  double period = 0.1;            ///< [s] between the leader's messages
  double latency = 0.03;          ///< [s] from send to receive
  double loss_probability = 0;    ///< per message
  double lost_after = sim::never; ///< [s] the link drops for good
  static constexpr std::size_t max_message_bytes = 64;
};

class BluetoothLink {
 public:
  explicit BluetoothLink(BluetoothConfig config = {}) : c_(config) {
    if (!(c_.period > 0) || !(c_.latency >= 0) || !(c_.loss_probability >= 0 && c_.loss_probability <= 1))
      throw InputError(ErrorCode::invalid_argument,
                       detail::concat("bluetooth: need period > 0, latency >= 0 and a loss probability in [0, 1]; got ",
                                      c_.period, ", ", c_.latency, ", ", c_.loss_probability));
  }
  const BluetoothConfig& config() const { return c_; }

  static std::string encode(double distance_m) {
    char text[512];  // room for any double (no truncation); the protocol's limit is checked below
    const int n = std::snprintf(text, sizeof text, "FD %.4f", distance_m);
    if (n < 0 || std::size_t(n) > BluetoothConfig::max_message_bytes)
      throw InputError(ErrorCode::invalid_argument,
                       detail::concat("bluetooth: formation distance ", distance_m, " does not fit a 64-byte message"));
    return text;
  }
  static double decode(const std::string& message) { return std::stod(message.substr(3)); }

  /// The leader sends at time t; the message may be lost.
  void send(double t, double distance_m, sim::Random& random) {
    ++sent_;
    const auto message = encode(distance_m);
    if (t >= c_.lost_after || random.bernoulli(c_.loss_probability)) {
      ++lost_;
      return;
    }
    in_flight_.push_back({t + c_.latency, message});
  }
  /// Time of the next delivery (never if nothing is in flight).
  double next_delivery() const { return in_flight_.empty() ? sim::never : in_flight_.front().arrival; }
  /// Delivers every message due by t; returns the newest value, if any arrived.
  std::optional<double> receive(double t) {
    std::optional<double> value;
    const double tolerance = 1e-9 * std::max(1.0, t);
    while (!in_flight_.empty() && in_flight_.front().arrival <= t + tolerance) {
      value = decode(in_flight_.front().payload);
      in_flight_.pop_front();
      ++received_;
    }
    return value;
  }
  long sent() const { return sent_; }
  long lost() const { return lost_; }
  long received() const { return received_; }

 private:
  struct Message {
    double arrival;
    std::string payload;
  };
  BluetoothConfig c_;
  std::deque<Message> in_flight_;
  long sent_ = 0, lost_ = 0, received_ = 0;
};

}  // namespace tfc::nxt
