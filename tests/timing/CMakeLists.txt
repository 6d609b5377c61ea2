# The timing blocks (sampling_report, resample, align, integrate, offset_estimate) through the
# real runtime, on generated irregular data with known truth and on the MPU6050 recordings.
sensorflow_add_test(timing_tests
  SOURCES test_sampling_report.cpp test_resample.cpp test_align.cpp test_integrate.cpp
          test_real_graphs.cpp timing_test_data.cpp ../runtime/graph_test_support.cpp
  LIBRARIES sensorflow::runtime)
target_compile_definitions(timing_tests PRIVATE
  SENSORFLOW_TEST_PLUGIN_DIR="${SENSORFLOW_BUILD_PLUGIN_DIR}"
  SENSORFLOW_PROBE_PLUGIN_DIR="${SENSORFLOW_BUILD_PLUGIN_DIR}")
add_dependencies(timing_tests timing sources sinks arithmetic)
