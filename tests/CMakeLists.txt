find_package(Catch2 2 REQUIRED)
include(Catch)

# One Catch2 main shared by every test program.
add_library(tfc_catch_main OBJECT catch_main.cpp)
target_link_libraries(tfc_catch_main PUBLIC Catch2::Catch2 tfc_build_flags)

# tfc_add_test(name source... [LIBS lib...]): a Catch2 program whose test cases
# are registered with ctest one by one.
function(tfc_add_test name)
  cmake_parse_arguments(ARG "" "" "LIBS" ${ARGN})
  add_executable(${name} ${ARG_UNPARSED_ARGUMENTS} $<TARGET_OBJECTS:tfc_catch_main>)
  target_link_libraries(${name} PRIVATE tfc::tfc Catch2::Catch2 tfc_build_flags ${ARG_LIBS})
  target_compile_definitions(${name} PRIVATE TFC_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  # A ';' in a test name splits it in ctest into filters that match nothing; --warn NoTests
  # makes such a filter fail instead of passing silently.
  catch_discover_tests(${name} TEST_PREFIX "${name}: " EXTRA_ARGS --warn NoTests)
endfunction()

tfc_add_test(test_care test_care.cpp)
tfc_add_test(test_state_space test_state_space.cpp)
tfc_add_test(test_lqr test_lqr.cpp)
tfc_add_test(test_models test_models.cpp)
tfc_add_test(test_sim test_sim.cpp)
tfc_add_test(test_scenarios test_scenarios.cpp LIBS tfc::io)
tfc_add_test(test_formation test_formation.cpp LIBS tfc::io)
tfc_add_test(test_nxt test_nxt.cpp LIBS tfc::io)
tfc_add_test(test_mariner test_mariner.cpp LIBS tfc::io)

# The command-line program: help, version, listing, a plotted run, a refused file.
add_test(NAME formation_sim_help COMMAND formation_sim --help)
add_test(NAME formation_sim_version COMMAND formation_sim --version)
set_tests_properties(formation_sim_version PROPERTIES PASS_REGULAR_EXPRESSION "formation_sim \\(tfc\\) ${PROJECT_VERSION}")
add_test(NAME formation_sim_list COMMAND formation_sim --list)
set_tests_properties(formation_sim_list PROPERTIES PASS_REGULAR_EXPRESSION "ch3_heading_smc.toml  Ch. 3 heading")
add_test(NAME formation_sim_plot COMMAND formation_sim --scenario ${PROJECT_SOURCE_DIR}/scenarios/ch3_waypoint_lqr.toml
  --out ${CMAKE_CURRENT_BINARY_DIR}/plot_run --plot)
add_test(NAME formation_sim_nxt_plot COMMAND formation_sim --scenario ${PROJECT_SOURCE_DIR}/scenarios/ch5_nxt_pid_hold.toml
  --out ${CMAKE_CURRENT_BINARY_DIR}/nxt_plot_run --plot)
# Scenarios whose tests call the library directly also run once through the program.
foreach(scenario ch4_formation_smc_bl ch4_formation_smc_st)
  add_test(NAME formation_sim_${scenario} COMMAND formation_sim --scenario ${PROJECT_SOURCE_DIR}/scenarios/${scenario}.toml
    --out ${CMAKE_CURRENT_BINARY_DIR}/${scenario}_run)
endforeach()
add_test(NAME formation_sim_refuses_bad_set COMMAND formation_sim --scenario ${PROJECT_SOURCE_DIR}/scenarios/ch3_heading_lqr.toml
  --set ship.rudder_limit_deg=400 --out ${CMAKE_CURRENT_BINARY_DIR}/refused_run)
set_tests_properties(formation_sim_refuses_bad_set PROPERTIES WILL_FAIL ON)

# Installs tfc into a temporary prefix and builds and runs an outside consumer against it.
add_test(NAME install_and_consume
  COMMAND ${CMAKE_COMMAND}
    -DTFC_BINARY_DIR=${PROJECT_BINARY_DIR}
    -DCONSUMER_SOURCE_DIR=${CMAKE_CURRENT_SOURCE_DIR}/consumer
    -DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/install_and_consume
    -DCMAKE_GENERATOR=${CMAKE_GENERATOR}
    -P ${CMAKE_CURRENT_SOURCE_DIR}/consumer/run.cmake)
set_tests_properties(install_and_consume PROPERTIES LABELS packaging)
