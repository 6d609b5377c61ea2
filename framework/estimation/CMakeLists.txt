# The estimation library's filter factories, compiled once for this project's own targets (see
# framework/include/sensorflow/estimation/fixed_sizes.hpp). Every target that links
# sensorflow::estimation_filters sees the factories as declarations only; without this, each
# translation unit that includes the filters' headers compiles every fixed-size filter, which
# took most of the build's time. Out-of-tree plugins use the header-only SDK unchanged.
add_library(sensorflow_estimation_filters STATIC kalman_filters.cpp pseudo_model_filters.cpp)
add_library(sensorflow::estimation_filters ALIAS sensorflow_estimation_filters)
target_link_libraries(sensorflow_estimation_filters PUBLIC sensorflow::sdk)
target_compile_definitions(sensorflow_estimation_filters
  PUBLIC SENSORFLOW_ESTIMATION_FILTERS_ELSEWHERE
  PRIVATE SENSORFLOW_ESTIMATION_DEFINE_FILTERS)
sensorflow_strict_warnings(sensorflow_estimation_filters)
# Linked into plugins (shared modules): nothing of it is exported from them.
set_target_properties(sensorflow_estimation_filters PROPERTIES
  CXX_VISIBILITY_PRESET hidden VISIBILITY_INLINES_HIDDEN ON)
