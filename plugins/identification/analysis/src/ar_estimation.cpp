#include "sensorflow/identification/ar_estimation.hpp"

#include "sensorflow/errors.hpp"
#include "sensorflow/identification/data_checks.hpp"
#include "sensorflow/identification/stationarity_transform.hpp"

#include <Eigen/Dense>

#include <algorithm>
#include <cmath>
#include <string>

namespace sensorflow::identification {
namespace {

void check_ar_input(std::span<const double> x, unsigned order, const char* what) {
    if (order == 0) throw ConfigError(std::string(what) + ": AR order must be at least 1");
    require_finite(x, what);
    require_length(x, minimum_samples_for(order + 1), what,
                   "AR(" + std::to_string(order) + ") estimation");
    require_not_constant(x, what);
}

std::vector<double> centred_copy(std::span<const double> x, bool demean) {
    std::vector<double> out(x.begin(), x.end());
    if (demean) {
        double mean = 0.0;
        for (double v : out) mean += v;
        mean /= static_cast<double>(out.size());
        for (double& v : out) v -= mean;
    }
    return out;
}

} // namespace

std::size_t minimum_samples_for(std::size_t parameters) {
    return std::max<std::size_t>(20, 10 * parameters);
}

ArEstimate yule_walker(std::span<const double> x, unsigned order,
                       const YuleWalkerOptions& options) {
    check_ar_input(x, order, "Yule-Walker");
    const auto y = centred_copy(x, options.demean);
    const std::size_t n = y.size();
    Eigen::VectorXd r(order + 1);
    for (unsigned k = 0; k <= order; ++k) {
        double sum = 0.0;
        for (std::size_t t = 0; t + k < n; ++t) sum += y[t] * y[t + k];
        const std::size_t denominator =
            (options.denominator == AutocovarianceDenominator::adjusted && k > 0) ? n - k : n;
        r(k) = sum / static_cast<double>(denominator);
    }
    Eigen::MatrixXd toeplitz(order, order);
    for (unsigned i = 0; i < order; ++i) {
        for (unsigned j = 0; j < order; ++j) toeplitz(i, j) = r(i > j ? i - j : j - i);
    }
    const Eigen::FullPivLU<Eigen::MatrixXd> lu(toeplitz);
    if (!lu.isInvertible()) {
        throw ProcessingError("Yule-Walker: autocovariance matrix is singular");
    }
    const Eigen::VectorXd rho = lu.solve(r.tail(order));
    ArEstimate estimate;
    estimate.ar.assign(rho.data(), rho.data() + rho.size());
    estimate.sigma2 = r(0) - r.tail(order).dot(rho);
    if (!(estimate.sigma2 > 0.0) || !std::isfinite(estimate.sigma2)) {
        throw ProcessingError("Yule-Walker: innovation variance came out " +
                              std::to_string(estimate.sigma2) + " (adjusted autocovariances are " +
                              "not positive definite here; use the mle denominator or Burg)");
    }
    return estimate;
}

ArEstimate burg(std::span<const double> x, unsigned order, bool demean) {
    check_ar_input(x, order, "Burg");
    const auto y = centred_copy(x, demean);
    const std::size_t n = y.size();
    // After stage m, forward[t] and backward[t] hold the order-m prediction errors f_t and b_{t-1}
    // aligned for t = m..n-1.
    std::vector<double> forward(y), backward(y);
    std::vector<double> pacf;
    double sigma2 = 0.0;
    for (unsigned m = 1; m <= order; ++m) {
        double cross = 0.0, power = 0.0;
        for (std::size_t t = m; t < n; ++t) {
            cross += forward[t] * backward[t - 1];
            power += forward[t] * forward[t] + backward[t - 1] * backward[t - 1];
        }
        if (!(power > 0.0))
            throw ProcessingError("Burg: prediction errors vanished at order " + std::to_string(m));
        const double k = 2.0 * cross / power;
        pacf.push_back(k);
        double next_power = 0.0;
        for (std::size_t t = n; t-- > m;) {
            const double f = forward[t], b = backward[t - 1];
            forward[t] = f - k * b;
            backward[t] = b - k * f;
            next_power += forward[t] * forward[t] + backward[t] * backward[t];
        }
        sigma2 = next_power / (2.0 * static_cast<double>(n - m));
    }
    ArEstimate estimate;
    estimate.ar = ar_from_partial_autocorrelations(pacf);
    estimate.sigma2 = sigma2;
    estimate.partial_autocorrelations = std::move(pacf);
    require_finite_result(sigma2, "Burg innovation variance");
    return estimate;
}

} // namespace sensorflow::identification
