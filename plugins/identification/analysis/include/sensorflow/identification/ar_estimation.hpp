// AR(p) estimation by Yule-Walker and by Burg. Both give stationary estimates (Yule-Walker
// with the biased "mle" autocovariances always, with the "adjusted" ones nearly always); Burg is
// the better of the two on short records (less bias near the unit circle).
#pragma once

#include <span>
#include <vector>

namespace sensorflow::identification {

struct ArEstimate {
    std::vector<double> ar;                       ///< x_t = ar_1 x_{t-1} + ... + e_t
    double sigma2 = 0.0;                          ///< innovation variance
    std::vector<double> partial_autocorrelations; ///< Burg's reflection coefficients (Burg only)
};

enum class AutocovarianceDenominator {
    adjusted, ///< sum / (n - k), statsmodels' yule_walker default "adjusted"
    mle       ///< sum / n, always positive definite: the textbook estimator (Brockwell and
              ///< Davis; R's ar.yw), statsmodels' "mle"
};

struct YuleWalkerOptions {
    AutocovarianceDenominator denominator = AutocovarianceDenominator::mle;
    bool demean = true;
};

/// Solves the Toeplitz Yule-Walker equations; sigma2 = r_0 - sum ar_k r_k. Throws DataError for
/// NaN, constant or too-short data (needs 10 (p + 1) samples) and ProcessingError when the
/// autocovariance matrix is singular or sigma2 comes out non-positive.
ArEstimate yule_walker(std::span<const double> x, unsigned order,
                       const YuleWalkerOptions& options = {});

/// Burg's method (Brockwell and Davis 2016, section 5.1.2): reflection coefficients minimising
/// the summed forward and backward prediction errors; sigma2 is their mean square at order p,
/// sum (f_t^2 + b_t^2) / (2 (n - p)), as statsmodels' burg.
ArEstimate burg(std::span<const double> x, unsigned order, bool demean = true);

/// The samples an estimator of `parameters` coefficients requires: 10 per parameter, at least 20.
std::size_t minimum_samples_for(std::size_t parameters);

} // namespace sensorflow::identification
