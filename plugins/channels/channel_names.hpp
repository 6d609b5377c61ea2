// Finding a stream's channel by what a graph file calls it: its name ("x") or its index (0).
#pragma once

#include <sensorflow/sdk.hpp>

#include <optional>

namespace sensorflow::channels {

inline std::string channel_list(const StartContext& ctx, std::size_t port) {
    std::string list;
    for (std::size_t c = 0; c < ctx.input_channels(port); ++c) {
        const std::string& name = ctx.input(port, c).channel;
        list += (list.empty() ? "" : ", ") + (name.empty() ? std::to_string(c) : name);
    }
    return list;
}

/// The index of the channel `which` names (a name or an index from 0); ConfigError otherwise.
inline std::size_t find_channel(const StartContext& ctx, std::size_t port, const Value& which) {
    const std::size_t count = ctx.input_channels(port);
    if (which.is_integer()) {
        if (which.as_integer() >= 0 && static_cast<std::size_t>(which.as_integer()) < count)
            return static_cast<std::size_t>(which.as_integer());
        throw ConfigError("channel " + which.to_toml() + " does not exist: the stream has " +
                              std::to_string(count) + " (" + channel_list(ctx, port) + ")",
                          which.where(), "channels are numbered from 0");
    }
    if (which.is_string()) {
        for (std::size_t c = 0; c < count; ++c)
            if (ctx.input(port, c).channel == which.as_string()) return c;
        throw ConfigError("the stream has no channel '" + which.as_string() + "'", which.where(),
                          "its channels are " + channel_list(ctx, port));
    }
    throw ConfigError("a channel is a name or an index, not " + which.to_toml(), which.where());
}

} // namespace sensorflow::channels
