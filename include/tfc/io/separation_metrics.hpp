#pragma once
/// \file
/// The separation between the vehicles of a formation whose followers are vehicles
/// (chapter 6), taken sample by sample from the table's positions
/// (tfc/formation/separation.hpp): the least clearance between two vehicles, the pair,
/// when, and the time in contact. summary.json: metrics.separation.

#include <nlohmann/json.hpp>

#include <string>
#include <vector>

#include "tfc/formation/separation.hpp"
#include "tfc/formation/vehicle_formation.hpp"
#include "tfc/sim/recorder.hpp"

namespace tfc::io {

class SeparationMetrics {
 public:
  SeparationMetrics(const VehicleFormation& formation, const std::vector<std::string>& columns)
      : monitor_(std::vector<double>(std::size_t(formation.vehicles()), formation.vehicle_radius()),
                 formation.reference().spatial()),
        radius_(formation.vehicle_radius()) {
    const sim::Recorder index(columns);
    for (int i = 1; i <= formation.vehicles(); ++i) {
      const std::string p = "uv" + std::to_string(i);
      x_.push_back(index.column_index(p + "_x_m"));
      y_.push_back(index.column_index(p + "_y_m"));
      if (formation.reference().spatial()) z_.push_back(index.column_index(p + "_z_m"));
    }
    at_.resize(x_.size());
  }

  void add(const double* row) {
    for (std::size_t k = 0; k < at_.size(); ++k) at_[k] = {row[x_[k]], row[y_[k]], z_.empty() ? 0.0 : row[z_[k]]};
    monitor_.add(row[0], at_);
  }

  nlohmann::json json() const {
    const auto& r = monitor_.report();
    if (r.first == 0) return nullptr;  // a single vehicle
    return {{"radius_m", radius_},
            {"least_clearance_m", r.least_clearance},
            {"least_distance_m", r.distance},
            {"contact_distance_m", r.contact_distance},
            {"pair", {r.first, r.second}},
            {"t_s", r.t},
            {"collision", r.collision()},
            {"contact_time_s", r.contact_time},
            {"pairs_in_contact", r.pairs_in_contact}};
  }

 private:
  SeparationMonitor monitor_;
  double radius_;
  std::vector<std::size_t> x_, y_, z_;
  std::vector<Point3> at_;
};

}  // namespace tfc::io
