// Streaming FIR filtering (scipy.signal.lfilter(taps, 1.0, x)).
#pragma once

#include <cstddef>
#include <span>
#include <vector>

namespace sensorflow::dsp {

/// y[n] = sum_k taps[k] x[n - k], starting from rest (x[n] = 0 for n < 0). The history lives in a
/// doubled ring buffer, so the last `taps.size()` inputs are always contiguous and newest first:
/// no copy or allocation per sample. Bit-identical output however the input is cut into spans.
class FirFilter {
public:
    /// Throws FilterDesignError for empty or non-finite taps.
    explicit FirFilter(std::vector<double> taps);

    const std::vector<double>& taps() const { return taps_; }
    void reset();

    /// Filters `in` into `out` (same size; may be the very same memory).
    void process(std::span<const double> in, std::span<double> out);

    /// One sample in, without computing the output (used to skip outputs when decimating).
    void push(double x) {
        position_ = position_ == 0 ? taps_.size() - 1 : position_ - 1;
        history_[position_] = x;
        history_[position_ + taps_.size()] = x;
    }
    /// A history of `x0` only: the steady state of a constant input (lfilter_zi * x0).
    void fill(double x0) {
        for (std::size_t i = 0; i < taps_.size(); ++i) push(x0);
    }
    /// Output for the newest sample pushed.
    double output() const;

private:
    std::vector<double> taps_;
    std::vector<double> history_; ///< 2 * taps copies: window [position_, position_ + taps)
    std::size_t position_ = 0;
};

} // namespace sensorflow::dsp
