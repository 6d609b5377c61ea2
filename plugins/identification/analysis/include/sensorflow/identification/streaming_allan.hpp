// Overlapping Allan, modified Allan and overlapping Hadamard variances accumulated sample by
// sample, in memory bounded by the largest cluster size, not by the record length.
//
// The same estimators as allan_deviation() (analysis/allan_deviation.hpp), on the phase
// x_k = sum_{i<k} (y_i - y_0) kept as a double-double (hi + lo): y_0, the first sample, replaces
// the library's record mean (unknown while streaming; the variances do not depend on it). Per
// cluster size m, each new phase point x_k completes
//   one overlapping Allan term   (x_k - x_{k-m}) - (x_{k-m} - x_{k-2m})                k >= 2m
//   one Hadamard term            (x_k - x_{k-m}) - 2 (x_{k-m} - x_{k-2m}) + (...)      k >= 3m
//   one modified Allan window    sum of the last m Allan terms, slid with Kahan compensation
// whose squares are summed. Only the last spans * m_max + block phase points are needed: they
// live in a ring buffer of a power-of-two size (spans = 2 for Allan only, 3 with modified or
// Hadamard). Memory: 24 bytes per ring entry, e.g. 2^21 entries = 48 MiB for m_max = 2^19 and
// Allan only.
//
// Gaps: a missing (NaN) sample enters the phase as a zero deviation from y_0, and a term is
// counted only when the samples it spans (2m, or 3m for Hadamard and modified Allan) hold no
// missing one: the estimate is the mean over the complete clusters, so a gap costs the clusters
// that touch it and biases nothing. A ring of missing-sample counts (prefix sums) tells in O(1).
// Work: O(number of cluster sizes) per sample; the samples are processed in blocks, one cluster
// size at a time, so each inner loop streams through three or four ring regions.
#pragma once

#include "sensorflow/identification/allan_deviation.hpp"

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

namespace sensorflow::identification {

class StreamingAllan {
public:
    static constexpr std::size_t block = 4096;

    struct Sums {
        double overlapping = 0.0, modified = 0.0, hadamard = 0.0; ///< sums of squared terms
        std::uint64_t overlapping_terms = 0, modified_terms = 0, hadamard_terms = 0;
    };

    /// `sizes` ascending, each >= 1.
    StreamingAllan(std::vector<std::size_t> sizes, bool modified, bool hadamard)
        : sizes_(std::move(sizes))
        , modified_(modified)
        , hadamard_(hadamard)
        , sums_(sizes_.size())
        , windows_(sizes_.size()) {
        const std::size_t spans = (modified || hadamard) ? 3 : 2;
        const std::size_t needed = spans * (sizes_.empty() ? 1 : sizes_.back()) + block + 1;
        std::size_t cap = 1;
        while (cap < needed) cap *= 2;
        hi_.assign(cap, 0.0);
        lo_.assign(cap, 0.0);
        missing_before_.assign(cap, 0);
        mask_ = cap - 1;
    }

    const std::vector<std::size_t>& sizes() const { return sizes_; }
    const Sums& sums(std::size_t i) const { return sums_[i]; }
    std::uint64_t count() const { return k_; }
    std::uint64_t missing() const { return missing_; }
    std::size_t ring_entries() const { return hi_.size(); }
    std::size_t memory_bytes() const {
        return hi_.size() * (2 * sizeof(double) + sizeof(std::uint64_t));
    }

    /// Adds samples: finite, or NaN for missing ones.
    void push(std::span<const double> y) {
        while (!y.empty()) {
            const std::size_t n = std::min(block, y.size());
            push_block(y.first(n));
            y = y.subspan(n);
        }
    }

private:
    struct Window {
        double sum = 0.0, compensation = 0.0;
        void add(double v) {
            const double y = v - compensation;
            const double t = sum + y;
            compensation = (t - sum) - y;
            sum = t;
        }
    };

    void push_block(std::span<const double> y) {
        if (!have_origin_)
            for (double v : y)
                if (!std::isnan(v)) {
                    origin_ = v;
                    have_origin_ = true;
                    break;
                }
        // Extend the phase (Knuth two-sum, renormalised).
        double hi = hi_[k_ & mask_], lo = lo_[k_ & mask_];
        std::uint64_t missing = missing_before_[k_ & mask_];
        const std::uint64_t first = k_ + 1;
        for (std::size_t i = 0; i < y.size(); ++i) {
            const bool gap = std::isnan(y[i]);
            missing += gap;
            missing_before_[(first + i) & mask_] = missing;
            const double v = gap ? 0.0 : y[i] - origin_;
            const double s = hi + v;
            const double bv = s - hi;
            const double e = (hi - (s - bv)) + (v - bv);
            const double t = lo + e;
            hi = s + t;
            lo = t - (hi - s);
            hi_[(first + i) & mask_] = hi;
            lo_[(first + i) & mask_] = lo;
        }
        const std::uint64_t last = k_ + y.size(); // phase points first..last are new
        k_ = last;
        missing_ = missing;
        // A term new in this block spans at most `widest` samples before its phase point.
        const std::uint64_t widest =
            ((modified_ || hadamard_) ? 3 : 2) * (sizes_.empty() ? 1 : sizes_.back());
        const std::uint64_t earliest = first > widest ? first - widest : 0;
        if (missing_before_[last & mask_] != missing_before_[earliest & mask_]) {
            push_terms_with_gaps(first, last);
            return;
        }
        const double* H = hi_.data();
        const double* L = lo_.data();
        const std::uint64_t mask = mask_;
        auto diff = [H, L, mask](std::uint64_t b, std::uint64_t a) {
            return (H[b & mask] - H[a & mask]) + (L[b & mask] - L[a & mask]);
        };
        for (std::size_t s = 0; s < sizes_.size(); ++s) {
            const std::uint64_t m = sizes_[s];
            Sums& acc = sums_[s];
            if (last < 2 * m) break; // larger sizes have even less
            const std::uint64_t from = std::max<std::uint64_t>(first, 2 * m);
            double a0 = 0.0, a1 = 0.0;
            std::uint64_t k = from;
            for (; k + 1 <= last; k += 2) {
                const double d0 = diff(k, k - m) - diff(k - m, k - 2 * m);
                const double d1 = diff(k + 1, k + 1 - m) - diff(k + 1 - m, k + 1 - 2 * m);
                a0 += d0 * d0;
                a1 += d1 * d1;
            }
            for (; k <= last; ++k) {
                const double d = diff(k, k - m) - diff(k - m, k - 2 * m);
                a0 += d * d;
            }
            acc.overlapping += a0 + a1;
            acc.overlapping_terms += last - from + 1;
            if (hadamard_ && last >= 3 * m) {
                const std::uint64_t h_from = std::max<std::uint64_t>(first, 3 * m);
                double sum = 0.0;
                for (std::uint64_t j = h_from; j <= last; ++j) {
                    const double d =
                        diff(j, j - m) - 2.0 * diff(j - m, j - 2 * m) + diff(j - 2 * m, j - 3 * m);
                    sum += d * d;
                }
                acc.hadamard += sum;
                acc.hadamard_terms += last - h_from + 1;
            }
            if (modified_) slide_modified(s, from, last, diff, [](std::uint64_t) { return true; });
        }
    }

    // Modified Allan: the window of the last m Allan terms slid over phase points from..last;
    // a window ending at j is summed when `counted(j)`.
    template <class Diff, class Counted>
    void slide_modified(std::size_t s, std::uint64_t from, std::uint64_t last, Diff diff,
                        Counted counted) {
        // Allan term d_i starts at phase index i = k - 2m. Window j covers d_j..d_{j+m-1}.
        const std::uint64_t m = sizes_[s];
        Window w = windows_[s];
        double sum = 0.0;
        std::uint64_t terms = 0;
        for (std::uint64_t j = from; j <= last; ++j) {
            const std::uint64_t i = j - 2 * m;
            const double d = diff(j, j - m) - diff(j - m, j - 2 * m);
            if (i < m) {
                w.add(d);
            } else {
                const double old = diff(j - m, j - 2 * m) - diff(j - 2 * m, j - 3 * m);
                w.add(d - old);
            }
            if (i + 1 >= m && counted(j)) {
                sum += w.sum * w.sum;
                ++terms;
            }
        }
        windows_[s] = w;
        sums_[s].modified += sum;
        sums_[s].modified_terms += terms;
    }

    // The same sums, term by term, leaving out every term whose span holds a missing sample.
    // Used for the blocks where a term can touch one (rare), so the gap-free path stays fast.
    void push_terms_with_gaps(std::uint64_t first, std::uint64_t last) {
        const double* H = hi_.data();
        const double* L = lo_.data();
        const std::uint64_t* M = missing_before_.data();
        const std::uint64_t mask = mask_;
        auto diff = [H, L, mask](std::uint64_t b, std::uint64_t a) {
            return (H[b & mask] - H[a & mask]) + (L[b & mask] - L[a & mask]);
        };
        auto complete = [M, mask](std::uint64_t b, std::uint64_t a) { // samples a..b-1
            return M[b & mask] == M[a & mask];
        };
        for (std::size_t s = 0; s < sizes_.size(); ++s) {
            const std::uint64_t m = sizes_[s];
            Sums& acc = sums_[s];
            if (last < 2 * m) break;
            const std::uint64_t from = std::max<std::uint64_t>(first, 2 * m);
            for (std::uint64_t k = from; k <= last; ++k) {
                if (!complete(k, k - 2 * m)) continue;
                const double d = diff(k, k - m) - diff(k - m, k - 2 * m);
                acc.overlapping += d * d;
                ++acc.overlapping_terms;
            }
            if (hadamard_ && last >= 3 * m)
                for (std::uint64_t j = std::max<std::uint64_t>(first, 3 * m); j <= last; ++j) {
                    if (!complete(j, j - 3 * m)) continue;
                    const double d =
                        diff(j, j - m) - 2.0 * diff(j - m, j - 2 * m) + diff(j - 2 * m, j - 3 * m);
                    acc.hadamard += d * d;
                    ++acc.hadamard_terms;
                }
            if (modified_)
                slide_modified(s, from, last, diff,
                               [&](std::uint64_t j) { return complete(j, j + 1 - 3 * m); });
        }
    }

    std::vector<std::size_t> sizes_;
    bool modified_, hadamard_;
    std::vector<Sums> sums_;
    std::vector<Window> windows_;
    std::vector<double> hi_, lo_;
    std::vector<std::uint64_t> missing_before_; ///< missing samples before each phase point
    std::uint64_t mask_ = 0, k_ = 0, missing_ = 0;
    double origin_ = 0.0;
    bool have_origin_ = false;
};

/// The curve of `kind` from the accumulated sums: every size m with m <= largest and whose
/// clusters fit the record (sizes whose every cluster touches a gap are left out), with the
/// intervals of assign_intervals. With gaps, the complete samples count as the record length.
inline AllanCurve curve_from_sums(const StreamingAllan& allan, AllanKind kind,
                                  double sample_rate_hz, double confidence, std::size_t largest) {
    const std::uint64_t n = allan.count();
    const std::size_t spans = clusters_per_term(kind);
    AllanCurve curve{
        kind, sample_rate_hz, static_cast<std::size_t>(n - allan.missing()), confidence, {}};
    for (std::size_t s = 0; s < allan.sizes().size(); ++s) {
        const std::size_t m = allan.sizes()[s];
        if (m > largest || m * spans > n) break;
        const StreamingAllan::Sums& sums = allan.sums(s);
        AllanPoint pt;
        pt.m = m;
        pt.tau_s = static_cast<double>(m) / sample_rate_hz;
        const double mm = static_cast<double>(m);
        switch (kind) {
        case AllanKind::overlapping:
            pt.terms = sums.overlapping_terms;
            pt.variance = sums.overlapping / (2.0 * mm * mm * static_cast<double>(pt.terms));
            break;
        case AllanKind::modified:
            pt.terms = sums.modified_terms;
            pt.variance = sums.modified / (2.0 * mm * mm * mm * mm * static_cast<double>(pt.terms));
            break;
        case AllanKind::hadamard:
            pt.terms = sums.hadamard_terms;
            pt.variance = sums.hadamard / (6.0 * mm * mm * static_cast<double>(pt.terms));
            break;
        }
        if (pt.terms == 0) continue;
        pt.deviation = std::sqrt(pt.variance);
        curve.points.push_back(pt);
    }
    assign_intervals(curve);
    return curve;
}

} // namespace sensorflow::identification
