#include "array_io.hpp"

#include <algorithm>
#include <chrono>
#include <cstring>

namespace sensorflow::python {

namespace {
template <class T>
void convert(const std::byte* data, std::ptrdiff_t stride, std::size_t count, double* out) {
    for (std::size_t i = 0; i < count; ++i) {
        T v;
        std::memcpy(&v, data + static_cast<std::ptrdiff_t>(i) * stride, sizeof v);
        out[i] = static_cast<double>(v);
    }
}
} // namespace

void Column::read(std::size_t first, std::size_t count, double* out) const {
    const std::byte* at = data + static_cast<std::ptrdiff_t>(first) * stride;
    if (type == Type::f64 && stride == sizeof(double)) {
        std::memcpy(out, at, count * sizeof(double));
        return;
    }
    switch (type) {
    case Type::f64:
        return convert<double>(at, stride, count, out);
    case Type::f32:
        return convert<float>(at, stride, count, out);
    case Type::i8:
        return convert<std::int8_t>(at, stride, count, out);
    case Type::i16:
        return convert<std::int16_t>(at, stride, count, out);
    case Type::i32:
        return convert<std::int32_t>(at, stride, count, out);
    case Type::i64:
        return convert<std::int64_t>(at, stride, count, out);
    case Type::u8:
        return convert<std::uint8_t>(at, stride, count, out);
    case Type::u16:
        return convert<std::uint16_t>(at, stride, count, out);
    case Type::u32:
        return convert<std::uint32_t>(at, stride, count, out);
    case Type::u64:
        return convert<std::uint64_t>(at, stride, count, out);
    }
}

ArrayFeed::ArrayFeed(std::vector<std::vector<Column>> channels, std::optional<Column> time,
                     std::size_t length)
    : channels_(std::move(channels))
    , time_(time)
    , length_(length) {}

std::size_t ArrayFeed::fill(ProcessContext& ctx, std::size_t room, bool& ended) {
    const std::size_t n = std::min(room, length_ - position_);
    for (std::size_t p = 0; p < channels_.size(); ++p) {
        for (std::size_t c = 0; c < channels_[p].size(); ++c)
            channels_[p][c].read(position_, n, ctx.out(p, c).data());
        if (time_) time_->read(position_, n, ctx.out_time(p).data());
    }
    position_ += n;
    ended = position_ == length_;
    return n;
}

PushedChunks::PushedChunks(std::size_t inputs)
    : queues_(inputs) {}

void PushedChunks::push(std::vector<Chunk> chunks) {
    {
        std::lock_guard lock(mutex_);
        for (std::size_t k = 0; k < chunks.size() && k < queues_.size(); ++k)
            if (chunks[k].length > 0) queues_[k].push_back(std::move(chunks[k]));
        waiting_ = false;
    }
    changed_.notify_all();
}

void PushedChunks::close() {
    {
        std::lock_guard lock(mutex_);
        closed_ = true;
    }
    changed_.notify_all();
}

void PushedChunks::abandon() {
    {
        std::lock_guard lock(mutex_);
        abandoned_ = closed_ = true;
    }
    changed_.notify_all();
}

void PushedChunks::mark_ended() {
    {
        std::lock_guard lock(mutex_);
        ended_ = true;
    }
    changed_.notify_all();
}

bool PushedChunks::all_empty() const {
    return std::all_of(queues_.begin(), queues_.end(), [](const auto& q) { return q.empty(); });
}

bool PushedChunks::wait_idle(int timeout_ms) {
    std::unique_lock lock(mutex_);
    return changed_.wait_for(lock, std::chrono::milliseconds(timeout_ms),
                             [&] { return ended_ || (waiting_ && all_empty()); });
}

std::size_t PushedChunks::fill(std::size_t k, const std::vector<std::size_t>& port_channels,
                               ProcessContext& ctx, std::size_t room, bool timed, bool& ended) {
    std::unique_lock lock(mutex_);
    auto& queue = queues_[k];
    if (queue.empty() && !closed_) {
        // Another input still has data: let the graph go on with it rather than wait here.
        if (!all_empty()) return 0;
        waiting_ = true;
        changed_.notify_all();
        changed_.wait(lock, [&] { return !queue.empty() || closed_; });
    }
    if (abandoned_) {
        ended = true;
        return 0;
    }
    std::size_t n = 0;
    while (n < room && !queue.empty()) {
        Chunk& chunk = queue.front();
        const std::size_t take = std::min(room - n, chunk.length - chunk.used);
        std::size_t flat = 0;
        for (std::size_t p = 0; p < port_channels.size(); ++p)
            for (std::size_t c = 0; c < port_channels[p]; ++c, ++flat)
                std::copy_n(chunk.channels[flat].data() + chunk.used, take,
                            ctx.out(p, c).data() + n);
        if (timed)
            for (std::size_t p = 0; p < port_channels.size(); ++p)
                std::copy_n(chunk.time.data() + chunk.used, take, ctx.out_time(p).data() + n);
        chunk.used += take;
        n += take;
        if (chunk.used == chunk.length) queue.pop_front();
    }
    ended = queue.empty() && closed_;
    return n;
}

void Capture::describe(std::vector<StreamInfo> channels) {
    std::lock_guard lock(mutex_);
    streams_ = std::move(channels);
    samples_.channels.assign(streams_.size(), {});
    if (!streams_.empty() && streams_.front().length)
        for (auto& c : samples_.channels) c.reserve(*streams_.front().length);
}

std::vector<StreamInfo> Capture::streams() const {
    std::lock_guard lock(mutex_);
    return streams_;
}

void Capture::append(const ProcessContext& ctx) {
    std::lock_guard lock(mutex_);
    for (std::size_t c = 0; c < samples_.channels.size(); ++c) {
        const auto in = ctx.in(0, c);
        samples_.channels[c].insert(samples_.channels[c].end(), in.begin(), in.end());
    }
    const auto t = ctx.in_time(0);
    samples_.time.insert(samples_.time.end(), t.begin(), t.end());
}

Capture::Taken Capture::take() {
    std::lock_guard lock(mutex_);
    Taken out = std::move(samples_);
    samples_ = {};
    samples_.channels.assign(streams_.size(), {});
    return out;
}

BindingTable& BindingTable::instance() {
    static BindingTable table;
    return table;
}

std::int64_t BindingTable::add_feed(Feeding feeding) {
    std::lock_guard lock(mutex_);
    feeds_.emplace(next_, std::move(feeding));
    return next_++;
}

std::int64_t BindingTable::add_capture(std::shared_ptr<Capture> capture) {
    std::lock_guard lock(mutex_);
    captures_.emplace(next_, std::move(capture));
    return next_++;
}

std::optional<BindingTable::Feeding> BindingTable::feed(std::int64_t binding) const {
    std::lock_guard lock(mutex_);
    auto it = feeds_.find(binding);
    if (it == feeds_.end()) return std::nullopt;
    return it->second;
}

std::shared_ptr<Capture> BindingTable::capture(std::int64_t binding) const {
    std::lock_guard lock(mutex_);
    auto it = captures_.find(binding);
    return it == captures_.end() ? nullptr : it->second;
}

void BindingTable::remove(std::int64_t binding) {
    std::lock_guard lock(mutex_);
    feeds_.erase(binding);
    captures_.erase(binding);
}

Bindings::~Bindings() {
    for (std::int64_t b : held_) BindingTable::instance().remove(b);
}

std::int64_t Bindings::feed(BindingTable::Feeding feeding) {
    held_.push_back(BindingTable::instance().add_feed(std::move(feeding)));
    return held_.back();
}

std::int64_t Bindings::capture(std::shared_ptr<Capture> capture) {
    held_.push_back(BindingTable::instance().add_capture(std::move(capture)));
    return held_.back();
}

namespace {
constexpr const char* fed_from_python =
    "pass the data to run: Graph.run(inputs={\"BLOCK\": array}) replaces any source block";

std::int64_t binding_of(const StartContext& ctx) {
    const Parameters& p = ctx.params();
    if (!p.has("binding"))
        throw ConfigError(std::string(ctx.instance_name()) +
                              " is fed by the program that runs the graph, and none fed it",
                          p.block_location(), fed_from_python);
    return p.integer("binding");
}
} // namespace

BlockSpec ArrayInput::spec() {
    return BlockSpec(type, "Streams arrays a program hands to the graph (Python: Graph.run "
                           "inputs=...).\n\n"
                           "The program names the ports; it puts this block in place of the "
                           "source it replaces, so a graph written for files runs on arrays "
                           "unchanged. The arrays are read in place, one chunk at a time.")
        .outputs_named_by("ports", "one array")
        .output_groups_named_by("streams")
        .param(ParamSpec::strings("ports", "one-channel output ports"))
        .param(ParamSpec::table("streams", "multichannel output ports: name = [channel names]"))
        .param(ParamSpec::integer("binding", "the run's data, set by the program").at_least(1))
        .variable_production();
}

void ArrayInput::start(StartContext& ctx) {
    const std::int64_t binding = binding_of(ctx);
    std::optional<BindingTable::Feeding> feeding = BindingTable::instance().feed(binding);
    if (!feeding)
        throw ConfigError("no data bound to " + ctx.instance_name(), ctx.params().where("binding"),
                          fed_from_python);
    const FeedLayout& layout = feeding->layout;
    if (layout.ports.size() != ctx.output_count())
        throw ConfigError("the data has " + std::to_string(layout.ports.size()) +
                          " ports, the block " + std::to_string(ctx.output_count()));
    for (std::size_t p = 0; p < layout.ports.size(); ++p) {
        const FeedPort& port = layout.ports[p];
        ctx.set_output_channels(p, port.channel_count());
        for (std::size_t c = 0; c < port.channel_count(); ++c) {
            StreamInfo& s = ctx.output(p, c);
            s.name = port.name;
            s.channel = port.channels.empty() ? std::string() : port.channels[c];
            s.unit = port.unit;
            s.sample_rate_hz = layout.sample_rate_hz;
            s.timing = layout.timed ? Timing::irregular : Timing::uniform;
            s.start_time_s = layout.start_time_s;
            s.length = layout.length;
        }
    }
    feed_ = std::move(feeding->feed);
}

void ArrayInput::process(ProcessContext& ctx) {
    bool ended = false;
    const std::size_t n = feed_->fill(ctx, ctx.out(0).size(), ended);
    ctx.produce_all(n);
    if (ended) ctx.finish_stream();
}

BlockSpec ArrayOutput::spec() {
    return BlockSpec(type, "Collects a stream into arrays the program reads back (Python: "
                           "Graph.run outputs=[...]).")
        .vector_input("in", "the stream to collect, every channel", any_channels)
        .param(
            ParamSpec::integer("binding", "where the samples go, set by the program").at_least(1))
        .on_missing(MissingPolicy::propagate, "missing samples are collected as NaN");
}

void ArrayOutput::start(StartContext& ctx) {
    capture_ = BindingTable::instance().capture(binding_of(ctx));
    if (!capture_)
        throw ConfigError("nothing collects " + ctx.instance_name(), ctx.params().where("binding"));
    std::vector<StreamInfo> streams;
    for (std::size_t c = 0; c < ctx.input_channels(0); ++c) streams.push_back(ctx.input(0, c));
    capture_->describe(std::move(streams));
}

void ArrayOutput::process(ProcessContext& ctx) {
    capture_->append(ctx);
}

} // namespace sensorflow::python
