# ctest driver for a refusal: runs the command given after the script and passes its
# output through (PASS_REGULAR_EXPRESSION checks the message); an exit status other than
# STATUS, a crash included, prints "unexpected exit status", which fails the test
# through FAIL_REGULAR_EXPRESSION.
set(command)
math(EXPR last "${CMAKE_ARGC} - 1")
foreach(i RANGE 4 ${last})
  list(APPEND command "${CMAKE_ARGV${i}}")
endforeach()
execute_process(COMMAND ${command} RESULT_VARIABLE status OUTPUT_VARIABLE out ERROR_VARIABLE err)
message("${out}${err}")
if(NOT status STREQUAL "${STATUS}")
  message(FATAL_ERROR "unexpected exit status '${status}', expected ${STATUS}")
endif()
