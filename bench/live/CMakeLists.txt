# sensorflow_bench_live: the live gyro graph on loopback UDP, latency and loss end to end
# (README.md here). It runs the `sensorflow` command of this build on graphs/live/gyro_chain.toml.
if(NOT TARGET live)
  return()
endif()
add_executable(sensorflow_bench_live bench_live.cpp)
find_package(Threads REQUIRED)
target_link_libraries(sensorflow_bench_live PRIVATE Threads::Threads)
sensorflow_strict_warnings(sensorflow_bench_live)
target_compile_definitions(sensorflow_bench_live PRIVATE
  SENSORFLOW_BENCH_CLI="$<TARGET_FILE:sensorflow>"
  SENSORFLOW_BENCH_GRAPH="${PROJECT_SOURCE_DIR}/graphs/live/gyro_chain.toml")
add_dependencies(sensorflow_bench_live sensorflow live timing prefilters corrections estimators)
# Also a test (when tests are built): the shipped live graph on loopback UDP for 2 s at 1 kHz,
# every sample must come back. The latency figures are printed, not judged: they depend on the
# machine's load.
if(SENSORFLOW_BUILD_TESTS)
  add_test(NAME live_udp_no_loss COMMAND sensorflow_bench_live --rate 1000 --seconds 2)
  set_tests_properties(live_udp_no_loss PROPERTIES LABELS live TIMEOUT 60)
endif()
