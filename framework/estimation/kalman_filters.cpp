// make_filter(): every fixed-size linear filter, compiled once (fixed_sizes.hpp).
#include <sensorflow/estimation/kalman_filter.hpp>
