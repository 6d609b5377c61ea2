// The estimation library's dense linear algebra (linalg.hpp), compiled once.
#define SENSORFLOW_ESTIMATION_DEFINE_LINALG
#include <sensorflow/estimation/linalg.hpp>
