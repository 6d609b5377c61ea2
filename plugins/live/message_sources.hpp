// Live sources that receive messages: UDP datagrams (udp_source) and ZeroMQ SUB messages
// (zmq_source). A message holds one or more whole lines or records; one that does not decode is
// counted and dropped. UDP datagrams the kernel dropped because the socket buffer was full are
// counted too (SO_RXQ_OVFL), so a loss is reported even without a sequence column.
#pragma once

#include "live_source.hpp"

#include <memory>

namespace sensorflow::live {

struct ZmqSocket;

class UdpSource final : public LiveSource {
public:
    static BlockSpec spec();
    ~UdpSource() override;

protected:
    void open_input(const Parameters& p) override;
    bool read_input(int timeout_ms) override;
    void report(FinishContext& ctx) override;

private:
    int fd_ = -1;
    std::uint32_t kernel_dropped_ = 0;
};

class ZmqSource final : public LiveSource {
public:
    static BlockSpec spec();
    ZmqSource();
    ~ZmqSource() override;

protected:
    void open_input(const Parameters& p) override;
    bool read_input(int timeout_ms) override;

private:
    std::unique_ptr<ZmqSocket> socket_;
    std::string topic_;
};

} // namespace sensorflow::live
