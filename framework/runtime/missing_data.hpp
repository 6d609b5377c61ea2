// The runtime's side of the missing-data contract (sensorflow/missing.hpp): the `on_missing`
// parameter every block with inputs gets, the per-stream count of missing samples and gaps, and
// the report a run prints of what each block met.
#pragma once

#include <sensorflow/block.hpp>

#include <cstdint>
#include <span>
#include <string>
#include <vector>

namespace sensorflow::runtime {

/// Adds `on_missing` to the spec of a block with inputs: its declared policy by default, or the
/// runtime's "hold" and "fail".
void add_missing_data_parameter(BlockSpec& spec);

/// The policy a planned block runs with (its `on_missing` parameter).
MissingPolicy chosen_missing_policy(const BlockSpec& spec, const Parameters& params);

/// One line saying what a policy does, for plans and reports: the block's own sentence for its
/// declared policy, the runtime's for hold and fail.
std::string missing_policy_text(const BlockSpec& spec, MissingPolicy chosen);

/// A sample time in messages: ten significant digits, enough for any recording, without the
/// last bits of binary rounding ("199.99", not "199.98999999999998").
std::string time_text(double t);

/// Where a gap starts: the sample's index in its stream and its time.
struct StreamPoint {
    std::uint64_t index = 0;
    double time_s = 0.0;
};

/// One run of missing samples: where it starts and how many.
struct Gap {
    StreamPoint start;
    std::uint64_t samples = 0;
};

/// Missing samples of one stream, counted as they are produced, in bounded memory. Time gaps
/// (a timestamp step longer than twice the nominal period on an irregular stream) are counted
/// beside them: they are samples the source never delivered.
class GapTracker {
public:
    /// `info` is the stream's metadata, used for the time of samples of a uniform stream.
    explicit GapTracker(const StreamInfo& info);

    /// Samples [first, first + data.size()) of the stream; `time` is empty for uniform streams.
    void scan(std::span<const double> data, std::span<const double> time, std::uint64_t first);
    /// As scan() for samples known to be valid (whoever wrote them checked): only the times.
    void scan_valid(std::span<const double> time, std::uint64_t first);
    /// The time of sample `index` of the stream, which is time[i] of a span on irregular streams.
    double time_of(std::span<const double> time, std::size_t i, std::uint64_t index) const;
    /// Closes a gap still open at the end of the stream.
    void finish();

    std::uint64_t missing() const { return missing_; }
    /// A gap is open: the last sample scanned was missing.
    bool open() const { return run_ > 0; }
    std::uint64_t gaps() const { return gaps_ + (run_ > 0 ? 1 : 0); }
    std::uint64_t longest() const { return std::max(longest_, run_); }
    StreamPoint longest_at() const { return run_ > longest_ ? run_start_ : longest_start_; }
    /// The first `listed_gaps` gaps, in order (finish() closes the last one).
    const std::vector<Gap>& listed() const { return listed_; }
    static constexpr std::size_t listed_gaps = 10;
    StreamPoint first_at() const { return first_; }
    std::uint64_t time_gaps() const { return time_gaps_; }
    double longest_time_gap_s() const { return longest_time_gap_; }
    StreamPoint longest_time_gap_at() const { return longest_time_gap_start_; }

private:
    void scan_values(std::span<const double> data, std::span<const double> time,
                     std::uint64_t first);
    void scan_times(std::span<const double> time, std::uint64_t first);

    double start_time_s_ = 0.0, rate_hz_ = 1.0;
    bool timed_ = false;
    std::uint64_t missing_ = 0, gaps_ = 0, longest_ = 0, run_ = 0;
    StreamPoint first_, longest_start_, run_start_;
    std::vector<Gap> listed_;
    std::uint64_t time_gaps_ = 0;
    double longest_time_gap_ = 0.0, last_time_ = 0.0;
    bool have_last_time_ = false;
    StreamPoint longest_time_gap_start_;
};

/// What one block input met: the stream it reads, the counts, and what the block did.
struct MissingDataReport {
    std::string block, type, port, stream; ///< stream: "producer.port"
    std::string policy;                    ///< policy name
    std::string policy_text;               ///< what was done
    std::uint64_t missing = 0, gaps = 0, longest = 0;
    StreamPoint first, longest_at;
    std::uint64_t time_gaps = 0;
    double longest_time_gap_s = 0.0;
    StreamPoint longest_time_gap_at;
    std::vector<Gap> listed; ///< the first GapTracker::listed_gaps gaps

    /// The figures that go into run output and batch summaries (port-qualified names).
    std::vector<Figure> figures() const;
    /// Human-readable lines (first the counts and places, then what was done).
    std::vector<std::string> lines() const;
};

/// The report's text for a run: a heading, then each report's lines. The channels of one
/// multichannel input (or of one block applied per channel) that met the same missing samples
/// are told once, as `in[x,y,z]`; their figures stay per channel.
std::vector<std::string> missing_data_text(const std::vector<MissingDataReport>& reports);

} // namespace sensorflow::runtime
