# The imu plugin through the real runtime: calibration fits against scipy on the MPU6050
# recordings, corrections, attitude filters.
sensorflow_add_test(imu_tests
  SOURCES test_sphere_fit.cpp test_imu_graphs.cpp test_imu_truth.cpp
          ../runtime/graph_test_support.cpp
  LIBRARIES sensorflow::runtime)
target_compile_definitions(imu_tests PRIVATE
  SENSORFLOW_TEST_PLUGIN_DIR="${SENSORFLOW_BUILD_PLUGIN_DIR}"
  SENSORFLOW_PROBE_PLUGIN_DIR="${SENSORFLOW_BUILD_PLUGIN_DIR}")
add_dependencies(imu_tests imu channels sources sinks timing)

# The README's walk-through as a user runs it: scripts/imu/run.sh, figures, a wrong convention.
add_test(NAME imu_walkthrough_tests
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/imu_walkthrough_tests.sh $<TARGET_FILE:sensorflow>
                 ${PROJECT_SOURCE_DIR})
set_tests_properties(imu_walkthrough_tests PROPERTIES TIMEOUT 300)
