#include "sensorflow/identification/polynomial_detrend.hpp"

#include "sensorflow/errors.hpp"
#include "sensorflow/identification/data_checks.hpp"

#include <Eigen/Dense>

#include <cmath>
#include <string>

namespace sensorflow::identification {

double PolynomialTrend::evaluate(double t_s) const {
    double value = 0.0;
    for (std::size_t k = coefficients.size(); k-- > 0;)
        value = value * (t_s - centre_s) + coefficients[k];
    return value;
}

Detrended detrend_polynomial(std::span<const double> x, unsigned degree, double sample_rate_hz) {
    require_sample_rate(sample_rate_hz);
    require_finite(x, "polynomial detrend");
    require_length(x, static_cast<std::size_t>(degree) + 2, "polynomial detrend",
                   "a degree-" + std::to_string(degree) + " trend with a residual");
    const auto n = static_cast<Eigen::Index>(x.size());
    const double centre_index = 0.5 * static_cast<double>(n - 1);
    const double half_width = std::max(centre_index, 1.0);
    Eigen::MatrixXd vandermonde(n, degree + 1);
    for (Eigen::Index i = 0; i < n; ++i) {
        const double u = (static_cast<double>(i) - centre_index) / half_width;
        double power = 1.0;
        for (unsigned k = 0; k <= degree; ++k, power *= u) vandermonde(i, k) = power;
    }
    const Eigen::Map<const Eigen::VectorXd> y(x.data(), n);
    const Eigen::VectorXd scaled = vandermonde.householderQr().solve(y);

    Detrended out;
    out.trend.centre_s = centre_index / sample_rate_hz;
    const double half_width_s = half_width / sample_rate_hz;
    for (unsigned k = 0; k <= degree; ++k) {
        const double c = scaled(k) / std::pow(half_width_s, static_cast<double>(k));
        require_finite_result(c, "trend coefficient " + std::to_string(k));
        out.trend.coefficients.push_back(c);
    }
    const Eigen::VectorXd residual = y - vandermonde * scaled;
    out.residuals.assign(residual.data(), residual.data() + n);
    return out;
}

} // namespace sensorflow::identification
