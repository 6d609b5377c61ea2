sensorflow_add_plugin(sinks SOURCES sinks_plugin.cpp)
