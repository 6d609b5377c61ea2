sensorflow_add_test(estimators_tests SOURCES test_kalman_block.cpp test_pseudo_model.cpp
  ../runtime/graph_test_support.cpp
  LIBRARIES sensorflow::runtime sensorflow::estimation_compiled)
target_include_directories(estimators_tests PRIVATE ${PROJECT_SOURCE_DIR}/tests/runtime
  ${PROJECT_SOURCE_DIR}/tests/estimation)
target_compile_definitions(estimators_tests PRIVATE
  SENSORFLOW_TEST_PLUGIN_DIR="${SENSORFLOW_BUILD_PLUGIN_DIR}"
  SENSORFLOW_PROBE_PLUGIN_DIR="${SENSORFLOW_BUILD_PLUGIN_DIR}"
  SENSORFLOW_GRAPHS_DIR="${PROJECT_SOURCE_DIR}/graphs")
add_dependencies(estimators_tests estimators sources sinks arithmetic simulators)
