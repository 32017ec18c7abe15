# ctest driver: install the build tree into WORK_DIR/prefix, then configure, build
# and run the consumer project against that prefix only.
file(REMOVE_RECURSE ${WORK_DIR})
function(run)
  execute_process(COMMAND ${ARGN} RESULT_VARIABLE rc)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "failed (${rc}): ${ARGN}")
  endif()
endfunction()
run(${CMAKE_COMMAND} --install ${TFC_BINARY_DIR} --prefix ${WORK_DIR}/prefix)
run(${CMAKE_COMMAND} -S ${CONSUMER_SOURCE_DIR} -B ${WORK_DIR}/build -G ${CMAKE_GENERATOR}
    -DCMAKE_PREFIX_PATH=${WORK_DIR}/prefix -DCMAKE_FIND_USE_PACKAGE_REGISTRY=OFF
    -DTFC_EXAMPLES_DIR=${TFC_EXAMPLES_DIR})
run(${CMAKE_COMMAND} --build ${WORK_DIR}/build)
run(${WORK_DIR}/build/consumer)
run(${WORK_DIR}/build/consumer_formation)
include(${TFC_EXAMPLES_DIR}/expected_output.cmake)
foreach(example ${TFC_EXAMPLES})
  execute_process(COMMAND ${WORK_DIR}/build/example_${example} OUTPUT_VARIABLE output RESULT_VARIABLE rc)
  if(NOT rc EQUAL 0 OR NOT output MATCHES "${TFC_EXAMPLE_${example}_OUTPUT}")
    message(FATAL_ERROR "example ${example} (${rc}) did not print '${TFC_EXAMPLE_${example}_OUTPUT}':\n${output}")
  endif()
endforeach()
# tfc::tfc alone, where neither SUNDIALS nor Boost can be found.
run(${CMAKE_COMMAND} -S ${CONSUMER_SOURCE_DIR}/core_only -B ${WORK_DIR}/core_only -G ${CMAKE_GENERATOR}
    -DCMAKE_PREFIX_PATH=${WORK_DIR}/prefix -DCMAKE_FIND_USE_PACKAGE_REGISTRY=OFF
    -DCMAKE_DISABLE_FIND_PACKAGE_SUNDIALS=ON -DCMAKE_DISABLE_FIND_PACKAGE_Boost=ON)
run(${CMAKE_COMMAND} --build ${WORK_DIR}/core_only)
run(${WORK_DIR}/core_only/core_only)
# The installed program finds the installed scenarios beside it.
execute_process(COMMAND ${WORK_DIR}/prefix/bin/formation_sim --list OUTPUT_VARIABLE listing RESULT_VARIABLE rc)
if(NOT rc EQUAL 0 OR NOT listing MATCHES "share/tfc/scenarios/ch3_heading_smc.toml")
  message(FATAL_ERROR "the installed formation_sim does not list the installed scenarios (${rc}):\n${listing}")
endif()
