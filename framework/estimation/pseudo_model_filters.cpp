// make_pseudo_model_filter(): every fixed-size pseudo-model EKF (fixed_sizes.hpp), compiled once.
#define SENSORFLOW_ESTIMATION_DEFINE_PSEUDO_MODEL_FACTORY
#include <sensorflow/estimation/pseudo_model_ekf.hpp>
