#pragma once
/// \file
/// The sensors of tfc's vehicles as tfc::Sensor specifications, each with its own seed:
///  - the NXT ultrasonic range (SPEC section 5: whole centimetres, 0-254; the noise and the
///    30 ms between readings of tfc::nxt::UltrasonicSensor);
///  - the NXT light-sensor pair on the follower's head (tfc::nxt::LightSensorPair: whole
///    percent, the wall between them);
///  - a GPS position, a compass heading, and a range and bearing between two vehicles, with
///    the noise and the rate as arguments.
/// A filter's measurement covariance for them is diag(channel.white_variance()).

#include <Eigen/Core>
#include <cmath>
#include <cstdint>

#include "tfc/estimation/sensor.hpp"
#include "tfc/nxt/light_sensors.hpp"
#include "tfc/nxt/ultrasonic_sensor.hpp"

namespace tfc {

namespace detail {
inline SensorSpec sensor_spec(std::string name, std::vector<SensorChannel> channels, double period, std::uint64_t seed) {
  SensorSpec s;
  s.name = std::move(name);
  s.channels = std::move(channels);
  s.period = period;
  s.seed = seed;
  return s;
}
}  // namespace detail

/// The range [m] of the NXT's ultrasonic sensor: input the true range.
inline SensorSpec nxt_ultrasonic(std::uint64_t seed, const nxt::UltrasonicSensor& us = {}) {
  SensorChannel range{"range"};
  range.sigma = us.noise_sigma_cm / 100;
  range.quantum = 0.01;
  range.lowest = 0;
  range.highest = (nxt::UltrasonicSensor::no_echo - 1) / 100.0;
  return detail::sensor_spec("nxt ultrasonic", {range}, us.update_interval, seed);
}

/// The NXT light-sensor pair's (left, right) readings [%]: input the head's (x, y,
/// direction) and the light source's (x, y); `sigma_pct` the noise before the rounding to
/// whole percent; `period` [s] between readings.
inline SensorSpec nxt_light_pair(std::uint64_t seed, double period, double sigma_pct = 0, const nxt::LightSensorPair& pair = {}) {
  SensorChannel left{"left"}, right{"right"};
  for (auto* ch : {&left, &right}) ch->sigma = sigma_pct, ch->quantum = 1, ch->lowest = 0, ch->highest = 100;
  auto s = detail::sensor_spec("nxt light pair", {left, right}, period, seed);
  s.input_size = 5;
  s.measure = [pair](const double* in, double* out) {
    const auto [l, r] = pair.readings(Point{in[0], in[1]}, in[2], Point{in[3], in[4]});
    out[0] = l, out[1] = r;
  };
  return s;
}

/// A GPS position (x, y) [m]: input the true (x, y); `sigma_m` per axis.
inline SensorSpec gps(double sigma_m, double period, std::uint64_t seed) {
  return detail::sensor_spec("gps", {{"x", sigma_m}, {"y", sigma_m}}, period, seed);
}

/// A compass heading [rad], wrapped to (-pi, pi]: input the true heading; `quantum_rad` its
/// resolution (0: none).
inline SensorSpec compass(double sigma_rad, double period, std::uint64_t seed, double quantum_rad = 0) {
  SensorChannel heading{"heading", sigma_rad};
  heading.angle = true;
  heading.quantum = quantum_rad;
  return detail::sensor_spec("compass", {heading}, period, seed);
}

/// The range [m] and the bearing [rad, world frame] from one vehicle to another: input the
/// observer's (x, y) then the target's (x, y).
inline SensorSpec range_bearing(double sigma_range_m, double sigma_bearing_rad, double period, std::uint64_t seed) {
  SensorChannel range{"range", sigma_range_m}, bearing{"bearing", sigma_bearing_rad};
  range.lowest = 0;
  bearing.angle = true;
  auto s = detail::sensor_spec("range and bearing", {range, bearing}, period, seed);
  s.input_size = 4;
  s.measure = [](const double* in, double* out) {
    out[0] = std::hypot(in[2] - in[0], in[3] - in[1]);
    out[1] = std::atan2(in[3] - in[1], in[2] - in[0]);
  };
  return s;
}

/// diag(white_variance()) of the spec's channels: the RN a filter takes for it.
inline Eigen::MatrixXd measurement_covariance(const SensorSpec& s) {
  Eigen::VectorXd v(Eigen::Index(s.channels.size()));
  for (std::size_t i = 0; i < s.channels.size(); ++i) v(Eigen::Index(i)) = s.channels[i].white_variance();
  return v.asDiagonal();
}

}  // namespace tfc
