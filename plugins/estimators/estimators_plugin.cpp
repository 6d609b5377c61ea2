#include "kalman_block.hpp"

using namespace sensorflow::estimators;

SENSORFLOW_PLUGIN("estimators", sensorflow::block<KalmanBlock>())
