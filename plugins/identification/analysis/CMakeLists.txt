# Identification analysis: Allan-family deviations and their noise-term fit, AR/ARMA estimation,
# order selection and residual diagnostics. A plain static library over spans of samples; the
# identification blocks wrap it.
add_library(sensorflow_identification_analysis STATIC
  src/data_checks.cpp
  src/allan_deviation.cpp
  src/equivalent_dof.cpp
  src/nnls.cpp
  src/allan_noise_model.cpp
  src/allan_noise_fit.cpp
  src/allan_noise_bootstrap.cpp
  src/autocorrelation.cpp
  src/ar_estimation.cpp
  src/stationarity_transform.cpp
  src/arma_state_space.cpp
  src/quasi_newton.cpp
  src/arma_fit.cpp
  src/arma_validation.cpp
  src/polynomial_detrend.cpp)
add_library(sensorflow::identification_analysis ALIAS sensorflow_identification_analysis)
target_include_directories(sensorflow_identification_analysis PUBLIC
  ${CMAKE_CURRENT_SOURCE_DIR}/include)
find_package(Threads REQUIRED) # the fit's bootstrap draws its replicas on every core
target_link_libraries(sensorflow_identification_analysis PUBLIC sensorflow::sdk Threads::Threads)
sensorflow_strict_warnings(sensorflow_identification_analysis)
