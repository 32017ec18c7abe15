#pragma once
/// \file
/// Umbrella header of the simulation engine (needs SUNDIALS CVODE): the CVODE
/// wrapper, hybrid systems, signal sources, recorder, metrics and the chapter 3 system.

#include "tfc/sim/cvode.hpp"
#include "tfc/sim/hybrid_system.hpp"
#include "tfc/sim/metrics.hpp"
#include "tfc/sim/recorder.hpp"
#include "tfc/sim/signals.hpp"
#include "tfc/sim/simulator.hpp"
#include "tfc/systems/heading_autopilot.hpp"
