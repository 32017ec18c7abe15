find_package(Catch2 2 REQUIRED)
include(Catch)

# TFC_LONG_TESTS=OFF leaves out the test cases tagged [long] (full scenario runs) and the
# scenario answer files; the sanitizer stage of .ci/run uses it.
option(TFC_LONG_TESTS "Register the long scenario runs with ctest" ON)

# One Catch2 main shared by every test program.
add_library(tfc_catch_main OBJECT catch_main.cpp)
target_link_libraries(tfc_catch_main PUBLIC Catch2::Catch2 tfc_build_flags)

# tfc_add_test(name source... [LIBS lib...]): one Catch2 program of several units whose
# test cases are registered with ctest one by one. Tests are built at -O2 (half the
# compile time of -O3 for the same run time).
function(tfc_add_test name)
  cmake_parse_arguments(ARG "" "" "LIBS" ${ARGN})
  add_executable(${name} ${ARG_UNPARSED_ARGUMENTS} $<TARGET_OBJECTS:tfc_catch_main>)
  target_link_libraries(${name} PRIVATE tfc::tfc tfc_riccati tfc_paths Catch2::Catch2 tfc_build_flags
    ${ARG_LIBS})
  target_compile_options(${name} PRIVATE $<$<CONFIG:Release>:-O2>)
  set(spec)
  if(NOT TFC_LONG_TESTS)
    set(spec TEST_SPEC "~[long]")
  endif()
  # A ';' in a test name splits it in ctest into filters that match nothing; --warn NoTests
  # makes such a filter fail instead of passing silently.
  catch_discover_tests(${name} ${spec} TEST_PREFIX "${name}: " EXTRA_ARGS --warn NoTests)
endfunction()

# Core: Riccati solver, state space, LQR, models.
tfc_add_test(test_core test_care.cpp test_state_space.cpp test_lqr.cpp test_models.cpp)
# Engine: CVODE wrapper, events, signals, blocks, metrics.
tfc_add_test(test_sim test_sim.cpp)
# Systems through their scenarios: chapters 3-5, the Mariner, the scenario files.
tfc_add_test(test_systems test_scenarios.cpp test_formation.cpp test_nxt.cpp test_mariner.cpp
  LIBS tfc::io)

# The command-line program: help, version, listing, a plotted run, refused input.
add_test(NAME formation_sim_help COMMAND formation_sim --help)
set_tests_properties(formation_sim_help PROPERTIES PASS_REGULAR_EXPRESSION "--scenario")
add_test(NAME formation_sim_version COMMAND formation_sim --version)
set_tests_properties(formation_sim_version PROPERTIES PASS_REGULAR_EXPRESSION "formation_sim \\(tfc\\) ${PROJECT_VERSION}")
add_test(NAME formation_sim_list COMMAND formation_sim --list)
set_tests_properties(formation_sim_list PROPERTIES PASS_REGULAR_EXPRESSION "ch3_heading_smc.toml  Ch. 3 heading")
add_test(NAME formation_sim_plot COMMAND formation_sim --scenario ${PROJECT_SOURCE_DIR}/scenarios/ch3_waypoint_lqr.toml
  --out ${CMAKE_CURRENT_BINARY_DIR}/plot_run --plot)
add_test(NAME formation_sim_nxt_plot COMMAND formation_sim --scenario ${PROJECT_SOURCE_DIR}/scenarios/ch5_nxt_pid_hold.toml
  --out ${CMAKE_CURRENT_BINARY_DIR}/nxt_plot_run --plot)
set_tests_properties(formation_sim_plot formation_sim_nxt_plot PROPERTIES LABELS long)

# Refusals: the exit status (through tests/expect_failure.cmake) and the message.
function(tfc_add_refusal name status message)
  add_test(NAME ${name} COMMAND ${CMAKE_COMMAND} -DSTATUS=${status} -P ${CMAKE_CURRENT_SOURCE_DIR}/expect_failure.cmake
    $<TARGET_FILE:formation_sim> ${ARGN})
  set_tests_properties(${name} PROPERTIES PASS_REGULAR_EXPRESSION "${message}"
    FAIL_REGULAR_EXPRESSION "unexpected exit status")
endfunction()
set(refused_out ${CMAKE_CURRENT_BINARY_DIR}/refused_run)
tfc_add_refusal(formation_sim_refuses_bad_set 2 "invalid scenario: .*ch3_heading_lqr.toml: key 'ship.rudder_limit_deg': value 400 is out of range"
  --scenario ${PROJECT_SOURCE_DIR}/scenarios/ch3_heading_lqr.toml --set ship.rudder_limit_deg=400 --out ${refused_out})
tfc_add_refusal(formation_sim_refuses_missing_file 2 "invalid scenario: .*no_such_scenario.toml"
  --scenario ${CMAKE_CURRENT_BINARY_DIR}/no_such_scenario.toml --out ${refused_out})
tfc_add_refusal(formation_sim_refuses_unknown_key 2 "invalid scenario: .*ch4_formation_lqr.toml: .*'formation.vehicels'"
  --scenario ${PROJECT_SOURCE_DIR}/scenarios/ch4_formation_lqr.toml --set formation.vehicels=3 --out ${refused_out})
tfc_add_refusal(formation_sim_requires_scenario 1 "--scenario FILE is required")
tfc_add_refusal(formation_sim_refuses_unknown_option 1 "The following argument was not expected: --bogus|--bogus"
  --bogus)

# Installs tfc into a temporary prefix and builds and runs an outside consumer against it.
add_test(NAME install_and_consume
  COMMAND ${CMAKE_COMMAND}
    -DTFC_BINARY_DIR=${PROJECT_BINARY_DIR}
    -DCONSUMER_SOURCE_DIR=${CMAKE_CURRENT_SOURCE_DIR}/consumer
    -DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/install_and_consume
    -DCMAKE_GENERATOR=${CMAKE_GENERATOR}
    -P ${CMAKE_CURRENT_SOURCE_DIR}/consumer/run.cmake)
set_tests_properties(install_and_consume PROPERTIES LABELS packaging)
