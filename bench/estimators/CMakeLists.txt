# sensorflow_bench_estimators: the estimator blocks through the runtime against hand-written
# fixed-size Eigen filters in the same run, and against statsmodels (statsmodels_kf.py, run by the
# benchmark when a Python with statsmodels is found). Self-timed, best of N, interleaved: each
# ratio needs both sides measured back to back and printed in one table. See README.md.
add_executable(sensorflow_bench_estimators bench_estimators.cpp)
target_link_libraries(sensorflow_bench_estimators PRIVATE sensorflow::runtime sensorflow::estimation_compiled)
sensorflow_strict_warnings(sensorflow_bench_estimators)

# The benchmark loads the real plugins from the build tree; it finds them by this path relative
# to its own folder (or --plugins DIR), and the script in this source folder (or --script FILE).
file(RELATIVE_PATH bench_estimators_plugin_dir ${CMAKE_CURRENT_BINARY_DIR}
  ${SENSORFLOW_BUILD_PLUGIN_DIR})
target_compile_definitions(sensorflow_bench_estimators PRIVATE
  SENSORFLOW_BENCH_PLUGIN_DIR="${bench_estimators_plugin_dir}"
  SENSORFLOW_BENCH_SCRIPT_DIR="${CMAKE_CURRENT_SOURCE_DIR}")
foreach(plugin IN ITEMS estimators sources sinks)
  if(TARGET ${plugin})
    add_dependencies(sensorflow_bench_estimators ${plugin})
  endif()
endforeach()
