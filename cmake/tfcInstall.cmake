include(CMakePackageConfigHelpers)
set(TFC_CMAKE_DIR ${CMAKE_INSTALL_DATADIR}/cmake/tfc)  # architecture-independent: header-only
install(TARGETS tfc tfc_sim EXPORT tfcTargets)
# tfc/io is the programs' layer (tfc_io, not exported): not installed.
install(DIRECTORY include/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR} PATTERN io EXCLUDE)
# The shipped scenarios, where the installed formation_sim looks for them.
install(DIRECTORY scenarios/ DESTINATION ${CMAKE_INSTALL_DATADIR}/tfc/scenarios FILES_MATCHING PATTERN "*.toml")
# The Riccati stack's units and the geometry's, compiled by tfcConfig.cmake into the
# consumer's own build as tfc::riccati and tfc::geometry (the consumer's compiler and flags,
# so no ABI to match).
set(TFC_SRC_DIR ${CMAKE_INSTALL_DATADIR}/tfc/src)
install(FILES ${TFC_RICCATI_SOURCES} ${TFC_GEOMETRY_SOURCES} DESTINATION ${TFC_SRC_DIR})
install(EXPORT tfcTargets NAMESPACE tfc:: DESTINATION ${TFC_CMAKE_DIR})
configure_package_config_file(cmake/tfcConfig.cmake.in
  ${PROJECT_BINARY_DIR}/tfcConfig.cmake INSTALL_DESTINATION ${TFC_CMAKE_DIR} PATH_VARS TFC_SRC_DIR)
write_basic_package_version_file(${PROJECT_BINARY_DIR}/tfcConfigVersion.cmake
  COMPATIBILITY SameMajorVersion ARCH_INDEPENDENT)
install(FILES ${PROJECT_BINARY_DIR}/tfcConfig.cmake ${PROJECT_BINARY_DIR}/tfcConfigVersion.cmake
  DESTINATION ${TFC_CMAKE_DIR})
