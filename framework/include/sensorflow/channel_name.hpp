// The name a source gives channel `c` of a `count`-channel stream when its file names none:
// x, y, z for up to three (a 3-axis sensor), c0, c1, ... beyond.
#pragma once

#include <cstddef>
#include <string>

namespace sensorflow {

inline std::string default_channel_name(std::size_t c, std::size_t count) {
    if (count <= 3) return std::string(1, "xyz"[c]);
    std::string name = std::to_string(c);
    name.insert(name.begin(), 'c'); // (no operator+: GCC 12 warns wrongly on "c" + string)
    return name;
}

} // namespace sensorflow
