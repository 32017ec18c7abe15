cmake_minimum_required(VERSION 3.16)
project(tfc VERSION 0.1.0 DESCRIPTION "Tensegrity formation control library" LANGUAGES CXX)

if(CMAKE_SOURCE_DIR STREQUAL PROJECT_SOURCE_DIR)
  set(TFC_MAIN_PROJECT ON)
else()
  set(TFC_MAIN_PROJECT OFF)
endif()

option(TFC_BUILD_TESTS "Build the tests" ${TFC_MAIN_PROJECT})
option(TFC_BUILD_APPS "Build the programs in apps/" ${TFC_MAIN_PROJECT})
option(TFC_BUILD_BENCHMARKS "Build the benchmarks (ctest label 'benchmark')" ${TFC_MAIN_PROJECT})
option(TFC_INSTALL "Generate the install target" ${TFC_MAIN_PROJECT})
option(TFC_WERROR "Treat compiler warnings as errors" OFF)
set(TFC_SANITIZE "" CACHE STRING "Sanitizers for tests and apps, e.g. 'address,undefined'")

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

include(cmake/tfcDependencies.cmake)

# The header-only core: Eigen for the linear algebra, CVODE for the engine.
add_library(tfc INTERFACE)
add_library(tfc::tfc ALIAS tfc)
target_compile_features(tfc INTERFACE cxx_std_17)
target_include_directories(tfc INTERFACE
  $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(tfc INTERFACE Eigen3::Eigen ${TFC_CVODE_TARGET})

# Warnings and sanitizers for the project's own programs (never on the INTERFACE target).
add_library(tfc_build_flags INTERFACE)
target_compile_options(tfc_build_flags INTERFACE -Wall -Wextra -Wpedantic
  $<$<BOOL:${TFC_WERROR}>:-Werror>)
if(TFC_SANITIZE)
  # GCC documents false -Wmaybe-uninitialized reports under the sanitizers (seen in
  # libstdc++'s <regex> through Catch2); keep the rest of the warnings as errors.
  target_compile_options(tfc_build_flags INTERFACE -fsanitize=${TFC_SANITIZE} -fno-omit-frame-pointer
    -fno-sanitize-recover=all $<$<CXX_COMPILER_ID:GNU>:-Wno-maybe-uninitialized>)
  target_link_options(tfc_build_flags INTERFACE -fsanitize=${TFC_SANITIZE})
endif()

if(TFC_BUILD_APPS OR TFC_BUILD_TESTS OR TFC_BUILD_BENCHMARKS)
  include(cmake/tfcIo.cmake)
endif()
if(TFC_BUILD_APPS)
  add_subdirectory(apps)
endif()
if(TFC_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(TFC_BUILD_BENCHMARKS)
  enable_testing()
  add_subdirectory(benchmarks)
endif()
if(TFC_INSTALL)
  include(cmake/tfcInstall.cmake)
endif()
