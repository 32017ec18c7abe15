#pragma once
/// \file
/// Scenario kind "manoeuvre": the standard step and zig-zag trials of the nonlinear
/// Mariner against its Nomoto models.

#include "tfc/io/part_readers.hpp"
#include "tfc/systems/manoeuvre_trial.hpp"

namespace tfc::io {

struct ManoeuvreScenario {
  ManoeuvreConfig trial;
};

/// [ship] (the nonlinear Mariner and its Nomoto models) and [manoeuvre].
inline ManoeuvreScenario read_manoeuvre_scenario(TableReader& root) {
  ManoeuvreScenario s;
  {
    TableReader t = root.table("ship");
    HeadingAutopilotConfig ships;
    read_ship_parameters(t, ships, true);
    t.finish();
    s.trial.first_order = ships.first_order;
    s.trial.second_order = ships.second_order;
    s.trial.mariner = ships.mariner;
  }
  TableReader t = root.table("manoeuvre");
  s.trial.kind = t.string("type", std::nullopt, {"step", "zigzag"}) == "step" ? Manoeuvre::step : Manoeuvre::zigzag;
  s.trial.rudder = deg2rad(t.number("rudder_deg", std::nullopt, -90, 90));
  if (s.trial.kind == Manoeuvre::zigzag) s.trial.trigger = deg2rad(t.number("trigger_deg", std::nullopt, 1e-3, 180));
  t.finish();
  return s;
}

}  // namespace tfc::io
