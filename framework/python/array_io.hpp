// The blocks through which a program hands arrays to a graph and takes arrays back: array_input
// (a source) and array_output (a sink). They are blocks like any other, so the planner checks
// channel counts, units and rates of what a program feeds exactly as it checks a file source.
// They exist only in a process that hosts the runtime (the Python module registers them), and
// find their data through a binding: a number in their parameters that names a Feed or a Capture
// in this process's BindingTable for the length of one run.
#pragma once

#include <sensorflow/sdk.hpp>

#include <condition_variable>
#include <cstddef>
#include <cstdint>
#include <deque>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

namespace sensorflow::python {

/// One output port of an array_input: a scalar port (no channel names) or a multichannel one.
struct FeedPort {
    std::string name;
    std::vector<std::string> channels; ///< empty: a one-channel port
    std::string unit;

    std::size_t channel_count() const { return channels.empty() ? 1 : channels.size(); }
};

struct FeedLayout {
    std::vector<FeedPort>
        ports; ///< scalar ports first, then multichannel ones (the planner's order)
    double sample_rate_hz = 0.0; ///< exact for uniform streams, nominal with timestamps
    double start_time_s = 0.0;
    bool timed = false; ///< every sample has its own timestamp
    std::optional<std::uint64_t> length;
};

/// Where an array_input's samples come from.
class Feed {
public:
    virtual ~Feed() = default;
    /// Writes up to `room` samples into every channel of ctx's outputs (and their timestamps when
    /// timed); returns how many, and sets `ended` when no more will come.
    virtual std::size_t fill(ProcessContext& ctx, std::size_t room, bool& ended) = 0;
};

/// A column of numbers in memory that the program owns, read in place: any stride, and the
/// integer and float types sensor data come in (converted to double one chunk at a time, so a
/// recording is never copied whole).
struct Column {
    enum class Type { f64, f32, i8, i16, i32, i64, u8, u16, u32, u64 };
    const std::byte* data = nullptr;
    std::ptrdiff_t stride = 0; ///< bytes between consecutive samples
    Type type = Type::f64;

    void read(std::size_t first, std::size_t count, double* out) const;
};

/// A feed of whole arrays: `length` samples, every channel a Column.
class ArrayFeed final : public Feed {
public:
    ArrayFeed(std::vector<std::vector<Column>> channels, std::optional<Column> time,
              std::size_t length);
    std::size_t fill(ProcessContext& ctx, std::size_t room, bool& ended) override;

private:
    std::vector<std::vector<Column>> channels_; // per port, per channel
    std::optional<Column> time_;
    std::size_t length_, position_ = 0;
};

/// The feeds of a graph run piece by piece (push, pull): every array_input of the run reads from
/// one queue each, and all share one state, so a source waits for data only when every queue is
/// empty (while one input still has data, the graph goes on with it).
class PushedChunks {
public:
    struct Chunk {
        std::vector<std::vector<double>> channels; ///< every channel of every port, in order
        std::vector<double> time;                  ///< empty unless the input is timed
        std::size_t length = 0, used = 0;
    };

    explicit PushedChunks(std::size_t inputs);
    /// Adds one chunk per input (an input without data in this push gets an empty chunk).
    void push(std::vector<Chunk> chunks);
    /// No more data: every source ends once its queue is drained.
    void close();
    /// Wakes a waiting source for good (the run is being stopped).
    void abandon();
    /// Blocks until the graph has taken every pushed sample and waits for more, or has ended.
    /// Returns false when `timeout_ms` passed first.
    bool wait_idle(int timeout_ms);
    void mark_ended();

    /// For the feed of input `k`: the same contract as Feed::fill.
    /// `port_channels`: the input's channels per port (a chunk holds them all, in order).
    std::size_t fill(std::size_t k, const std::vector<std::size_t>& port_channels,
                     ProcessContext& ctx, std::size_t room, bool timed, bool& ended);

private:
    bool all_empty() const;

    std::mutex mutex_;
    std::condition_variable changed_;
    std::vector<std::deque<Chunk>> queues_;
    bool closed_ = false, abandoned_ = false, waiting_ = false, ended_ = false;
};

class PushedFeed final : public Feed {
public:
    PushedFeed(std::shared_ptr<PushedChunks> chunks, std::size_t input, const FeedLayout& layout)
        : chunks_(std::move(chunks))
        , input_(input)
        , timed_(layout.timed) {
        for (const FeedPort& port : layout.ports) port_channels_.push_back(port.channel_count());
    }
    std::size_t fill(ProcessContext& ctx, std::size_t room, bool& ended) override {
        return chunks_->fill(input_, port_channels_, ctx, room, timed_, ended);
    }

private:
    std::shared_ptr<PushedChunks> chunks_;
    std::size_t input_;
    bool timed_;
    std::vector<std::size_t> port_channels_;
};

/// What an array_output collected: the stream's description and its samples, per channel.
/// Filled by the run's thread and taken by the program's (take()), hence the lock.
class Capture {
public:
    struct Taken {
        std::vector<std::vector<double>> channels;
        std::vector<double> time; ///< empty for a uniform stream
    };

    void describe(std::vector<StreamInfo> channels);
    std::vector<StreamInfo> streams() const;
    void append(const ProcessContext& ctx);
    /// Moves out everything collected so far.
    Taken take();

private:
    mutable std::mutex mutex_;
    std::vector<StreamInfo> streams_;
    Taken samples_;
};

/// This process's feeds and captures, by binding number, for the blocks to find in start().
class BindingTable {
public:
    struct Feeding {
        std::shared_ptr<Feed> feed;
        FeedLayout layout;
    };

    static BindingTable& instance();
    std::int64_t add_feed(Feeding feeding);
    std::int64_t add_capture(std::shared_ptr<Capture> capture);
    std::optional<Feeding> feed(std::int64_t binding) const;
    std::shared_ptr<Capture> capture(std::int64_t binding) const;
    void remove(std::int64_t binding);

private:
    mutable std::mutex mutex_;
    std::int64_t next_ = 1;
    std::map<std::int64_t, Feeding> feeds_;
    std::map<std::int64_t, std::shared_ptr<Capture>> captures_;
};

/// Removes its bindings when a run is over, however it ends.
class Bindings {
public:
    Bindings() = default;
    Bindings(const Bindings&) = delete;
    Bindings& operator=(const Bindings&) = delete;
    ~Bindings();
    std::int64_t feed(BindingTable::Feeding feeding);
    std::int64_t capture(std::shared_ptr<Capture> capture);

private:
    std::vector<std::int64_t> held_;
};

class ArrayInput final : public Block {
public:
    static constexpr const char* type = "array_input";
    static BlockSpec spec();
    void start(StartContext& ctx) override;
    void process(ProcessContext& ctx) override;

private:
    std::shared_ptr<Feed> feed_;
};

class ArrayOutput final : public Block {
public:
    static constexpr const char* type = "array_output";
    static BlockSpec spec();
    void start(StartContext& ctx) override;
    void process(ProcessContext& ctx) override;

private:
    std::shared_ptr<Capture> capture_;
};

} // namespace sensorflow::python
