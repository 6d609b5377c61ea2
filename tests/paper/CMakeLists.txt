# The paper's figure graphs (graphs/paper) run as they are, from the source tree, with their
# outputs in a temporary folder.
sensorflow_add_test(paper_tests SOURCES test_paper_figures.cpp ../runtime/graph_test_support.cpp
  LIBRARIES sensorflow::runtime)
target_include_directories(paper_tests PRIVATE ${PROJECT_SOURCE_DIR}/tests/runtime)
target_compile_definitions(paper_tests PRIVATE
  SENSORFLOW_TEST_PLUGIN_DIR="${SENSORFLOW_BUILD_PLUGIN_DIR}"
  SENSORFLOW_PROBE_PLUGIN_DIR="${SENSORFLOW_BUILD_PLUGIN_DIR}"
  SENSORFLOW_PAPER_GRAPHS="${PROJECT_SOURCE_DIR}/graphs/paper")
add_dependencies(paper_tests estimators sources sinks arithmetic simulators)
