#include "allan_sink.hpp"
#include "arma_sink.hpp"
#include "model_fit_sink.hpp"

using namespace sensorflow::identification;

SENSORFLOW_PLUGIN("identification", sensorflow::block<AllanSink>(), sensorflow::block<ArmaSink>(),
                  sensorflow::block<ModelFitSink>())
