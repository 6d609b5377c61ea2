# Deliberately broken plugins for the loader tests, kept out of the real plugin folder.
set(bad_plugin_dir ${CMAKE_CURRENT_BINARY_DIR}/bad_plugins)
foreach(bad wrong_abi no_manifest duplicate_gain throwing_spec)
  add_library(bad_${bad} MODULE bad_plugins/${bad}.cpp)
  target_link_libraries(bad_${bad} PRIVATE sensorflow::sdk)
  set_target_properties(bad_${bad} PROPERTIES PREFIX "libsensorflow_" LIBRARY_OUTPUT_DIRECTORY ${bad_plugin_dir}/${bad}
    CXX_VISIBILITY_PRESET hidden VISIBILITY_INLINES_HIDDEN ON)
  list(APPEND bad_plugins bad_${bad})
endforeach()

# Probe blocks for executor paths no production block uses yet.
set(probe_plugin_dir ${CMAKE_CURRENT_BINARY_DIR}/probe_plugins)
add_library(executor_probes MODULE test_plugins/executor_probes.cpp)
target_link_libraries(executor_probes PRIVATE sensorflow::sdk)
set_target_properties(executor_probes PROPERTIES PREFIX "libsensorflow_" LIBRARY_OUTPUT_DIRECTORY ${probe_plugin_dir}
  CXX_VISIBILITY_PRESET hidden VISIBILITY_INLINES_HIDDEN ON)
sensorflow_strict_warnings(executor_probes)

sensorflow_add_test(runtime_tests
  SOURCES test_validation.cpp test_executor.cpp test_blocks.cpp test_csv_source.cpp test_loader.cpp
          test_names.cpp test_fusion.cpp graph_test_support.cpp
  LIBRARIES sensorflow::runtime)
target_compile_definitions(runtime_tests PRIVATE
  SENSORFLOW_TEST_PLUGIN_DIR="${SENSORFLOW_BUILD_PLUGIN_DIR}"
  SENSORFLOW_BAD_PLUGIN_DIR="${bad_plugin_dir}"
  SENSORFLOW_PROBE_PLUGIN_DIR="${probe_plugin_dir}")
add_dependencies(runtime_tests ${bad_plugins} executor_probes arithmetic sources sinks)

# The command end to end: exit codes, messages, files left behind.
add_test(NAME cli_tests COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli_tests.sh $<TARGET_FILE:sensorflow>
         ${PROJECT_SOURCE_DIR})
