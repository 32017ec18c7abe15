# Small programs that use the library as a user would; each also runs as a test, passing
# when its output matches (examples/expected_output.cmake).
include(${CMAKE_CURRENT_SOURCE_DIR}/expected_output.cmake)
foreach(name ${TFC_EXAMPLES})
  add_executable(${name} ${name}.cpp)
  target_link_libraries(${name} PRIVATE tfc_engines tfc_build_flags)
  if(TFC_BUILD_TESTS)
    add_test(NAME example_${name} COMMAND ${name})
    set_tests_properties(example_${name} PROPERTIES PASS_REGULAR_EXPRESSION "${TFC_EXAMPLE_${name}_OUTPUT}")
  endif()
endforeach()
