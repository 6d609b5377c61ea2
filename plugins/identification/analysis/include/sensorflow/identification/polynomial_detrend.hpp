// Polynomial detrending before identification (the paper removes the DC trend of the gyro
// offset before fitting an ARMA to what is left).
//
// Least squares by Householder QR on powers of centred, scaled time u = (t - t_c) / h in [-1, 1]
// (t_c the record's middle, h half its duration): raw powers of t in seconds make a Vandermonde
// matrix whose condition number explodes with the degree and the record length.
#pragma once

#include <span>
#include <vector>

namespace sensorflow::identification {

struct PolynomialTrend {
    /// trend(t) = sum_k coefficients[k] (t - centre_s)^k, t in s from the first sample;
    /// coefficient k in (sample unit) / s^k.
    std::vector<double> coefficients;
    double centre_s = 0.0;
    double evaluate(double t_s) const;
};

struct Detrended {
    PolynomialTrend trend;
    std::vector<double> residuals; ///< samples minus the trend
};

/// Throws ConfigError for a bad sample rate, DataError for NaN (first index) or fewer than
/// degree + 2 samples.
Detrended detrend_polynomial(std::span<const double> x, unsigned degree, double sample_rate_hz);

} // namespace sensorflow::identification
