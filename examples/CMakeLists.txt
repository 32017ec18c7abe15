# Small programs that use the library as a user would; each also runs as a test.
add_executable(closed_loop closed_loop.cpp)
target_link_libraries(closed_loop PRIVATE tfc::sim tfc_riccati tfc_build_flags)
if(TFC_BUILD_TESTS)
  add_test(NAME example_closed_loop COMMAND closed_loop)
  set_tests_properties(example_closed_loop PROPERTIES PASS_REGULAR_EXPRESSION "settling time \\(2 %\\) [0-9]")
endif()
