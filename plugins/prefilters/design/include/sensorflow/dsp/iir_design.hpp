// IIR design from physical parameters: analog prototype -> frequency transform -> bilinear
// transform with pre-warping -> second-order sections, reproducing scipy.signal's butter, cheby1
// (output='sos', fs=...) and iirnotch, including zpk2sos's 'nearest' pole-zero pairing, its
// section order (poles closest to the unit circle last) and the gain in the first section.
#pragma once

#include "sensorflow/dsp/sos.hpp"

namespace sensorflow::dsp {

inline constexpr int min_iir_order = 1;
inline constexpr int max_iir_order = 8;

/// Butterworth filter of `order` (1..8). `f1_hz` is the cutoff of a low/high-pass and the lower
/// edge of a band-pass/band-stop, `f2_hz` the upper band edge (not used by low/high-pass). All
/// frequencies must lie strictly inside (0, fs_hz / 2). Band-pass/band-stop have 2 * order poles.
/// Equals scipy.signal.butter(order, Wn, band, fs=fs_hz, output='sos').
Sos design_butterworth(Band band, int order, double f1_hz, double f2_hz, double fs_hz);

/// Chebyshev type I filter with `ripple_db` (> 0) of pass-band ripple; edges as for Butterworth
/// (the cutoff is where the response leaves the ripple band).
/// Equals scipy.signal.cheby1(order, ripple_db, Wn, band, fs=fs_hz, output='sos').
Sos design_chebyshev1(Band band, int order, double ripple_db, double f1_hz, double f2_hz,
                      double fs_hz);

/// Second-order notch at `f0_hz` with quality factor `quality` (= f0 / -3 dB bandwidth).
/// Equals scipy.signal.iirnotch(f0_hz, quality, fs=fs_hz) as one section.
SosSection design_notch(double f0_hz, double quality, double fs_hz);

} // namespace sensorflow::dsp
