sensorflow_add_plugin(estimators SOURCES estimators_plugin.cpp kalman_block.cpp pseudo_model_block.cpp)
# The filters compiled once (framework/estimation), instead of in each block's source file.
target_link_libraries(estimators PRIVATE sensorflow::estimation_compiled)
