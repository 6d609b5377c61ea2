# Multichannel streams through the real runtime: per-channel instances against scalar graphs,
# channel-count validation, the channel blocks, on the MPU6050 recordings.
sensorflow_add_test(channels_tests
  SOURCES test_multichannel.cpp test_channel_blocks.cpp ../runtime/graph_test_support.cpp
  LIBRARIES sensorflow::runtime)
target_compile_definitions(channels_tests PRIVATE
  SENSORFLOW_TEST_PLUGIN_DIR="${SENSORFLOW_BUILD_PLUGIN_DIR}"
  SENSORFLOW_PROBE_PLUGIN_DIR="${SENSORFLOW_BUILD_PLUGIN_DIR}")
add_dependencies(channels_tests channels sources sinks arithmetic prefilters timing corrections)
