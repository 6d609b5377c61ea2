# Live inputs and outputs: standard input and named pipes, serial ports, UDP, ZeroMQ (Debian's
# libzmq3-dev with cppzmq-dev, found by pkg-config; -DSENSORFLOW_EXCLUDE_FOLDERS=live leaves the
# family out).
find_package(PkgConfig REQUIRED)
pkg_check_modules(ZMQ REQUIRED IMPORTED_TARGET libzmq)
sensorflow_add_plugin(live SOURCES live_plugin.cpp live_source.cpp stream_sources.cpp
  message_sources.cpp live_sinks.cpp LIBRARIES PkgConfig::ZMQ)
