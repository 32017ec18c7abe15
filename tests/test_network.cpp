// Chapter 6, communication (tfc/formation/network.hpp): the clocks and the hops of the
// three architectures; the link loop's margins for every law (tfc/control/law_loop.hpp);
// a delay below the margin holds the formation and one above it is detected and
// reported; the relay chain fails from the depth its margin predicts; losses, noise and
// re-hung links; the refused inputs.
#include <cmath>
#include <tfc/control/law_loop.hpp>
#include <tfc/io/network_metrics.hpp>
#include <tfc/io/run.hpp>
#include <tfc/sim/simulator.hpp>

#include "test_helpers.hpp"

// A namespace of its own: the test programs compile their files as unity builds.
namespace tfc_test_network {

namespace {
using tfc::FormationNetwork;
using tfc::NetworkArchitecture;
using tfc::NetworkConfig;
using cd = std::complex<double>;

NetworkConfig network(NetworkArchitecture a, double period, double latency, bool own_clocks = false) {
  NetworkConfig n;
  n.architecture = a;
  n.channel.period = period;
  n.channel.latency = latency;
  n.own_clocks = own_clocks;
  return n;
}

/// Runs a network of m vehicles for `span` seconds on links whose state is (t, 0):
/// the distance a law holds is the time its sample was taken. Returns the largest age
/// each follower saw at its ticks.
std::vector<double> ages(FormationNetwork& net, int m, double span) {
  const auto truth = [](double t) { return [t](int) { return std::pair{t, 0.0}; }; };
  net.start(truth(0));
  std::vector<double> worst(std::size_t(m) + 1, 0.0);
  for (double t = net.next_tick(0); t <= span; t = net.next_tick(t)) {
    const auto formation = [&] { return std::vector<double>(2 * std::size_t(m - 1), t); };
    net.tick(t, formation, truth(t));
    for (int i = 2; i <= m; ++i) {
      CHECK(net.measurement(i).distance == Approx(net.measurement(i).taken).margin(1e-12));
      worst[std::size_t(i)] = std::max(worst[std::size_t(i)], t - net.measurement(i).taken);
    }
  }
  return worst;
}

/// The chapter 4 LQR formation of m vehicles through `n`, for t_end seconds: its samples
/// and its network's report.
struct NetworkRun {
  tfc::sim::SimulationResult result;
  nlohmann::json json;
};
NetworkRun run_network(NetworkConfig n, int m, double t_end) {
  tfc::FormationConfig c;
  c.vehicles = m;
  for (int j = 0; j < m - 1; ++j) c.theta.push_back(tfc::deg2rad(135 + 90 * (j % 3)));
  c.leader.route.waypoints = {{300, 0}, {500, 200}};
  c.leader.route.speed = 1;
  c.setpoints = std::make_shared<tfc::sim::StepSequence>(std::vector<double>{0}, std::vector<double>{26});
  c.network = n;
  tfc::Formation formation(c);
  tfc::sim::SimulationOptions o(0, t_end, 0.1);
  o.solver.method = tfc::sim::Method::rk45;
  o.solver.relative_tolerance = 1e-6;
  o.solver.absolute_tolerance = 1e-8;
  auto result = tfc::sim::simulate(formation, o);
  return {std::move(result), tfc::io::network_json(formation)};
}
}  // namespace

TEST_CASE("network: every clock ticks once a period, on its own phase or all together") {
  for (bool own : {false, true}) {
    FormationNetwork net(network(NetworkArchitecture::broadcast, 0.01, 0, own), 5);
    net.start([](int) { return std::pair{0.0, 0.0}; });
    long ticks = 0;
    double t = 0;
    for (t = net.next_tick(0); t <= 1.0 + 1e-9; t = net.next_tick(t)) {
      const auto before = net.stats().ticks;
      net.tick(t, [] { return std::vector<double>(8, 0.0); }, [](int) { return std::pair{0.0, 0.0}; });
      CHECK(net.stats().ticks > before);  // every time next_tick names, a clock ticks
      ++ticks;
    }
    INFO("own clocks " << own);
    CHECK(net.stats().ticks == 5 * 100);  // 5 clocks, 100 periods in (0, 1]
    CHECK(ticks == (own ? 5 * 100 : 100));                  // shared: one instant per period
  }
}

TEST_CASE("network: a broadcast's samples are one latency old, a relay's one hop per depth") {
  const double T = 0.01, latency = 0.003;
  SECTION("broadcast, one clock: every follower one latency behind, and the period's wait") {
    FormationNetwork net(network(NetworkArchitecture::broadcast, T, latency), 6);
    const auto worst = ages(net, 6, 2);
    for (int i = 2; i <= 6; ++i) CHECK(worst[std::size_t(i)] == Approx(T).margin(1e-9));  // arrives at +3 ms, used at +10 ms
  }
  SECTION("relay, one clock: depth j waits j periods (each hop's message misses the tick it arrives after)") {
    FormationNetwork net(network(NetworkArchitecture::relay, T, latency), 6);
    const auto worst = ages(net, 6, 2);
    for (int i = 2; i <= 6; ++i) {
      CHECK(net.depth(i) == i - 1);
      CHECK(worst[std::size_t(i)] == Approx((i - 1) * T).margin(1e-9));
    }
  }
  SECTION("relay, zero latency, one clock: the sample runs down the chain within its tick") {
    FormationNetwork net(network(NetworkArchitecture::relay, T, 0), 6);
    const auto worst = ages(net, 6, 2);
    for (int i = 2; i <= 6; ++i) CHECK(worst[std::size_t(i)] == Approx(0).margin(1e-9));
  }
  SECTION("sensor, own clocks: each follower's own sample, at most a period old") {
    FormationNetwork net(network(NetworkArchitecture::sensor, T, 0, true), 6);
    const auto worst = ages(net, 6, 2);
    for (int i = 2; i <= 6; ++i) {  // taken at its own tick; it ages until the next
      CHECK(worst[std::size_t(i)] < T);
      CHECK(worst[std::size_t(i)] > T / 2);  // seen at the other clocks' ticks, between its own
    }
    CHECK(net.stats().sent == 5 * 200);
  }
}

TEST_CASE("network: losses in bursts hold the last sample, and the counts add up") {
  auto n = network(NetworkArchitecture::broadcast, 0.01, 0.002);
  n.channel.loss_probability = 0.3;
  n.channel.burst_length = 5;
  FormationNetwork net(n, 3);
  const auto worst = ages(net, 3, 1000);
  const auto s = net.stats();
  CHECK(s.sent == 2 * 100000);
  CHECK(double(s.lost) / double(s.sent) == Approx(0.3).margin(0.01));
  CHECK(s.received == s.sent - s.lost);
  CHECK(worst[2] > 10 * 0.01);  // a long burst: the hold kept a sample for many periods
}

TEST_CASE("margins: law_loop gives every law's loop on the link, as the closed forms do") {
  const tfc::SpringMassDamper link{};
  const Eigen::RowVector2d C(1, 0);
  SECTION("the LQR servo: the loop of its state feedback on the augmented plant") {
    const auto design = tfc::lqr_servo(link.A(), link.B(), C, Eigen::Matrix3d(Eigen::Vector3d(40, 1000, 10000).asDiagonal()),
                                       Eigen::Matrix<double, 1, 1>::Constant(5));
    const auto a = tfc::margins(tfc::law_loop(tfc::LqrServoLaw::from(design), link.A(), link.B(), C));
    const auto b = tfc::margins(tfc::state_feedback_loop(design.A_aug, design.B_aug, design.K));
    CHECK(a.phase_margin == Approx(b.phase_margin).epsilon(1e-6));
    CHECK(a.gain_crossover == Approx(b.gain_crossover).epsilon(1e-6));
    CHECK(a.delay_margin == Approx(0.0358).epsilon(2e-3));  // 90.7 deg at 44.2 rad/s
  }
  SECTION("the PID: (P + I/s + D N s / (s + N)) / (s^2 + s + 1)") {
    const tfc::Pid pid(0.5, 0.2, 5, 10);
    const auto m = tfc::margins(tfc::law_loop(pid, link.A(), link.B(), C));
    const auto closed = tfc::margins([&](double w) {
      const cd s(0, w);
      return (pid.P + pid.I / s + pid.D * pid.N * s / (s + pid.N)) / (s * s + s + 1.0);
    });
    CHECK(m.phase_margin == Approx(closed.phase_margin).epsilon(1e-6));
    CHECK(m.delay_margin == Approx(closed.delay_margin).epsilon(1e-6));
  }
  SECTION("the boundary-layer SMC inside its layer: (U / phi)(lambda + beta s) / (s^2 + s + 1)") {
    const tfc::BoundaryLayerSmc smc({1, 1}, 10000, 1);
    const auto m = tfc::margins(tfc::law_loop(smc, link.A(), link.B(), C), 0, 1e-3, 1e7);
    const auto closed = tfc::margins([](double w) { return 1e4 * cd(1, w) / (cd(1 - w * w, w)); }, 0, 1e-3, 1e7);
    CHECK(m.gain_crossover == Approx(closed.gain_crossover).epsilon(1e-6));
    CHECK(m.gain_crossover == Approx(1e4).epsilon(1e-3));
    CHECK(m.delay_margin == Approx(closed.delay_margin).epsilon(1e-6));  // ~ 0.16 ms: the layer is stiff
  }
  SECTION("a relay has no linear loop") {
    REQUIRE_TFC_ERROR(tfc::law_loop(tfc::RelaySmc({1, 1}, 10000, 0.01), link.A(), link.B(), C),
                      tfc::ErrorCode::invalid_argument, "no linear loop");
  }
}

TEST_CASE("network: below the delay margin the formation holds, past it the run reports the diverged links") {
  // The margin is 35.8 ms; the nominal delay of a broadcast is its latency and a period.
  const auto held = run_network(network(NetworkArchitecture::broadcast, 0.005, 0.025, true), 4, 40);
  CHECK(held.json["holds"] == true);
  CHECK(held.json["peak_link_error_m"].get<double>() < 22);  // the 26 m step against the 1 s setpoint filter
  CHECK(held.json["link_margins"]["delay_margin_s"].get<double>() == Approx(0.0358).epsilon(2e-3));
  const auto& table = held.result.table;
  const auto d = table.column("link1_d_m");
  CHECK(d.back() == Approx(26).margin(0.05));  // settled

  const auto lost = run_network(network(NetworkArchitecture::broadcast, 0.005, 0.04, true), 4, 40);
  CHECK(lost.json["holds"] == false);
  CHECK(lost.json["diverged_links"] == 3);
  for (const auto& l : lost.json["links"]) CHECK(l["diverged_at_s"].get<double>() < 10);
  CHECK(lost.result.table.column("t").back() == Approx(40));  // the run went on to its end
  const auto d3 = lost.result.table.column("link3_d_m");
  for (double v : d3) CHECK(std::isfinite(v));
}

TEST_CASE("network: a relay chain fails from the depth at which the nominal delay passes the margin") {
  // 5 ms period, 2 ms per hop: depth j waits about j (2 + 2.5) + 2.5 ms, past 35.8 ms from j = 8.
  const auto r = run_network(network(NetworkArchitecture::relay, 0.005, 0.002, true), 12, 20);
  CHECK(r.json["predicted_unstable_depth"] == 8);
  CHECK(r.json["first_diverged_depth"] == 8);
  for (const auto& l : r.json["links"]) {
    INFO("link " << l["link"]);
    CHECK(l["diverged_at_s"].is_null() == (l["depth"].get<int>() < 8));
  }
}

TEST_CASE("network: the realised delay is the clocks' own, and it predicts each link of other seeds", "[long]") {
  // The transit of every sample a follower takes (the age at the tick it arrives) is the
  // realised delay less the hold's half period.
  for (const auto a : {NetworkArchitecture::relay, NetworkArchitecture::broadcast, NetworkArchitecture::sensor}) {
    const double T = 0.005;
    auto n = network(a, T, 0.002, true);
    n.seed = 3;
    FormationNetwork net(n, 8);
    const auto truth = [](double t) { return [t](int) { return std::pair{t, 0.0}; }; };
    net.start(truth(0));
    int seen = 0;
    for (double t = net.next_tick(0); t <= 0.5; t = net.next_tick(t)) {
      const auto formation = [&] { return std::vector<double>(2 * 7, t); };
      for (int i : net.tick(t, formation, truth(t))) {
        INFO(tfc::to_string(a) << ", vehicle " << i << " at " << t);
        CHECK(t - net.measurement(i).taken == Approx(net.realised_delay(i) - T / 2).margin(1e-9));
        ++seen;
      }
    }
    CHECK(seen > 7 * 50);
  }
  // Seeds whose clocks make the first unstable depth 7 and 10 on this chain, where the
  // nominal delay says 8: every link whose realised delay is below the margin holds, and
  // every one 1 ms or more past it diverges. Within 1 ms past it a link's oscillation grows
  // too slowly to be sure of within the run (the 20-vehicle study of docs/future-work.md
  // has one such link among 456).
  for (const std::uint64_t seed : {2, 4}) {
    INFO("seed " << seed);
    auto n = network(NetworkArchitecture::relay, 0.005, 0.002, true);
    n.seed = seed;
    const auto r = run_network(n, 12, 30);
    CHECK(r.json["predicted_unstable_depth"] == 8);
    CHECK(r.json["first_diverged_depth"] == (seed == 2 ? 7 : 10));
    const double margin = r.json["link_margins"]["delay_margin_s"];
    int decided = 0;
    for (const auto& l : r.json["links"]) {
      INFO("link " << l["link"] << ": " << l.dump());
      const double delay = l["realised_delay_s"];
      CHECK((l["predicted"] == "unstable") == (delay >= margin));
      if (delay < margin) CHECK(l["diverged_at_s"].is_null());
      if (delay >= margin + 0.001) CHECK_FALSE(l["diverged_at_s"].is_null());
      decided += delay < margin || delay >= margin + 0.001;
    }
    CHECK(decided >= 10);
  }
}

TEST_CASE("network: a failed vehicle's follower is re-hung and takes no sample of its old link") {
  auto n = network(NetworkArchitecture::relay, 0.005, 0.002, true);
  tfc::FormationConfig c;
  c.vehicles = 4;
  c.theta = {tfc::deg2rad(135), tfc::deg2rad(225), tfc::deg2rad(315)};
  c.leader.route.waypoints = {{300, 0}, {500, 200}};
  c.setpoints = std::make_shared<tfc::sim::StepSequence>(std::vector<double>{0}, std::vector<double>{26});
  c.events = {{3, 30.0, false}, {3, 60.0, true}};
  c.network = n;
  tfc::Formation f(c);
  tfc::sim::SimulationOptions o(0, 90, 0.05);
  o.solver.method = tfc::sim::Method::rk45;
  const auto result = tfc::sim::simulate(f, o);
  const auto json = tfc::io::network_json(f);
  CHECK(json["holds"] == true);
  // Vehicle 4 hangs on 2 between the events, at depth 2, then on 3 again at depth 3.
  const auto t = result.table.column("t"), received = result.table.column("link3_received_m"),
             d = result.table.column("link3_d_m"), x4 = result.table.column("uv4_x_m");
  for (std::size_t k = 1; k < t.size(); ++k) {
    CHECK(std::abs(x4[k] - x4[k - 1]) < 5 * 0.05);  // continuous: the chain re-forms in place
    if (t[k] > 30.2 && t[k] < 60) CHECK(std::abs(received[k] - d[k]) < 0.5);  // the new link's samples only
  }
  CHECK(f.chain().network()->depth(4) == 2 + 1);
}

TEST_CASE("network: the scenarios' bad input is named", "[errors]") {
  const auto refused = [](const std::vector<std::string>& overrides, const std::string& text) {
    INFO(text);
    CHECK_THROWS_WITH(tfc::io::read_scenario(tfc::paths::scenario("ch6_network_loss"), overrides),
                      Catch::Matchers::Contains(text));
  };
  refused({"network.latency_s=-0.01"}, "key 'network.latency_s'");
  refused({"network.loss_probability=1.5"}, "key 'network.loss_probability'");
  refused({"network.loss_probability=-0.1"}, "key 'network.loss_probability'");
  refused({"network.architecture=\"mesh\""}, "key 'network.architecture': 'mesh' is not one of");
  refused({"network.burst_length=0.5"}, "key 'network.burst_length'");
  refused({"network.period_s=0"}, "key 'network.period_s'");
  refused({"network.period_s=1e-6"}, "key 'network': period_s = 1e-06 with 3 clocks of their own ticks 3000000 times a second");
  refused({"network.loss_probability=0.9", "network.burst_length=2"},
          "key 'network.loss_probability': 0.9 is more than bursts of burst_length = 2 can lose: at most L / (L + 1) = 0.6666666667");
  refused({"network.clocks=\"gps\""}, "key 'network.clocks'");
  refused({"network.ttl=3"}, "key 'network.ttl': unknown key");
  refused({"sweep.key=\"network.latency\"", "sweep.values=[0.01]"}, "key 'network.latency': unknown key");
  refused({"sweep.key=\"network.latency_s\"", "sweep.values=[]"}, "key 'sweep.values'");
  refused({"sweep.key=\"network.latency_s\"", "sweep.values=[-1]"}, "key 'network.latency_s'");
  const auto dir = tfc_test::scratch_dir("network_engine");
  CHECK_THROWS_WITH(tfc::io::run_scenario(tfc::io::read_scenario(tfc::paths::scenario("ch6_network_loss"),
                                                                 {"simulation.engine=\"exact\""}),
                                          dir, false),
                    Catch::Matchers::Contains("key 'simulation.engine': simulate: the engine 'exact' does not model a network ([network]) of this formation"));
  REQUIRE_TFC_ERROR(FormationNetwork(network(NetworkArchitecture::sensor, 0.01, -1), 3), tfc::ErrorCode::invalid_argument,
                    "latency must be >= 0");
}

TEST_CASE("network: a sweep runs each value as a scenario of its own, into its own folder", "[long]") {
  const auto dir = tfc_test::scratch_dir("network_sweep");
  const auto scenario = tfc::io::read_scenario(tfc::paths::scenario("ch6_network_delay_sweep"),
                                               {"simulation.t_end_s=30", "sweep.values=[0.02, 0.045]"});
  const auto summary = tfc::io::run_scenario(scenario, dir, false);
  const auto& runs = summary["metrics"]["sweep"]["runs"];
  REQUIRE(runs.size() == 2);
  CHECK(runs[0]["metrics"]["network"]["holds"] == true);
  CHECK(runs[1]["metrics"]["network"]["holds"] == false);
  CHECK(std::filesystem::exists(dir / "run1" / "summary.json"));
  CHECK(std::filesystem::exists(dir / "run2" / "timeseries.csv"));
  CHECK(summary["solver"]["steps"].get<long>() > 0);
}

TEST_CASE("margins: a relay's limit cycle by the describing function, and the chapter 4 SMC's") {
  // K / (s + 1)^3 reaches -180 degrees at sqrt 3 with |L| = K / 8: a = 4 U K / (8 pi).
  const double K = 2, U = 5;
  const auto cycle = tfc::relay_limit_cycle([&](double w) { return K / std::pow(cd(1, w), 3); }, U);
  REQUIRE(cycle);
  CHECK(cycle->frequency == Approx(std::sqrt(3.0)).epsilon(1e-9));
  CHECK(cycle->amplitude == Approx(4 * U * K / (8 * 3.14159265358979323846)).epsilon(1e-9));
  // The relay's surface on the bare link never reaches -180 degrees: no loop cycle.
  const tfc::SpringMassDamper link{};
  const Eigen::RowVector2d C(1, 0);
  CHECK_FALSE(tfc::relay_limit_cycle(tfc::relay_linear_part(tfc::RelaySmc({1, 1}, 1e4, 0.01), link.A(), link.B(), C), 1e4));
  // Through the chapter 4 filter (300 rad/s, 0.9) it does; a delay lowers the frequency.
  const tfc::RelaySmc smc({1, 1}, 1e4, 0.01, tfc::SecondOrderFilter{300, 0.9});
  const auto L = tfc::relay_linear_part(smc, link.A(), link.B(), C);
  const auto bare = tfc::relay_limit_cycle(L, 1e4), delayed = tfc::relay_limit_cycle(L, 1e4, 0.005);
  REQUIRE(bare);
  REQUIRE(delayed);
  INFO("limit cycle " << bare->frequency << " rad/s, " << bare->amplitude << "; with 5 ms " << delayed->frequency
                      << " rad/s, " << delayed->amplitude);
  CHECK(delayed->frequency < bare->frequency);
  CHECK(delayed->amplitude > bare->amplitude);
}

}  // namespace tfc_test_network
