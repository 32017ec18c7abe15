// The safe area's geometry (Boost.Geometry) compiled once for tfc's own programs (CMake
// target tfc_geometry); units that link it are built with TFC_PRECOMPILED_GEOMETRY and
// see only the declarations (include/tfc/formation/safe_area.hpp).
#define TFC_INSTANTIATE_GEOMETRY
#include <tfc/formation/safe_area.hpp>
