#pragma once
/// \file
/// Umbrella header of the simulation engine (needs SUNDIALS CVODE): the CVODE
/// wrapper, the exact engine, hybrid systems, blocks and diagrams of them (a diagram run
/// as a BlockSystem), feedback loops from parts (plant, law, reference), signal
/// sources, random stream, recorder and metrics. The
/// systems built on it have headers of their own: tfc/systems/heading_autopilot.hpp,
/// tfc/formation/formation.hpp, tfc/nxt/experiment.hpp.

#include "tfc/sim/arkode.hpp"
#include "tfc/sim/block_system.hpp"
#include "tfc/sim/cvode.hpp"
#include "tfc/sim/diagram.hpp"
#include "tfc/sim/exact_simulator.hpp"
#include "tfc/sim/feedback.hpp"
#include "tfc/sim/hybrid_system.hpp"
#include "tfc/sim/linearise.hpp"
#include "tfc/sim/metrics.hpp"
#include "tfc/sim/random.hpp"
#include "tfc/sim/recorder.hpp"
#include "tfc/sim/signals.hpp"
#include "tfc/sim/simulation.hpp"
#include "tfc/sim/simulator.hpp"
