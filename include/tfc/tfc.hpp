#pragma once
/// \file
/// Umbrella header of the tfc core: errors, angles, state space and plants, the
/// Riccati solver, LQR design and the control laws. Needs only Eigen. The simulation engine (SUNDIALS) is brought in by
/// <tfc/sim.hpp>; scenario I/O by the headers in tfc/io.

#include "tfc/core/angles.hpp"
#include "tfc/core/error.hpp"
#include "tfc/core/plant.hpp"
#include "tfc/core/state_space.hpp"
#include "tfc/core/types.hpp"
#include "tfc/linalg/care.hpp"
#include "tfc/linalg/dare.hpp"
#include "tfc/linalg/discretise.hpp"
#include "tfc/linalg/lyapunov.hpp"
#include "tfc/linalg/ordered_qz.hpp"
#include "tfc/linalg/ordered_schur.hpp"
#include "tfc/control/law.hpp"
#include "tfc/control/law_design.hpp"
#include "tfc/control/lqe.hpp"
#include "tfc/control/lqg.hpp"
#include "tfc/control/lqr.hpp"
#include "tfc/control/state_feedback.hpp"
