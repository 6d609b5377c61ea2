#include "message_sources.hpp"

#include "network_address.hpp"

#include "zmq_endpoint.hpp"

#include <cerrno>
#include <cstring>
#include <sys/socket.h>
#include <unistd.h>

namespace sensorflow::live {

namespace {
// A call takes at most this many messages, so a flood cannot keep the graph from running.
constexpr int max_messages_per_call = 4096;
} // namespace

BlockSpec UdpSource::spec() {
    return with_stream_parameters(
               BlockSpec("udp_source",
                         "Receives samples in UDP datagrams (one or more csv lines or binary "
                         "records each) as they come.\n\n"
                         "Loss is never silent: datagrams the kernel dropped (a full socket "
                         "buffer) are counted, and with a sequence_column every lost or "
                         "reordered sample is.")
                   .param(ParamSpec::string("address", "local address to listen on")
                              .default_to("127.0.0.1"))
                   .param(ParamSpec::integer("port", "UDP port to listen on")
                              .at_least(1)
                              .at_most(65535)
                              .require())
                   .param(ParamSpec::integer("receive_buffer_bytes",
                                             "socket receive buffer (the kernel may cap it)")
                              .at_least(4096)
                              .default_to(4 << 20)))
        .live_source();
}

UdpSource::~UdpSource() {
    if (fd_ >= 0) ::close(fd_);
}

void UdpSource::open_input(const Parameters& p) {
    const std::string address = p.string("address");
    const int port = static_cast<int>(p.integer("port"));
    input_name_ = "udp " + address + ":" + std::to_string(port);
    fd_ = open_udp_socket(address, port, true, p.where("port"));
    const int buffer = static_cast<int>(p.integer("receive_buffer_bytes"));
    ::setsockopt(fd_, SOL_SOCKET, SO_RCVBUF, &buffer, sizeof buffer);
    const int on = 1;
    ::setsockopt(fd_, SOL_SOCKET, SO_RXQ_OVFL, &on, sizeof on);
}

bool UdpSource::read_input(int timeout_ms) {
    if (wait_readable(fd_, timeout_ms) != Readiness::data) return true;
    char buffer[65536];
    alignas(cmsghdr) char control[CMSG_SPACE(sizeof(std::uint32_t))];
    for (int k = 0; k < max_messages_per_call; ++k) {
        iovec io{buffer, sizeof buffer};
        msghdr msg{};
        msg.msg_iov = &io;
        msg.msg_iovlen = 1;
        msg.msg_control = control;
        msg.msg_controllen = sizeof control;
        const ssize_t n = ::recvmsg(fd_, &msg, MSG_DONTWAIT);
        if (n < 0) {
            if (errno == EAGAIN || errno == EWOULDBLOCK || errno == EINTR) break;
            throw DataError(input_name_ + ": " + std::strerror(errno));
        }
        for (cmsghdr* c = CMSG_FIRSTHDR(&msg); c; c = CMSG_NXTHDR(&msg, c))
            if (c->cmsg_level == SOL_SOCKET && c->cmsg_type == SO_RXQ_OVFL)
                std::memcpy(&kernel_dropped_, CMSG_DATA(c), sizeof kernel_dropped_);
        if (msg.msg_flags & MSG_TRUNC) {
            ++messages_;
            ++malformed_messages_;
            continue;
        }
        accept_message(std::string_view(buffer, static_cast<std::size_t>(n)));
    }
    return true;
}

void UdpSource::report(FinishContext& ctx) {
    ctx.report("datagrams", static_cast<double>(messages_));
    ctx.report("malformed_datagrams", static_cast<double>(malformed_messages_));
    ctx.report("kernel_dropped_datagrams", static_cast<double>(kernel_dropped_));
    if (kernel_dropped_ > 0)
        ctx.print(input_name_ + ": the kernel dropped " + std::to_string(kernel_dropped_) +
                  " datagrams (socket buffer full); raise receive_buffer_bytes or "
                  "net.core.rmem_max");
}

ZmqSource::ZmqSource() = default;
ZmqSource::~ZmqSource() = default;

BlockSpec ZmqSource::spec() {
    return with_stream_parameters(
               BlockSpec("zmq_source",
                         "Receives samples from a ZeroMQ PUB socket (SUB side) as they come.\n\n"
                         "A message holds csv lines or binary records: float32 records of one "
                         "channel are what GNU Radio's ZMQ PUB Sink sends for a float stream. "
                         "With a topic, a first frame equal to it (or a prefix of the message) "
                         "is dropped.")
                   .param(ParamSpec::string("endpoint",
                                            "ZeroMQ endpoint, e.g. tcp://127.0.0.1:5555 or "
                                            "ipc:///tmp/imu")
                              .require())
                   .param(ParamSpec::boolean("bind", "bind the endpoint instead of connecting")
                              .default_to(false))
                   .param(ParamSpec::string("topic", "subscription prefix").default_to("")))
        .live_source();
}

void ZmqSource::open_input(const Parameters& p) {
    const std::string endpoint = p.string("endpoint");
    input_name_ = "zmq " + endpoint;
    topic_ = p.string("topic");
    socket_ = std::make_unique<ZmqSocket>(zmq::socket_type::sub);
    socket_->socket.set(zmq::sockopt::subscribe, topic_);
    socket_->socket.set(zmq::sockopt::linger, 0);
    open_endpoint(*socket_, p);
}

bool ZmqSource::read_input(int timeout_ms) {
    zmq::pollitem_t item{static_cast<void*>(socket_->socket), 0, ZMQ_POLLIN, 0};
    try {
        if (zmq::poll(&item, 1, std::chrono::milliseconds(timeout_ms)) == 0) return true;
        for (int k = 0; k < max_messages_per_call; ++k) {
            zmq::message_t part;
            if (!socket_->socket.recv(part, zmq::recv_flags::dontwait)) break;
            std::string_view bytes(static_cast<const char*>(part.data()), part.size());
            if (!topic_.empty() && bytes == topic_ && part.more()) {
                if (!socket_->socket.recv(part, zmq::recv_flags::none)) break;
                bytes = std::string_view(static_cast<const char*>(part.data()), part.size());
            } else if (!topic_.empty() && bytes.substr(0, topic_.size()) == topic_) {
                bytes.remove_prefix(topic_.size());
            }
            accept_message(bytes);
            while (part.more()) { // further frames are not samples
                if (!socket_->socket.recv(part, zmq::recv_flags::none)) break;
            }
        }
    } catch (const zmq::error_t& e) {
        if (e.num() == EINTR) return true;
        throw DataError(input_name_ + ": " + e.what());
    }
    return true;
}

} // namespace sensorflow::live
