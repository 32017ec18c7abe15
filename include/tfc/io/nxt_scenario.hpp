#pragma once
/// \file
/// Scenario kind "nxt" (chapter 5): the emulated LEGO NXT leader and follower, their
/// sensors, Bluetooth link and the follower's law.

#include <string>

#include "tfc/io/part_readers.hpp"
#include "tfc/nxt/experiment.hpp"

namespace tfc::io {

struct NxtScenario {
  nxt::NxtExperimentConfig experiment;
};

inline void read_drive(TableReader& t, DifferentialDrive& d) {
  d.wheel_diameter = t.number("wheel_diameter_m", 0.056, 1e-3, 1.0);
  d.track = t.number("track_m", 0.12, 1e-3, 2.0);
  d.motor.top_speed_rpm = t.number("top_speed_rpm", 170.0, 1.0, 1e4);
  d.motor.time_constant = t.number("motor_time_constant_s", 0.1, 1e-4, 10.0);
  d.left_efficiency = t.number("left_efficiency", 1.0, 0.0, 2.0);
  d.right_efficiency = t.number("right_efficiency", 1.0, 0.0, 2.0);
}

inline void read_nxt_controller(TableReader t, nxt::FollowerProgramConfig& f) {
  const std::vector<std::string> builtin{"lqr", "pid"};
  const auto type = read_law_type(t, builtin);
  if (is_user_law(type, builtin)) {
    f.law = read_user_law(t, type);
  } else if (type == "lqr") {
    if (t.has("Q") && t.has("K")) t.fail("K", t.raw("K"), "give either K or Q and R, not both");
    if (t.has("Q")) {  // design it, or take the program's gains as the dissertation gives them
      const auto q = t.numbers("Q", std::nullopt, 0.0);
      if (q.size() != 3) t.fail("Q", nullptr, "needs 3 diagonal weights over [xi, d, d']");
      f.law = LqrServoLaw::from(lqr_servo(f.smd.A(), f.smd.B(), Eigen::RowVector2d(1, 0),
                                          Eigen::Matrix3d(Eigen::Vector3d(q[0], q[1], q[2]).asDiagonal()),
                                          Eigen::Matrix<double, 1, 1>::Constant(t.number("R", std::nullopt, 1e-300))));
    } else {
      const auto k = t.numbers("K", std::vector<double>{-0.8165, 5.2837, 12.3504});
      if (k.size() != 3 || k[0] == 0) t.fail("K", nullptr, "needs [Ki, Kd, Kv] over [xi, d, d'] with Ki != 0");
      LqrServoLaw lqr;
      lqr.Ki = k[0];
      lqr.Kx = (Eigen::RowVectorXd(2) << k[1], k[2]).finished();
      f.law = lqr;
    }
  } else {
    f.law = read_pid(t);
  }
  t.finish();
}

/// The chapter 5 experiment: [protocol], [setpoints], [leader], [follower], [controller],
/// [ultrasonic], [light], [bluetooth], [[obstacles]].
inline NxtScenario read_nxt_scenario(TableReader& root) {
  NxtScenario s;
  auto& c = s.experiment;
  c.seed = std::uint64_t(root.integer("seed", 1, 0, std::int64_t(9007199254740992)));
  {
    TableReader t = root.table("protocol");
    c.initial_distance = t.number("initial_distance_m", 0.5, 0.0, 2.5);
    c.follower_start = t.number("follower_start_s", 10.0, 0.0);
    t.finish();
  }
  {
    TableReader t = root.table("setpoints");
    c.setpoints = read_schedule(t, "times_s", "distance_m", 0.0, 2.5);
    t.finish();
  }
  {
    TableReader t = root.table("leader");
    read_drive(t, c.leader_drive);
    c.leader.power = read_schedule(t, "power_times_s", "power_pct", -100, 100);
    c.leader.period = t.number("period_s", 0.01, 1e-4, 1.0);
    c.leader.heading_gain = t.number("heading_gain_pct_per_rad", 100.0, 0.0, 1e4);
    c.rear_offset = t.number("rear_offset_m", 0.1, 0.0, 1.0);
    t.finish();
  }
  auto& f = c.follower;
  {
    TableReader t = root.table("follower");
    read_drive(t, c.follower_drive);
    // Every default is the library's (FollowerProgramConfig's, NxtExperimentConfig's).
    f.period = t.number("period_s", f.period, 1e-4, 1.0);
    f.speed_gain = t.number("speed_gain_pct_per_m_s", -100 / c.follower_drive.top_speed(), -1e6, 1e6);
    f.rate_limit = t.number("rate_limit_pct_per_s", f.rate_limit, 1e-6, 1e6);
    f.power_limit = t.number("power_limit_pct", f.power_limit, 1e-3, 100.0);
    f.stop_beyond_cm = int(t.integer("stop_beyond_cm", f.stop_beyond_cm, 0, 255));
    f.halt_below_cm = int(t.integer("halt_below_cm", f.halt_below_cm, 0, 255));
    if (!(f.halt_below_cm < f.stop_beyond_cm)) t.fail("halt_below_cm", nullptr, "must be below stop_beyond_cm");
    f.steering_gain = t.number("steering_gain_pct_per_rad", f.steering_gain, -1e4, 1e4);
    f.setpoint_time_constant = t.number("setpoint_time_constant_s", f.setpoint_time_constant, 0.0, 1e3);
    f.rest_at_setpoint =
        t.string("rest_length", f.rest_at_setpoint ? "setpoint" : "zero", {"setpoint", "zero"}) == "setpoint";
    f.smd = {t.number("mass", f.smd.m, 1e-9), t.number("spring", f.smd.k, 0.0), t.number("damper", f.smd.b, 0.0)};
    c.head_offset = t.number("head_offset_m", c.head_offset, 0.0, 1.0);
    {
      TableReader h = t.table("head");
      f.head_pid.P = h.number("P", f.head_pid.P);
      f.head_pid.I = h.number("I", f.head_pid.I);
      f.head_pid.D = h.number("D", f.head_pid.D);
      f.head_pid.N = h.number("N", f.head_pid.N, 1e-9, 1e9);
      c.head_motor.top_speed_rpm = h.number("top_speed_rpm", c.head_motor.top_speed_rpm, 1.0, 1e4);
      c.head_motor.time_constant = h.number("motor_time_constant_s", c.head_motor.time_constant, 1e-4, 10.0);
      h.finish();
    }
    t.finish();
  }
  read_nxt_controller(root.table("controller"), f);
  {
    TableReader t = root.table("ultrasonic");
    c.ultrasonic.cone_half_angle = deg2rad(t.number("cone_half_angle_deg", 15.0, 0.1, 90.0));
    c.ultrasonic.noise_sigma_cm = t.number("noise_sigma_cm", 0.5, 0.0, 100.0);
    c.ultrasonic.update_interval = t.number("update_interval_s", 0.03, 1e-4, 10.0);
    t.finish();
  }
  {
    TableReader t = root.table("light");
    c.light.ambient_pct = t.number("ambient_pct", 10.0, 0.0, 100.0);
    c.light.source_pct = t.number("source_pct", 40.0, 0.0, 1e4);
    c.light.reference_distance = t.number("reference_distance_m", 0.4, 1e-3, 10.0);
    c.light.axis_offset = deg2rad(t.number("axis_offset_deg", 20.0, 0.0, 90.0));
    c.light.wall_angle = deg2rad(t.number("wall_angle_deg", 5.0, 0.0, 90.0));
    c.light.lobe_exponent = t.number("lobe_exponent", 2.0, 0.0, 100.0);
    t.finish();
  }
  {
    TableReader t = root.table("bluetooth");
    c.bluetooth.enabled = t.boolean("enabled", true);
    c.bluetooth.period = t.number("period_s", 0.1, 1e-3, 100.0);
    c.bluetooth.latency = t.number("latency_s", 0.03, 0.0, 100.0);
    c.bluetooth.loss_probability = t.number("loss_probability", 0.0, 0.0, 1.0);
    c.bluetooth.lost_after = t.number("lost_after_s", sim::never, 0.0);
    t.finish();
  }
  root.tables("obstacles", [&](TableReader& t) {
    c.obstacles.push_back({{t.number("x_m", std::nullopt), t.number("y_m", std::nullopt)}, t.number("radius_m", 0.0, 0.0)});
  });
  return s;
}

}  // namespace tfc::io
