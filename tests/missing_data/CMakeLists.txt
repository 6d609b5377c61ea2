# The missing-data contract (sensorflow/missing.hpp): every block's declared policy tested one by
# one on recordings with isolated missing samples, runs of them, leading and trailing gaps and a
# dropout; the runtime's report, --strict, on_missing; time faults in csv_source; the barometer
# case and the gyro chain through a 30 s dropout; a real MPU6050 recording with a gap.
sensorflow_add_test(missing_data_tests
  SOURCES test_contract.cpp test_filters.cpp test_other_blocks.cpp test_time_faults.cpp
          test_recordings.cpp missing_data_support.cpp ../runtime/graph_test_support.cpp
  LIBRARIES sensorflow::runtime)
target_compile_definitions(missing_data_tests PRIVATE
  SENSORFLOW_TEST_PLUGIN_DIR="${SENSORFLOW_BUILD_PLUGIN_DIR}"
  SENSORFLOW_PROBE_PLUGIN_DIR="${SENSORFLOW_BUILD_PLUGIN_DIR}")
add_dependencies(missing_data_tests timing sources sinks arithmetic prefilters corrections
                 estimators identification gyro simulators)

# The command: the report on stderr, --strict, exit codes.
add_test(NAME missing_data_cli_tests
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/missing_data_cli_tests.sh $<TARGET_FILE:sensorflow>
                 ${CMAKE_CURRENT_SOURCE_DIR})
