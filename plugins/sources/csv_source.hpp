// `csv_source`: columns of a delimited text file as streams, read in bounded memory.
// With a time column the streams are irregular and carry each row's timestamp; without one
// they are uniform at sample_rate_hz. Several files (`paths`) are one recording read in turn,
// each after a missing sample that marks the seam (so windows, filters and gaps restart there);
// a calibration fitted on several recordings at once reads them this way.
#pragma once

#include "csv_reader.hpp"
#include "time_faults.hpp"

#include <sensorflow/sdk.hpp>

#include <memory>
#include <optional>

namespace sensorflow::sources {

class CsvSource final : public Block {
public:
    static BlockSpec spec();
    void start(StartContext& ctx) override;
    void process(ProcessContext& ctx) override;
    void finish(FinishContext& ctx) override;

    static std::vector<std::string> channel_names(const std::vector<std::string>& columns);

private:
    void open();
    bool open_next_file();
    std::span<double> out(ProcessContext& ctx, std::size_t column) const {
        return ctx.out(channel_of_[column].first, channel_of_[column].second);
    }
    void process_timed(ProcessContext& ctx);

    std::vector<std::filesystem::path> paths_;
    std::size_t file_ = 0;      // of paths_, the one being read
    bool seam_pending_ = false; // without a time column: the seam's missing sample is still due
    std::uint64_t skipped_in_earlier_files_ = 0; // rows skipped (missing = skip_row) before file_
    CsvFormat format_;
    std::vector<std::string> columns_;                            // the time column last
    std::vector<std::pair<std::size_t, std::size_t>> channel_of_; // column -> port, channel
    bool has_time_ = false;
    double time_scale_ = 1.0;
    std::unique_ptr<CsvReader> reader_;
    std::vector<double*> targets_;
    // With a time column: rows are read into scratch columns (the time last), then emitted as
    // the time-fault filter accepts them.
    std::optional<TimeFaultFilter> faults_;
    std::vector<double> scratch_; // column c of a batch at [c * scratch_chunk_, ...)
    std::size_t scratch_chunk_ = 0;
    static constexpr std::size_t probe_rows = 1024; // read in start() for the nominal rate
    std::size_t preread_ = 0;                       // of them, not yet offered
    bool preread_short_ = false;                    // the file ended within them
    std::vector<double> held_values_;               // the row the filter holds back, if any
    std::vector<double> queue_; // rows (values, then time) waiting for output room
    std::size_t queue_head_ = 0;
    std::uint64_t next_row_ = 0;
    bool at_end_ = false;
    std::vector<std::uint64_t> lines_; // file line of each row read, for time errors
};

} // namespace sensorflow::sources
