#include "model_simulators.hpp"

using namespace sensorflow::simulators;

SENSORFLOW_PLUGIN("simulators", sensorflow::block<ModelSource>(),
                  sensorflow::block<RandomWalkSource>(), sensorflow::block<GaussMarkovSource>(),
                  sensorflow::block<IntegratedRandomWalkSource>(), sensorflow::block<ArmaSource>())
