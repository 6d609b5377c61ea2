# The identification sinks (allan, arma_fit) through the real runtime on simulated recordings
# with known noise terms and ARMA models, their model files read back (and filtered with, by the
# estimator blocks), and their failures.
sensorflow_add_test(identification_sinks_tests
  SOURCES test_allan_sink.cpp test_allan_uncertainty.cpp test_arma_sink.cpp test_model_fit.cpp test_round_trip.cpp
    ../runtime/graph_test_support.cpp
  LIBRARIES sensorflow::runtime sensorflow::identification_analysis tomlplusplus::tomlplusplus)
target_include_directories(identification_sinks_tests PRIVATE
  ${PROJECT_SOURCE_DIR}/plugins/identification/sinks)
target_compile_definitions(identification_sinks_tests PRIVATE
  SENSORFLOW_TEST_PLUGIN_DIR="${SENSORFLOW_BUILD_PLUGIN_DIR}"
  SENSORFLOW_PROBE_PLUGIN_DIR="${SENSORFLOW_BUILD_PLUGIN_DIR}"
  SENSORFLOW_GRAPHS_DIR="${PROJECT_SOURCE_DIR}/graphs"
  SENSORFLOW_REFERENCE_DIR="${PROJECT_SOURCE_DIR}/tests/reference")
add_dependencies(identification_sinks_tests identification simulators sources sinks arithmetic
  estimators gyro prefilters corrections)
