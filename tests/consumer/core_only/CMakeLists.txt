# An outside project that uses tfc::tfc alone, configured where SUNDIALS and Boost cannot be
# found (run.cmake: CMAKE_DISABLE_FIND_PACKAGE_*): the package needs Eigen alone for it.
cmake_minimum_required(VERSION 3.16)
project(tfc_core_only LANGUAGES CXX)
find_package(tfc 0.1 CONFIG REQUIRED)
if(tfc_sim_FOUND OR TARGET tfc::geometry)
  message(FATAL_ERROR "tfc::sim or tfc::geometry reported found without SUNDIALS and Boost")
endif()
find_package(tfc 0.1 CONFIG QUIET COMPONENTS sim)
if(tfc_FOUND)
  message(FATAL_ERROR "find_package(tfc COMPONENTS sim) succeeded without SUNDIALS")
endif()
add_executable(core_only core_only.cpp)
target_link_libraries(core_only PRIVATE tfc::tfc)
