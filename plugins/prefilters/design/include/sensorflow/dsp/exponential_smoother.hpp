// First-order exponential smoothing from a time constant.
#pragma once

#include "sensorflow/dsp/sos.hpp"

#include <span>

namespace sensorflow::dsp {

/// Smoothing factor a = 1 - exp(-dt / tau), dt = 1 / fs_hz, of y[n] = y[n-1] + a (x[n] - y[n-1]).
///
/// Discretisation: it is the exact (zero-order-hold) solution of the first-order lag
/// tau dy/dt + y = x over one sample period when x is constant over (t[n-1], t[n]] at the value
/// x[n]; unity DC gain, and a step reaches 1 - 1/e of its height after tau seconds. a is computed
/// with expm1 so that it stays accurate when tau spans many samples (a << 1).
/// Throws FilterDesignError for tau_s <= 0 ("tau_s") or fs_hz <= 0 ("fs_hz").
double exponential_smoothing_alpha(double tau_s, double fs_hz);

/// The same filter as one section [a, 0, 0, 1, a - 1, 0] (scipy: lfilter([a], [1, a - 1], x)).
SosSection exponential_smoothing_section(double tau_s, double fs_hz);

/// y += a (x - y), one multiply-add per sample.
class ExponentialSmoother {
public:
    /// `alpha` in (0, 1]; throws FilterDesignError ("alpha") otherwise.
    explicit ExponentialSmoother(double alpha, double initial_output = 0.0);

    double alpha() const { return alpha_; }
    double output() const { return y_; }
    /// Restarts from `initial_output` (the first input is the usual choice).
    void reset(double initial_output = 0.0) { y_ = initial_output; }

    /// Filters `in` into `out` (same size; may be the very same memory).
    void process(std::span<const double> in, std::span<double> out);

private:
    double alpha_;
    double y_;
};

} // namespace sensorflow::dsp
