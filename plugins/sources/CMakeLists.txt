sensorflow_add_plugin(sources SOURCES sources_plugin.cpp csv_reader.cpp csv_source.cpp time_faults.cpp binary_source.cpp)
