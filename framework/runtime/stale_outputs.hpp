// Hidden temporaries (`.sensorflow-PID-...`) that a killed run left beside its outputs: found
// and removed before the next run that writes to the same folders, and reported.
#pragma once

#include "runtime/plan.hpp"

#include <string>
#include <vector>

namespace sensorflow::runtime {

/// Removes the temporaries of processes that no longer run from every folder the plan's outputs
/// go to; one line per folder that had any. A live process's temporaries are left alone.
std::vector<std::string> remove_stale_temporaries(const Plan& plan);

} // namespace sensorflow::runtime
