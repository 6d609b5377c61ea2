#include "live_sinks.hpp"
#include "message_sources.hpp"
#include "stream_sources.hpp"

SENSORFLOW_PLUGIN("live", sensorflow::block<sensorflow::live::PipeSource>(),
                  sensorflow::block<sensorflow::live::SerialSource>(),
                  sensorflow::block<sensorflow::live::UdpSource>(),
                  sensorflow::block<sensorflow::live::ZmqSource>(),
                  sensorflow::block<sensorflow::live::StdoutSink>(),
                  sensorflow::block<sensorflow::live::UdpSink>(),
                  sensorflow::block<sensorflow::live::ZmqSink>())
