// What a block knows about a stream before any sample flows: set by the block that produces it in
// its start(), read by the blocks it feeds in theirs.
#pragma once

#include <cstdint>
#include <optional>
#include <string>

namespace sensorflow {

enum class Timing {
    uniform,  ///< sample i is at start_time_s + i / sample_rate_hz
    irregular ///< every sample carries its own timestamp (ProcessContext::in_time)
};

struct StreamInfo {
    std::string name; ///< what the stream is, e.g. "gyro_z"
    /// The channel's short name within a multichannel stream ("x"); empty for a scalar stream.
    std::string channel;
    std::string unit;            ///< e.g. "deg/s", "degC"; empty when unknown or dimensionless
    double sample_rate_hz = 0.0; ///< exact for uniform streams, nominal for irregular ones
    Timing timing = Timing::uniform;
    double start_time_s = 0.0;           ///< time of the first sample
    std::optional<std::uint64_t> length; ///< number of samples, when the producer knows it

    bool is_uniform() const { return timing == Timing::uniform; }
    double sample_period_s() const { return 1.0 / sample_rate_hz; }
};

} // namespace sensorflow
