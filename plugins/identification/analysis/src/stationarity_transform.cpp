#include "sensorflow/identification/stationarity_transform.hpp"

#include "sensorflow/errors.hpp"

#include <cmath>
#include <string>

namespace sensorflow::identification {
namespace {

std::vector<double> negated(std::span<const double> v) {
    std::vector<double> out(v.begin(), v.end());
    for (double& x : out) x = -x;
    return out;
}

} // namespace

std::vector<double> ar_from_partial_autocorrelations(std::span<const double> pacf) {
    std::vector<double> phi;
    for (std::size_t k = 0; k < pacf.size(); ++k) {
        std::vector<double> next(k + 1);
        for (std::size_t j = 0; j < k; ++j) next[j] = phi[j] - pacf[k] * phi[k - 1 - j];
        next[k] = pacf[k];
        phi = std::move(next);
    }
    return phi;
}

std::vector<double> partial_autocorrelations_from_ar(std::span<const double> ar) {
    std::vector<double> phi(ar.begin(), ar.end());
    std::vector<double> pacf(ar.size());
    for (std::size_t k = phi.size(); k-- > 0;) {
        const double r = phi[k];
        if (!(std::abs(r) < 1.0)) {
            throw DataError("AR polynomial is not stationary (partial autocorrelation " +
                            std::to_string(k + 1) + " is " + std::to_string(r) + ")");
        }
        pacf[k] = r;
        std::vector<double> lower(k);
        for (std::size_t j = 0; j < k; ++j)
            lower[j] = (phi[j] + r * phi[k - 1 - j]) / (1.0 - r * r);
        phi = std::move(lower);
    }
    return pacf;
}

bool is_stationary(std::span<const double> ar) {
    try {
        partial_autocorrelations_from_ar(ar);
        return true;
    } catch (const DataError&) {
        return false;
    }
}

std::vector<double> constrain_stationary(std::span<const double> unconstrained) {
    std::vector<double> pacf(unconstrained.size());
    for (std::size_t k = 0; k < pacf.size(); ++k) {
        pacf[k] = unconstrained[k] / std::sqrt(1.0 + unconstrained[k] * unconstrained[k]);
    }
    return ar_from_partial_autocorrelations(pacf);
}

std::vector<double> unconstrain_stationary(std::span<const double> ar) {
    auto pacf = partial_autocorrelations_from_ar(ar);
    for (double& r : pacf) r = r / std::sqrt(1.0 - r * r);
    return pacf;
}

std::vector<double> constrain_invertible(std::span<const double> unconstrained) {
    return negated(constrain_stationary(unconstrained));
}

std::vector<double> unconstrain_invertible(std::span<const double> ma) {
    return unconstrain_stationary(negated(ma));
}

bool is_invertible(std::span<const double> ma) {
    return is_stationary(negated(ma));
}

} // namespace sensorflow::identification
