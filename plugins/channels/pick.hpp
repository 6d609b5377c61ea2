// `pick`: some channels of a multichannel stream, in a chosen order (one: a scalar stream).
#pragma once

#include "channel_names.hpp"

#include <algorithm>

namespace sensorflow::channels {

class Pick final : public Block {
public:
    static BlockSpec spec() {
        return BlockSpec("pick", "Takes some channels of a multichannel stream, in the order "
                                 "given (one channel gives a one-channel stream).")
            .on_missing(MissingPolicy::propagate, "channels are passed on as they are")
            .vector_input("in", "a stream of any number of channels", any_channels)
            .vector_output("out", "the chosen channels", any_channels)
            .param(ParamSpec::any("channels",
                                  "the channels: names (\"x\") or indices from 0, a list or one")
                       .require());
    }
    void start(StartContext& ctx) override {
        const Value& v = ctx.params().value("channels");
        if (v.is_array()) {
            if (v.as_array().empty())
                ctx.params().fail("channels", "names no channel",
                                  "e.g. channels = [\"x\", \"y\"] (the stream has " +
                                      channel_list(ctx, 0) + ")");
            for (const Value& c : v.as_array()) chosen_.push_back(find_channel(ctx, 0, c));
        } else {
            chosen_.push_back(find_channel(ctx, 0, v));
        }
        ctx.set_output_channels(0, chosen_.size());
        for (std::size_t c = 0; c < chosen_.size(); ++c) {
            ctx.output(0, c) = ctx.input(0, chosen_[c]);
            if (chosen_.size() == 1) ctx.output(0, c).channel.clear();
        }
    }
    void process(ProcessContext& ctx) override {
        for (std::size_t c = 0; c < chosen_.size(); ++c) {
            const auto in = ctx.in(0, chosen_[c]);
            std::copy(in.begin(), in.end(), ctx.out(0, c).begin());
        }
    }

private:
    std::vector<std::size_t> chosen_;
};

} // namespace sensorflow::channels
