# tfc's Python package: the compiled core tfc._core (nanobind) and the pure-Python parts
# (python/tfc). In tfc's own build (TFC_BUILD_PYTHON) the package is assembled in
# BUILD/python, where the tests import it; a wheel (pip install ./python, scikit-build-core)
# installs the same files.
find_package(Python 3.9 COMPONENTS Interpreter Development.Module REQUIRED)
execute_process(COMMAND "${Python_EXECUTABLE}" -m nanobind --cmake_dir
  OUTPUT_STRIP_TRAILING_WHITESPACE OUTPUT_VARIABLE nanobind_ROOT RESULT_VARIABLE nanobind_missing)
if(nanobind_missing)
  message(FATAL_ERROR "TFC_BUILD_PYTHON: ${Python_EXECUTABLE} has no nanobind (scripts/install-deps.sh makes the .venv that has it)")
endif()
find_package(nanobind CONFIG REQUIRED)

# NB_STATIC: nanobind's runtime linked in, one module, no libnanobind to ship.
nanobind_add_module(tfc_python NB_STATIC src/tfc_module.cpp)
set_target_properties(tfc_python PROPERTIES OUTPUT_NAME _core LIBRARY_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/python/tfc)
target_link_libraries(tfc_python PRIVATE tfc_scenarios tfc_build_flags)
target_compile_definitions(tfc_python PRIVATE TFC_VERSION="${PROJECT_VERSION}")

# The package's Python files beside the module, copied as they change.
file(GLOB_RECURSE tfc_python_sources CONFIGURE_DEPENDS RELATIVE ${CMAKE_CURRENT_SOURCE_DIR} tfc/*.py)
set(copied)
foreach(file ${tfc_python_sources})
  add_custom_command(OUTPUT ${PROJECT_BINARY_DIR}/python/${file}
    COMMAND ${CMAKE_COMMAND} -E copy ${CMAKE_CURRENT_SOURCE_DIR}/${file} ${PROJECT_BINARY_DIR}/python/${file}
    DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${file})
  list(APPEND copied ${PROJECT_BINARY_DIR}/python/${file})
endforeach()
add_custom_target(tfc_python_files ALL DEPENDS ${copied})
add_dependencies(tfc_python tfc_python_files)

if(SKBUILD)
  install(TARGETS tfc_python LIBRARY DESTINATION tfc)
endif()

if(TFC_BUILD_TESTS)
  # pytest, one ctest test per file (they run side by side); formation_sim for the tests
  # that hold tfc.run's tables against it.
  file(GLOB tfc_python_tests CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/tests/test_*.py)
  foreach(test ${tfc_python_tests})
    get_filename_component(name ${test} NAME_WE)
    add_test(NAME "python:${name}" COMMAND ${Python_EXECUTABLE} -m pytest -q -p no:cacheprovider ${test}
      WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
    set_tests_properties("python:${name}" PROPERTIES LABELS python
      ENVIRONMENT "PYTHONPATH=${PROJECT_BINARY_DIR}/python;TFC_FORMATION_SIM=$<TARGET_FILE:formation_sim>;PYTHONDONTWRITEBYTECODE=1")
  endforeach()
endif()
