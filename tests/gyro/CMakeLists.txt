# The gyro simulator and the metrics sink through the real runtime: the gyro's noise terms,
# formulas, quantization and reproducibility; metrics against hand-computed figures.
sensorflow_add_test(gyro_tests
  SOURCES test_gyro_source.cpp test_gyro_errors.cpp test_metrics.cpp gyro_test_support.cpp
          ../runtime/graph_test_support.cpp
  LIBRARIES sensorflow::runtime)
target_compile_definitions(gyro_tests PRIVATE
  SENSORFLOW_TEST_PLUGIN_DIR="${SENSORFLOW_BUILD_PLUGIN_DIR}"
  SENSORFLOW_PROBE_PLUGIN_DIR="${SENSORFLOW_BUILD_PLUGIN_DIR}")
add_dependencies(gyro_tests gyro sources sinks)
