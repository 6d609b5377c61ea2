// Where the estimation library's heavy non-template code is compiled.
//
// Header-only by default: an out-of-tree plugin includes the headers and links nothing. The
// price is compile time. The filter factories compile every fixed-size filter
// (fixed_sizes.hpp), and the linear algebra instantiates Eigen's eigen solvers and matrix
// exponential, in every translation unit that includes them, used or not. A program with many
// such units defines SENSORFLOW_ESTIMATION_COMPILED_ELSEWHERE in all of them: the headers then
// declare those functions only, and the program links units that define them once. Each such
// unit defines the header's own macro before including it (SENSORFLOW_ESTIMATION_DEFINE_LINALG,
// ..._DEFINE_FILTER_FACTORY, ..._DEFINE_PSEUDO_MODEL_FACTORY). This project's own build does so
// in framework/estimation/ (the target sensorflow::estimation_compiled).
#pragma once

#if defined(SENSORFLOW_ESTIMATION_COMPILED_ELSEWHERE)
#define SENSORFLOW_ESTIMATION_INLINE
#else
#define SENSORFLOW_ESTIMATION_INLINE inline
#endif
