// make_pseudo_model_filter(): every fixed-size pseudo-model EKF, compiled once (fixed_sizes.hpp).
#include <sensorflow/estimation/pseudo_model_ekf.hpp>
