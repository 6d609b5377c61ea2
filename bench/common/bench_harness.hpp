// What every sensorflow benchmark measures with: compiler barriers, the calling thread's CPU
// time, and the consumers of a reference loop's output (one that only keeps the chunk alive, one
// that computes what a `stats` sink reports, for checking the two sides agree before timing).
#pragma once

#include <algorithm>
#include <chrono>
#include <cstdint>
#include <fstream>
#include <limits>
#include <span>
#include <string>

#include <time.h>

namespace sensorflow::bench {

/// Compiler barrier: the optimizer must assume the memory at `p` is read and written here, so
/// stores before it happen and loads after it are not folded away.
inline void escape(const void* p) {
    asm volatile("" : : "g"(p) : "memory");
}

/// Hides a value from constant propagation.
template <class T>
T opaque(T value) {
    escape(&value);
    return value;
}

using Clock = std::chrono::steady_clock;

inline double seconds_since(Clock::time_point t0) {
    return std::chrono::duration<double>(Clock::now() - t0).count();
}

/// CPU time of the calling thread (user + system, page faults and file reads included). The
/// runtime runs a graph on the calling thread, so this is its cost; unlike wall time it leaves
/// out the time other processes hold the CPU, which keeps ratios stable on a busy machine.
inline double thread_cpu_seconds() {
    timespec t{};
    ::clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
    return static_cast<double>(t.tv_sec) + 1e-9 * static_cast<double>(t.tv_nsec);
}

/// The 1, 5 and 15 minute load averages, printed beside the figures: a busy machine explains
/// a ratio that moved.
inline std::string load_average() {
    std::ifstream in("/proc/loadavg");
    std::string a, b, c;
    in >> a >> b >> c;
    return a.empty() ? "unknown" : a + " " + b + " " + c;
}

inline volatile double consumed = 0.0; // the reference loops' results end here

/// Timed consumer of a reference loop's output: keeps the chunk alive, reads one sample.
struct Discard {
    double last = 0.0;
    void operator()(std::span<const double> chunk) {
        escape(chunk.data());
        if (!chunk.empty()) last = chunk.back();
    }
    ~Discard() { consumed = consumed + last; }
};

/// Verification consumer: the figures a `stats` sink reports, and the last value.
struct Stats {
    std::uint64_t count = 0;
    double sum = 0.0, last = 0.0;
    double min = std::numeric_limits<double>::infinity();
    double max = -std::numeric_limits<double>::infinity();
    void operator()(std::span<const double> chunk) {
        for (double v : chunk) {
            ++count;
            sum += v;
            min = std::min(min, v);
            max = std::max(max, v);
        }
        if (!chunk.empty()) last = chunk.back();
    }
    double mean() const { return count ? sum / static_cast<double>(count) : 0.0; }
};

} // namespace sensorflow::bench
