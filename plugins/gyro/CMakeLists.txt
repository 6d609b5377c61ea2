# The gyro correction chain's ends: `gyro`, a simulated MEMS gyro (paper section 5) that outputs
# its truth and every error component next to the measurement, and `metrics`, which judges an
# estimate against that truth.
sensorflow_add_plugin(gyro SOURCES gyro_plugin.cpp)
