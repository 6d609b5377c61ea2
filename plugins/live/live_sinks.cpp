#include "live_sinks.hpp"

#include "network_address.hpp"

#include "zmq_endpoint.hpp"

#include <cerrno>
#include <cstring>
#include <sys/socket.h>
#include <unistd.h>

namespace sensorflow::live {

BlockSpec RowSink::with_row_parameters(BlockSpec spec, bool header_default) {
    return std::move(spec)
        .on_missing(MissingPolicy::skip, "a missing sample is sent as nan (csv) or NaN (binary)")
        .inputs_named_by("columns", "a column of the rows (one per channel, NAME_CHANNEL, for "
                                    "a multichannel stream)")
        .named_ports_channels(any_channels)
        .param(ParamSpec::strings("columns", "input port names, in order").require())
        .param(ParamSpec::string("format",
                                 "csv: text lines; float32 / float64: little-endian binary "
                                 "records, one value per column")
                   .default_to("csv")
                   .one_of({"csv", "float32", "float64"}))
        .param(ParamSpec::boolean("time", "a first column with each sample's time (s)")
                   .default_to(true))
        .param(ParamSpec::boolean("sequence",
                                  "before it, the sample's index in the stream, so a receiver "
                                  "can count what it lost")
                   .default_to(false))
        .param(ParamSpec::boolean("header", "csv: a first line naming the columns")
                   .default_to(header_default));
}

void RowSink::start(StartContext& ctx) {
    const Parameters& p = ctx.params();
    const std::string format = p.string("format");
    rows_.start(ctx, p.strings("columns"),
                {.format = format == "csv"       ? SampleRows::Format::csv
                           : format == "float32" ? SampleRows::Format::float32
                                                 : SampleRows::Format::float64,
                 .time = p.boolean("time"),
                 .sequence = p.boolean("sequence")});
    if (p.boolean("header")) header_ = rows_.header();
    if (!ctx.dry_run()) open_output(p);
}

void RowSink::process(ProcessContext& ctx) {
    const std::size_t n = ctx.in(0).size();
    if (n == 0) return;
    send(ctx, 0, n);
    samples_ += n;
}

void RowSink::finish(FinishContext& ctx) {
    ctx.report("samples", static_cast<double>(samples_));
    ctx.report("messages", static_cast<double>(messages_));
}

BlockSpec StdoutSink::spec() {
    return with_row_parameters(BlockSpec("stdout_sink",
                                         "Writes its inputs to standard output as they come, "
                                         "flushed every chunk: `sensorflow run g.toml | "
                                         "consumer`.\n\n"
                                         "The command then prints its figures to standard "
                                         "error, so the data stay clean."),
                               true)
        .writes_standard_output();
}

void StdoutSink::send(const ProcessContext& ctx, std::size_t first, std::size_t end) {
    bytes_ = std::exchange(header_, {});
    rows_.append(ctx, first, end, bytes_);
    std::size_t written = 0;
    while (written < bytes_.size()) {
        const ssize_t n = ::write(STDOUT_FILENO, bytes_.data() + written, bytes_.size() - written);
        if (n < 0 && errno == EINTR) continue;
        if (n <= 0)
            throw DataError(std::string("cannot write to standard output: ") +
                            (n < 0 ? std::strerror(errno) : "nothing written") +
                            " (the reader went away?)");
        written += static_cast<std::size_t>(n);
    }
    ++messages_;
}

BlockSpec UdpSink::spec() {
    return with_row_parameters(
        BlockSpec("udp_sink", "Sends its inputs in UDP datagrams as they come: as many whole rows "
                              "as fit in max_datagram_bytes (or rows_per_datagram).\n\n"
                              "UDP may lose datagrams: with sequence = true each row starts with "
                              "its index, so the receiver (udp_source's sequence_column) counts "
                              "what it lost.")
            .param(ParamSpec::string("address", "where to send").default_to("127.0.0.1"))
            .param(ParamSpec::integer("port", "destination UDP port")
                       .at_least(1)
                       .at_most(65535)
                       .require())
            .param(ParamSpec::integer("max_datagram_bytes",
                                      "largest datagram (1472 fits an Ethernet frame)")
                       .at_least(64)
                       .at_most(65507)
                       .default_to(1472))
            .param(ParamSpec::integer("rows_per_datagram",
                                      "at most this many rows per datagram (0: as many "
                                      "as fit)")
                       .at_least(0)
                       .default_to(0)),
        false);
}

UdpSink::~UdpSink() {
    if (fd_ >= 0) ::close(fd_);
}

void UdpSink::open_output(const Parameters& p) {
    const std::string address = p.string("address");
    const int port = static_cast<int>(p.integer("port"));
    output_name_ = "udp " + address + ":" + std::to_string(port);
    max_datagram_ = static_cast<std::size_t>(p.integer("max_datagram_bytes"));
    rows_per_datagram_ = static_cast<std::size_t>(p.integer("rows_per_datagram"));
    fd_ = open_udp_socket(address, port, false, p.where("port"));
}

void UdpSink::send(const ProcessContext& ctx, std::size_t first, std::size_t end) {
    // Rows are formatted one at a time and packed into datagrams at row boundaries.
    std::string row;
    bytes_ = std::exchange(header_, {});
    std::size_t rows = 0;
    auto flush = [&] {
        if (bytes_.empty()) return;
        if (::send(fd_, bytes_.data(), bytes_.size(), 0) < 0) {
            // A receiver that is not listening (ECONNREFUSED) loses datagrams; UDP says so,
            // and so does the report.
            if (errno != ECONNREFUSED && errno != EINTR && errno != ENOBUFS && errno != EAGAIN)
                throw DataError(output_name_ + ": " + std::strerror(errno));
            ++send_failures_;
        }
        ++messages_;
        bytes_.clear();
        rows = 0;
    };
    for (std::size_t i = first; i < end; ++i) {
        row.clear();
        rows_.append(ctx, i, i + 1, row);
        if (!bytes_.empty() && (bytes_.size() + row.size() > max_datagram_ ||
                                (rows_per_datagram_ > 0 && rows >= rows_per_datagram_)))
            flush();
        bytes_ += row;
        ++rows;
    }
    flush();
}

ZmqSink::ZmqSink() = default;
ZmqSink::~ZmqSink() = default;

BlockSpec ZmqSink::spec() {
    return with_row_parameters(
        BlockSpec("zmq_sink", "Publishes its inputs on a ZeroMQ PUB socket as they come, one "
                              "message per chunk.\n\n"
                              "format = \"float32\" with time = false and one input is what GNU "
                              "Radio's ZMQ SUB Source reads as a float stream. A topic goes first "
                              "as its own frame.")
            .param(ParamSpec::string("endpoint", "e.g. tcp://127.0.0.1:5555").require())
            .param(
                ParamSpec::boolean("bind", "bind the endpoint (PUB usually does)").default_to(true))
            .param(ParamSpec::string("topic", "a first frame before each message").default_to("")),
        false);
}

void ZmqSink::open_output(const Parameters& p) {
    const std::string endpoint = p.string("endpoint");
    output_name_ = "zmq " + endpoint;
    topic_ = p.string("topic");
    socket_ = std::make_unique<ZmqSocket>(zmq::socket_type::pub);
    socket_->socket.set(zmq::sockopt::linger, 1000);
    open_endpoint(*socket_, p);
}

void ZmqSink::send(const ProcessContext& ctx, std::size_t first, std::size_t end) {
    bytes_ = std::exchange(header_, {});
    rows_.append(ctx, first, end, bytes_);
    try {
        if (!topic_.empty()) socket_->socket.send(zmq::buffer(topic_), zmq::send_flags::sndmore);
        socket_->socket.send(zmq::buffer(bytes_), zmq::send_flags::none);
    } catch (const zmq::error_t& e) {
        if (e.num() != EINTR) throw DataError(output_name_ + ": " + e.what());
    }
    ++messages_;
}

} // namespace sensorflow::live
