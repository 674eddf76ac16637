# The Python module's tests: pytest (Debian python3-pytest), one CTest case per test
# file, label `python`. They import the package from <build dir>/python and run the
# `screen` program built beside it for the reference output.
# The interpreter the module is built for (CMakeLists.txt: Debian's python3).
set(MOUNTSCREEN_PYTEST_PYTHON ${PYTHON_EXECUTABLE})
execute_process(COMMAND ${MOUNTSCREEN_PYTEST_PYTHON} -c "import pytest, numpy"
                RESULT_VARIABLE MOUNTSCREEN_NO_PYTEST OUTPUT_QUIET ERROR_QUIET)
if(MOUNTSCREEN_NO_PYTEST)
  message(STATUS "pytest or numpy not found for ${PYTHON_EXECUTABLE} (Debian python3-pytest, python3-numpy): the Python module's tests are skipped")
  return()
endif()
file(GLOB MOUNTSCREEN_PYTHON_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/test_*.py)
foreach(test_file IN LISTS MOUNTSCREEN_PYTHON_TESTS)
  get_filename_component(name ${test_file} NAME_WE)
  add_test(NAME python.${name}
           COMMAND ${MOUNTSCREEN_PYTEST_PYTHON} -m pytest -q -p no:cacheprovider ${test_file}
           WORKING_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR})
  set_tests_properties(python.${name} PROPERTIES
    LABELS python
    ENVIRONMENT "PYTHONPATH=${PROJECT_BINARY_DIR}/python;MOUNTSCREEN_SCREEN_EXE=$<TARGET_FILE:screen>;MOUNTSCREEN_SOURCE_DIR=${PROJECT_SOURCE_DIR};PYTHONDONTWRITEBYTECODE=1")
endforeach()
