// Blocks that exercise the executor's less common paths: decimation, interpolation, output
// emitted only after the end of input, and independent inputs.
#include <sensorflow/sdk.hpp>

#include <algorithm>
#include <vector>

namespace {

using namespace sensorflow;

/// Keeps samples 0, D, 2D, ... (decimation without filtering).
class KeepEvery final : public Block {
public:
    static BlockSpec spec() {
        return BlockSpec("keep_every", "keeps every factor-th sample")
            .input("in", "x")
            .output("out", "x[0], x[D], ...")
            .param(ParamSpec::integer("factor", "D").default_to(3).at_least(1))
            .rate_changing();
    }
    void start(StartContext& ctx) override {
        d_ = static_cast<std::uint32_t>(ctx.params().integer("factor"));
        ctx.set_rate_change({1, d_});
    }
    void process(ProcessContext& ctx) override {
        std::size_t j = 0;
        const auto in = ctx.in(0);
        for (std::size_t i = 0; i < in.size(); ++i)
            if ((ctx.in_position(0) + i) % d_ == 0) ctx.out(0)[j++] = in[i];
        if (j != ctx.out(0).size()) throw Error("runtime sized the output wrongly");
    }

private:
    std::uint32_t d_ = 1;
};

/// Repeats each sample U times.
class Repeat final : public Block {
public:
    static BlockSpec spec() {
        return BlockSpec("repeat", "repeats every sample")
            .input("in", "x")
            .output("out", "x, x, ...")
            .param(ParamSpec::integer("factor", "U").default_to(2).at_least(1))
            .rate_changing();
    }
    void start(StartContext& ctx) override {
        u_ = static_cast<std::uint32_t>(ctx.params().integer("factor"));
        ctx.set_rate_change({u_, 1});
    }
    void process(ProcessContext& ctx) override {
        const auto in = ctx.in(0);
        for (std::size_t i = 0; i < in.size(); ++i)
            for (std::uint32_t k = 0; k < u_; ++k) ctx.out(0)[i * u_ + k] = in[i];
    }

private:
    std::uint32_t u_ = 1;
};

/// Emits its whole input reversed, after the input has ended (a stand-in for whole-record
/// blocks such as smoothers). Holds the record in memory: a test block only.
class Reverse final : public Block {
public:
    static BlockSpec spec() {
        return BlockSpec("reverse", "the whole input, reversed, after the end")
            .input("in", "x")
            .output("out", "x reversed")
            .variable_production();
    }
    void start(StartContext&) override {}
    // On an irregular stream the samples keep their times in order (only the values reverse).
    void process(ProcessContext& ctx) override {
        for (double v : ctx.in(0)) kept_.push_back(v);
        for (double t : ctx.in_time(0)) times_.push_back(t);
        if (!ctx.end_of_input()) return;
        const std::size_t n = std::min(ctx.out(0).size(), kept_.size());
        for (std::size_t i = 0; i < n; ++i) {
            ctx.out(0)[i] = kept_.back();
            kept_.pop_back();
            if (!ctx.out_time(0).empty()) ctx.out_time(0)[i] = times_[emitted_ + i];
        }
        emitted_ += n;
        ctx.produce(0, n);
        if (kept_.empty()) ctx.finish_stream();
    }

private:
    std::vector<double> kept_, times_;
    std::size_t emitted_ = 0;
};

/// Interleaves its two inputs independently: a, b, a, b... as long as both have data.
class Zip final : public Block {
public:
    static BlockSpec spec() {
        return BlockSpec("zip", "a0, b0, a1, b1, ...")
            .input("a", "x")
            .input("b", "y")
            .output("out", "interleaved")
            .independent_inputs();
    }
    void start(StartContext&) override {}
    void process(ProcessContext& ctx) override {
        const std::size_t n = std::min({ctx.in(0).size(), ctx.in(1).size(), ctx.out(0).size() / 2});
        for (std::size_t i = 0; i < n; ++i) {
            ctx.out(0)[2 * i] = ctx.in(0)[i];
            ctx.out(0)[2 * i + 1] = ctx.in(1)[i];
        }
        ctx.consume(0, n);
        ctx.consume(1, n);
        ctx.produce(0, 2 * n);
        // Ends when an input has ended with nothing left, not when the output was short of room.
        if ((ctx.in_ended(0) && ctx.in(0).size() == n) ||
            (ctx.in_ended(1) && ctx.in(1).size() == n))
            ctx.finish_stream();
    }
};

/// A source that never ends and never produces: the executor must stop it, not hang.
class Stuck final : public Block {
public:
    static BlockSpec spec() {
        return BlockSpec("stuck", "produces nothing, forever")
            .output("out", "nothing")
            .variable_production();
    }
    void start(StartContext& ctx) override { ctx.output(0).sample_rate_hz = 1.0; }
    void process(ProcessContext&) override {}
};

/// A sink whose input port requires degrees Celsius, for the planner's unit check on edges.
class CelsiusSink final : public Block {
public:
    static BlockSpec spec() {
        return BlockSpec("celsius_sink", "accepts only degC").input("temperature", "T", "degC");
    }
    void start(StartContext&) override {}
    void process(ProcessContext&) override {}
};

/// A fixed-ratio block that writes only the first half of its output: debug builds must catch it.
class HalfWriter final : public Block {
public:
    static BlockSpec spec() {
        return BlockSpec("half_writer", "writes half of what it owes")
            .input("in", "x")
            .output("out", "half of x, then garbage");
    }
    void start(StartContext&) override {}
    void process(ProcessContext& ctx) override {
        for (std::size_t i = 0; i < ctx.in(0).size() / 2; ++i) ctx.out(0)[i] = ctx.in(0)[i];
    }
};

/// Passes its input on and claims it has no missing sample: debug builds must catch the lie.
class NoMissingClaim final : public Block {
public:
    static BlockSpec spec() {
        return BlockSpec("no_missing_claim", "says its output has no missing sample")
            .on_missing(MissingPolicy::propagate, "passes missing samples on")
            .input("in", "x")
            .output("out", "x");
    }
    void start(StartContext&) override {}
    void process(ProcessContext& ctx) override {
        std::copy(ctx.in(0).begin(), ctx.in(0).end(), ctx.out(0).begin());
        ctx.output_has_no_missing(0);
    }
};

} // namespace

SENSORFLOW_PLUGIN("executor_probes", sensorflow::block<CelsiusSink>(),
                  sensorflow::block<KeepEvery>(), sensorflow::block<Repeat>(),
                  sensorflow::block<Reverse>(), sensorflow::block<Zip>(),
                  sensorflow::block<Stuck>(), sensorflow::block<HalfWriter>(),
                  sensorflow::block<NoMissingClaim>())
