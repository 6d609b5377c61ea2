# Robustness: outputs as one transaction (all or nothing, previous files restored, no
# temporaries left, paths kept inside --out), and the command fed malformed graphs, data and
# paths, a full disk, and signals at every phase.
sensorflow_add_test(robustness_tests
  SOURCES test_output_files.cpp test_json_outputs.cpp ../runtime/graph_test_support.cpp
  LIBRARIES sensorflow::runtime)
target_compile_definitions(robustness_tests PRIVATE
  SENSORFLOW_TEST_PLUGIN_DIR="${SENSORFLOW_BUILD_PLUGIN_DIR}"
  SENSORFLOW_PROBE_PLUGIN_DIR="${SENSORFLOW_BUILD_PLUGIN_DIR}")
add_dependencies(robustness_tests sources sinks arithmetic timing)

add_test(NAME robustness_cli_tests
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/robustness_cli_tests.sh $<TARGET_FILE:sensorflow>
                 ${PROJECT_SOURCE_DIR})
