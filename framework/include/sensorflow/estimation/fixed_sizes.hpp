// Which fixed-size instantiations make_filter() and make_pseudo_model_filter() hold.
//
// SENSORFLOW_ESTIMATION_MAX_FIXED_STATES: the largest state size with its own fixed-size Eigen
// instantiation; larger models run on the dynamic-size code, which computes the same thing with
// matrices allocated once. A build where compile time matters more than speed (the sanitizer
// build of the tests) may lower it, to at least 2 so that both kinds of code are exercised;
// releases keep 8.
//
// Both factories compile every size, used or not, wherever they are defined: see
// separate_compilation.hpp for compiling them once per program.
#pragma once

#ifndef SENSORFLOW_ESTIMATION_MAX_FIXED_STATES
#define SENSORFLOW_ESTIMATION_MAX_FIXED_STATES 8
#endif

namespace sensorflow::estimation {

inline constexpr int max_fixed_states = SENSORFLOW_ESTIMATION_MAX_FIXED_STATES;
static_assert(max_fixed_states >= 2 && max_fixed_states <= 16,
              "SENSORFLOW_ESTIMATION_MAX_FIXED_STATES must be within 2..16");

} // namespace sensorflow::estimation
