# The estimation library's heavy non-template code (the filter factories, the linear algebra),
# compiled once for this project's own targets (see
# framework/include/sensorflow/estimation/separate_compilation.hpp). Every target that links
# sensorflow::estimation_compiled sees those functions as declarations only; without it, each
# translation unit that includes the estimation headers compiles them all, which took most of the
# build's time. Out-of-tree plugins use the header-only SDK unchanged.
add_library(sensorflow_estimation_compiled STATIC
  linalg.cpp kalman_filters.cpp pseudo_model_filters.cpp)
add_library(sensorflow::estimation_compiled ALIAS sensorflow_estimation_compiled)
target_link_libraries(sensorflow_estimation_compiled PUBLIC sensorflow::sdk)
target_compile_definitions(sensorflow_estimation_compiled
  PUBLIC SENSORFLOW_ESTIMATION_COMPILED_ELSEWHERE)
sensorflow_strict_warnings(sensorflow_estimation_compiled)
# Linked into plugins (shared modules): nothing of it is exported from them.
set_target_properties(sensorflow_estimation_compiled PROPERTIES
  CXX_VISIBILITY_PRESET hidden VISIBILITY_INLINES_HIDDEN ON)
