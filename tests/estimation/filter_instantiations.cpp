// The nine filter sizes, compiled once for the whole test program instead of once per test file
// (see make_filter's note in kalman_filter.hpp).
#define SENSORFLOW_ESTIMATION_DEFINE_FILTERS
#include <sensorflow/estimation/kalman_filter.hpp>
