// Reading a live input: waiting for data a slice at a time (a live source hands control back to
// the runtime at least every wait_slice_ms, so Ctrl-C ends a run within that), splitting a byte
// stream into lines, and decoding a line or a binary record into samples.
#pragma once

#include <sensorflow/sdk.hpp>

#include <cerrno>
#include <charconv>
#include <chrono>
#include <cstring>
#include <ctime>
#include <optional>
#include <poll.h>
#include <string>
#include <string_view>
#include <vector>

namespace sensorflow::live {

inline constexpr int wait_slice_ms = 100;

enum class Readiness { data, nothing_yet, closed };

/// Waits at most `timeout_ms` for `fd` to be readable. A hang-up with nothing left to read is
/// `closed`; an interrupted wait is `nothing_yet` (the caller comes back).
inline Readiness wait_readable(int fd, int timeout_ms) {
    pollfd p{fd, POLLIN, 0};
    const int n = ::poll(&p, 1, timeout_ms);
    if (n < 0) {
        if (errno == EINTR) return Readiness::nothing_yet;
        throw DataError(std::string("waiting for input failed: ") + std::strerror(errno));
    }
    if (n == 0) return Readiness::nothing_yet;
    if (p.revents & POLLIN) return Readiness::data;
    return Readiness::closed; // POLLHUP, POLLERR, POLLNVAL without data
}

/// Seconds since the Unix epoch: the time a live sample arrived, comparable across programs.
inline double wall_clock_s() {
    timespec t{};
    ::clock_gettime(CLOCK_REALTIME, &t);
    return static_cast<double>(t.tv_sec) + 1e-9 * static_cast<double>(t.tv_nsec);
}

/// Collects bytes and hands out complete lines ("\n" or "\r\n"); a partial line waits for the rest.
/// A line longer than max_line_bytes (an input that is not lines at all) is cut off there and
/// handed out, so that memory stays bounded whatever comes in.
class LineSplitter {
public:
    static constexpr std::size_t max_line_bytes = 1 << 20;

    void add(std::string_view bytes) { pending_.append(bytes); }

    /// The next complete line without its end, or nothing.
    std::optional<std::string_view> next() {
        auto end = pending_.find('\n', head_);
        if (end == std::string::npos) {
            pending_.erase(0, head_);
            head_ = 0;
            if (pending_.size() <= max_line_bytes) return std::nullopt;
            end = max_line_bytes; // no newline in sight: the cut-off part goes out as a line
            pending_.insert(end, 1, '\n');
        }
        std::string_view line(pending_.data() + head_, end - head_);
        head_ = end + 1;
        if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
        return line;
    }
    /// What is left when the input ends: a last line without its newline.
    std::optional<std::string> rest() {
        std::string last = pending_.substr(head_);
        pending_.clear();
        head_ = 0;
        if (!last.empty() && last.back() == '\r') last.pop_back();
        if (last.empty()) return std::nullopt;
        return last;
    }

private:
    std::string pending_;
    std::size_t head_ = 0;
};

/// Splits `line` at `delimiter` into numbers (what from_chars reads, "nan" and empty fields as
/// missing samples). Returns the 1-based field that is not a number, or 0 when all are; a line
/// with another number of fields than `values.size()` returns -1.
inline int parse_fields(std::string_view line, char delimiter, std::vector<double>& values) {
    std::size_t field = 0;
    while (true) {
        const auto end = line.find(delimiter);
        std::string_view text = line.substr(0, end);
        while (!text.empty() && (text.front() == ' ' || text.front() == '\t'))
            text.remove_prefix(1);
        while (!text.empty() && (text.back() == ' ' || text.back() == '\t')) text.remove_suffix(1);
        if (field >= values.size()) return -1;
        if (text.empty() || text == "nan" || text == "NaN") {
            values[field] = missing_sample;
        } else {
            double v = 0.0;
            const auto [ptr, ec] = std::from_chars(text.data(), text.data() + text.size(), v);
            if (ec != std::errc() || ptr != text.data() + text.size())
                return static_cast<int>(field) + 1;
            values[field] = v;
        }
        ++field;
        if (end == std::string_view::npos) break;
        line.remove_prefix(end + 1);
    }
    return field == values.size() ? 0 : -1;
}

/// Little-endian float32 or float64 samples, channels interleaved.
enum class SampleFormat { csv, float32, float64 };

inline std::optional<SampleFormat> parse_sample_format(std::string_view name) {
    if (name == "csv") return SampleFormat::csv;
    if (name == "float32") return SampleFormat::float32;
    if (name == "float64") return SampleFormat::float64;
    return std::nullopt;
}

inline std::size_t sample_size(SampleFormat f) {
    return f == SampleFormat::float32 ? 4 : 8;
}

/// Reads value `k` of a binary record.
inline double binary_value(const char* record, std::size_t k, SampleFormat f) {
    if (f == SampleFormat::float32) {
        float v;
        std::memcpy(&v, record + 4 * k, 4);
        return v;
    }
    double v;
    std::memcpy(&v, record + 8 * k, 8);
    return v;
}

} // namespace sensorflow::live
