// How long samples take through a graph: from the moment a source handed them to the runtime to
// the moment each block has processed them. Marks (stream position, arrival time) travel with the
// data from buffer to buffer, so a block's latency counts everything upstream of it; a sink's is
// the graph's end to end. Kept as histograms of 1 % resolution, so a run of any length takes
// constant memory.
#pragma once

#include <chrono>
#include <cstdint>
#include <deque>
#include <optional>
#include <string>
#include <vector>

namespace sensorflow::runtime {

struct LatencyReport {
    std::string block;
    std::uint64_t calls = 0; ///< process() calls that had data
    double p50_us = 0, p99_us = 0, max_us = 0;
};

class LatencyHistogram {
public:
    void add(double microseconds);
    std::uint64_t count() const { return count_; }
    /// The value below which a fraction q of the samples lie (within 1 %).
    double quantile(double q) const;
    double max() const { return max_; }

private:
    std::vector<std::uint64_t> buckets_;
    std::uint64_t count_ = 0;
    double max_ = 0;
};

class LatencyTracker {
public:
    using Clock = std::chrono::steady_clock;

    void enable(std::size_t buffers, std::size_t blocks);
    bool enabled() const { return !marks_.empty(); }

    /// Samples from `position` on in `buffer` arrived at `when`.
    void stamp(std::size_t buffer, std::uint64_t position, Clock::time_point when);
    /// When the sample at `position` of `buffer` arrived (nothing if no mark covers it).
    std::optional<Clock::time_point> arrival(std::size_t buffer, std::uint64_t position) const;
    /// Marks before `position` are no longer needed by any reader of `buffer`.
    void trim(std::size_t buffer, std::uint64_t position);
    void record(std::size_t block, Clock::time_point arrived, Clock::time_point done);

    std::vector<LatencyReport> reports(const std::vector<std::string>& block_names) const;

private:
    struct Mark {
        std::uint64_t position;
        Clock::time_point when;
    };
    std::vector<std::deque<Mark>> marks_;
    std::vector<LatencyHistogram> blocks_;
};

} // namespace sensorflow::runtime
