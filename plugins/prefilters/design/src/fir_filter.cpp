#include "sensorflow/dsp/fir_filter.hpp"

#include "sensorflow/dsp/filter_design_error.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace sensorflow::dsp {

FirFilter::FirFilter(std::vector<double> taps)
    : taps_(std::move(taps)) {
    if (taps_.empty()) throw FilterDesignError("taps", "an FIR filter needs at least one tap");
    if (!std::all_of(taps_.begin(), taps_.end(), [](double t) { return std::isfinite(t); }))
        throw FilterDesignError("taps", "FIR taps must be finite");
    history_.assign(2 * taps_.size(), 0.0);
}

void FirFilter::reset() {
    std::fill(history_.begin(), history_.end(), 0.0);
    position_ = 0;
}

double FirFilter::output() const {
    // Four partial sums break the add chain so the loop runs at throughput, not latency.
    const double* window = history_.data() + position_; // window[k] = x[n - k]
    const double* taps = taps_.data();
    const std::size_t length = taps_.size();
    double s0 = 0.0, s1 = 0.0, s2 = 0.0, s3 = 0.0;
    std::size_t k = 0;
    for (; k + 4 <= length; k += 4) {
        s0 += taps[k] * window[k];
        s1 += taps[k + 1] * window[k + 1];
        s2 += taps[k + 2] * window[k + 2];
        s3 += taps[k + 3] * window[k + 3];
    }
    for (; k < length; ++k) s0 += taps[k] * window[k];
    return (s0 + s1) + (s2 + s3);
}

void FirFilter::process(std::span<const double> in, std::span<double> out) {
    if (in.size() != out.size())
        throw std::invalid_argument("FirFilter::process: input and output sizes differ");
    for (std::size_t i = 0; i < in.size(); ++i) {
        push(in[i]);
        out[i] = output();
    }
}

} // namespace sensorflow::dsp
