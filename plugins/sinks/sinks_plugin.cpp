#include "csv_sink.hpp"
#include "stats_sink.hpp"

using namespace sensorflow::sinks;

SENSORFLOW_PLUGIN("sinks", sensorflow::block<CsvSink>(), sensorflow::block<StatsSink>(),
                  sensorflow::block<NullSink>())
