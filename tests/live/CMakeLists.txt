# Live inputs and outputs through the `sensorflow` command: pipes, UDP over loopback, a
# pseudo-terminal pair for the serial port, ZeroMQ over tcp and ipc (Debian's python3-zmq), and
# what Ctrl-C leaves behind. pytest (python3-pytest); every wait is bounded.
if(NOT TARGET live)
  return()
endif()
add_test(NAME live_streams
  COMMAND ${SENSORFLOW_TEST_PYTHON} -m pytest -q -p no:cacheprovider ${CMAKE_CURRENT_SOURCE_DIR})
set_tests_properties(live_streams PROPERTIES
  ENVIRONMENT "SENSORFLOW_CLI=$<TARGET_FILE:sensorflow>;SENSORFLOW_SOURCE_DIR=${PROJECT_SOURCE_DIR}"
  LABELS live
  TIMEOUT 300)
