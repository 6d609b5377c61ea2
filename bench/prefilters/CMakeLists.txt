# sensorflow_bench_prefilters: the 4th-order Butterworth block through the runtime against a
# hand-written biquad cascade in the same run, and against scipy's sosfilt (sosfilt_bench.py,
# run by the benchmark when /usr/bin/python3 has scipy). See README.md for the figures.
add_executable(sensorflow_bench_prefilters bench_prefilters.cpp)
target_link_libraries(sensorflow_bench_prefilters PRIVATE sensorflow::runtime)
sensorflow_strict_warnings(sensorflow_bench_prefilters)
file(RELATIVE_PATH bench_prefilters_plugin_dir ${CMAKE_CURRENT_BINARY_DIR} ${SENSORFLOW_BUILD_PLUGIN_DIR})
target_compile_definitions(sensorflow_bench_prefilters PRIVATE
  SENSORFLOW_BENCH_PLUGIN_DIR="${bench_prefilters_plugin_dir}"
  SENSORFLOW_BENCH_SCRIPT_DIR="${CMAKE_CURRENT_SOURCE_DIR}")
foreach(plugin IN ITEMS prefilters sources sinks)
  if(TARGET ${plugin})
    add_dependencies(sensorflow_bench_prefilters ${plugin})
  endif()
endforeach()
