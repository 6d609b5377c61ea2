#include "estimator_blocks.hpp"

using namespace sensorflow::estimators;

SENSORFLOW_PLUGIN("estimators", kalman_registration(), pseudo_model_registration())
