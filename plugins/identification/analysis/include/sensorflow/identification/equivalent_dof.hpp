// Equivalent degrees of freedom (EDF) of Allan-family variance estimates and the chi-square
// confidence intervals they give.
//
// Overlapping Allan variance: the closed forms of NIST SP 1065 (Riley 2008, section 5.3.3, after
// Howe, Allan and Barnes), one per power-law noise type. Modified Allan and overlapping Hadamard
// variance: a documented simpler, conservative choice, the number of disjoint (non-overlapping)
// difference terms, floor(n / m) - 2. It ignores the information the overlapping terms add, so
// their intervals come out wider than Greenhall's exact EDF, never narrower.
#pragma once

#include <cstddef>

namespace sensorflow::identification {

/// Power-law noise of the rate (frequency) samples, named as in the time and frequency
/// literature; in inertial terms: white_phase = quantization, white_frequency = angle random
/// walk, flicker_frequency = bias instability, random_walk_frequency = rate random walk.
enum class PowerLawNoise {
    white_phase,          ///< Allan variance ~ tau^-2
    flicker_phase,        ///< ~ tau^-2 (log-corrected); not separable from white_phase by slope
    white_frequency,      ///< ~ tau^-1
    flicker_frequency,    ///< ~ tau^0
    random_walk_frequency ///< ~ tau^+1
};

/// The noise type whose Allan-variance log-log slope is nearest to `slope` (rate ramps, slope
/// +2, map to random_walk_frequency). Slopes near -2 give white_phase.
PowerLawNoise noise_from_allan_variance_slope(double slope);

/// NIST SP 1065 EDF of the overlapping Allan variance at cluster size m from n rate samples
/// (n + 1 phase points). Never below 1.
double overlapping_allan_edf(PowerLawNoise noise, std::size_t sample_count, std::size_t m);

/// Conservative EDF for modified Allan and overlapping Hadamard variance (see file comment).
double disjoint_terms_edf(std::size_t sample_count, std::size_t m);

struct VarianceInterval {
    double low = 0.0;
    double high = 0.0;
};

/// Two-sided chi-square interval of a variance estimated with `edf` degrees of freedom:
/// [edf s^2 / chi2_{(1+c)/2}, edf s^2 / chi2_{(1-c)/2}] for confidence c in (0, 1).
VarianceInterval chi_square_variance_interval(double variance, double edf, double confidence);

} // namespace sensorflow::identification
