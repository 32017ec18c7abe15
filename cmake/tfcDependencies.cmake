# Dependencies of the core target, shared by the build and by tfcConfig.cmake.
include(GNUInstallDirs)
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(SUNDIALS REQUIRED)  # 6 (bookworm) or 7 (trixie): tfc/sim/sundials_compat.hpp
if(SUNDIALS_VERSION VERSION_LESS 6)
  message(FATAL_ERROR "tfc needs SUNDIALS 6 or 7, found ${SUNDIALS_VERSION}")
endif()
# SUNDIALS 6 exports cvode_shared; 7 adds the plain name.
if(TARGET SUNDIALS::cvode)
  set(TFC_CVODE_TARGET SUNDIALS::cvode)
else()
  set(TFC_CVODE_TARGET SUNDIALS::cvode_shared)
endif()
