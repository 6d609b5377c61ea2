add_subdirectory(design)
# The prefilter blocks: filters designed from physical parameters and the input's sample rate.
sensorflow_add_plugin(prefilters SOURCES prefilters_plugin.cpp LIBRARIES sensorflow_filter_design)
