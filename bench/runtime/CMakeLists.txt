# sensorflow_bench_runtime: the runtime measured as ratios against hand-written loops in the same
# run (see bench/README.md). Self-timed (std::chrono, best of N) rather than Google Benchmark: each
# ratio needs both sides measured back to back, interleaved, and printed in one table.
add_executable(sensorflow_bench_runtime bench_runtime.cpp)
target_link_libraries(sensorflow_bench_runtime PRIVATE sensorflow::runtime)
sensorflow_strict_warnings(sensorflow_bench_runtime)

# The benchmark loads the real plugins from the build tree; it finds them by this path relative
# to its own folder (or --plugins DIR).
file(RELATIVE_PATH bench_plugin_dir ${CMAKE_CURRENT_BINARY_DIR} ${SENSORFLOW_BUILD_PLUGIN_DIR})
target_compile_definitions(sensorflow_bench_runtime PRIVATE
  SENSORFLOW_BENCH_PLUGIN_DIR="${bench_plugin_dir}")
foreach(plugin IN ITEMS arithmetic sources sinks)
  if(TARGET ${plugin})
    add_dependencies(sensorflow_bench_runtime ${plugin})
  endif()
endforeach()
