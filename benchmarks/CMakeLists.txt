# Benchmarks: ctest label 'benchmark', run serially; `ctest -LE benchmark` skips them.
function(tfc_add_benchmark name)
  add_executable(${name} ${ARGN})
  target_link_libraries(${name} PRIVATE tfc::tfc tfc_build_flags)
  add_test(NAME ${name} COMMAND ${name})
  set_tests_properties(${name} PROPERTIES LABELS benchmark RUN_SERIAL ON TIMEOUT 900)
endfunction()

tfc_add_benchmark(bench_care bench_care.cpp)
