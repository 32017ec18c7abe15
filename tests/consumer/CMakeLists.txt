# An outside project: finds the installed tfc. The design program links tfc::tfc, which
# needs Eigen alone; the closed loop links tfc::sim, which adds CVODE. Both link
# tfc::riccati, the Riccati solvers as installed, compiled; the formation program adds
# tfc::geometry.
cmake_minimum_required(VERSION 3.16)
project(tfc_consumer LANGUAGES CXX)
find_package(tfc 0.1 CONFIG REQUIRED)
add_executable(consumer main.cpp)
target_link_libraries(consumer PRIVATE tfc::tfc tfc::riccati)
add_executable(consumer_loop closed_loop.cpp)
target_link_libraries(consumer_loop PRIVATE tfc::sim tfc::riccati)
# The formation and guidance headers: tfc::sim with the geometry compiled once.
add_executable(consumer_formation formation.cpp)
target_link_libraries(consumer_formation PRIVATE tfc::sim tfc::riccati tfc::geometry)
# examples/mimo_lqr.cpp as a user builds it: blocks and a diagram, on CVODE and the exact engine.
add_executable(consumer_mimo ${TFC_EXAMPLES_DIR}/mimo_lqr.cpp)
target_link_libraries(consumer_mimo PRIVATE tfc::sim tfc::riccati)
