# 3-axis IMU blocks: calibration fits of |M (v - b)| to a constant (accelerometer on gravity,
# magnetometer on the field), the correction they feed, attitude estimation and a simulator with
# truth. toml++ reads the calibration files so that their errors carry line and column.
sensorflow_add_plugin(imu
  SOURCES imu_plugin.cpp axis_calibration_file.cpp
  LIBRARIES tomlplusplus::tomlplusplus)
