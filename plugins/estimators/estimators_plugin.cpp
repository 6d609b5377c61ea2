#include "kalman_block.hpp"
#include "pseudo_model_block.hpp"

using namespace sensorflow::estimators;

SENSORFLOW_PLUGIN("estimators", sensorflow::block<KalmanBlock>(),
                  sensorflow::block<PseudoModelBlock>())
