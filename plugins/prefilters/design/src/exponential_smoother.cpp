#include "sensorflow/dsp/exponential_smoother.hpp"

#include "sensorflow/dsp/filter_design_error.hpp"

#include <cmath>
#include <stdexcept>
#include <string>

namespace sensorflow::dsp {

double exponential_smoothing_alpha(double tau_s, double fs_hz) {
    if (!std::isfinite(fs_hz) || fs_hz <= 0.0)
        throw FilterDesignError("fs_hz", "sample rate fs_hz must be positive and finite");
    if (!std::isfinite(tau_s) || tau_s <= 0.0)
        throw FilterDesignError("tau_s", "time constant tau_s must be positive and finite, got " +
                                             std::to_string(tau_s) + " s");
    return -std::expm1(-1.0 / (fs_hz * tau_s));
}

SosSection exponential_smoothing_section(double tau_s, double fs_hz) {
    const double a = exponential_smoothing_alpha(tau_s, fs_hz);
    return {a, 0.0, 0.0, 1.0, a - 1.0, 0.0};
}

ExponentialSmoother::ExponentialSmoother(double alpha, double initial_output)
    : alpha_(alpha)
    , y_(initial_output) {
    if (!(alpha > 0.0 && alpha <= 1.0))
        throw FilterDesignError("alpha", "smoothing factor alpha must be in (0, 1], got " +
                                             std::to_string(alpha));
}

void ExponentialSmoother::process(std::span<const double> in, std::span<double> out) {
    if (in.size() != out.size())
        throw std::invalid_argument("ExponentialSmoother::process: input and output sizes differ");
    const double a = alpha_;
    double y = y_;
    for (std::size_t i = 0; i < in.size(); ++i) {
        y += a * (in[i] - y);
        out[i] = y;
    }
    y_ = y;
}

} // namespace sensorflow::dsp
