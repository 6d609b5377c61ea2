// `norm`: the Euclidean length of each sample's vector (|a| of an accelerometer, |m| of a
// magnetometer): the figure calibrations are judged by.
#pragma once

#include <sensorflow/sdk.hpp>

#include <cmath>

namespace sensorflow::channels {

class Norm final : public Block {
public:
    static BlockSpec spec() {
        return BlockSpec("norm", "The Euclidean norm of a multichannel stream, sample by sample: "
                                 "sqrt(x^2 + y^2 + ...).")
            .on_missing(MissingPolicy::propagate, "output missing where any channel is")
            .vector_input("in", "a stream of any number of channels", any_channels)
            .output("out", "the norm, in the channels' unit");
    }
    void start(StartContext& ctx) override {
        const std::size_t channels = ctx.input_channels(0);
        for (std::size_t c = 1; c < channels; ++c)
            if (ctx.input(0, c).unit != ctx.input(0).unit)
                throw ConfigError("the channels carry different units (" + ctx.input(0).unit +
                                      ", " + ctx.input(0, c).unit + "): their norm has none",
                                  ctx.params().block_location(),
                                  "convert the channels to one unit first");
        ctx.output(0).channel.clear();
        ctx.output(0).name = ctx.input(0).name + " norm";
    }
    void process(ProcessContext& ctx) override {
        const auto out = ctx.out(0);
        const std::size_t channels = ctx.in_channels(0);
        std::fill(out.begin(), out.end(), 0.0);
        for (std::size_t c = 0; c < channels; ++c) {
            const auto in = ctx.in(0, c);
            for (std::size_t i = 0; i < in.size(); ++i) out[i] += in[i] * in[i];
        }
        for (double& v : out) v = std::sqrt(v);
    }
};

} // namespace sensorflow::channels
