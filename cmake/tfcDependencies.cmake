# Dependencies of the core target, shared by the build and by tfcConfig.cmake.
include(GNUInstallDirs)
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(SUNDIALS 6 REQUIRED)
# SUNDIALS 6 exports cvode_shared; 7 adds the plain name.
if(TARGET SUNDIALS::cvode)
  set(TFC_CVODE_TARGET SUNDIALS::cvode)
else()
  set(TFC_CVODE_TARGET SUNDIALS::cvode_shared)
endif()
