include(CMakePackageConfigHelpers)
set(TFC_CMAKE_DIR ${CMAKE_INSTALL_DATADIR}/cmake/tfc)  # architecture-independent: header-only
install(TARGETS tfc EXPORT tfcTargets)
install(DIRECTORY include/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(EXPORT tfcTargets NAMESPACE tfc:: DESTINATION ${TFC_CMAKE_DIR})
configure_package_config_file(cmake/tfcConfig.cmake.in
  ${PROJECT_BINARY_DIR}/tfcConfig.cmake INSTALL_DESTINATION ${TFC_CMAKE_DIR})
write_basic_package_version_file(${PROJECT_BINARY_DIR}/tfcConfigVersion.cmake
  COMPATIBILITY SameMajorVersion ARCH_INDEPENDENT)
install(FILES ${PROJECT_BINARY_DIR}/tfcConfig.cmake ${PROJECT_BINARY_DIR}/tfcConfigVersion.cmake
  DESTINATION ${TFC_CMAKE_DIR})
