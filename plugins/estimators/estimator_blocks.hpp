// The estimator blocks' registrations. The plugin's entry point includes only this: each block's
// translation unit alone compiles its filters (all fixed state sizes each), instead of every
// unit that names the block class.
#pragma once

#include <sensorflow/plugin.hpp>

namespace sensorflow::estimators {

BlockRegistration kalman_registration();
BlockRegistration pseudo_model_registration();

} // namespace sensorflow::estimators
