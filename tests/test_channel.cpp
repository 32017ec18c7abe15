// The message channel (tfc/sim/channel.hpp): latency and order, independent and bursty
// losses against their statistics, the bandwidth keeping the newest sample, refused input.
#include <tfc/sim/channel.hpp>

#include "test_helpers.hpp"

// A namespace of its own: the test programs compile their files as unity builds.
namespace tfc_test_channel {

namespace {
/// Sends n samples (value k at t = k period) and delivers each one as soon as it is due.
struct Trace {
  std::vector<double> arrivals, taken;
  std::vector<bool> lost;
};
Trace run(tfc::sim::Channel<int>& channel, int n, std::uint64_t seed = 7) {
  tfc::sim::Random random(seed);
  Trace trace;
  const double period = channel.config().period;
  for (int k = 0; k < n; ++k) {
    const double t = k * period;
    // Deliver what arrives before this send, at its own arrival time.
    while (channel.next_delivery() <= t) {
      const double due = channel.next_delivery();
      channel.receive(due);
      trace.arrivals.push_back(due);
      trace.taken.push_back(channel.held()->t);
    }
    const long lost = channel.lost();
    channel.send(t, k, random);
    trace.lost.push_back(channel.lost() > lost);
  }
  return trace;
}
}  // namespace

TEST_CASE("channel: a fixed latency delivers every sample late by it, in order, held until the next") {
  tfc::sim::Channel<int> channel({0.1, 0.25});
  tfc::sim::Random random;
  CHECK_FALSE(channel.held());
  channel.send(0.0, 10, random);
  channel.send(0.1, 11, random);
  CHECK(channel.next_delivery() == Approx(0.25));
  CHECK_FALSE(channel.receive(0.2));
  CHECK(channel.receive(0.25));
  CHECK(channel.held()->value == 10);
  CHECK(channel.held()->t == 0.0);
  CHECK(channel.receive(0.4));
  CHECK(channel.held()->value == 11);
  CHECK_FALSE(channel.receive(10));  // nothing new: the hold keeps the last value
  CHECK(channel.held()->value == 11);
  CHECK(channel.received() == 2);
}

TEST_CASE("channel: jitter delays messages but never reorders them") {
  tfc::sim::ChannelConfig c;
  c.period = 0.01;
  c.latency = 0.05;
  c.jitter = 0.03;
  tfc::sim::Channel<int> channel(c);
  const auto trace = run(channel, 5000);
  // A message held up behind a later one arrives with it: the hold takes the newest.
  CHECK(channel.received() > 4900);
  REQUIRE(trace.taken.size() > 1000);
  double longest = 0;
  for (std::size_t k = 1; k < trace.taken.size(); ++k) {
    CHECK(trace.taken[k] > trace.taken[k - 1]);
    CHECK(trace.arrivals[k] >= trace.arrivals[k - 1]);
    longest = std::max(longest, trace.arrivals[k] - trace.taken[k]);
  }
  CHECK(longest > c.latency + 2 * c.jitter);  // the tail of the normal is there
}

TEST_CASE("channel: independent and bursty losses have the share and the burst length asked for") {
  const int n = 200000;
  for (const double burst : {0.0, 5.0}) {
    INFO("burst length " << burst);
    tfc::sim::ChannelConfig c;
    c.loss_probability = 0.3;
    c.burst_length = burst;
    tfc::sim::Channel<int> channel(c);
    const auto trace = run(channel, n);
    long lost = 0, bursts = 0;
    for (int k = 0; k < n; ++k) {
      lost += trace.lost[std::size_t(k)];
      if (trace.lost[std::size_t(k)] && (k == 0 || !trace.lost[std::size_t(k - 1)])) ++bursts;
    }
    const double share = double(lost) / n, mean_burst = double(lost) / double(bursts);
    // Binomial: sigma = sqrt(p (1 - p) / n) = 0.001; bursts inflate it by about sqrt(burst).
    CHECK(share == Approx(0.3).margin(0.01));
    // Independent losses come in geometric runs of mean 1 / (1 - p) = 1.43.
    CHECK(mean_burst == Approx(burst > 0 ? burst : 1 / 0.7).epsilon(0.05));
    CHECK(channel.lost() == lost);
  }
}

TEST_CASE("channel: the bandwidth spaces messages and the newest waiting sample goes") {
  tfc::sim::ChannelConfig c;
  c.period = 0.01;       // 100 samples per second offered
  c.bandwidth = 20;      // 20 messages per second carried
  tfc::sim::Channel<int> channel(c);
  const auto trace = run(channel, 1000);  // 10 s
  CHECK(double(trace.arrivals.size()) == Approx(200).margin(2));
  for (std::size_t k = 1; k < trace.arrivals.size(); ++k) CHECK(trace.arrivals[k] - trace.arrivals[k - 1] >= 0.05 - 1e-12);
  // Each message carries the newest sample offered before it left: at most 0.05 s old.
  for (std::size_t k = 0; k < trace.arrivals.size(); ++k) CHECK(trace.arrivals[k] - trace.taken[k] <= 0.05 + 1e-12);
  CHECK(channel.replaced() > 700);
}

TEST_CASE("channel: bad input is named", "[errors]") {
  using Config = tfc::sim::ChannelConfig;
  const auto refused = [](void (*set)(Config&), const char* text) {
    Config c;
    set(c);
    REQUIRE_TFC_ERROR(tfc::sim::Channel<int>{c}, tfc::ErrorCode::invalid_argument, text);
  };
  refused([](Config& c) { c.latency = -0.1; }, "latency must be >= 0, got -0.1");
  refused([](Config& c) { c.loss_probability = 1.5; }, "loss_probability must lie in [0, 1], got 1.5");
  refused([](Config& c) { c.burst_length = 0.5; }, "burst_length must be 0 (independent losses) or >= 1 message");
  refused([](Config& c) { c.period = 0; }, "period must be > 0");
  refused([](Config& c) { c.bandwidth = 0; }, "bandwidth must be > 0");
  // Bursts of mean length L lose at most L / (L + 1): p = 0.9 with L = 2 would give 2/3.
  refused([](Config& c) { c.loss_probability = 0.9, c.burst_length = 2; },
          "loss_probability 0.9 with burst_length 2: bursts of mean length L lose at most L / (L + 1) = 0.6666666667");
}

TEST_CASE("channel: bursts at the largest loss they can give still lose the share asked for") {
  tfc::sim::ChannelConfig c;
  c.burst_length = 2;
  c.loss_probability = tfc::sim::ChannelConfig::max_burst_loss(2);  // 2/3: the bad state entered at every good message
  tfc::sim::Channel<int> channel(c);
  const int n = 200000;
  const auto trace = run(channel, n);
  long lost = 0;
  for (int k = 0; k < n; ++k) lost += trace.lost[std::size_t(k)];
  CHECK(double(lost) / n == Approx(2.0 / 3).margin(0.01));
}

}  // namespace tfc_test_channel
