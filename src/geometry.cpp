// The geometry of chapter 6 compiled once for tfc's own programs (CMake target
// tfc_geometry): the safe area's Boost.Geometry, the safety filter and its small QP. Units
// that link it are built with TFC_PRECOMPILED_GEOMETRY and see only the declarations
// (include/tfc/formation/safe_area.hpp, guidance/safety_filter.hpp, linalg/small_qp.hpp).
#define TFC_INSTANTIATE_GEOMETRY
#include <tfc/formation/safe_area.hpp>
#include <tfc/guidance/safety_filter.hpp>
#include <tfc/linalg/small_qp.hpp>
