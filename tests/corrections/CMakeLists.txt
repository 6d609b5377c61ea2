# The correction blocks and the polyfit calibration sink through the real runtime and plugins.
sensorflow_add_test(corrections_tests
  SOURCES corrections_test.cpp ../runtime/graph_test_support.cpp
  LIBRARIES sensorflow::runtime)
target_include_directories(corrections_tests PRIVATE ${PROJECT_SOURCE_DIR}/tests/runtime)
target_compile_definitions(corrections_tests PRIVATE
  SENSORFLOW_TEST_PLUGIN_DIR="${SENSORFLOW_BUILD_PLUGIN_DIR}"
  SENSORFLOW_PROBE_PLUGIN_DIR="${SENSORFLOW_BUILD_PLUGIN_DIR}"
  SENSORFLOW_GRAPHS_DIR="${PROJECT_SOURCE_DIR}/graphs")
add_dependencies(corrections_tests corrections sources sinks arithmetic)
