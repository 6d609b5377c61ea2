// Live sinks: each call's samples go out at once, as csv lines or binary records (the rows
// csv_sink writes, sensorflow/sample_rows.hpp): to standard output (stdout_sink), in UDP
// datagrams (udp_sink) or as ZeroMQ PUB messages (zmq_sink, which GNU Radio's ZMQ SUB Source reads
// as float32 records of one channel).
#pragma once

#include <sensorflow/sample_rows.hpp>
#include <sensorflow/sdk.hpp>

#include <memory>

namespace sensorflow::live {

struct ZmqSocket;

class RowSink : public Block {
public:
    static BlockSpec with_row_parameters(BlockSpec spec, bool header_default);
    void start(StartContext& ctx) override;
    void process(ProcessContext& ctx) override;
    void finish(FinishContext& ctx) override;

protected:
    virtual void open_output(const Parameters& p) = 0;
    /// Sends rows [first, end) of this call, already formatted in `bytes` (one message, or
    /// split where the transport needs it, at row boundaries).
    virtual void send(const ProcessContext& ctx, std::size_t first, std::size_t end) = 0;

    SampleRows rows_;
    std::string bytes_, header_;
    std::uint64_t samples_ = 0, messages_ = 0;
    std::string output_name_;
};

class StdoutSink final : public RowSink {
public:
    static BlockSpec spec();

protected:
    void open_output(const Parameters&) override { output_name_ = "stdout"; }
    void send(const ProcessContext& ctx, std::size_t first, std::size_t end) override;
};

class UdpSink final : public RowSink {
public:
    static BlockSpec spec();
    ~UdpSink() override;

protected:
    void open_output(const Parameters& p) override;
    void send(const ProcessContext& ctx, std::size_t first, std::size_t end) override;

private:
    int fd_ = -1;
    std::size_t max_datagram_ = 1472, rows_per_datagram_ = 0;
    std::uint64_t send_failures_ = 0;
};

class ZmqSink final : public RowSink {
public:
    static BlockSpec spec();
    ZmqSink();
    ~ZmqSink() override;

protected:
    void open_output(const Parameters& p) override;
    void send(const ProcessContext& ctx, std::size_t first, std::size_t end) override;

private:
    std::unique_ptr<ZmqSocket> socket_;
    std::string topic_;
};

} // namespace sensorflow::live
