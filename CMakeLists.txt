cmake_minimum_required(VERSION 3.16)
project(tfc VERSION 0.1.0 DESCRIPTION "Tensegrity formation control library" LANGUAGES CXX)

if(CMAKE_SOURCE_DIR STREQUAL PROJECT_SOURCE_DIR)
  set(TFC_MAIN_PROJECT ON)
else()
  set(TFC_MAIN_PROJECT OFF)
endif()

option(TFC_BUILD_TESTS "Build the tests" ${TFC_MAIN_PROJECT})
option(TFC_BUILD_APPS "Build the programs in apps/" ${TFC_MAIN_PROJECT})
option(TFC_BUILD_EXAMPLES "Build the programs in examples/" ${TFC_MAIN_PROJECT})
option(TFC_BUILD_BENCHMARKS "Build the benchmarks (ctest label 'benchmark')" ${TFC_MAIN_PROJECT})
option(TFC_INSTALL "Generate the install target" ${TFC_MAIN_PROJECT})
option(TFC_BUILD_PYTHON "Build the Python package (python/; needs nanobind, scripts/install-deps.sh makes a .venv with it)" OFF)
option(TFC_WERROR "Treat compiler warnings as errors" OFF)
set(TFC_SANITIZE "" CACHE STRING "Sanitizers for tests and apps, e.g. 'address,undefined'")

# Release by default for tfc's own build; a parent project keeps its own choice.
if(TFC_MAIN_PROJECT AND NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

include(cmake/tfcDependencies.cmake)

# ccache when installed. Sources reach the compiler by relative paths under
# CCACHE_BASEDIR (scripts/test.sh sets it), and no absolute path of the checkout is baked
# into a compile line (see tfc_paths below), so a clean clone elsewhere hits the cache.
option(TFC_CCACHE "Compile through ccache when it is installed" ON)
find_program(TFC_CCACHE_PROGRAM ccache)
if(TFC_CCACHE AND TFC_CCACHE_PROGRAM AND NOT CMAKE_CXX_COMPILER_LAUNCHER)
  set(CMAKE_CXX_COMPILER_LAUNCHER ${TFC_CCACHE_PROGRAM})
endif()

# The header-only core (core, linalg, control, models, guidance): Eigen alone.
add_library(tfc INTERFACE)
add_library(tfc::tfc ALIAS tfc)
target_compile_features(tfc INTERFACE cxx_std_17)
target_include_directories(tfc INTERFACE
  $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(tfc INTERFACE Eigen3::Eigen)
# The simulation engine and the systems on it (sim, systems, formation, nxt): adds CVODE,
# and Boost's headers for the formation's safe area (Boost.Geometry).
add_library(tfc_sim INTERFACE)
add_library(tfc::sim ALIAS tfc_sim)
set_target_properties(tfc_sim PROPERTIES EXPORT_NAME sim)
target_link_libraries(tfc_sim INTERFACE tfc ${TFC_SUNDIALS_TARGETS} Boost::headers)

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

# The Riccati stack's units: tfc_riccati here, tfc::riccati for an installed consumer.
set(TFC_RICCATI_SOURCES src/riccati.cpp src/riccati_dare.cpp src/riccati_doubling.cpp src/decompositions.cpp)
set(TFC_GEOMETRY_SOURCES src/geometry.cpp)
set(TFC_OWN_PROGRAMS OFF)
if(TFC_BUILD_APPS OR TFC_BUILD_TESTS OR TFC_BUILD_BENCHMARKS OR TFC_BUILD_EXAMPLES OR TFC_BUILD_PYTHON)
  set(TFC_OWN_PROGRAMS ON)
endif()
if(TFC_OWN_PROGRAMS OR TFC_INSTALL)
  # The Riccati stack compiled once for all of tfc's own programs and installed, compiled, as
  # tfc::riccati (TFC_PRECOMPILED_RICCATI, include/tfc/linalg/care.hpp); users of the
  # header-only target are not affected.
  # TFC_NUMERICS_FROM: a Release build folder of this checkout whose tfc_riccati and
  # tfc_geometry a sanitizer build links instead of compiling them again (.ci/run; about 400 s
  # of compile time under the sanitizers). Those two stay uninstrumented there, and their
  # own tests run in the Release build; every unit must then allocate as they do:
  # AddressSanitizer turns Eigen's plain aligned malloc into its hand-made one
  # (EIGEN_MALLOC_ALREADY_ALIGNED), and a block allocated by one and freed by the other fails.
  set(TFC_NUMERICS_FROM "" CACHE PATH "Build folder whose tfc_riccati and tfc_geometry to link (sanitizer builds)")
  if(TFC_NUMERICS_FROM)
    if(NOT TFC_SANITIZE)
      message(FATAL_ERROR "TFC_NUMERICS_FROM is for a sanitizer build (TFC_SANITIZE)")
    endif()
    foreach(lib riccati geometry)
      if(NOT EXISTS ${TFC_NUMERICS_FROM}/libtfc_${lib}.a)
        message(FATAL_ERROR "TFC_NUMERICS_FROM: ${TFC_NUMERICS_FROM}/libtfc_${lib}.a not found (build it there first)")
      endif()
      add_library(tfc_${lib} STATIC IMPORTED)
      set_target_properties(tfc_${lib} PROPERTIES IMPORTED_LOCATION ${TFC_NUMERICS_FROM}/libtfc_${lib}.a)
    endforeach()
    target_link_libraries(tfc_riccati INTERFACE tfc::tfc)
    target_compile_definitions(tfc_riccati INTERFACE TFC_PRECOMPILED_RICCATI)
    target_link_libraries(tfc_geometry INTERFACE tfc::tfc Boost::headers)
    target_compile_definitions(tfc_geometry INTERFACE TFC_PRECOMPILED_GEOMETRY)
    target_compile_definitions(tfc_build_flags INTERFACE EIGEN_MALLOC_ALREADY_ALIGNED=1)
  else()
    add_library(tfc_riccati STATIC ${TFC_RICCATI_SOURCES})
    # PIC: a consumer may link it into a shared library (a Python module).
    set_target_properties(tfc_riccati PROPERTIES EXPORT_NAME riccati POSITION_INDEPENDENT_CODE ON)
    target_link_libraries(tfc_riccati PUBLIC tfc::tfc PRIVATE $<BUILD_INTERFACE:tfc_build_flags>)
    target_compile_definitions(tfc_riccati PUBLIC TFC_PRECOMPILED_RICCATI)
    # -O2: a quarter less compile time than -O3 (solve times in docs/riccati.md).
    target_compile_options(tfc_riccati PRIVATE $<$<CONFIG:Release>:-O2>)
    # Under the sanitizers -O0: a fifth less compile time for the largest units of the
    # sanitizer stage; their own tests run in Release (tests/CMakeLists.txt).
    if(TFC_SANITIZE)
      target_compile_options(tfc_riccati PRIVATE -O0)
    endif()
    # Chapter 6's geometry compiled once: the safe area (Boost.Geometry), the safety filter and
    # its QP (TFC_PRECOMPILED_GEOMETRY,
    # include/tfc/formation/safe_area.hpp); a consumer of the headers is not affected.
    add_library(tfc_geometry STATIC ${TFC_GEOMETRY_SOURCES})
    set_target_properties(tfc_geometry PROPERTIES EXPORT_NAME geometry POSITION_INDEPENDENT_CODE ON)
    target_link_libraries(tfc_geometry PUBLIC tfc::tfc Boost::headers PRIVATE $<BUILD_INTERFACE:tfc_build_flags>)
    target_compile_definitions(tfc_geometry PUBLIC TFC_PRECOMPILED_GEOMETRY)
  endif()
  # The engines compiled once (TFC_PRECOMPILED_ENGINES, include/tfc/sim/simulation_options.hpp):
  # CVODE/ARKODE on one system, the exact engine, the formation's engines by parts. Every
  # unit that simulated compiled them again (20 to 40 s each). Compiled under the sanitizers
  # too: it is the code the sanitizer stage is for.
  add_library(tfc_engines STATIC src/engines.cpp)
  set_target_properties(tfc_engines PROPERTIES EXPORT_NAME engines POSITION_INDEPENDENT_CODE ON)
  target_link_libraries(tfc_engines PUBLIC tfc_sim tfc_riccati tfc_geometry PRIVATE $<BUILD_INTERFACE:tfc_build_flags>)
  target_compile_definitions(tfc_engines PUBLIC TFC_PRECOMPILED_ENGINES)
endif()
if(TFC_OWN_PROGRAMS)
  include(cmake/tfcIo.cmake)
  # The scenario layer compiled once for tfc's own programs (TFC_PRECOMPILED_SCENARIOS,
  # include/tfc/io/run.hpp); a consumer of the headers is not affected.
  add_library(tfc_scenarios STATIC src/scenarios.cpp)
  # PIC: the Python module links it (python/).
  set_target_properties(tfc_scenarios PROPERTIES POSITION_INDEPENDENT_CODE ON)
  target_link_libraries(tfc_scenarios PUBLIC tfc::io tfc_engines PRIVATE tfc_build_flags)
  target_compile_definitions(tfc_scenarios PUBLIC TFC_PRECOMPILED_SCENARIOS)
  # Paths of the checkout, kept out of the compile lines of every other unit (ccache).
  configure_file(src/paths.cpp.in ${PROJECT_BINARY_DIR}/tfc_paths.cpp @ONLY)
  add_library(tfc_paths STATIC ${PROJECT_BINARY_DIR}/tfc_paths.cpp)
  target_include_directories(tfc_paths PUBLIC src)
endif()
if(TFC_BUILD_APPS)
  add_subdirectory(apps)
endif()
if(TFC_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(TFC_BUILD_PYTHON)
  add_subdirectory(python)
endif()
if(TFC_BUILD_EXAMPLES)
  add_subdirectory(examples)
endif()
if(TFC_BUILD_BENCHMARKS)
  enable_testing()
  add_subdirectory(benchmarks)
endif()
if(TFC_INSTALL)
  include(cmake/tfcInstall.cmake)
endif()
