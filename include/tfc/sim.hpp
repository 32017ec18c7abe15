#pragma once
/// \file
/// Umbrella header of the simulation engine (needs SUNDIALS CVODE): the CVODE
/// wrapper, hybrid systems, signal sources, random stream, recorder, metrics, and the
/// systems of chapters 3-5 (heading autopilot, formation, NXT experiment).

#include "tfc/sim/cvode.hpp"
#include "tfc/sim/hybrid_system.hpp"
#include "tfc/sim/metrics.hpp"
#include "tfc/sim/random.hpp"
#include "tfc/sim/recorder.hpp"
#include "tfc/sim/signals.hpp"
#include "tfc/sim/simulator.hpp"
#include "tfc/formation/formation.hpp"
#include "tfc/nxt/experiment.hpp"
#include "tfc/systems/heading_autopilot.hpp"
