#pragma once
/// \file
/// The obstacle-avoidance part of a formation run's summary (issue 15), taken as the run
/// goes from the safety filter's columns (tfc/formation/vehicle_formation.hpp): the least
/// clearance to the obstacles and between the vehicles, the time the filter changed each
/// command, the time it found its barriers infeasible within the bound (and by how much),
/// the most barriers active at once; the shape error while avoiding (each follower's
/// distance to its parent against its link's d), and whether and when the shape re-forms
/// afterwards (every link within `reformed_within_m` of its d, to the end of the run).

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include "tfc/formation/vehicle_formation.hpp"
#include "tfc/io/summary.hpp"
#include "tfc/sim/recorder.hpp"

namespace tfc::io {

class SafetyMetrics {
 public:
  static constexpr double reformed_within_m = 1;

  SafetyMetrics(const VehicleFormation& formation, const std::vector<std::string>& columns) : formation_(formation) {
    const sim::Recorder index(columns);
    for (int i = 2; i <= formation.vehicles(); ++i) {
      const std::string p = "uv" + std::to_string(i) + "_", l = "link" + std::to_string(i - 1) + "_";
      vehicles_.push_back({i, index.column_index(p + "clearance_m"), index.column_index(p + "separation_m"),
                           index.column_index(p + "filtered"), index.column_index(p + "barriers"),
                           index.column_index(p + "slack_m_s2"), index.column_index(l + "measured_m"),
                           index.column_index(l + "d_m"), index.column_index(l + "active")});
    }
  }

  void add(const double* row) {
    const double t = row[0], dt = samples_++ ? t - last_t_ : 0.0;
    last_t_ = t;
    bool avoiding = false;
    double shape = 0;
    for (auto& v : vehicles_) {
      v.clearance = std::min(v.clearance, row[v.clearance_column]);
      v.separation = std::min(v.separation, row[v.separation_column]);
      if (row[v.active] == 0) continue;
      const bool filtered = row[v.filtered] != 0;
      avoiding = avoiding || filtered;
      if (filtered) v.filtered_time += dt;
      if (row[v.slack] > 0) {
        v.infeasible_time += dt;
        v.slack_max = std::max(v.slack_max, row[v.slack]);
      }
      v.barriers_max = std::max(v.barriers_max, int(row[v.barriers]));
      shape = std::max(shape, std::abs(row[v.measured] - row[v.d]));
    }
    if (avoiding) {
      shape_while_avoiding_ = std::max(shape_while_avoiding_, shape);
      last_avoiding_ = t;
      reformed_at_ = std::nan("");
    } else if (shape > reformed_within_m) {
      reformed_at_ = std::nan("");
    } else if (std::isnan(reformed_at_)) {
      reformed_at_ = t;
    }
  }

  nlohmann::json json() const {
    nlohmann::json per = nlohmann::json::array();
    double clearance = std::numeric_limits<double>::infinity(), separation = clearance, filtered = 0, infeasible = 0;
    for (const auto& v : vehicles_) {
      clearance = std::min(clearance, v.clearance);
      separation = std::min(separation, v.separation);
      filtered = std::max(filtered, v.filtered_time);
      infeasible = std::max(infeasible, v.infeasible_time);
      per.push_back({{"vehicle", v.vehicle},
                     {"clearance_min_m", finite_or_null(v.clearance)},
                     {"separation_min_m", finite_or_null(v.separation)},
                     {"filter_active_s", v.filtered_time},
                     {"infeasible_s", v.infeasible_time},
                     {"slack_max_m_s2", v.slack_max},
                     {"barriers_active_max", v.barriers_max}});
    }
    const auto& c = formation_.safety_filter()->config();
    const bool avoided = std::isfinite(last_avoiding_);
    return {{"margin_m", c.margin},
            {"separation_m", c.separation},
            {"obstacles", c.obstacles.size()},
            {"clearance_min_m", finite_or_null(clearance)},
            {"separation_min_m", finite_or_null(separation)},
            {"filter_active_max_s", filtered},
            {"infeasible_max_s", infeasible},
            {"shape_error_while_avoiding_m", shape_while_avoiding_},
            {"last_avoidance_s", avoided ? nlohmann::json(last_avoiding_) : nlohmann::json()},
            {"reformed", !std::isnan(reformed_at_)},
            {"reformed_after_s", avoided && !std::isnan(reformed_at_) ? nlohmann::json(reformed_at_ - last_avoiding_)
                                                                     : nlohmann::json()},
            {"vehicles", per}};
  }

 private:
  struct Vehicle {
    int vehicle;
    std::size_t clearance_column, separation_column, filtered, barriers, slack, measured, d, active;
    double clearance = std::numeric_limits<double>::infinity(), separation = std::numeric_limits<double>::infinity();
    double filtered_time = 0, infeasible_time = 0, slack_max = 0;
    int barriers_max = 0;
  };
  const VehicleFormation& formation_;
  std::vector<Vehicle> vehicles_;
  long samples_ = 0;
  double last_t_ = 0, shape_while_avoiding_ = 0;
  double last_avoiding_ = -std::numeric_limits<double>::infinity();
  double reformed_at_ = std::nan("");
};

}  // namespace tfc::io
