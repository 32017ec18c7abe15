# Dependencies of the core target, shared by the build and by tfcConfig.cmake.
include(GNUInstallDirs)
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(Boost 1.71 REQUIRED)  # Boost.Geometry (headers): the safe area, the safety filter
find_package(SUNDIALS REQUIRED)  # 6 (bookworm) or 7 (trixie): tfc/sim/sundials_compat.hpp
if(SUNDIALS_VERSION VERSION_LESS 6)
  message(FATAL_ERROR "tfc needs SUNDIALS 6 or 7, found ${SUNDIALS_VERSION}")
endif()
# CVODE (BDF, Adams) and ARKODE (explicit Runge-Kutta). SUNDIALS 6 exports <name>_shared;
# 7 adds the plain name.
set(TFC_SUNDIALS_TARGETS)
foreach(component cvode arkode)
  if(TARGET SUNDIALS::${component})
    list(APPEND TFC_SUNDIALS_TARGETS SUNDIALS::${component})
  else()
    list(APPEND TFC_SUNDIALS_TARGETS SUNDIALS::${component}_shared)
  endif()
endforeach()
