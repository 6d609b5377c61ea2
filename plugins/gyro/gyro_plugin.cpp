#include "gyro_source.hpp"
#include "metrics_sink.hpp"

using namespace sensorflow::gyro;

SENSORFLOW_PLUGIN("gyro", sensorflow::block<GyroSource>(), sensorflow::block<MetricsSink>())
