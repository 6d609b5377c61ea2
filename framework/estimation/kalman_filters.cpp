// make_filter(): every fixed-size linear filter (fixed_sizes.hpp), compiled once.
#define SENSORFLOW_ESTIMATION_DEFINE_FILTER_FACTORY
#include <sensorflow/estimation/kalman_filter.hpp>
