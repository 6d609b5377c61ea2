# The estimation library (framework/include/sensorflow/estimation). Reference vectors come from
# scripts/reference/kalman_statsmodels.py (tests/reference/kalman).
sensorflow_add_test(estimation_tests
  SOURCES
    test_components.cpp
    test_model.cpp
    test_model_toml.cpp
    test_statsmodels_oracle.cpp
    test_filter_statistics.cpp
    test_ekf.cpp
    test_smoother.cpp
  LIBRARIES sensorflow::estimation_filters tomlplusplus::tomlplusplus)

# Its own executable: EIGEN_RUNTIME_NO_MALLOC changes Eigen's inline allocation functions, which
# must not be mixed with other translation units' copies (so it does not link the compiled
# filters; it instantiates the two it checks itself and needs the factories declared only).
sensorflow_add_test(estimation_no_allocation_tests
  SOURCES test_no_allocation.cpp allocation_counter.cpp
  LIBRARIES sensorflow::sdk)
target_compile_definitions(estimation_no_allocation_tests PRIVATE
  SENSORFLOW_ESTIMATION_FILTERS_ELSEWHERE)
