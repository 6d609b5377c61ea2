# The simulator sources (model_source, random_walk, gauss_markov, integrated_random_walk, arma)
# through the runtime: reproducibility, chunk-size independence, and their statistics.
sensorflow_add_test(simulators_tests
  SOURCES test_simulators.cpp ../runtime/graph_test_support.cpp
  LIBRARIES sensorflow::runtime)
target_compile_definitions(simulators_tests PRIVATE
  SENSORFLOW_TEST_PLUGIN_DIR="${SENSORFLOW_BUILD_PLUGIN_DIR}"
  SENSORFLOW_PROBE_PLUGIN_DIR="${SENSORFLOW_BUILD_PLUGIN_DIR}")
add_dependencies(simulators_tests simulators sources sinks)
