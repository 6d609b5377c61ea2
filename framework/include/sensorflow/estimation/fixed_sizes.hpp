// The largest state size that gets its own fixed-size Eigen instantiation in make_filter() and
// make_pseudo_model_filter(); larger models run on the dynamic-size code, which computes the same
// thing with heap-allocated (once) matrices.
//
// Every fixed size is compiled into each program that builds filters, and those instantiations
// dominate its compile time. A build where compile time matters more than speed (the sanitizer
// build of the tests) may define a lower bound, at least 2 so that both the fixed-size and the
// dynamic-size code are exercised; releases keep 8.
#pragma once

#ifndef SENSORFLOW_ESTIMATION_MAX_FIXED_STATES
#define SENSORFLOW_ESTIMATION_MAX_FIXED_STATES 8
#endif

namespace sensorflow::estimation {

inline constexpr int max_fixed_states = SENSORFLOW_ESTIMATION_MAX_FIXED_STATES;
static_assert(max_fixed_states >= 2 && max_fixed_states <= 16,
              "SENSORFLOW_ESTIMATION_MAX_FIXED_STATES must be within 2..16");

} // namespace sensorflow::estimation
