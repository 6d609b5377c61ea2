// `merge`: aligned one-channel streams as the channels of one stream (three axes as a vector).
#pragma once

#include <sensorflow/sdk.hpp>

#include <algorithm>

namespace sensorflow::channels {

class Merge final : public Block {
public:
    static BlockSpec spec() {
        return BlockSpec("merge", "Makes one multichannel stream of aligned one-channel streams, "
                                  "a channel per input, named after the input ports.")
            .on_missing(MissingPolicy::propagate, "channels are passed on as they are")
            .inputs_named_by("channels", "one channel of the merged stream")
            .vector_output("out", "the merged stream", any_channels)
            .param(ParamSpec::strings("channels", "channel (and input port) names, in order, "
                                                  "e.g. [\"x\", \"y\", \"z\"]")
                       .require())
            .param(ParamSpec::string("unit", "unit of every channel (default: the inputs')"));
    }
    void start(StartContext& ctx) override {
        const Parameters& p = ctx.params();
        const std::vector<std::string> names = p.strings("channels");
        if (names.size() < 2)
            p.fail("channels", "a merged stream has at least two channels",
                   "to rename a stream, connect it directly");
        ctx.set_output_channels(0, names.size());
        for (std::size_t c = 0; c < names.size(); ++c) {
            StreamInfo& s = ctx.output(0, c);
            s = ctx.input(c);
            s.channel = names[c];
            if (p.has("unit")) s.unit = p.string("unit");
        }
    }
    void process(ProcessContext& ctx) override {
        for (std::size_t c = 0; c < ctx.out_channels(0); ++c) {
            const auto in = ctx.in(c);
            std::copy(in.begin(), in.end(), ctx.out(0, c).begin());
        }
    }
};

} // namespace sensorflow::channels
