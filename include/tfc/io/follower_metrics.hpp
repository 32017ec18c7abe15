#pragma once
/// \file
/// The metrics of followers that are vehicles (chapter 6), taken sample by sample beside
/// the links' (tfc/io/formation_metrics.hpp): per follower, its tracking error to its
/// tensegrity point (over the run, and settled: the last 25 s of each setpoint window), its
/// peak speed, its time at an actuator limit and each actuator's use; per link, the
/// formation's shape measured between the actual vehicles (distance against the setpoint,
/// direction against the designed one) in the same settled windows. A lost vehicle's
/// samples are left out. A follower
/// keeps up when its settled tracking error stays below keep_up_fraction of the setpoint.

#include <nlohmann/json.hpp>

#include <cmath>
#include <string>
#include <vector>

#include "tfc/formation/vehicle_formation.hpp"
#include "tfc/io/formation_metrics.hpp"

namespace tfc::io {

class FollowerMetrics {
 public:
  static constexpr double keep_up_fraction = 0.1;

  FollowerMetrics(const VehicleFormation& formation, const std::vector<std::string>& columns, double t_end)
      : formation_(formation), windows_(setpoint_windows(formation.reference().config(), t_end)) {
    const sim::Recorder index(columns);
    for (int i = 2; i <= formation.vehicles(); ++i) {
      const std::string p = "uv" + std::to_string(i) + "_", l = "link" + std::to_string(i - 1) + "_";
      Vehicle v;
      v.error = index.column_index(p + "error_m");
      v.speed = index.column_index(p + "speed_m_s");
      v.saturated = index.column_index(p + "saturated");
      v.measured = index.column_index(l + "measured_m");
      v.bearing = index.column_index(l + "bearing_error_deg");
      v.active = index.column_index(l + "active");
      for (const auto& a : formation.follower().actuator_names()) v.actuators.push_back({index.column_index(p + a)});
      vehicles_.push_back(std::move(v));
    }
  }

  void add(const double* row) {
    const double t = row[0], dt = samples_ ? t - last_t_ : 0.0;
    const SetpointWindow* window = nullptr;
    for (const auto& w : windows_)
      if (w.settled(t)) window = &w;
    for (auto& v : vehicles_) {
      if (row[v.active] == 0) continue;  // a lost vehicle tracks nothing
      const double e = row[v.error];
      v.error_max = std::max(v.error_max, e);
      v.error_sum2 += e * e;
      v.peak_speed = std::max(v.peak_speed, row[v.speed]);
      if (row[v.saturated] != 0) v.saturation_time += dt;
      for (auto& a : v.actuators) {
        a.max = std::max(a.max, std::abs(row[a.column]));
        a.integral += std::abs(row[a.column]) * dt;
      }
      if (window) {
        v.settled_error_max = std::max(v.settled_error_max, e);
        if (e > keep_up_fraction * window->to) v.keeps_up = false;
        const double shape = row[v.measured] - window->to;
        v.shape_sum2 += shape * shape;
        v.shape_max = std::max(v.shape_max, std::abs(shape));
        v.bearing_max = std::max(v.bearing_max, std::abs(row[v.bearing]));
        ++v.settled_samples;
      }
    }
    if (!samples_) first_t_ = t;
    last_t_ = t;
    ++samples_;
  }

  nlohmann::json json() const {
    nlohmann::json per = nlohmann::json::array();
    double worst_error = 0, worst_settled = 0, worst_shape = 0, worst_bearing = 0, worst_saturation = 0;
    bool all_keep_up = true;
    const auto names = formation_.follower().actuator_names();
    const double span = last_t_ - first_t_, top = formation_.follower().top_speed();
    for (std::size_t k = 0; k < vehicles_.size(); ++k) {
      const Vehicle& v = vehicles_[k];
      nlohmann::json actuators;
      for (std::size_t a = 0; a < names.size(); ++a)
        actuators[names[a]] = {{"max_abs", v.actuators[a].max},
                               {"mean_abs", span > 0 ? v.actuators[a].integral / span : 0.0}};
      const double shape_rms = v.settled_samples ? std::sqrt(v.shape_sum2 / double(v.settled_samples)) : 0.0;
      per.push_back({{"vehicle", k + 2},
                     {"tracking_error_max_m", v.error_max},
                     {"tracking_error_rms_m", samples_ ? std::sqrt(v.error_sum2 / double(samples_)) : 0.0},
                     {"tracking_error_settled_max_m", v.settled_error_max},
                     {"peak_speed_m_s", v.peak_speed},
                     {"saturation_time_s", v.saturation_time},
                     {"actuators", actuators},
                     {"shape_distance_error_max_m", v.shape_max},
                     {"shape_distance_error_rms_m", shape_rms},
                     {"shape_bearing_error_max_deg", v.bearing_max},
                     {"keeps_up", v.keeps_up}});
      worst_error = std::max(worst_error, v.error_max);
      worst_settled = std::max(worst_settled, v.settled_error_max);
      worst_shape = std::max(worst_shape, v.shape_max);
      worst_bearing = std::max(worst_bearing, v.bearing_max);
      worst_saturation = std::max(worst_saturation, v.saturation_time);
      all_keep_up = all_keep_up && v.keeps_up;
    }
    return {{"model", formation_.follower().model()},
            {"top_speed_m_s", finite_or_null(top)},  // none: null
            {"vehicles", per},
            {"keep_up", all_keep_up},
            {"tracking_error_max_m", worst_error},
            {"tracking_error_settled_max_m", worst_settled},
            {"shape_distance_error_max_m", worst_shape},
            {"shape_bearing_error_max_deg", worst_bearing},
            {"saturation_time_max_s", worst_saturation}};
  }

 private:
  struct Actuator {
    std::size_t column;
    double max = 0, integral = 0;
  };
  struct Vehicle {
    std::size_t error = 0, speed = 0, saturated = 0, measured = 0, bearing = 0, active = 0;
    std::vector<Actuator> actuators;
    double error_max = 0, error_sum2 = 0, settled_error_max = 0, peak_speed = 0, saturation_time = 0;
    double shape_sum2 = 0, shape_max = 0, bearing_max = 0;
    std::size_t settled_samples = 0;
    bool keeps_up = true;
  };

  const VehicleFormation& formation_;
  std::vector<SetpointWindow> windows_;
  std::vector<Vehicle> vehicles_;
  std::size_t samples_ = 0;
  double first_t_ = 0, last_t_ = 0;
};

}  // namespace tfc::io
