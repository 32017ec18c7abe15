# An outside project: finds the installed tfc. The design program links tfc::tfc, which
# needs Eigen alone; the examples link tfc::sim, which adds CVODE. All link tfc::riccati,
# the Riccati solvers as installed, compiled; the formation program adds tfc::geometry.
cmake_minimum_required(VERSION 3.16)
project(tfc_consumer LANGUAGES CXX)
find_package(tfc 0.1 CONFIG REQUIRED)
add_executable(consumer main.cpp)
target_link_libraries(consumer PRIVATE tfc::tfc tfc::riccati)
# The formation and guidance headers: tfc::sim with the geometry compiled once.
add_executable(consumer_formation formation.cpp)
target_link_libraries(consumer_formation PRIVATE tfc::sim tfc::riccati tfc::geometry)
# The examples as a user builds them (examples/expected_output.cmake): among them
# mimo_lqr, blocks and a diagram on CVODE and the exact engine.
include(${TFC_EXAMPLES_DIR}/expected_output.cmake)
foreach(example ${TFC_EXAMPLES})
  add_executable(example_${example} ${TFC_EXAMPLES_DIR}/${example}.cpp)
  target_link_libraries(example_${example} PRIVATE tfc::sim tfc::riccati)
endforeach()
