// The runtime names a block applied per channel, and each channel of a multichannel port, with
// the channel as a suffix: "lp[x]", "in[y]". What stands before and inside the brackets.
#pragma once

#include <string>
#include <utility>

namespace sensorflow::runtime {

/// "name[c]" -> {"name", "c"}; a name without a channel suffix -> {name, ""}.
inline std::pair<std::string, std::string> split_channel(const std::string& name) {
    const std::size_t open = name.rfind('[');
    if (name.empty() || name.back() != ']' || open == std::string::npos) return {name, ""};
    return {name.substr(0, open), name.substr(open + 1, name.size() - open - 2)};
}

inline std::string without_channel(const std::string& name) {
    return split_channel(name).first;
}

} // namespace sensorflow::runtime
