# An outside project: finds the installed tfc. The design program links tfc::tfc, which
# needs Eigen alone, and tfc::riccati, the Riccati solvers as installed, compiled; the
# formation program and the examples link tfc::engines, tfc::sim's engines compiled (with
# the Riccati solvers and the geometry).
cmake_minimum_required(VERSION 3.16)
project(tfc_consumer LANGUAGES CXX)
find_package(tfc 0.1 CONFIG REQUIRED)
add_executable(consumer main.cpp)
target_link_libraries(consumer PRIVATE tfc::tfc tfc::riccati)
# The formation and guidance headers: tfc::sim with its engines and the geometry compiled once.
add_executable(consumer_formation formation.cpp)
target_link_libraries(consumer_formation PRIVATE tfc::engines)
# The examples as a user builds them (examples/expected_output.cmake): among them
# mimo_lqr, blocks and a diagram on CVODE and the exact engine.
include(${TFC_EXAMPLES_DIR}/expected_output.cmake)
foreach(example ${TFC_EXAMPLES})
  add_executable(example_${example} ${TFC_EXAMPLES_DIR}/${example}.cpp)
  target_link_libraries(example_${example} PRIVATE tfc::engines)
endforeach()
