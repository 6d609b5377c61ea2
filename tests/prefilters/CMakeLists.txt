sensorflow_add_test(prefilters_filter_design
  SOURCES
    reference_csv.cpp
    iir_design_test.cpp
    fir_design_test.cpp
    sos_filter_test.cpp
    fir_filter_test.cpp
    exponential_smoother_test.cpp
    zero_phase_filter_test.cpp
    decimator_test.cpp
    frequency_response_test.cpp
  LIBRARIES sensorflow_filter_design)
