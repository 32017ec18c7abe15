find_package(Catch2 2 REQUIRED)
include(Catch)

# TFC_LONG_TESTS=OFF leaves out the test cases tagged [long] (full scenario runs) and the
# scenario answer files; the sanitizer stage of .ci/run uses it.
option(TFC_LONG_TESTS "Register the long scenario runs with ctest" ON)

# One Catch2 main shared by every test program.
add_library(tfc_catch_main OBJECT catch_main.cpp)
target_link_libraries(tfc_catch_main PUBLIC Catch2::Catch2)
# Catch2's own runtime is not tfc's code: left uninstrumented under the sanitizers (71 s
# of compile time there).
if(NOT TFC_SANITIZE)
  target_link_libraries(tfc_catch_main PRIVATE tfc_build_flags)
endif()

# tfc_add_test(name source... [SEPARATE] [LIBS lib...]): one Catch2 program of several units whose
# test cases are registered with ctest one by one. Tests are built at -O1, not -O3, and as
# unity builds of TFC_TEST_BATCH files a unit: the files of a program instantiate the same
# models and engines, once per unit (docs/development.md). Each file keeps its helpers in a
# namespace of its own.
set(TFC_TEST_BATCH 5 CACHE STRING "Test files compiled together in one unit (unity build); 1: each alone")
function(tfc_add_test name)
  cmake_parse_arguments(ARG "SEPARATE" "" "LIBS" ${ARGN})
  add_executable(${name} ${ARG_UNPARSED_ARGUMENTS} $<TARGET_OBJECTS:tfc_catch_main>)
  if(TFC_TEST_BATCH GREATER 1 AND NOT ARG_SEPARATE)
    set_target_properties(${name} PROPERTIES UNITY_BUILD ON UNITY_BUILD_BATCH_SIZE ${TFC_TEST_BATCH})
  endif()
  target_link_libraries(${name} PRIVATE tfc_engines tfc_paths Catch2::Catch2 tfc_build_flags
    ${ARG_LIBS})
  # GCC 12 at -O1 reports -Wmaybe-uninitialized inside Eigen's and std::variant's copies
  # (false positives, as under the sanitizers); the programs at -O3 keep the warning.
  target_compile_options(${name} PRIVATE $<$<CONFIG:Release>:-O1 $<$<CXX_COMPILER_ID:GNU>:-Wno-maybe-uninitialized>>)
  set(spec)
  if(NOT TFC_LONG_TESTS)
    set(spec TEST_SPEC "~[long]")
  endif()
  # A ';' in a test name splits it in ctest into filters that match nothing; --warn NoTests
  # makes such a filter fail instead of passing silently.
  catch_discover_tests(${name} ${spec} TEST_PREFIX "${name}: " EXTRA_ARGS --warn NoTests)
endfunction()

# Core: Riccati solver, state space, LQR, control laws, models; Eigen alone (tfc::tfc).
# SEPARATE: the Riccati tests instantiate the solvers at many sizes; one unit of five files
# took 167 s against some 130 s on two cores apart.
# The sanitizer build (CI budget, docs/development.md) runs the engine's tests (test_sim),
# the refusals and the output faults, and every shipped scenario through formation_sim:
# the code with pointers, buffers and lifetimes, on the paths of real runs. It leaves out
# the core's unit tests and test_systems, whose answers the Release stage checks; the
# laws, models, channels and designs they test run under the sanitizers inside every
# scenario.
if(NOT TFC_SANITIZE)
  tfc_add_test(test_core test_care.cpp test_dare.cpp test_lqr.cpp test_state_space.cpp test_laws.cpp test_models.cpp
    test_geometry.cpp test_margins.cpp test_channel.cpp test_small_qp.cpp test_link_tree.cpp SEPARATE)
endif()
# The doubling method and the heap-free fixed-size path; its own program, since it counts
# every malloc (not under AddressSanitizer, which owns malloc).
if(NOT TFC_SANITIZE)
  tfc_add_test(test_doubling test_doubling.cpp)
endif()
# The Riccati solvers against SLICOT (Debian's libslicot-dev, installed by
# scripts/install-deps.sh): the CAREX and DAREX collections from BB01AD and BB02AD, with
# SB02OD as the baseline. Test-only; the library never links SLICOT.
# Not in the sanitizer build, as test_care and test_dare.
find_library(TFC_SLICOT_LIBRARY slicot)
if(TFC_SLICOT_LIBRARY AND NOT TFC_SANITIZE)
  tfc_add_test(test_riccati_slicot test_riccati_slicot.cpp LIBS ${TFC_SLICOT_LIBRARY})
else()
  message(STATUS "test_riccati_slicot is not built (SLICOT not found, or a sanitizer build)")
endif()
# Engine: CVODE wrapper, events, signals, blocks, metrics; the graph formations' blocks.
tfc_add_test(test_sim test_sim.cpp test_affine_flow.cpp test_blocks.cpp test_graphs.cpp test_estimation.cpp LIBS tfc::sim)
# Systems through their scenarios: chapters 3-5, the Mariner, the scenario files.
set(system_tests test_scenarios.cpp test_formation.cpp test_exact_engine.cpp test_nxt.cpp test_output.cpp
  test_followers.cpp test_network.cpp test_safe_area.cpp test_obstacles.cpp test_user_law.cpp test_compare.cpp)
if(NOT TFC_SANITIZE)
  list(APPEND system_tests test_mariner.cpp)
endif()
if(NOT TFC_SANITIZE)
  tfc_add_test(test_systems ${system_tests} LIBS tfc_scenarios)
else()
  # Under the sanitizers the systems run through formation_sim instead: every shipped
  # scenario for its first 60 s, each model, engine, network, area and writer on the paths
  # of the real runs, at no compile cost beyond formation_sim's (test_systems' units took
  # some 300 s to compile there). The Release stage runs test_systems and the answers.
  file(GLOB scenario_files CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/scenarios/*.toml)
  foreach(file ${scenario_files})
    get_filename_component(scenario ${file} NAME_WE)
    add_test(NAME scenario_${scenario} COMMAND formation_sim --scenario ${file} --set simulation.t_end_s=60
      --out ${CMAKE_CURRENT_BINARY_DIR}/sanitized/${scenario})
    set_tests_properties(scenario_${scenario} PROPERTIES LABELS sanitized)
  endforeach()
endif()

# Every shipped scenario against its committed answer file (tests/answers, regenerated by
# scripts/answers.sh): the SUNDIALS practice, so that drift inside the test bands shows.
if(TFC_LONG_TESTS)
  file(GLOB scenario_files CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/scenarios/*.toml)
  foreach(file ${scenario_files})
    get_filename_component(scenario ${file} NAME_WE)
    add_test(NAME answer_${scenario} COMMAND formation_sim --scenario ${file}
      --out ${CMAKE_CURRENT_BINARY_DIR}/answers/${scenario}
      --answer ${CMAKE_CURRENT_SOURCE_DIR}/answers/${scenario}.json)
    set_tests_properties(answer_${scenario} PROPERTIES LABELS "answer;long")
  endforeach()
  # The longest answer (18 runs on both cores, some 26 s alone): started first (COST).
  set_tests_properties(answer_compare_tensegrity_consensus PROPERTIES COST 5000)
endif()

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
# The manoeuvres draw every ship of the trial (a fourth once crashed the plot).
add_test(NAME formation_sim_manoeuvre_plot COMMAND formation_sim --scenario ${PROJECT_SOURCE_DIR}/scenarios/mariner_zigzag_10.toml
  --out ${CMAKE_CURRENT_BINARY_DIR}/manoeuvre_plot_run --plot)
set_tests_properties(formation_sim_plot formation_sim_nxt_plot formation_sim_manoeuvre_plot PROPERTIES LABELS long)
# The formation's parts as Graphviz text: the chain as it hangs (UV4 on UV3), the event sources.
add_test(NAME formation_sim_dot COMMAND formation_sim --scenario ${PROJECT_SOURCE_DIR}/scenarios/ch6_safe_area.toml --dot)
set_tests_properties(formation_sim_dot PROPERTIES PASS_REGULAR_EXPRESSION "UV3 -> UV4.*gusts -> UV4.*area -> UV5")

# Refusals: the exit status (through tests/expect_failure.cmake) and the message.
function(tfc_add_refusal name status message)
  add_test(NAME ${name} COMMAND ${CMAKE_COMMAND} -DSTATUS=${status} -P ${CMAKE_CURRENT_SOURCE_DIR}/expect_failure.cmake
    $<TARGET_FILE:formation_sim> ${ARGN})
  set_tests_properties(${name} PROPERTIES PASS_REGULAR_EXPRESSION "${message}"
    FAIL_REGULAR_EXPRESSION "unexpected exit status")
endfunction()
tfc_add_refusal(formation_sim_refuses_bad_set 2 "invalid scenario: .*ch3_heading_lqr.toml: key 'ship.rudder_limit_deg': value 400 is out of range"
  --scenario ${PROJECT_SOURCE_DIR}/scenarios/ch3_heading_lqr.toml --set ship.rudder_limit_deg=400 --out ${CMAKE_CURRENT_BINARY_DIR}/formation_sim_refuses_bad_set_run)
tfc_add_refusal(formation_sim_refuses_missing_file 2 "invalid scenario: .*no_such_scenario.toml"
  --scenario ${CMAKE_CURRENT_BINARY_DIR}/no_such_scenario.toml --out ${CMAKE_CURRENT_BINARY_DIR}/formation_sim_refuses_missing_file_run)
tfc_add_refusal(formation_sim_refuses_unknown_key 2 "invalid scenario: .*ch4_formation_lqr.toml: .*'formation.vehicels'"
  --scenario ${PROJECT_SOURCE_DIR}/scenarios/ch4_formation_lqr.toml --set formation.vehicels=3 --out ${CMAKE_CURRENT_BINARY_DIR}/formation_sim_refuses_unknown_key_run)
tfc_add_refusal(formation_sim_refuses_other_answer 5 "/scenario: \"ch3_heading_pd\" where the answer has \"ch3_heading_lqr\".*differs from its answer file"
  --scenario ${PROJECT_SOURCE_DIR}/scenarios/ch3_heading_pd.toml --answer ${CMAKE_CURRENT_SOURCE_DIR}/answers/ch3_heading_lqr.json
  --out ${CMAKE_CURRENT_BINARY_DIR}/formation_sim_refuses_other_answer_run)
# Input errors found while the system is built are input errors too (2), not output failures.
tfc_add_refusal(formation_sim_refuses_impossible_design 2 "invalid scenario: the CARE has no stabilising solution"
  --scenario ${PROJECT_SOURCE_DIR}/scenarios/ch3_heading_lqr.toml --set "controller.Q=[0, 0, 0]" --out ${CMAKE_CURRENT_BINARY_DIR}/formation_sim_refuses_impossible_design_run)
tfc_add_refusal(formation_sim_refuses_zero_hysteresis 2 "invalid scenario: .*'controller.hysteresis_deg': must be > 0"
  --scenario ${PROJECT_SOURCE_DIR}/scenarios/ch3_heading_smc.toml --set controller.hysteresis_deg=0 --out ${CMAKE_CURRENT_BINARY_DIR}/formation_sim_refuses_zero_hysteresis_run)
tfc_add_refusal(formation_sim_refuses_fractional_count 2 "invalid scenario: .*'formation.vehicles': expected a whole number, got 2.5"
  --scenario ${PROJECT_SOURCE_DIR}/scenarios/ch4_formation_lqr.toml --set formation.vehicles=2.5 --out ${CMAKE_CURRENT_BINARY_DIR}/formation_sim_refuses_fractional_count_run)
tfc_add_refusal(formation_sim_refuses_huge_output 2 "invalid scenario: simulate: the output would hold 7000002 samples x [0-9]+ columns = .*sample less often"
  --scenario ${PROJECT_SOURCE_DIR}/scenarios/ch4_scaling.toml --set formation.vehicles=10000 --set simulation.output_interval_s=0.0001
  --out ${CMAKE_CURRENT_BINARY_DIR}/formation_sim_refuses_huge_output_run)
tfc_add_refusal(formation_sim_refuses_dot_of_heading 2 "--dot draws a formation"
  --scenario ${PROJECT_SOURCE_DIR}/scenarios/ch3_heading_smc.toml --dot)
tfc_add_refusal(formation_sim_requires_scenario 1 "--scenario FILE is required")
tfc_add_refusal(formation_sim_refuses_unknown_option 1 "The following argument was not expected: --bogus|--bogus"
  --bogus)
# Graph formations (issue 28): a graph consensus cannot run on, naming its components; a
# shape the distance law cannot hold, naming the vehicles its flex moves.
tfc_add_refusal(formation_sim_refuses_disconnected_graph 2
  "graph_consensus_delay.toml: key 'graph.edges': .*the graph is disconnected: 2 components \\{1, 2, 3\\} and \\{4, 5\\}"
  --scenario ${PROJECT_SOURCE_DIR}/scenarios/graph_consensus_delay.toml "--set=graph.edges=[[1, 2], [2, 3], [4, 5]]"
  --out ${CMAKE_CURRENT_BINARY_DIR}/formation_sim_refuses_disconnected_graph_run)
tfc_add_refusal(formation_sim_refuses_graph_without_spanning_tree 2
  "key 'graph.edges': .*no spanning tree.*2 groups hear from no one outside them: \\{1\\} and \\{3\\}"
  --scenario ${PROJECT_SOURCE_DIR}/scenarios/graph_consensus_delay.toml "--set=graph.edges=[[1, 2], [3, 2], [2, 4], [4, 5]]"
  --set graph.directed=true --out ${CMAKE_CURRENT_BINARY_DIR}/formation_sim_refuses_graph_without_spanning_tree_run)
tfc_add_refusal(formation_sim_refuses_flexible_shape 2
  "graph_rigid_hexagon.toml:[0-9]+: key 'shape': .*not rigid: its rigidity matrix has rank 6 of the 9 needed \\(2n - 3\\); a flex that keeps every edge's length moves vehicles \\{1, 2, 6\\}"
  --scenario ${PROJECT_SOURCE_DIR}/scenarios/graph_rigid_hexagon.toml
  "--set=graph.edges=[[1, 2], [2, 3], [3, 4], [4, 5], [5, 6], [6, 1]]"
  --out ${CMAKE_CURRENT_BINARY_DIR}/formation_sim_refuses_flexible_shape_run)

# formation_sim as a user can break it (tests/cli_faults.sh): scenario text that tries to run
# commands, folders that are not tfc's, interrupted and concurrent runs, a full disk, a
# missing gnuplot, oversized input. One test per case, so that they run in parallel.
foreach(case injection user_folders failed_run_keeps_result interrupt concurrent no_gnuplot full_disk listing bounds)
  add_test(NAME formation_sim_faults_${case} COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli_faults.sh
    $<TARGET_FILE:formation_sim> ${PROJECT_SOURCE_DIR}/scenarios ${CMAKE_CURRENT_BINARY_DIR}/cli_faults/${case} ${case})
  set_tests_properties(formation_sim_faults_${case} PROPERTIES TIMEOUT 120 LABELS faults)
endforeach()

# Installs tfc into a temporary prefix and builds and runs an outside consumer against it.
if(TFC_INSTALL)
  add_test(NAME install_and_consume
    COMMAND ${CMAKE_COMMAND}
      -DTFC_BINARY_DIR=${PROJECT_BINARY_DIR}
      -DCONSUMER_SOURCE_DIR=${CMAKE_CURRENT_SOURCE_DIR}/consumer
      -DTFC_EXAMPLES_DIR=${PROJECT_SOURCE_DIR}/examples
      -DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/install_and_consume
      -DCMAKE_GENERATOR=${CMAKE_GENERATOR}
      -P ${CMAKE_CURRENT_SOURCE_DIR}/consumer/run.cmake)
  # A long test (four consumer programs to compile): started first (COST), beside the rest.
  set_tests_properties(install_and_consume PROPERTIES LABELS packaging COST 10000)
endif()
