# Filter design and streaming filtering for the prefilter blocks (namespace sensorflow::dsp).
# It needs only the standard library and the SDK's header-only missing-data contract, so the
# blocks and the tests link it directly.
add_library(sensorflow_filter_design STATIC
  src/filter_design_error.cpp
  src/sos.cpp
  src/zpk.cpp
  src/zpk_to_sos.cpp
  src/iir_design.cpp
  src/fir_design.cpp
  src/sos_filter.cpp
  src/fir_filter.cpp
  src/exponential_smoother.cpp
  src/spill_file.cpp
  src/zero_phase_filter.cpp
  src/decimator.cpp
  src/frequency_response.cpp)
add_library(sensorflow::filter_design ALIAS sensorflow_filter_design)
target_include_directories(sensorflow_filter_design PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_compile_features(sensorflow_filter_design PUBLIC cxx_std_20)
# sensorflow/missing.hpp: the missing-data contract the streaming filters follow.
target_link_libraries(sensorflow_filter_design PUBLIC sensorflow::sdk)
# The library ends up inside plugin modules built with hidden visibility; keep its symbols private
# there too, so two plugins linking it cannot interpose each other's copies.
set_target_properties(sensorflow_filter_design PROPERTIES
  CXX_VISIBILITY_PRESET hidden
  VISIBILITY_INLINES_HIDDEN ON)
sensorflow_strict_warnings(sensorflow_filter_design)
