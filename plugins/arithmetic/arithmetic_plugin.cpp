#include "elementwise.hpp"

using namespace sensorflow::arithmetic;

SENSORFLOW_PLUGIN("arithmetic", sensorflow::block<Gain>(), sensorflow::block<Offset>(),
                  sensorflow::block<Binary<AddOp>>(), sensorflow::block<Binary<SubtractOp>>(),
                  sensorflow::block<Binary<MultiplyOp>>())
