// What a sample-by-sample block computes, stated so that the runtime can fuse a chain of such
// blocks into one pass over memory. A chain of five trivial blocks otherwise costs five passes
// (and five buffers in cache) for work that fits in registers.
//
// The contract: a block that returns a step from Block::elementwise_step() promises that its
// process() computes exactly that step, operation for operation in the order written below, on
// every sample, so that the fused pass gives bit-identical results. The block must be aligned,
// 1:1, on_missing = propagate, with one output the step writes (any further output must be
// left unconnected for the runtime to fuse it). Every step maps NaN to NaN, which is what lets
// the runtime check for missing samples once, at the end of a fused chain.
#pragma once

#include <cstddef>
#include <cstdint>
#include <utility>
#include <vector>

namespace sensorflow {

struct ElementwiseStep {
    enum class Kind {
        scale,      ///< out = a * in
        shift,      ///< out = in + a
        affine,     ///< out = a * in + b
        polynomial, ///< x = in - a; y = 0; y = y * x + c_i for i from the last down to 0
        clamp,      ///< out = in < a ? a : (in > b ? b : in); `clamped` counts in < a or in > b
        add,        ///< out = in(0) + in(1)
        subtract,   ///< out = in(0) - in(1)
        multiply,   ///< out = in(0) * in(1)
    };
    Kind kind = Kind::scale;
    double a = 0.0, b = 0.0;
    std::vector<double> coefficients; ///< polynomial: c_0, c_1, ...
    /// clamp: where the fused pass adds the samples it clamped, which the block reports.
    std::uint64_t* clamped = nullptr;

    /// Two-input steps (add, subtract, multiply) read in(0) and in(1); the others in(0).
    bool binary() const {
        return kind == Kind::add || kind == Kind::subtract || kind == Kind::multiply;
    }

    static ElementwiseStep of(Kind kind, double a = 0.0, double b = 0.0) {
        ElementwiseStep s;
        s.kind = kind;
        s.a = a;
        s.b = b;
        return s;
    }
    static ElementwiseStep polynomial_of(std::vector<double> coefficients, double centre) {
        ElementwiseStep s = of(Kind::polynomial, centre);
        s.coefficients = std::move(coefficients);
        return s;
    }
    static ElementwiseStep clamp_of(double lo, double hi, std::uint64_t* clamped) {
        ElementwiseStep s = of(Kind::clamp, lo, hi);
        s.clamped = clamped;
        return s;
    }
};

} // namespace sensorflow
