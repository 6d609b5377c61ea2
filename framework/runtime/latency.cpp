#include "runtime/latency.hpp"

#include <algorithm>
#include <cmath>

namespace sensorflow::runtime {

namespace {
// Bucket k holds values up to growth^k - 1 microseconds: 1 % wide, 1850 buckets reach 100 s.
const double log_growth = std::log(1.01);
constexpr std::size_t bucket_count = 1900;

std::size_t bucket_of(double us) {
    const double k = std::ceil(std::log1p(std::max(us, 0.0)) / log_growth);
    return std::min(bucket_count - 1, static_cast<std::size_t>(k));
}
double bucket_value(std::size_t k) {
    return std::expm1(static_cast<double>(k) * log_growth);
}
} // namespace

void LatencyHistogram::add(double us) {
    if (buckets_.empty()) buckets_.assign(bucket_count, 0);
    ++buckets_[bucket_of(us)];
    ++count_;
    max_ = std::max(max_, us);
}

double LatencyHistogram::quantile(double q) const {
    if (count_ == 0) return 0.0;
    const auto wanted = static_cast<std::uint64_t>(std::ceil(q * static_cast<double>(count_)));
    std::uint64_t seen = 0;
    for (std::size_t k = 0; k < buckets_.size(); ++k) {
        seen += buckets_[k];
        if (seen >= wanted) return std::min(bucket_value(k), max_);
    }
    return max_;
}

void LatencyTracker::enable(std::size_t buffers, std::size_t blocks) {
    marks_.assign(std::max<std::size_t>(buffers, 1), {});
    blocks_.assign(blocks, {});
}

void LatencyTracker::stamp(std::size_t buffer, std::uint64_t position, Clock::time_point when) {
    auto& marks = marks_[buffer];
    if (!marks.empty() && marks.back().position == position) {
        marks.back().when = std::min(marks.back().when, when);
        return;
    }
    marks.push_back({position, when});
}

std::optional<LatencyTracker::Clock::time_point>
LatencyTracker::arrival(std::size_t buffer, std::uint64_t position) const {
    const auto& marks = marks_[buffer];
    auto after = std::upper_bound(marks.begin(), marks.end(), position,
                                  [](std::uint64_t p, const Mark& m) { return p < m.position; });
    if (after == marks.begin()) return std::nullopt;
    return std::prev(after)->when;
}

void LatencyTracker::trim(std::size_t buffer, std::uint64_t position) {
    auto& marks = marks_[buffer];
    while (marks.size() > 1 && marks[1].position <= position) marks.pop_front();
}

void LatencyTracker::record(std::size_t block, Clock::time_point arrived, Clock::time_point done) {
    blocks_[block].add(std::chrono::duration<double, std::micro>(done - arrived).count());
}

std::vector<LatencyReport> LatencyTracker::reports(const std::vector<std::string>& names) const {
    std::vector<LatencyReport> out;
    for (std::size_t b = 0; b < blocks_.size() && b < names.size(); ++b) {
        const LatencyHistogram& h = blocks_[b];
        if (h.count() == 0) continue;
        out.push_back({names[b], h.count(), h.quantile(0.5), h.quantile(0.99), h.max()});
    }
    return out;
}

} // namespace sensorflow::runtime
