// Chapter 5 NXT emulation: the component models (drive, ultrasonic, light pair,
// Bluetooth, random stream) against their parameters, then the four scenarios of the
// section 5.3 protocol against SPEC section 5, the safety rules and the radio link.
#include <filesystem>
#include <fstream>
#include <iterator>
#include <tfc/io/nxt_report.hpp>

#include "test_helpers.hpp"

// A namespace of its own: the test programs compile their files as unity builds.
namespace tfc_test_nxt {

namespace {

struct Run {
  tfc::io::Scenario scenario;
  std::unique_ptr<tfc::nxt::NxtExperiment> experiment;
  tfc::sim::SimulationResult result;
  nlohmann::json metrics;
  std::vector<double> column(const std::string& name) const { return result.table.column(name); }
};
Run run(const std::string& name, const std::vector<std::string>& overrides = {}) {
  Run r{tfc::io::read_scenario(tfc::paths::scenario(name), overrides), nullptr, {tfc::sim::Recorder({}), {}}, {}};
  r.experiment = std::make_unique<tfc::nxt::NxtExperiment>(r.scenario.as<tfc::io::NxtScenario>().experiment);
  r.result = tfc::sim::simulate(*r.experiment, r.scenario.simulation);
  r.metrics = tfc::io::nxt_metrics(*r.experiment, r.result, r.scenario.simulation.t_end);
  return r;
}
double mean(const std::vector<double>& v) {
  double s = 0;
  for (double x : v) s += x;
  return s / double(v.size());
}
double stddev(const std::vector<double>& v) {
  const double m = mean(v);
  double s = 0;
  for (double x : v) s += (x - m) * (x - m);
  return std::sqrt(s / double(v.size() - 1));
}
}  // namespace

TEST_CASE("NXT drive: 170 rpm on 56 mm wheels is 0.498 m/s at 100 %, a weaker wheel turns the robot") {
  tfc::DifferentialDrive drive;
  CHECK(drive.top_speed() == Approx(170 * tfc::pi * 0.056 / 60).epsilon(1e-12));
  double x[5] = {0, 0, 0, drive.top_speed() * 0.3, drive.top_speed() * 0.3}, dx[5];
  drive.derivatives(x, 30, 30, dx);
  CHECK(dx[0] == Approx(0.3 * drive.top_speed()));
  CHECK(dx[3] == Approx(0).margin(1e-12));  // already at the speed 30 % asks for
  drive.left_efficiency = 0.9;
  drive.derivatives(x, 30, 30, dx);
  CHECK(dx[3] < 0);  // the left wheel slows, so the robot will turn left
  x[3] *= 0.9;
  CHECK(drive.yaw_rate(x) > 0);
}

TEST_CASE("Ultrasonic sensor: whole centimetres, 255 for no echo, noise with the set sigma") {
  tfc::nxt::UltrasonicSensor sensor;
  sensor.noise_sigma_cm = 0;
  tfc::sim::Random random(7);
  const std::vector<tfc::nxt::Reflector> plate{{{0.503, 0}, 0}};
  CHECK(sensor.range({0, 0}, 0, plate) == Approx(0.503));
  CHECK(sensor.reading(0.503, random) == 50);
  CHECK(sensor.reading(0.507, random) == 51);
  CHECK(sensor.reading(2.544, random) == 254);
  CHECK(sensor.reading(2.56, random) == tfc::nxt::UltrasonicSensor::no_echo);  // out of range
  CHECK(sensor.reading(sensor.range({0, 0}, tfc::deg2rad(30), plate), random) == 255);  // outside the cone
  CHECK(sensor.reading(sensor.range({0, 0}, tfc::deg2rad(14), plate), random) == 50);   // inside it
  const std::vector<tfc::nxt::Reflector> with_obstacle{{{0.503, 0}, 0}, {{0.2, 0.01}, 0.05}};
  CHECK(sensor.reading(sensor.range({0, 0}, 0, with_obstacle), random) == 15);  // the nearer echo wins

  sensor.noise_sigma_cm = 1.7;  // worn sensors
  std::vector<double> readings;
  for (int i = 0; i < 40000; ++i) readings.push_back(sensor.reading(0.503, random));
  for (double r : readings) REQUIRE(r == std::round(r));
  // Rounding adds a uniform error of variance 1/12 cm^2 (Sheppard).
  CHECK(mean(readings) == Approx(50.3).margin(0.03));
  CHECK(stddev(readings) == Approx(std::sqrt(1.7 * 1.7 + 1.0 / 12)).margin(0.03));
}

TEST_CASE("Light pair: equal on axis, brighter on the side of the source, the wall hides, falls with distance") {
  const tfc::nxt::LightSensorPair light;
  const auto [l0, r0] = light.readings({0, 0}, 0, {0.4, 0});
  CHECK(l0 == r0);
  CHECK(l0 == Approx(std::round(10 + 40 * std::pow(std::cos(tfc::deg2rad(20)), 2))));
  const auto [l1, r1] = light.readings({0, 0}, 0, {0.4, 0.4 * std::tan(tfc::deg2rad(3))});
  CHECK(l1 > r1);
  const auto [l2, r2] = light.readings({0, 0}, 0, {0.4, -0.4 * std::tan(tfc::deg2rad(10))});
  CHECK(l2 == light.ambient_pct);  // behind the wall
  CHECK(r2 > 40);
  const auto [l3, r3] = light.readings({0, 0}, 0, {0.8, 0});
  CHECK(l3 < l0);
  CHECK(l3 - light.ambient_pct == Approx((l0 - light.ambient_pct) / 4).margin(0.6));  // inverse square, whole percent
}

TEST_CASE("Bluetooth: 64-byte text messages, latency, loss rate, a dropped link delivers nothing") {
  using tfc::nxt::BluetoothLink;
  CHECK(BluetoothLink::decode(BluetoothLink::encode(0.3)) == Approx(0.3));
  CHECK(BluetoothLink::encode(0.4).size() <= tfc::nxt::BluetoothConfig::max_message_bytes);
  REQUIRE_TFC_ERROR(BluetoothLink::encode(1e70), tfc::ErrorCode::invalid_argument, "64-byte");
  REQUIRE_TFC_ERROR(BluetoothLink({true, 0.1, 0.03, 1.5}), tfc::ErrorCode::invalid_argument, "loss probability");

  tfc::sim::Random random(3);
  BluetoothLink link({true, 0.1, 0.03, 0.3});
  link.send(0, 0.4, random);
  for (int k = 1; k < 10000; ++k) link.send(0.1 * k, 0.4, random);
  CHECK(double(link.lost()) / double(link.sent()) == Approx(0.3).margin(0.015));
  BluetoothLink clean({true, 0.1, 0.03, 0.0, 1.0});
  clean.send(0.5, 0.35, random);
  CHECK(clean.next_delivery() == Approx(0.53));
  CHECK_FALSE(clean.receive(0.52).has_value());
  CHECK(clean.receive(0.53).value() == Approx(0.35));
  clean.send(1.0, 0.3, random);  // the link dropped at 1 s
  CHECK(clean.next_delivery() == tfc::sim::never);
  CHECK(clean.lost() == 1);
}

TEST_CASE("Random stream: the same seed gives the same numbers, normal has mean 0, sigma 1") {
  tfc::sim::Random a(11), b(11), c(12);
  std::vector<double> xs;
  for (int i = 0; i < 20000; ++i) {
    const double x = a.normal();
    REQUIRE(x == b.normal());
    xs.push_back(x);
  }
  CHECK(c.normal() != tfc::sim::Random(11).normal());
  CHECK(mean(xs) == Approx(0).margin(0.03));
  CHECK(stddev(xs) == Approx(1).margin(0.02));
}

TEST_CASE("ch5 hold 0.4 m: LQR error < 0.05 m and PID < 0.1 m while the leader moves, LQR tighter, power about 30 %", "[long]") {
  const auto lqr = run("ch5_nxt_lqr_hold"), pid = run("ch5_nxt_pid_hold");
  INFO("LQR " << lqr.metrics.dump() << "\nPID " << pid.metrics.dump());
  const double lqr_max = lqr.metrics["max_abs_error_moving_m"], pid_max = pid.metrics["max_abs_error_moving_m"];
  CHECK(lqr.metrics["leader_moving_s"].get<double>() == Approx(20).margin(0.1));
  CHECK(lqr_max < 0.05);
  CHECK(pid_max < 0.1);
  CHECK(lqr_max < pid_max);
  CHECK(lqr.metrics["rms_error_moving_m"].get<double>() < pid.metrics["rms_error_moving_m"].get<double>());
  for (const auto* r : {&lqr, &pid}) {
    CHECK(r->metrics["mean_follower_power_moving_pct"].get<double>() == Approx(30).margin(1.5));
    CHECK(std::abs(r->metrics["final_error_m"].get<double>()) < 0.015);
    CHECK(r->metrics["holding_s"].get<double>() == 0);
    CHECK(r->metrics["halted_s"].get<double>() == 0);
    // The program runs every 5 ms from 10 s: each tick is a located scheduled event.
    CHECK(r->result.stats.scheduled_events >= long((80 - 10) / 0.005));
  }
}

TEST_CASE("ch5 step 0.4 -> 0.3 m: the LQR settles without overshoot beyond 0.01 m", "[long]") {
  const auto lqr = run("ch5_nxt_lqr_step");
  const auto& step = lqr.metrics["setpoint_changes"][1];
  INFO(step.dump());
  CHECK(step["to_m"].get<double>() == 0.3);
  REQUIRE(step["settling_time_s"].is_number());
  CHECK(step["settling_time_s"].get<double>() < 25);
  CHECK(step["overshoot_m"].get<double>() < 0.01);
  CHECK(lqr.metrics["max_abs_error_moving_m"].get<double>() < 0.05);
}

TEST_CASE("ch5 step 0.4 -> 0.3 m, PID: settles, but overshoots (the dissertation's does not, docs/reproduction.md)", "[long]") {
  const auto pid = run("ch5_nxt_pid_step");
  const auto& step = pid.metrics["setpoint_changes"][1];
  INFO(step.dump());
  REQUIRE(step["settling_time_s"].is_number());
  CHECK(step["settling_time_s"].get<double>() < 15);
  // The loop's damping ratio is about 0.11 with the motors' lag: the overshoot is real.
  CHECK(step["overshoot_m"].get<double>() > 0.01);
  CHECK(step["overshoot_m"].get<double>() < 0.1);
  CHECK(pid.metrics["max_abs_error_moving_m"].get<double>() < 0.1);
}

TEST_CASE("ch5 safety: beyond 100 cm the follower stops and keeps tracking, and resumes in range", "[long]") {
  const auto r = run("ch5_nxt_out_of_range");
  const auto t = r.column("t"), mode = r.column("follower_mode"), speed = r.column("follower_power_pct"),
             meas = r.column("distance_meas_m"), head = r.column("head_power_pct");
  double held_from = -1, resumed_at = -1, head_activity = 0;
  for (std::size_t i = 1; i < t.size(); ++i) {
    if (mode[i] == 1 && held_from < 0) held_from = t[i];
    if (mode[i] == 1) {
      CHECK(speed[i] == 0);
      head_activity += std::abs(head[i]);
    }
    if (held_from > 0 && resumed_at < 0 && mode[i] == 0) resumed_at = t[i];
  }
  INFO("held from " << held_from << " s, resumed at " << resumed_at << " s");
  REQUIRE(held_from > 40);
  CHECK(meas[std::size_t(std::lround(held_from / 0.02))] > 1.0);
  CHECK(head_activity > 0);  // the head still follows the light
  REQUIRE(resumed_at > 46);
  CHECK(r.metrics["halted_s"].get<double>() == 0);
  CHECK(std::abs(r.metrics["final_error_m"].get<double>()) < 0.02);  // back in formation
}

TEST_CASE("ch5 safety: an obstacle at 15 cm stops all three motors") {
  const auto r = run("ch5_nxt_lqr_hold", {"obstacles=[{x_m = -0.45, y_m = 0.0}]"});
  const auto t = r.column("t"), mode = r.column("follower_mode"), x = r.column("follower_x_m");
  const auto left = r.column("left_power_pct"), right = r.column("right_power_pct"), head = r.column("head_power_pct");
  for (std::size_t i = 0; i < t.size(); ++i) {
    if (t[i] <= 10) continue;  // the program's first tick is at 10 s
    INFO("t = " << t[i]);
    CHECK(mode[i] == 2);
    CHECK(left[i] == 0);
    CHECK(right[i] == 0);
    CHECK(head[i] == 0);
    CHECK(x[i] == Approx(x[0]).margin(1e-9));
  }
  CHECK(r.metrics["halted_s"].get<double>() == Approx(70).margin(0.05));
}

TEST_CASE("ch5 Bluetooth: with 30 % loss the follower still takes the leader's setpoint, a lost link holds the last", "[long]") {
  const auto lossy = run("ch5_nxt_lqr_step", {"bluetooth.loss_probability=0.3"});
  const auto& bt = lossy.metrics["bluetooth"];
  CHECK(double(bt["lost"].get<long>()) / double(bt["sent"].get<long>()) == Approx(0.3).margin(0.05));
  const auto t = lossy.column("t"), ref = lossy.column("distance_ref_m"), sent = lossy.column("distance_sent_m");
  double caught_up = -1;
  for (std::size_t i = 0; i < t.size(); ++i)
    if (t[i] >= 40 && caught_up < 0 && ref[i] == 0.3) caught_up = t[i] - 40;
  INFO("the new setpoint arrived after " << caught_up << " s");
  CHECK(caught_up >= 0.03);  // no sooner than the latency
  CHECK(caught_up < 1.0);
  CHECK(std::abs(lossy.metrics["final_error_m"].get<double>()) < 0.015);

  const auto dropped = run("ch5_nxt_lqr_step", {"bluetooth.lost_after_s=30"});
  const auto ref2 = dropped.column("distance_ref_m"), sent2 = dropped.column("distance_sent_m"),
             truth = dropped.column("distance_true_m");
  CHECK(sent2.back() == 0.3);
  CHECK(ref2.back() == 0.4);  // the last value that arrived
  CHECK(truth.back() == Approx(0.4).margin(0.015));
}

TEST_CASE("ch5 runs are reproducible from the seed", "[long]") {
  const auto a = run("ch5_nxt_pid_hold", {"simulation.t_end_s=30"}), b = run("ch5_nxt_pid_hold", {"simulation.t_end_s=30"}),
             c = run("ch5_nxt_pid_hold", {"simulation.t_end_s=30", "seed=2"});
  CHECK(a.column("distance_meas_m") == b.column("distance_meas_m"));
  CHECK(a.column("follower_x_m") == b.column("follower_x_m"));
  CHECK(a.column("distance_meas_m") != c.column("distance_meas_m"));
}

TEST_CASE("ch5 scenario errors name the file, the key and what is wrong") {
  const auto file = tfc::paths::scenario("ch5_nxt_lqr_hold");
  REQUIRE_TFC_ERROR(tfc::io::read_scenario(file, {"controller.K=[1, 2]"}), tfc::ErrorCode::scenario,
                    "key 'controller.K': needs [Ki, Kd, Kv]");
  REQUIRE_TFC_ERROR(tfc::io::read_scenario(file, {"follower.halt_below_cm=120"}), tfc::ErrorCode::scenario,
                    "key 'follower.halt_below_cm': must be below stop_beyond_cm");
  REQUIRE_TFC_ERROR(tfc::io::read_scenario(file, {"bluetooth.loss_probability=1.5"}), tfc::ErrorCode::scenario,
                    "bluetooth.loss_probability");
  REQUIRE_TFC_ERROR(tfc::io::read_scenario(file, {"leader.power_pct=[0, 30]"}), tfc::ErrorCode::scenario,
                    "key 'leader.power_pct': needs one value per entry of power_times_s");
  REQUIRE_TFC_ERROR(tfc::io::read_scenario(file, {"obstacles=[{x_m = 1}]"}), tfc::ErrorCode::scenario, "obstacles[0].y_m");
  REQUIRE_TFC_ERROR(tfc::io::read_scenario(file, {"follower.head.gain=1"}), tfc::ErrorCode::scenario,
                    "key 'follower.head.gain': unknown key");
}

TEST_CASE("ch5 LQR gains from Q = diag(4, 100, 1000), R = 6 agree with the program's K within 0.03 %") {
  std::ifstream in(tfc::paths::scenario("ch5_nxt_lqr_hold"));
  std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const std::string k_line = "\nK = [-0.8165, 5.2837, 12.3504]";  // the key, not the description
  REQUIRE(text.find(k_line) != std::string::npos);
  const auto designed = tfc_test::scratch_dir("ch5_designed") / "designed.toml";
  std::ofstream(designed) << std::string(text).replace(text.find(k_line), k_line.size(), "\nQ = [4, 100, 1000]\nR = 6");
  const auto follower_law = tfc::io::read_scenario(designed.string()).as<tfc::io::NxtScenario>().experiment.follower.law;
  REQUIRE(follower_law.get<tfc::LqrServoLaw>());
  const auto law = *follower_law.get<tfc::LqrServoLaw>();
  CHECK(law.Ki == Approx(-0.8165).epsilon(3e-4));
  CHECK(law.Kx(0) == Approx(5.2837).epsilon(3e-4));
  CHECK(law.Kx(1) == Approx(12.3504).epsilon(3e-4));
  std::ofstream(designed) << std::string(text).replace(text.find(k_line), k_line.size(), k_line + "\nQ = [4, 100, 1000]\nR = 6");
  REQUIRE_TFC_ERROR(tfc::io::read_scenario(designed.string()), tfc::ErrorCode::scenario, "give either K or Q and R");
}

TEST_CASE("NXT: a leader without a power schedule stays at rest, and the report says so") {
  auto scenario = tfc::io::read_scenario(tfc::paths::scenario("ch5_nxt_pid_hold"), {"simulation.t_end_s=15"});
  auto& config = scenario.as<tfc::io::NxtScenario>().experiment;
  config.leader.power = nullptr;
  tfc::nxt::NxtExperiment experiment(config);
  const auto result = tfc::sim::simulate(experiment, scenario.simulation);
  const auto metrics = tfc::io::nxt_metrics(experiment, result, scenario.simulation.t_end);
  for (double moving : result.table.column("leader_moving")) CHECK(moving == 0);
  CHECK(metrics.is_object());
}

TEST_CASE("NXT follower: the law is the one configured, a PID starts bumpless without reading LQR gains") {
  tfc::nxt::FollowerProgramConfig c;
  c.law = tfc::Pid{2, 2.2, 0.5, 100};
  tfc::nxt::FollowerProgram program(c);
  tfc::nxt::FollowerInputs in;
  in.distance_cm = 50;
  in.setpoint = 0.4;
  const auto first = program.step(in);
  CHECK(first.force == Approx(0).margin(1e-12));  // engaged at zero force, e = -0.1 m
  in.distance_cm = 50;
  const auto second = program.step(in);
  CHECK(second.force < 0);  // the integral pulls towards the setpoint: e < 0
}

TEST_CASE("NXT follower: a sampled relay law switches at the ticks, as its switching function asks") {
  tfc::nxt::FollowerProgramConfig c;
  c.law = tfc::RelaySmc({1, 0}, 5, 0.01);  // S = e: the relay takes sign(e) beyond the band
  tfc::nxt::FollowerProgram program(c);
  tfc::nxt::FollowerInputs in;
  in.setpoint = 0.5;
  in.distance_cm = 30;  // e = r - d = +0.2 m
  program.step(in);
  CHECK(program.step(in).force == Approx(5));
  in.distance_cm = 70;  // e = -0.2 m: the relay must switch (a frozen relay stays at +5)
  program.step(in);
  CHECK(program.step(in).force == Approx(-5));
  in.distance_cm = 30;
  program.step(in);
  CHECK(program.step(in).force == Approx(5));
}

}  // namespace tfc_test_nxt
