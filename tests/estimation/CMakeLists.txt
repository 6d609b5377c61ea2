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
  LIBRARIES sensorflow::estimation_compiled tomlplusplus::tomlplusplus)

# Its own executable: EIGEN_RUNTIME_NO_MALLOC changes Eigen's inline allocation functions, which
# must not be mixed with other translation units' copies. So it does not link the compiled
# estimation library: it defines the linear algebra itself, instantiates the filters it checks
# and leaves the factories, which it does not call, declared only.
sensorflow_add_test(estimation_no_allocation_tests
  SOURCES test_no_allocation.cpp allocation_counter.cpp
  LIBRARIES sensorflow::sdk)
target_compile_definitions(estimation_no_allocation_tests PRIVATE
  SENSORFLOW_ESTIMATION_COMPILED_ELSEWHERE SENSORFLOW_ESTIMATION_DEFINE_LINALG)
# The replaced operator new must stay in a file of its own (see allocation_counter.cpp).
set_source_files_properties(allocation_counter.cpp PROPERTIES SKIP_UNITY_BUILD_INCLUSION ON)
