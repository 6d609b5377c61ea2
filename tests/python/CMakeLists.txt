# The Python package's tests (pytest, Debian's python3-pytest), against the build tree's package
# and the `sensorflow` command of the same build; and an install of the build imported from a
# clean environment.
if(NOT TARGET sensorflow_python)
  return()
endif()
add_test(NAME python_module
  COMMAND ${SENSORFLOW_PYTHON_EXECUTABLE} -m pytest -q -p no:cacheprovider ${CMAKE_CURRENT_SOURCE_DIR})
set_tests_properties(python_module PROPERTIES
  ENVIRONMENT "PYTHONPATH=${PROJECT_BINARY_DIR}/python;SENSORFLOW_CLI=$<TARGET_FILE:sensorflow>;SENSORFLOW_SOURCE_DIR=${PROJECT_SOURCE_DIR}"
  LABELS python
  TIMEOUT 300)
add_test(NAME python_module_installed
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/installed_import.sh ${PROJECT_BINARY_DIR}
          ${SENSORFLOW_PYTHON_EXECUTABLE} ${SENSORFLOW_INSTALL_PYTHONDIR})
set_tests_properties(python_module_installed PROPERTIES LABELS python TIMEOUT 300)
add_test(NAME python_example_gyro_chain
  COMMAND ${SENSORFLOW_PYTHON_EXECUTABLE} ${PROJECT_SOURCE_DIR}/examples/python/gyro_chain.py --quick
          --out ${CMAKE_CURRENT_BINARY_DIR}/gyro_chain)
set_tests_properties(python_example_gyro_chain PROPERTIES
  ENVIRONMENT "PYTHONPATH=${PROJECT_BINARY_DIR}/python"
  LABELS "python;example"
  TIMEOUT 300)
