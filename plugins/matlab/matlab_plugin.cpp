#include "mat_source.hpp"

SENSORFLOW_PLUGIN("matlab", sensorflow::block<sensorflow::matlab::MatSource>())
