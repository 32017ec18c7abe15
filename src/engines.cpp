// The engines compiled once for tfc's own programs and the installed package (CMake target
// tfc_engines, tfc::engines): CVODE/ARKODE on one system, the exact engine, and the
// formation's engines by parts; the exact sampling of a linear model (the matrix
// exponential) and the heading autopilot's estimator. Units that link it are built with TFC_PRECOMPILED_ENGINES
// and see only the declarations (include/tfc/sim/simulation_options.hpp).
#define TFC_INSTANTIATE_ENGINES
#include <tfc/estimation/heading_estimator.hpp>
#include <tfc/linalg/discretise.hpp>
#include <tfc/formation/run_by_parts.hpp>
#include <tfc/sim/exact_simulator.hpp>
#include <tfc/sim/simulator.hpp>
