sensorflow_add_plugin(sources SOURCES sources_plugin.cpp csv_reader.cpp csv_source.cpp binary_source.cpp)
