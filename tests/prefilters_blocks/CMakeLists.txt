# The prefilter blocks through the real runtime and plugins, against scipy.signal references
# (scripts/reference/prefilter_blocks_scipy.py -> tests/reference/prefilter_blocks/).
sensorflow_add_test(prefilters_blocks
  SOURCES prefilter_blocks_test.cpp ../runtime/graph_test_support.cpp
  LIBRARIES sensorflow::runtime)
target_include_directories(prefilters_blocks PRIVATE ${PROJECT_SOURCE_DIR}/tests/runtime)
target_compile_definitions(prefilters_blocks PRIVATE
  SENSORFLOW_TEST_PLUGIN_DIR="${SENSORFLOW_BUILD_PLUGIN_DIR}"
  SENSORFLOW_PROBE_PLUGIN_DIR="${SENSORFLOW_BUILD_PLUGIN_DIR}")
add_dependencies(prefilters_blocks prefilters sources sinks arithmetic corrections)
