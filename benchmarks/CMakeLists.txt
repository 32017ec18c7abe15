find_package(benchmark REQUIRED)

# tfc_add_benchmark(name source... [LIBS lib...]): a Google Benchmark program, registered
# twice with ctest: `name` (label benchmark: every case, repetitions, medians, JSON in
# the build folder) and `name_smoke` (label smoke: one small case each, once).
function(tfc_add_benchmark name)
  cmake_parse_arguments(ARG "" "" "LIBS" ${ARGN})
  add_executable(${name} ${ARG_UNPARSED_ARGUMENTS})
  target_link_libraries(${name} PRIVATE tfc_engines tfc_paths benchmark::benchmark tfc_build_flags
    ${ARG_LIBS})
  add_test(NAME ${name} COMMAND ${name} --benchmark_out=${CMAKE_CURRENT_BINARY_DIR}/${name}.json
    --benchmark_out_format=json)
  set_tests_properties(${name} PROPERTIES LABELS benchmark RUN_SERIAL ON TIMEOUT 1800)
  add_test(NAME ${name}_smoke COMMAND ${name} --smoke)
  set_tests_properties(${name}_smoke PROPERTIES LABELS smoke)
endfunction()

# SLICOT (libslicot-dev) times SB02MD and SB02OD beside tfc in the same run when present.
find_library(TFC_SLICOT_LIBRARY slicot)
if(TFC_SLICOT_LIBRARY)
  tfc_add_benchmark(bench_care bench_care.cpp LIBS ${TFC_SLICOT_LIBRARY})
  target_compile_definitions(bench_care PRIVATE TFC_HAVE_SLICOT)
  target_include_directories(bench_care PRIVATE ${PROJECT_SOURCE_DIR}/tests)
else()
  tfc_add_benchmark(bench_care bench_care.cpp)
endif()
# The scenario readers (and runs) compiled once, in tfc_scenarios.
tfc_add_benchmark(bench_ch3 bench_ch3.cpp LIBS tfc_scenarios)
tfc_add_benchmark(bench_formation bench_formation.cpp LIBS tfc_scenarios)
tfc_add_benchmark(bench_nxt bench_nxt.cpp LIBS tfc_scenarios)
# The study tool (Python, docs/studies.md): its overhead per run and its throughput on 1 and
# 2 workers and on Dask, where the Python package is built.
if(TARGET tfc_python)
  add_test(NAME bench_study COMMAND ${Python_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/bench_study.py
    --json ${CMAKE_CURRENT_BINARY_DIR}/bench_study.json)
  set_tests_properties(bench_study PROPERTIES LABELS benchmark RUN_SERIAL ON TIMEOUT 1800
    ENVIRONMENT "PYTHONPATH=${PROJECT_BINARY_DIR}/python")
  add_test(NAME bench_study_smoke COMMAND ${Python_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/bench_study.py --smoke)
  set_tests_properties(bench_study_smoke PROPERTIES LABELS smoke ENVIRONMENT "PYTHONPATH=${PROJECT_BINARY_DIR}/python")
endif()
