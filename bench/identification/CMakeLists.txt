# sensorflow_bench_identification: overlapping Allan deviation of 8 h at 100 Hz at every octave
# cluster time, through the analysis library and through the allan sink in the runtime, against
# the simplest numpy implementation (allan_numpy.py) in the same run. See README.md.
add_executable(sensorflow_bench_identification bench_identification.cpp)
target_link_libraries(sensorflow_bench_identification PRIVATE sensorflow::runtime
  sensorflow::identification_analysis)
sensorflow_strict_warnings(sensorflow_bench_identification)
file(RELATIVE_PATH bench_identification_plugin_dir ${CMAKE_CURRENT_BINARY_DIR} ${SENSORFLOW_BUILD_PLUGIN_DIR})
target_compile_definitions(sensorflow_bench_identification PRIVATE
  SENSORFLOW_BENCH_PLUGIN_DIR="${bench_identification_plugin_dir}"
  SENSORFLOW_BENCH_SCRIPT_DIR="${CMAKE_CURRENT_SOURCE_DIR}")
foreach(plugin IN ITEMS identification sources sinks)
  if(TARGET ${plugin})
    add_dependencies(sensorflow_bench_identification ${plugin})
  endif()
endforeach()
