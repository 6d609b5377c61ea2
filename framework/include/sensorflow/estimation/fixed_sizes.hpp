// Which fixed-size instantiations make_filter() and make_pseudo_model_filter() hold, and where
// they are compiled.
//
// SENSORFLOW_ESTIMATION_MAX_FIXED_STATES: the largest state size with its own fixed-size Eigen
// instantiation; larger models run on the dynamic-size code, which computes the same thing with
// matrices allocated once. A build where compile time matters more than speed (the sanitizer
// build of the tests) may lower it, to at least 2 so that both kinds of code are exercised;
// releases keep 8.
//
// The instantiations dominate the compile time of any translation unit that includes the
// filters' headers: both factories are inline, so each such unit compiles every size, used or
// not. A program with many such units defines SENSORFLOW_ESTIMATION_FILTERS_ELSEWHERE in all of
// them, which leaves the factories declared only, and compiles them once in units that also
// define SENSORFLOW_ESTIMATION_DEFINE_FILTERS (this project's own build does so, in
// framework/estimation/). An out-of-tree plugin needs neither.
#pragma once

#if defined(SENSORFLOW_ESTIMATION_FILTERS_ELSEWHERE) &&                                            \
    !defined(SENSORFLOW_ESTIMATION_DEFINE_FILTERS)
#define SENSORFLOW_ESTIMATION_DECLARE_FILTERS_ONLY 1
#endif
#if defined(SENSORFLOW_ESTIMATION_FILTERS_ELSEWHERE)
#define SENSORFLOW_ESTIMATION_FILTER_FACTORY
#else
#define SENSORFLOW_ESTIMATION_FILTER_FACTORY inline
#endif

#ifndef SENSORFLOW_ESTIMATION_MAX_FIXED_STATES
#define SENSORFLOW_ESTIMATION_MAX_FIXED_STATES 8
#endif

namespace sensorflow::estimation {

inline constexpr int max_fixed_states = SENSORFLOW_ESTIMATION_MAX_FIXED_STATES;
static_assert(max_fixed_states >= 2 && max_fixed_states <= 16,
              "SENSORFLOW_ESTIMATION_MAX_FIXED_STATES must be within 2..16");

} // namespace sensorflow::estimation
