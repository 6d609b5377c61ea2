// Everything of the estimation library in one include: structural state-space models, their
// discretization, the linear Kalman filter and RTS smoother, the EKF, the pseudo-model EKF, the
// model-file syntax and a simulator.
#pragma once

#include "sensorflow/estimation/autodiff_jacobian.hpp"
#include "sensorflow/estimation/extended_kalman_filter.hpp"
#include "sensorflow/estimation/kalman_filter.hpp"
#include "sensorflow/estimation/model.hpp"
#include "sensorflow/estimation/model_toml.hpp"
#include "sensorflow/estimation/pseudo_model_ekf.hpp"
#include "sensorflow/estimation/rts_smoother.hpp"
#include "sensorflow/estimation/simulator.hpp"
