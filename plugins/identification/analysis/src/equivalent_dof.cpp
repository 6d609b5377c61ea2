#include "sensorflow/identification/equivalent_dof.hpp"

#include "sensorflow/errors.hpp"

#include <boost/math/distributions/chi_squared.hpp>

#include <algorithm>
#include <cmath>
#include <string>

namespace sensorflow::identification {

PowerLawNoise noise_from_allan_variance_slope(double slope) {
    if (slope <= -1.5) return PowerLawNoise::white_phase;
    if (slope <= -0.5) return PowerLawNoise::white_frequency;
    if (slope <= 0.5) return PowerLawNoise::flicker_frequency;
    return PowerLawNoise::random_walk_frequency;
}

double overlapping_allan_edf(PowerLawNoise noise, std::size_t sample_count, std::size_t m) {
    // SP 1065 writes the formulas in phase points N = rate samples + 1.
    const double N = static_cast<double>(sample_count) + 1.0;
    const double mm = static_cast<double>(m);
    double edf = 1.0;
    switch (noise) {
    case PowerLawNoise::white_phase:
        edf = (N + 1.0) * (N - 2.0 * mm) / (2.0 * (N - mm));
        break;
    case PowerLawNoise::flicker_phase:
        edf = std::exp(std::sqrt(std::log((N - 1.0) / (2.0 * mm)) *
                                 std::log((2.0 * mm + 1.0) * (N - 1.0) / 4.0)));
        break;
    case PowerLawNoise::white_frequency:
        edf = (3.0 * (N - 1.0) / (2.0 * mm) - 2.0 * (N - 2.0) / N) * 4.0 * mm * mm /
              (4.0 * mm * mm + 5.0);
        break;
    case PowerLawNoise::flicker_frequency:
        edf = m == 1 ? 2.0 * (N - 2.0) * (N - 2.0) / (2.3 * N - 4.9)
                     : 5.0 * N * N / (4.0 * mm * (N + 3.0 * mm));
        break;
    case PowerLawNoise::random_walk_frequency:
        edf = (N - 2.0) / mm * ((N - 1.0) * (N - 1.0) - 3.0 * mm * (N - 1.0) + 4.0 * mm * mm) /
              ((N - 3.0) * (N - 3.0));
        break;
    }
    // The closed forms are fits; near the largest cluster sizes they may dip below one.
    return std::isfinite(edf) ? std::max(edf, 1.0) : 1.0;
}

double disjoint_terms_edf(std::size_t sample_count, std::size_t m) {
    const auto clusters = sample_count / m;
    return clusters > 2 ? static_cast<double>(clusters - 2) : 1.0;
}

VarianceInterval chi_square_variance_interval(double variance, double edf, double confidence) {
    if (!(confidence > 0.0 && confidence < 1.0)) {
        throw ConfigError("confidence level must lie strictly between 0 and 1, got " +
                          std::to_string(confidence));
    }
    if (!(edf > 0.0) || !std::isfinite(edf)) {
        throw ProcessingError("equivalent degrees of freedom must be positive, got " +
                              std::to_string(edf));
    }
    const boost::math::chi_squared chi2(edf);
    const double tail = 0.5 * (1.0 - confidence);
    return {edf * variance / boost::math::quantile(chi2, 1.0 - tail),
            edf * variance / boost::math::quantile(chi2, tail)};
}

} // namespace sensorflow::identification
