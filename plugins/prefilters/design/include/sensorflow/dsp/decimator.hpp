// Anti-aliased decimation by an integer factor, streaming
// (scipy.signal.decimate(x, q, n, ftype, zero_phase=False)).
#pragma once

#include "sensorflow/dsp/fir_filter.hpp"
#include "sensorflow/dsp/sos_filter.hpp"

#include <cstddef>
#include <optional>
#include <span>
#include <variant>
#include <vector>

namespace sensorflow::dsp {

/// Low-pass filter, then keep samples 0, q, 2q, ... of the stream (counted across all spans).
class Decimator {
public:
    /// scipy's ftype='iir': Chebyshev I of `order` (scipy's n, default 8), 0.05 dB ripple,
    /// cutoff 0.8 / q of Nyquist. Throws FilterDesignError ("factor", "order").
    static Decimator chebyshev(int factor, int order = 8);
    /// scipy's ftype='fir': firwin(order + 1, 1 / q) with a Hamming window, order (scipy's n)
    /// defaulting to 20 q. Only the kept outputs are computed.
    static Decimator fir(int factor, std::optional<int> order = std::nullopt);

    int factor() const { return factor_; }
    /// Outputs the next process() call makes from `input_count` inputs.
    std::size_t output_count(std::size_t input_count) const;
    /// Filters `in` and writes the kept samples to the front of `out`, which needs
    /// output_count(in.size()) elements (std::invalid_argument otherwise); returns that count.
    std::size_t process(std::span<const double> in, std::span<double> out);
    /// Back to rest, the next input being sample 0 again.
    void reset();
    /// As if the constant `x0` had been there forever, keeping the phase: the restart after
    /// missing samples.
    void restart_steady_state(double x0);

private:
    Decimator(int factor, std::variant<SosFilter, FirFilter> filter);

    int factor_;
    std::variant<SosFilter, FirFilter> filter_;
    std::size_t phase_ = 0;       ///< index of the next input modulo factor_
    std::vector<double> scratch_; ///< IIR output block, sized once
};

} // namespace sensorflow::dsp
