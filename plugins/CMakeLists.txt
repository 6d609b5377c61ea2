include(SensorflowPlugin)
# One folder per block family, each building one plugin library (and any private helper library).
sensorflow_add_subfolders()
