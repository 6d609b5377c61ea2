// What every live source shares: its parameters, the decoding of lines and binary records into
// samples, the sequence and time columns, the counting of bad input, and handing samples to the
// runtime as they come. A source says only where its bytes come from (read_input).
//
// A live stream is irregular: each sample carries the time it arrived (seconds since the Unix
// epoch) or the time a column gives. It starts at its first sample: start() waits for it (not in
// a dry run), so that the stream's declared start time is that sample's. A sample whose sequence
// number skips ahead means samples were lost; one that comes back behind was reordered or repeated
// and is dropped. Both are counted and reported, never silent.
#pragma once

#include "live_input.hpp"

#include <sensorflow/sdk.hpp>

#include <cstdint>
#include <set>
#include <string>
#include <vector>

namespace sensorflow::live {

class LiveSource : public Block {
public:
    /// Adds the shared parameters to a live source's spec.
    static BlockSpec with_stream_parameters(BlockSpec spec);

    void start(StartContext& ctx) override;
    void process(ProcessContext& ctx) override;
    void finish(FinishContext& ctx) override;

protected:
    /// Opens the input (not in a dry run); ConfigError for what cannot work.
    virtual void open_input(const Parameters& p) = 0;
    /// Waits at most `timeout_ms` for input and decodes whatever came (accept_bytes,
    /// accept_message); false once the input has ended.
    virtual bool read_input(int timeout_ms) = 0;
    /// Extra figures and lines of the source (datagrams, device state).
    virtual void report(FinishContext&) {}

    /// Bytes of a stream (a pipe, a serial line): lines or records may span calls.
    void accept_bytes(std::string_view bytes);
    /// One message (a datagram): complete lines, or whole records; anything else in it is
    /// counted as malformed and the message is dropped.
    void accept_message(std::string_view bytes);
    /// The stream ended: a last line without its newline still counts.
    void end_of_stream();
    /// A line the input ended with a problem the user should see (a device that went away).
    void note(std::string line) { notes_.push_back(std::move(line)); }

    std::string input_name_; ///< for messages: "stdin", "udp 127.0.0.1:9000"
    SampleFormat format_ = SampleFormat::csv;
    std::uint64_t messages_ = 0, malformed_messages_ = 0;

private:
    void accept_line(std::string_view line);
    void accept_record(const char* record);
    void accept_fields(double arrival);
    void bad_input(const std::string& what);

    std::vector<std::string> field_names_;
    int time_column_ = -1, sequence_column_ = -1;
    std::vector<std::size_t> output_columns_; // columns that are output ports, in order
    char delimiter_ = ',';
    bool skip_header_ = false, fail_on_bad_ = false;
    double idle_timeout_s_ = 0.0, last_data_s_ = 0.0;
    std::uint64_t max_samples_ = 0;

    LineSplitter lines_;
    std::string partial_record_;
    std::vector<double> field_values_;
    std::vector<double> queue_; // rows of (outputs..., time)
    std::size_t queue_head_ = 0;
    bool ended_ = false, opened_ = false;
    double last_time_ = -1e300;

    std::uint64_t lines_read_ = 0, samples_ = 0, bad_ = 0, lost_ = 0, reordered_ = 0, repeated_ = 0;
    // The sequence numbers skipped lately, to tell a late sample from a repeated one.
    static constexpr std::size_t max_tracked_missing = 4096;
    std::set<std::uint64_t> missing_sequences_;
    std::uint64_t expected_sequence_ = 0;
    bool have_sequence_ = false;
    std::vector<std::string> first_bad_, notes_;
    std::string failure_; // bad_input = "error": raised once the samples before it are out
};

} // namespace sensorflow::live
