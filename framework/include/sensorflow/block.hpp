// The block interface. A block is its algorithm: start() reads parameters and input stream
// metadata and declares its outputs; process() works on spans of samples; finish() runs once at
// the end of the stream. The runtime owns every buffer and calls a graph's blocks one at a time,
// in topological order, so a block needs no locking and no scheduler knowledge.
#pragma once

#include "sensorflow/elementwise_step.hpp"
#include "sensorflow/errors.hpp"
#include "sensorflow/output_file.hpp"
#include "sensorflow/params.hpp"
#include "sensorflow/spec.hpp"
#include "sensorflow/stream.hpp"

#include <complex>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <optional>
#include <span>
#include <string>
#include <vector>

namespace sensorflow {

namespace runtime {
class ContextAccess; // the executor's key to the contexts' fields
}

/// Integer rate change of a block's outputs relative to its inputs.
struct RateChange {
    std::uint32_t interpolation = 1;
    std::uint32_t decimation = 1;
};

/// A figure a block reports for summaries (batch tables, metrics): name, value, unit.
struct Figure {
    std::string name;
    double value = 0.0;
    std::string unit;
};

/// Given to start(). Outputs start as a copy of the first connected input's stream (sources: empty,
/// they must set at least the sample rate).
class StartContext {
public:
    const Parameters& params() const { return *params_; }
    const std::string& instance_name() const { return instance_name_; }

    std::size_t input_count() const { return inputs_.size(); }
    bool input_connected(std::size_t port) const { return connected_[port]; }
    /// The input's stream (its first channel's, for a multichannel input).
    const StreamInfo& input(std::size_t port) const { return inputs_[port].front(); }
    /// Channels the input carries (0 when unconnected); only vector ports see more than one.
    std::size_t input_channels(std::size_t port) const {
        return connected_[port] ? inputs_[port].size() : 0;
    }
    const StreamInfo& input(std::size_t port, std::size_t channel) const {
        return inputs_[port][channel];
    }

    std::size_t output_count() const { return outputs_.size(); }
    StreamInfo& output(std::size_t port) { return outputs_[port].front(); }
    StreamInfo& output(std::size_t port, std::size_t channel) { return outputs_[port][channel]; }
    std::size_t output_channels(std::size_t port) const { return outputs_[port].size(); }
    /// Gives a vector output port of any_channels (or a grouped port) its channel count; new
    /// channels start as copies of the first. Name them with output(port, c).channel.
    void set_output_channels(std::size_t port, std::size_t channels) {
        outputs_[port].resize(channels == 0 ? 1 : channels, outputs_[port].front());
    }

    /// Declares the outputs' rate relative to the inputs (blocks whose spec is rate_changing()).
    /// The runtime scales the outputs' sample rates accordingly after start() returns, unless the
    /// block set them itself.
    void set_rate_change(RateChange change) { rate_change_ = change; }

    /// Largest number of input samples one process() call receives.
    std::size_t chunk_size() const { return chunk_size_; }
    /// True when the graph is only validated or planned: open no file, allocate nothing large.
    bool dry_run() const { return dry_run_; }
    /// True when the graph reads a live source: its data cannot be read again, so a sink writes
    /// its file progressively under its name (OutputFile::make_progressive) and flushes what
    /// each call brought, and a stopped run still finishes every block.
    bool live() const { return live_; }
    /// True once the user asked the run to stop (Ctrl-C): a source that waits in start() for
    /// its first data (a live source) checks it and gives up waiting.
    bool stop_requested() const { return stop_check_ && stop_check_(); }
    /// A folder for spilling whole-record state (smoothers, zero-phase filters).
    const std::filesystem::path& scratch_dir() const { return scratch_dir_; }
    /// One line of JSON describing the run (graph hash, parameters, version), for outputs to carry.
    const std::string& provenance() const { return provenance_; }

    /// Reports a configuration problem and lets start() go on checking the others: the runtime
    /// lists every problem of every block at once, and a block with any does not run. Throwing
    /// ConfigError reports one problem and ends the block's checks (for a problem after which
    /// nothing else can be checked).
    void problem(ConfigError error) { problems_.push_back(std::move(error)); }
    bool has_problems() const { return !problems_.empty(); }

private:
    friend class runtime::ContextAccess;
    const Parameters* params_ = nullptr;
    std::string instance_name_;
    std::vector<std::vector<StreamInfo>> inputs_; // per port, per channel (one if unconnected)
    std::vector<bool> connected_;
    std::vector<std::vector<StreamInfo>> outputs_;
    RateChange rate_change_{};
    std::size_t chunk_size_ = 0;
    bool dry_run_ = false;
    bool live_ = false;
    std::function<bool()> stop_check_;
    std::filesystem::path scratch_dir_;
    std::string provenance_;
    std::vector<ConfigError> problems_;
};

/// Given to process(), one call per chunk. Ports are the spec's; a multichannel port's channels
/// are separate spans of equal length (in(port, c)), so per-channel code needs no stride.
class ProcessContext {
public:
    /// Input samples (empty for an unconnected optional input).
    std::span<const double> in(std::size_t port, std::size_t channel = 0) const {
        return in_[in_first_[port] + channel];
    }
    std::size_t in_channels(std::size_t port) const {
        return in_first_[port + 1] - in_first_[port];
    }
    /// Timestamps of in(port) in seconds, only for irregular streams (empty for uniform ones).
    std::span<const double> in_time(std::size_t port) const { return in_time_[in_first_[port]]; }
    /// Index in its stream of the first sample of in(port): for error messages and uniform time.
    std::uint64_t in_position(std::size_t port) const { return in_position_[in_first_[port]]; }
    /// True when no input will follow what this call holds (the block's last call with data).
    bool end_of_input() const { return end_of_input_; }
    /// Independent inputs: true when in(port) holds everything that input will ever deliver.
    bool in_ended(std::size_t port) const { return in_ended_[in_first_[port]]; }

    /// Output samples. Fixed-ratio blocks fill the whole span; variable-production blocks may fill
    /// a prefix and say how much with produce().
    std::span<double> out(std::size_t port, std::size_t channel = 0) const {
        return out_[out_first_[port] + channel];
    }
    std::size_t out_channels(std::size_t port) const {
        return out_first_[port + 1] - out_first_[port];
    }
    /// Timestamps for out(port) when the output is irregular and the block produces variably
    /// (fixed-ratio blocks get their inputs' timestamps carried over by the runtime). Every
    /// channel of a port shares them.
    std::span<double> out_time(std::size_t port) const { return out_time_[out_first_[port]]; }
    /// Index in its stream of the first sample of out(port).
    std::uint64_t out_position(std::size_t port) const { return out_position_[out_first_[port]]; }

    /// Variable production: `count` samples of out(port) (every channel, and out_time(port)) are
    /// valid.
    void produce(std::size_t port, std::size_t count) {
        for (std::size_t i = out_first_[port]; i < out_first_[port + 1]; ++i) produced_[i] = count;
    }
    /// The same count on every output.
    void produce_all(std::size_t count) {
        for (auto& p : produced_) p = count;
    }
    /// Independent inputs: only the first `count` samples of in(port) were used; the rest is
    /// offered again next call.
    void consume(std::size_t port, std::size_t count) {
        for (std::size_t i = in_first_[port]; i < in_first_[port + 1]; ++i) consumed_[i] = count;
    }
    /// Sources and whole-record blocks: nothing more will be produced after this call.
    void finish_stream() { stream_finished_ = true; }
    /// What this call produces on out(port, channel) has no missing (NaN) sample, which the
    /// block knows without looking (a recursive filter whose last output is valid): the runtime
    /// then skips its own check of those samples. Debug and sanitizer builds check the claim and
    /// stop the run naming the block if it is wrong.
    void output_has_no_missing(std::size_t port, std::size_t channel = 0) {
        no_missing_[out_first_[port] + channel] = true;
    }

private:
    friend class runtime::ContextAccess;
    // Indexed by channel over all ports; in_first_[port] is a port's first channel (size
    // ports + 1), so a scalar block's ports and channels coincide.
    std::vector<std::span<const double>> in_, in_time_;
    std::vector<std::uint64_t> in_position_, out_position_;
    std::vector<std::span<double>> out_, out_time_;
    std::vector<std::size_t> produced_, consumed_;
    std::vector<bool> no_missing_;
    std::vector<std::size_t> in_first_, out_first_;
    std::vector<bool> in_ended_;
    bool end_of_input_ = false;
    bool stream_finished_ = false;
};

/// Given to finish(), once, after the last process() call.
class FinishContext {
public:
    /// A figure for summaries (printed by `run`, collected in batch tables).
    void report(std::string name, double value, std::string unit = {}) {
        figures_.push_back({std::move(name), value, std::move(unit)});
    }
    /// A line of human-readable output (stdout for `run`; kept in logs for batch).
    void print(std::string line) { lines_.push_back(std::move(line)); }
    /// Makes a finished output file visible (renamed into place) once the whole run has
    /// succeeded, so that a failure anywhere in the graph leaves no output of it. The block must
    /// keep the file object alive (a member) until it is destroyed.
    void publish(OutputFile& file) { published_.push_back(&file); }

private:
    friend class runtime::ContextAccess;
    std::vector<Figure> figures_;
    std::vector<std::string> lines_;
    std::vector<OutputFile*> published_;
};

class Block {
public:
    virtual ~Block() = default;
    Block() = default;
    Block(const Block&) = delete;
    Block& operator=(const Block&) = delete;

    /// Reads parameters and input streams, checks them (throw ConfigError), declares the outputs.
    virtual void start(StartContext& ctx) = 0;
    /// Processes one chunk.
    virtual void process(ProcessContext& ctx) = 0;
    /// End of stream: flush, commit output files, report figures.
    virtual void finish(FinishContext&) {}

    /// Extra lines for plans and `describe` once started (a filter's designed sections, say).
    virtual std::vector<std::string> summary() const { return {}; }
    /// Linear time-invariant blocks return their frequency response at f (Hz) once started, so
    /// that `sensorflow response` can print a design without running data.
    virtual bool has_frequency_response() const { return false; }
    virtual std::complex<double> frequency_response(double /*frequency_hz*/) const { return {}; }
    /// Sample-by-sample blocks state their computation once started, so that the runtime may
    /// run a chain of them as one fused pass instead of calling process() (see
    /// elementwise_step.hpp for the promise this makes).
    virtual std::optional<ElementwiseStep> elementwise_step() const { return std::nullopt; }
};

} // namespace sensorflow
