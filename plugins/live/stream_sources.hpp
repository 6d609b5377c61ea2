// Live sources that read a byte stream from a file descriptor: standard input or a named pipe
// (pipe_source) and a serial port (serial_source). Both decode lines or records as they come and
// end cleanly at the end of the stream; a serial device that goes away ends the run with what it
// has written, and says so.
#pragma once

#include "live_source.hpp"

namespace sensorflow::live {

/// Reads what a descriptor has, without waiting past `timeout_ms` for the first bytes.
class DescriptorSource : public LiveSource {
public:
    ~DescriptorSource() override;

protected:
    bool read_input(int timeout_ms) override;
    /// Opens the descriptor when the first data is wanted (a FIFO's open waits for a writer).
    virtual void open_descriptor() {}
    /// The input reached its end (a pipe's writer closed it, a device hung up).
    virtual void input_ended() {}

    int fd_ = -1;
    bool owned_ = false;
};

class PipeSource final : public DescriptorSource {
public:
    static BlockSpec spec();

protected:
    void open_input(const Parameters& p) override;
    void open_descriptor() override;

private:
    std::string path_;
};

class SerialSource final : public DescriptorSource {
public:
    static BlockSpec spec();
    /// The baud rate is checked here, so that `validate` finds a wrong one too.
    void start(StartContext& ctx) override;

protected:
    void open_input(const Parameters& p) override;
    void input_ended() override {
        note(input_name_ + " went away (hang-up): the run ends with what it has read");
    }
};

} // namespace sensorflow::live
