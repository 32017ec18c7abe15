include(CMakePackageConfigHelpers)
# Architecture-dependent: the Riccati stack and the geometry are installed compiled.
set(TFC_CMAKE_DIR ${CMAKE_INSTALL_LIBDIR}/cmake/tfc)
get_target_property(_tfc_imported tfc_riccati IMPORTED)
if(_tfc_imported)
  # A sanitizer build linking another build's numerics (TFC_NUMERICS_FROM) has none of its
  # own to install: install from that build.
  message(FATAL_ERROR "TFC_INSTALL: this build links tfc_riccati and tfc_geometry from TFC_NUMERICS_FROM; "
                      "install from that build (or configure with -DTFC_INSTALL=OFF)")
endif()
# tfc::tfc and tfc::riccati need Eigen alone; tfc::sim SUNDIALS and Boost's headers;
# tfc::geometry Boost's headers, and tfc::engines (the engines compiled, on the geometry)
# both: a set of their own, imported only where Boost is found.
install(TARGETS tfc tfc_sim tfc_riccati EXPORT tfcTargets)
install(TARGETS tfc_geometry tfc_engines EXPORT tfcGeometryTargets)
# tfc/io is the programs' layer (tfc_io, not exported): not installed.
install(DIRECTORY include/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR} PATTERN io EXCLUDE)
# The shipped scenarios, where the installed formation_sim looks for them.
install(DIRECTORY scenarios/ DESTINATION ${CMAKE_INSTALL_DATADIR}/tfc/scenarios FILES_MATCHING PATTERN "*.toml")
install(EXPORT tfcTargets NAMESPACE tfc:: DESTINATION ${TFC_CMAKE_DIR})
install(EXPORT tfcGeometryTargets NAMESPACE tfc:: DESTINATION ${TFC_CMAKE_DIR})
configure_package_config_file(cmake/tfcConfig.cmake.in
  ${PROJECT_BINARY_DIR}/tfcConfig.cmake INSTALL_DESTINATION ${TFC_CMAKE_DIR})
write_basic_package_version_file(${PROJECT_BINARY_DIR}/tfcConfigVersion.cmake COMPATIBILITY SameMajorVersion)
install(FILES ${PROJECT_BINARY_DIR}/tfcConfig.cmake ${PROJECT_BINARY_DIR}/tfcConfigVersion.cmake
  DESTINATION ${TFC_CMAKE_DIR})
