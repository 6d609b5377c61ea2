#include "stream_sources.hpp"

#include <cerrno>
#include <cstring>
#include <fcntl.h>
#include <filesystem>
#include <termios.h>
#include <unistd.h>

namespace sensorflow::live {

namespace {
// A call reads at most this much, so a fast input cannot keep the graph from running.
constexpr std::size_t max_bytes_per_call = 1 << 20;
} // namespace

DescriptorSource::~DescriptorSource() {
    if (owned_ && fd_ >= 0) ::close(fd_);
}

bool DescriptorSource::read_input(int timeout_ms) {
    if (fd_ < 0) open_descriptor();
    char buffer[65536];
    std::size_t total = 0;
    int wait = timeout_ms;
    while (total < max_bytes_per_call) {
        const Readiness ready = wait_readable(fd_, wait);
        if (ready == Readiness::nothing_yet) return true;
        const ssize_t n = ::read(fd_, buffer, sizeof buffer);
        if (n < 0) {
            if (errno == EINTR || errno == EAGAIN) return true;
            note(input_name_ + " went away: " + std::strerror(errno) +
                 "; the run ends with what it has read");
            end_of_stream();
            return false;
        }
        if (n == 0 || ready == Readiness::closed) {
            input_ended();
            end_of_stream();
            return false;
        }
        accept_bytes(std::string_view(buffer, static_cast<std::size_t>(n)));
        total += static_cast<std::size_t>(n);
        wait = 0; // take what else is there now, then let the graph run
    }
    return true;
}

BlockSpec PipeSource::spec() {
    return with_stream_parameters(
               BlockSpec("pipe_source",
                         "Reads samples from standard input or a named pipe as they come: "
                         "`logger | sensorflow run graph.toml`.\n\n"
                         "Lines of numbers (csv) or binary records; each sample is handed to "
                         "the graph as soon as it is read, and the stream ends at the end of "
                         "the input.")
                   .param(ParamSpec::string("path",
                                            "\"-\" for standard input, or a named pipe (FIFO) "
                                            "or file, relative to the working folder")
                              .default_to("-")))
        .live_source();
}

void PipeSource::open_input(const Parameters& p) {
    path_ = p.string("path");
    input_name_ = path_ == "-" ? "stdin" : path_;
    if (path_ == "-") {
        fd_ = STDIN_FILENO;
        return;
    }
    std::error_code ec;
    if (!std::filesystem::exists(path_, ec))
        throw ConfigError("'" + path_ + "' does not exist", p.where("path"),
                          "create the pipe first (mkfifo " + path_ + "), or use \"-\" for stdin");
}

void PipeSource::open_descriptor() {
    // Opening a FIFO waits for its writer: done here, once the graph runs, not while planning.
    fd_ = ::open(path_.c_str(), O_RDONLY | O_CLOEXEC);
    if (fd_ < 0) throw DataError("cannot open '" + path_ + "': " + std::strerror(errno));
    owned_ = true;
}

namespace {
speed_t baud_constant(std::int64_t baud) {
    switch (baud) {
    case 1200:
        return B1200;
    case 2400:
        return B2400;
    case 4800:
        return B4800;
    case 9600:
        return B9600;
    case 19200:
        return B19200;
    case 38400:
        return B38400;
    case 57600:
        return B57600;
    case 115200:
        return B115200;
    case 230400:
        return B230400;
    case 460800:
        return B460800;
    case 500000:
        return B500000;
    case 921600:
        return B921600;
    case 1000000:
        return B1000000;
    case 2000000:
        return B2000000;
    case 3000000:
        return B3000000;
    case 4000000:
        return B4000000;
    }
    return B0;
}
} // namespace

BlockSpec SerialSource::spec() {
    return with_stream_parameters(
               BlockSpec("serial_source",
                         "Reads samples from a serial port (8 data bits, no parity, 1 stop "
                         "bit, raw mode) as they come.\n\n"
                         "A device that goes away (unplugged) ends the stream: the run ends with "
                         "what it has read, and says so.")
                   .param(ParamSpec::string("device", "the port, e.g. /dev/ttyUSB0").require())
                   .param(ParamSpec::integer("baud", "line speed, bits per second")
                              .default_to(115200)
                              .at_least(1200)))
        .live_source();
}

void SerialSource::start(StartContext& ctx) {
    const Parameters& p = ctx.params();
    if (baud_constant(p.integer("baud")) == B0)
        ctx.problem(ConfigError(
            "baud rate " + std::to_string(p.integer("baud")) + " is not one a serial port takes",
            p.where("baud"), "use 9600, 19200, 38400, 57600, 115200, 230400, ..."));
    DescriptorSource::start(ctx);
}

void SerialSource::open_input(const Parameters& p) {
    const std::string device = p.string("device");
    input_name_ = device;
    const speed_t speed = baud_constant(p.integer("baud"));
    fd_ = ::open(device.c_str(), O_RDWR | O_NOCTTY | O_NONBLOCK | O_CLOEXEC);
    if (fd_ < 0)
        throw ConfigError("cannot open serial port '" + device + "': " + std::strerror(errno),
                          p.where("device"), "ls /dev/ttyUSB* /dev/ttyACM* lists the ports");
    owned_ = true;
    termios tty{};
    if (::tcgetattr(fd_, &tty) != 0)
        throw ConfigError("'" + device + "' is not a serial port: " + std::strerror(errno),
                          p.where("device"));
    ::cfmakeraw(&tty);
    tty.c_cflag |= CLOCAL | CREAD;
    tty.c_cflag &= ~static_cast<tcflag_t>(CSTOPB | PARENB);
    ::cfsetispeed(&tty, speed);
    ::cfsetospeed(&tty, speed);
    if (::tcsetattr(fd_, TCSANOW, &tty) != 0)
        throw ConfigError("cannot configure '" + device + "': " + std::strerror(errno),
                          p.where("device"));
}

} // namespace sensorflow::live
