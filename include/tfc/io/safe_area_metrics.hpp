#pragma once
/// \file
/// The safe area's part of a formation run's summary (issue 15): every located crossing as
/// it was acted on (a vehicle rejected on leaving, one joining on entering, and where), and
/// who is outside the chain at the end.

#include <nlohmann/json.hpp>

#include "tfc/formation/formation.hpp"

namespace tfc::io {

/// Null without a safe area.
inline nlohmann::json safe_area_json(const Formation& formation) {
  if (!formation.config().safe_area) return nullptr;
  nlohmann::json events = nlohmann::json::array(), outside = nlohmann::json::array();
  int rejected = 0, joined = 0;
  for (const auto& e : formation.chain().area_events()) {
    (e.entered ? joined : rejected) += 1;
    events.push_back({{"t_s", e.t},
                      {"vehicle", e.vehicle},
                      {"action", e.entered ? "joined" : "rejected"},
                      {"parent", e.entered ? nlohmann::json(e.parent) : nlohmann::json()}});
  }
  for (int i = 2; i <= formation.config().vehicles; ++i)
    if (formation.chain().outside(i)) outside.push_back(i);
  return {{"join", formation.config().safe_area->join() == SafeArea::Join::end ? "end" : "slot"},
          {"events", events},
          {"rejected", rejected},
          {"joined", joined},
          {"outside_at_end", outside}};
}

}  // namespace tfc::io
