#pragma once
/// \file
/// The chapter 5 leader/follower experiment (SPEC section 5) as one hybrid system.
/// Continuous: both tricycles (pose, wheel speeds) and the follower's head motor
/// (angle, speed), integrated by CVODE. Sampled, as scheduled events at their own
/// rates: the ultrasonic sensor's readings, the leader's and the follower's NXT
/// programs, the Bluetooth messages. Noise and message loss come from one seeded
/// stream, so a run is reproducible. The §5.3 protocol: the follower starts behind
/// the resting leader, its program starts after the sensors settle, then the
/// leader's power schedule drives it away and stops it.

#include <algorithm>
#include <array>
#include <cmath>
#include <vector>

#include "tfc/models/differential_drive.hpp"
#include "tfc/nxt/bluetooth.hpp"
#include "tfc/nxt/follower_program.hpp"
#include "tfc/nxt/leader_program.hpp"
#include "tfc/nxt/light_sensors.hpp"
#include "tfc/nxt/ultrasonic_sensor.hpp"
#include "tfc/sim/hybrid_system.hpp"

namespace tfc::nxt {

struct NxtExperimentConfig {
  DifferentialDrive leader_drive, follower_drive;
  NxtMotor head_motor{170, 0.05};
  double rear_offset = 0.1;   ///< leader's back plate and light behind its axle [m]
  double head_offset = 0.05;  ///< follower's head (sensors) ahead of its axle [m]
  double initial_distance = 0.5;  ///< head to the leader's back plate at t = 0 [m]
  double follower_start = 10;     ///< the follower program starts (sensors settled) [s]
  LeaderProgramConfig leader;
  FollowerProgramConfig follower;
  std::shared_ptr<const sim::StepSequence> setpoints;  ///< formation distance [m], held by the leader
  UltrasonicSensor ultrasonic;
  LightSensorPair light;
  BluetoothConfig bluetooth;  ///< disabled: the follower's program holds the setpoints itself
  std::vector<Reflector> obstacles;
  std::uint64_t seed = 1;
};

class NxtExperiment final : public sim::HybridSystem {
 public:
  static constexpr int leader = 0, follower = 5, head = 10;  ///< state offsets

  explicit NxtExperiment(NxtExperimentConfig config)
      : c_(std::move(config)), program_(c_.follower), link_(c_.bluetooth) {
    if (!c_.setpoints) throw InputError(ErrorCode::invalid_argument, "nxt experiment: no setpoints");
    for (double p : {c_.leader.period, c_.ultrasonic.update_interval})
      if (!(p > 0)) throw InputError(ErrorCode::invalid_argument, "nxt experiment: periods must be > 0");
  }
  const NxtExperimentConfig& config() const { return c_; }
  const BluetoothLink& bluetooth() const { return link_; }
  long no_echo_readings() const { return no_echo_; }

  std::size_t state_size() const override { return 12; }
  void initial_state(double* x) override {
    std::fill(x, x + state_size(), 0.0);
    x[follower] = -c_.rear_offset - c_.initial_distance - c_.head_offset;
    random_ = sim::Random(c_.seed);
    program_ = FollowerProgram(c_.follower);
    link_ = BluetoothLink(c_.bluetooth);
    ticks_ = {};
    commands_ = {};
    leader_power_ = {0, 0};
    setpoint_ = c_.setpoints->value(0);
    on_scheduled(0, x);
  }

  void derivatives(double, const double* x, double* dx) const override {
    c_.leader_drive.derivatives(x + leader, leader_power_.first, leader_power_.second, dx + leader);
    c_.follower_drive.derivatives(x + follower, commands_.left, commands_.right, dx + follower);
    dx[head] = x[head + 1];
    dx[head + 1] = (c_.head_motor.top_speed_rad_s() * commands_.head / 100 - x[head + 1]) / c_.head_motor.time_constant;
  }

  double next_scheduled(double /*t*/) const override {
    double next = std::min({clock(Clock::ultrasonic), clock(Clock::leader), clock(Clock::follower)});
    if (c_.bluetooth.enabled) next = std::min({next, clock(Clock::bluetooth), link_.next_delivery()});
    return next;  // on_scheduled serves every clock that is due, so next > t
  }

  int on_scheduled(double t, double* x) override {
    int events = 0;
    if (due(Clock::ultrasonic, t)) {
      reading_ = c_.ultrasonic.reading(c_.ultrasonic.range(head_position(x), head_direction(x), reflectors(x)), random_);
      no_echo_ += reading_ == UltrasonicSensor::no_echo;
      ++events;
    }
    if (c_.bluetooth.enabled) {
      if (due(Clock::bluetooth, t)) link_.send(t, c_.setpoints->value(t), random_);
      if (const auto received = link_.receive(t)) setpoint_ = *received;
    } else {
      setpoint_ = c_.setpoints->value(t);
    }
    if (due(Clock::leader, t)) {
      leader_power_ = LeaderProgram{c_.leader}.step(t, x[leader + 2]);
      ++events;
    }
    if (due(Clock::follower, t)) {
      const auto [left, right] = c_.light.readings(head_position(x), head_direction(x), back_plate(x));
      const double encoder = deg2rad(std::round(rad2deg(x[head])));  // whole degrees
      commands_ = program_.step({reading_, left, right, encoder, setpoint_});
      light_ = {left, right};
      ++events;
    }
    return events;
  }

  std::vector<std::string> output_names() const override {
    return {"leader_x_m",        "leader_y_m",      "leader_heading_deg", "follower_x_m",    "follower_y_m",
            "follower_heading_deg", "head_angle_deg", "distance_true_m",  "distance_meas_m", "distance_ref_m",
            "distance_sent_m",   "error_m",         "follower_power_pct", "force",          "wheel_diff_pct",
            "left_power_pct",    "right_power_pct", "head_power_pct",     "light_left_pct", "light_right_pct",
            "leader_power_pct",  "leader_moving",   "follower_mode"};
  }
  void outputs(double t, const double* x, double* out) const override {
    const double truth = distance_true(x);
    const double values[] = {x[leader], x[leader + 1], rad2deg(x[leader + 2]), x[follower], x[follower + 1],
                             rad2deg(x[follower + 2]), rad2deg(x[head]), truth, reading_ / 100.0, setpoint_,
                             c_.setpoints->value(t), setpoint_ - truth, commands_.speed, commands_.force,
                             commands_.left - commands_.right, commands_.left, commands_.right, commands_.head,
                             light_.first, light_.second, c_.leader.power ? c_.leader.power->value(t) : 0.0,
                             leader_power_.second != 0 ? 1.0 : 0.0, double(int(program_.mode()))};
    std::copy(std::begin(values), std::end(values), out);
  }

  Point back_plate(const double* x) const {
    return {x[leader] - c_.rear_offset * std::cos(x[leader + 2]), x[leader + 1] - c_.rear_offset * std::sin(x[leader + 2])};
  }
  Point head_position(const double* x) const {
    return {x[follower] + c_.head_offset * std::cos(x[follower + 2]),
            x[follower + 1] + c_.head_offset * std::sin(x[follower + 2])};
  }
  double head_direction(const double* x) const { return x[follower + 2] + x[head]; }
  /// True distance from the follower's head to the leader's back plate [m].
  double distance_true(const double* x) const {
    const Point a = head_position(x), b = back_plate(x);
    return std::hypot(b.x - a.x, b.y - a.y);
  }
  FollowerMode mode() const { return program_.mode(); }

 private:
  enum class Clock { ultrasonic, bluetooth, leader, follower, count };
  double period(Clock k) const {
    switch (k) {
      case Clock::ultrasonic: return c_.ultrasonic.update_interval;
      case Clock::bluetooth: return c_.bluetooth.period;
      case Clock::leader: return c_.leader.period;
      default: return c_.follower.period;
    }
  }
  double clock(Clock k) const {
    const double start = k == Clock::follower ? c_.follower_start : 0.0;
    return start + double(ticks_[std::size_t(k)]) * period(k);
  }
  /// True (and the clock advances) when clock k is due at t.
  bool due(Clock k, double t) {
    if (clock(k) > t + 1e-9 * std::max(1.0, t)) return false;
    ++ticks_[std::size_t(k)];
    return true;
  }
  std::vector<Reflector> reflectors(const double* x) const {
    std::vector<Reflector> r{{back_plate(x), 0.0}};
    r.insert(r.end(), c_.obstacles.begin(), c_.obstacles.end());
    return r;
  }

  NxtExperimentConfig c_;
  FollowerProgram program_;
  BluetoothLink link_;
  sim::Random random_;
  std::array<long, std::size_t(Clock::count)> ticks_{};
  FollowerCommands commands_;
  std::pair<double, double> leader_power_{0, 0}, light_{0, 0};
  int reading_ = UltrasonicSensor::no_echo;
  double setpoint_ = 0;
  long no_echo_ = 0;
};

}  // namespace tfc::nxt
