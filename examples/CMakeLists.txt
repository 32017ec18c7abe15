# Small programs that use the library as a user would; each also runs as a test, passing
# when its output matches.
function(tfc_add_example name expected)
  add_executable(${name} ${name}.cpp)
  target_link_libraries(${name} PRIVATE tfc::sim tfc_riccati tfc_build_flags)
  if(TFC_BUILD_TESTS)
    add_test(NAME example_${name} COMMAND ${name})
    set_tests_properties(example_${name} PROPERTIES PASS_REGULAR_EXPRESSION "${expected}")
  endif()
endfunction()
tfc_add_example(closed_loop "settling time \\(2 %\\) [0-9]")
tfc_add_example(mimo_lqr "agree to 1e-8")
