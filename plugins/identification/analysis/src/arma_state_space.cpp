#include "sensorflow/identification/arma_state_space.hpp"

#include "sensorflow/errors.hpp"
#include "sensorflow/identification/data_checks.hpp"
#include "sensorflow/identification/stationarity_transform.hpp"

#include <Eigen/Dense>

#include <boost/math/constants/constants.hpp>

#include <algorithm>
#include <cmath>

namespace sensorflow::identification {
namespace {

struct StateSpace {
    Eigen::MatrixXd T;
    Eigen::VectorXd R;
};

StateSpace harvey_form(const ArmaCoefficients& model) {
    const std::size_t r = std::max(model.ar.size(), model.ma.size() + 1);
    const auto ri = static_cast<Eigen::Index>(r);
    StateSpace ss{Eigen::MatrixXd::Zero(ri, ri), Eigen::VectorXd::Zero(ri)};
    for (std::size_t i = 0; i < model.ar.size(); ++i)
        ss.T(static_cast<Eigen::Index>(i), 0) = model.ar[i];
    for (Eigen::Index i = 0; i + 1 < ri; ++i) ss.T(i, i + 1) = 1.0;
    ss.R(0) = 1.0;
    for (std::size_t j = 0; j < model.ma.size(); ++j)
        ss.R(static_cast<Eigen::Index>(j + 1)) = model.ma[j];
    return ss;
}

// vec(P) = (I - T (x) T)^{-1} vec(R R'): r is small (a few states), so the direct Kronecker
// solve is both exact and cheap.
Eigen::MatrixXd stationary_covariance(const StateSpace& ss) {
    const Eigen::Index r = ss.T.rows();
    Eigen::MatrixXd kron(r * r, r * r);
    for (Eigen::Index i = 0; i < r; ++i) {
        for (Eigen::Index j = 0; j < r; ++j) kron.block(i * r, j * r, r, r) = ss.T(i, j) * ss.T;
    }
    const Eigen::MatrixXd Q = ss.R * ss.R.transpose();
    const Eigen::VectorXd vecP = (Eigen::MatrixXd::Identity(r * r, r * r) - kron)
                                     .partialPivLu()
                                     .solve(Eigen::Map<const Eigen::VectorXd>(Q.data(), r * r));
    Eigen::MatrixXd P = Eigen::Map<const Eigen::MatrixXd>(vecP.data(), r, r);
    return 0.5 * (P + P.transpose());
}

void require_stationary(const ArmaCoefficients& model) {
    if (!is_stationary(model.ar)) {
        throw ConfigError("ARMA likelihood: the AR part is not stationary, so the process has no "
                          "stationary distribution to start the filter from");
    }
}

} // namespace

double ArmaInnovations::concentrated_sigma2() const {
    return sum_scaled_squares / static_cast<double>(size());
}

double ArmaInnovations::log_likelihood(double sigma2) const {
    const auto n = static_cast<double>(size());
    return -0.5 * n * std::log(2.0 * boost::math::constants::pi<double>()) -
           0.5 * (sum_log_scaled_variances + n * std::log(sigma2)) -
           0.5 * sum_scaled_squares / sigma2;
}

double ArmaInnovations::concentrated_log_likelihood() const {
    return log_likelihood(concentrated_sigma2());
}

std::vector<double> ArmaInnovations::standardized(double sigma2) const {
    std::vector<double> out(size());
    for (std::size_t t = 0; t < size(); ++t) {
        out[t] = innovations[t] / std::sqrt(sigma2 * scaled_variances[t]);
    }
    return out;
}

ArmaInnovations arma_innovations(std::span<const double> x, const ArmaCoefficients& model) {
    require_finite(x, "ARMA likelihood");
    require_stationary(model);
    const StateSpace ss = harvey_form(model);
    const Eigen::Index r = ss.T.rows();
    Eigen::MatrixXd P = stationary_covariance(ss);
    const Eigen::MatrixXd Q = ss.R * ss.R.transpose();
    Eigen::VectorXd a = Eigen::VectorXd::Zero(r);
    Eigen::VectorXd gain(r), Ta(r);
    Eigen::MatrixXd TP(r, r);

    ArmaInnovations out;
    out.innovations.resize(x.size());
    out.scaled_variances.resize(x.size());
    // The Riccati recursion of a stationary model converges; once F and the gain stop changing
    // (to 1e-14 relative) the filter is in steady state and only the state needs updating,
    // which makes long records and order searches cheap without changing the result beyond
    // rounding.
    bool steady = false;
    double previous_F = 0.0;
    Eigen::VectorXd previous_gain = Eigen::VectorXd::Zero(r);
    for (std::size_t t = 0; t < x.size(); ++t) {
        const double v = x[t] - a(0);
        const double F = P(0, 0);
        if (!(F > 0.0)) {
            throw ProcessingError(
                "ARMA likelihood: innovation variance lost positivity at sample " +
                std::to_string(t));
        }
        out.innovations[t] = v;
        out.scaled_variances[t] = F;
        out.sum_log_scaled_variances += std::log(F);
        out.sum_scaled_squares += v * v / F;
        // Predict a_{t+1|t} and P_{t+1|t} directly from a_{t|t-1}, P_{t|t-1} (Z = e_1').
        if (!steady) {
            TP.noalias() = ss.T * P;
            gain = TP.col(0) / F;
        }
        Ta.noalias() = ss.T * a;
        a = Ta + gain * v;
        if (steady) continue;
        P.noalias() = TP * ss.T.transpose();
        P.noalias() -= gain * gain.transpose() * F;
        P += Q;
        P = 0.5 * (P + P.transpose()).eval();
        steady = std::abs(F - previous_F) <= 1e-14 * F &&
                 (gain - previous_gain).lpNorm<Eigen::Infinity>() <=
                     1e-14 * (1.0 + gain.lpNorm<Eigen::Infinity>());
        previous_F = F;
        previous_gain = gain;
    }
    return out;
}

std::vector<double> arma_autocovariance(const ArmaCoefficients& model, double sigma2,
                                        std::size_t max_lag) {
    require_stationary(model);
    const StateSpace ss = harvey_form(model);
    const Eigen::MatrixXd P = stationary_covariance(ss);
    std::vector<double> gamma(max_lag + 1);
    Eigen::MatrixXd Tk = P; // T^k P
    for (std::size_t k = 0; k <= max_lag; ++k) {
        gamma[k] = sigma2 * Tk(0, 0);
        Tk = ss.T * Tk;
    }
    return gamma;
}

} // namespace sensorflow::identification
