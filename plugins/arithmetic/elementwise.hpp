// Blocks that combine aligned inputs sample by sample. Each is a tiny loop the compiler
// vectorizes; the block's state is copied to locals for the loop.
#pragma once

#include <sensorflow/sdk.hpp>

namespace sensorflow::arithmetic {

inline std::string unit_of_pair(const StartContext& ctx, const char* block, bool must_match) {
    const std::string& a = ctx.input(0).unit;
    const std::string& b = ctx.input(1).unit;
    if (must_match && !a.empty() && !b.empty() && a != b)
        throw ConfigError(std::string("unit mismatch: ") + block + " of " + a + " and " + b,
                          ctx.params().block_location(),
                          "convert one input with a unit_convert block first");
    return a.empty() ? b : a;
}

class Gain final : public Block {
public:
    static BlockSpec spec() {
        return BlockSpec("gain", "Multiplies the signal by a constant factor: out = k in.")
            .on_missing(MissingPolicy::propagate, "output missing exactly where the input is")
            .input("in", "signal")
            .output("out", "k times the signal")
            .param(ParamSpec::real("k", "the factor").default_to(1.0))
            .param(ParamSpec::string("unit", "unit of the output (default: the input's)"));
    }
    void start(StartContext& ctx) override {
        k_ = ctx.params().real("k");
        if (ctx.params().has("unit")) ctx.output(0).unit = ctx.params().string("unit");
    }
    void process(ProcessContext& ctx) override {
        const auto in = ctx.in(0);
        const auto out = ctx.out(0);
        const double k = k_;
        for (std::size_t i = 0; i < in.size(); ++i) out[i] = k * in[i];
    }
    std::optional<ElementwiseStep> elementwise_step() const override {
        return ElementwiseStep::of(ElementwiseStep::Kind::scale, k_);
    }

private:
    double k_ = 1.0;
};

class Offset final : public Block {
public:
    static BlockSpec spec() {
        return BlockSpec("offset", "Adds a constant: out = in + c.")
            .on_missing(MissingPolicy::propagate, "output missing exactly where the input is")
            .input("in", "signal")
            .output("out", "signal plus c")
            .param(ParamSpec::real("c", "the constant, in the signal's unit").default_to(0.0));
    }
    void start(StartContext& ctx) override { c_ = ctx.params().real("c"); }
    void process(ProcessContext& ctx) override {
        const auto in = ctx.in(0);
        const auto out = ctx.out(0);
        const double c = c_;
        for (std::size_t i = 0; i < in.size(); ++i) out[i] = in[i] + c;
    }
    std::optional<ElementwiseStep> elementwise_step() const override {
        return ElementwiseStep::of(ElementwiseStep::Kind::shift, c_);
    }

private:
    double c_ = 0.0;
};

/// add, subtract, multiply: out = op(a, b) on two aligned inputs of one sample rate.
template <class Op>
class Binary final : public Block {
public:
    static BlockSpec spec() {
        return BlockSpec(Op::type, Op::doc)
            .on_missing(MissingPolicy::propagate, "output missing where either input is")
            .input("a", "first operand")
            .input("b", "second operand")
            .output("out", Op::result);
    }
    void start(StartContext& ctx) override { ctx.output(0).unit = Op::unit(ctx); }
    void process(ProcessContext& ctx) override {
        const auto a = ctx.in(0), b = ctx.in(1);
        const auto out = ctx.out(0);
        for (std::size_t i = 0; i < a.size(); ++i) out[i] = Op::apply(a[i], b[i]);
    }
    std::optional<ElementwiseStep> elementwise_step() const override {
        return ElementwiseStep::of(Op::step);
    }
};

struct AddOp {
    static constexpr ElementwiseStep::Kind step = ElementwiseStep::Kind::add;
    static constexpr const char* type = "add";
    static constexpr const char* doc = "Adds two streams: out = a + b.";
    static constexpr const char* result = "a + b";
    static double apply(double a, double b) { return a + b; }
    static std::string unit(const StartContext& ctx) { return unit_of_pair(ctx, "sum", true); }
};
struct SubtractOp {
    static constexpr ElementwiseStep::Kind step = ElementwiseStep::Kind::subtract;
    static constexpr const char* type = "subtract";
    static constexpr const char* doc = "Subtracts two streams: out = a - b.";
    static constexpr const char* result = "a - b";
    static double apply(double a, double b) { return a - b; }
    static std::string unit(const StartContext& ctx) {
        return unit_of_pair(ctx, "difference", true);
    }
};
struct MultiplyOp {
    static constexpr ElementwiseStep::Kind step = ElementwiseStep::Kind::multiply;
    static constexpr const char* type = "multiply";
    static constexpr const char* doc = "Multiplies two streams: out = a b.";
    static constexpr const char* result = "a b";
    static double apply(double a, double b) { return a * b; }
    static std::string unit(const StartContext& ctx) {
        const std::string& a = ctx.input(0).unit;
        const std::string& b = ctx.input(1).unit;
        if (a.empty() || b.empty()) return a.empty() ? b : a;
        return a + "*" + b;
    }
};

} // namespace sensorflow::arithmetic
