#include "sensorflow/identification/autocorrelation.hpp"

#include "sensorflow/errors.hpp"
#include "sensorflow/identification/data_checks.hpp"

#include <boost/math/distributions/chi_squared.hpp>

#include <algorithm>
#include <cmath>
#include <string>

namespace sensorflow::identification {

std::vector<double> autocorrelation(std::span<const double> x, std::size_t max_lag) {
    require_finite(x, "autocorrelation");
    require_length(x, max_lag + 1, "autocorrelation", "the requested number of lags");
    require_not_constant(x, "autocorrelation");
    const std::size_t n = x.size();
    double mean = 0.0;
    for (double v : x) mean += v;
    mean /= static_cast<double>(n);
    std::vector<double> centred(n);
    for (std::size_t t = 0; t < n; ++t) centred[t] = x[t] - mean;
    std::vector<double> r(max_lag + 1);
    for (std::size_t k = 0; k <= max_lag; ++k) {
        double sum = 0.0;
        for (std::size_t t = 0; t + k < n; ++t) sum += centred[t] * centred[t + k];
        r[k] = sum;
    }
    const double r0 = r[0];
    for (double& v : r) v /= r0;
    return r;
}

LjungBoxTest ljung_box(std::span<const double> residuals, std::size_t lags,
                       std::size_t model_parameters) {
    if (lags <= model_parameters) {
        throw ConfigError("Ljung-Box test: " + std::to_string(lags) + " lags leave no degrees of " +
                          "freedom after " + std::to_string(model_parameters) +
                          " model parameters");
    }
    require_length(residuals, lags + 2, "Ljung-Box test", "the requested number of lags");
    const auto r = autocorrelation(residuals, lags);
    const auto n = static_cast<double>(residuals.size());
    double sum = 0.0;
    for (std::size_t k = 1; k <= lags; ++k) sum += r[k] * r[k] / (n - static_cast<double>(k));
    LjungBoxTest test;
    test.lags = lags;
    test.degrees_of_freedom = lags - model_parameters;
    test.statistic = n * (n + 2.0) * sum;
    const boost::math::chi_squared chi2(static_cast<double>(test.degrees_of_freedom));
    test.p_value = boost::math::cdf(boost::math::complement(chi2, test.statistic));
    return test;
}

WhitenessDiagnostics whiteness_diagnostics(std::span<const double> residuals,
                                           std::size_t model_parameters, std::size_t lags,
                                           double significance) {
    if (lags == 0)
        lags = std::max<std::size_t>(1, std::min<std::size_t>(10, residuals.size() / 5)) +
               model_parameters;
    WhitenessDiagnostics d;
    d.ljung_box = ljung_box(residuals, lags, model_parameters);
    const auto r = autocorrelation(residuals, lags);
    d.autocorrelation_bound = 1.96 / std::sqrt(static_cast<double>(residuals.size()));
    for (std::size_t k = 1; k <= lags; ++k) {
        if (std::abs(r[k]) > d.max_abs_autocorrelation) {
            d.max_abs_autocorrelation = std::abs(r[k]);
            d.lag_of_max = k;
        }
        if (std::abs(r[k]) > d.autocorrelation_bound) ++d.lags_outside_bound;
    }
    d.white = d.ljung_box.p_value >= significance;
    return d;
}

} // namespace sensorflow::identification
