// FIR design: windowed-sinc low-pass (scipy.signal.firwin) and moving average.
#pragma once

#include <cstddef>
#include <optional>
#include <string_view>
#include <vector>

namespace sensorflow::dsp {

enum class WindowKind { hamming, blackman, kaiser };

struct Window {
    WindowKind kind = WindowKind::hamming;
    double kaiser_beta = 0.0; ///< shape of the Kaiser window; ignored by the others
};

/// "hamming", "blackman", "kaiser".
std::optional<WindowKind> parse_window_kind(std::string_view name);

/// Symmetric window of `length` points, as scipy.signal.get_window(..., fftbins=False).
std::vector<double> window_coefficients(const Window& window, std::size_t length);

/// Linear-phase low-pass of `numtaps` taps with cutoff (-6 dB) at `cutoff_hz`, normalised to unit
/// DC gain. Equals scipy.signal.firwin(numtaps, cutoff_hz, window=..., fs=fs_hz) (scale=True).
std::vector<double> design_fir_lowpass(std::size_t numtaps, double cutoff_hz, double fs_hz,
                                       const Window& window = {});

/// `length` equal taps summing to one: the mean of the last `length` samples.
std::vector<double> design_moving_average(std::size_t length);

} // namespace sensorflow::dsp
