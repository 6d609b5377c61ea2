sensorflow_add_test(test_identification_analysis
  SOURCES
    reference_files.cpp
    test_allan_reference.cpp
    test_allan_theory.cpp
    test_noise_fit.cpp
    test_ar_estimation.cpp
    test_arma_fit.cpp
    test_arma_real_series.cpp
    test_detrend.cpp
    test_guard_rails.cpp
  LIBRARIES sensorflow::identification_analysis)
