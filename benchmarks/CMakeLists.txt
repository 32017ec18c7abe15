# Benchmarks: ctest label 'benchmark', run serially; `ctest -LE benchmark` skips them.
function(tfc_add_benchmark name)
  cmake_parse_arguments(ARG "" "" "LIBS" ${ARGN})
  add_executable(${name} ${ARG_UNPARSED_ARGUMENTS})
  target_link_libraries(${name} PRIVATE tfc::tfc tfc_build_flags ${ARG_LIBS})
  target_compile_definitions(${name} PRIVATE TFC_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  add_test(NAME ${name} COMMAND ${name})
  set_tests_properties(${name} PROPERTIES LABELS benchmark RUN_SERIAL ON TIMEOUT 900)
endfunction()

tfc_add_benchmark(bench_care bench_care.cpp)
tfc_add_benchmark(bench_ch3 bench_ch3.cpp LIBS tfc::io)
tfc_add_benchmark(bench_formation bench_formation.cpp LIBS tfc::io)
tfc_add_benchmark(bench_nxt bench_nxt.cpp LIBS tfc::io)
