// Sample autocorrelation and the residual whiteness checks of an identified model.
#pragma once

#include <cstddef>
#include <span>
#include <vector>

namespace sensorflow::identification {

/// r_k = sum_t (x_t - mean)(x_{t+k} - mean) / sum_t (x_t - mean)^2 for k = 0..max_lag
/// (denominator n at every lag, as statsmodels' acf with adjusted=False).
std::vector<double> autocorrelation(std::span<const double> x, std::size_t max_lag);

struct LjungBoxTest {
    std::size_t lags = 0;
    std::size_t degrees_of_freedom = 0; ///< lags - model parameters
    double statistic = 0.0;             ///< Q = n (n + 2) sum_{k=1}^{h} r_k^2 / (n - k)
    double p_value = 0.0;               ///< chi-square survival function of Q
};

/// Ljung-Box portmanteau test over lags 1..lags of residuals of a model with
/// `model_parameters` fitted ARMA coefficients (p + q). Throws ConfigError when
/// lags <= model_parameters, DataError for too-short, non-finite or constant residuals.
LjungBoxTest ljung_box(std::span<const double> residuals, std::size_t lags,
                       std::size_t model_parameters);

struct WhitenessDiagnostics {
    LjungBoxTest ljung_box;
    double max_abs_autocorrelation = 0.0; ///< over lags 1..lags
    std::size_t lag_of_max = 0;
    double autocorrelation_bound = 0.0; ///< 1.96 / sqrt(n): the 95% band of white noise
    std::size_t lags_outside_bound = 0;
    /// Ljung-Box p-value >= significance (the ACF band is reported, not used: with h lags about
    /// 5% of them leave it for white noise).
    bool white = false;
};

/// Default lags: min(10, n / 5) + model_parameters, as a common choice (Box, Jenkins, Reinsel).
WhitenessDiagnostics whiteness_diagnostics(std::span<const double> residuals,
                                           std::size_t model_parameters, std::size_t lags = 0,
                                           double significance = 0.05);

} // namespace sensorflow::identification
