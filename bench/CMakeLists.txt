sensorflow_add_subfolders()
