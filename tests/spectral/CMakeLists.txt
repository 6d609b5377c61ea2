# The psd sink through the real runtime against scipy.signal.welch (reference vectors from
# scripts/reference/spectral_welch_scipy.py), the noise read-off on simulated white noise and a
# random walk, missing samples, bad parameters; on the real MPU6050 at rest against the Allan fit.
sensorflow_add_test(spectral_tests
  SOURCES test_psd.cpp ../runtime/graph_test_support.cpp
  LIBRARIES sensorflow::runtime)
target_compile_definitions(spectral_tests PRIVATE
  SENSORFLOW_TEST_PLUGIN_DIR="${SENSORFLOW_BUILD_PLUGIN_DIR}"
  SENSORFLOW_PROBE_PLUGIN_DIR="${SENSORFLOW_BUILD_PLUGIN_DIR}"
  SENSORFLOW_REFERENCE_DIR="${PROJECT_SOURCE_DIR}/tests/reference"
  SENSORFLOW_GRAPHS_DIR="${PROJECT_SOURCE_DIR}/graphs")
add_dependencies(spectral_tests spectral sources sinks simulators arithmetic identification timing)
