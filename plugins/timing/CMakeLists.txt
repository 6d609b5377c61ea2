# Blocks for real, irregularly sampled recordings: sampling report, resampling onto a uniform grid,
# aligning channels of different rates, integration over the real time steps, offset estimates.
sensorflow_add_plugin(timing SOURCES timing_plugin.cpp)
