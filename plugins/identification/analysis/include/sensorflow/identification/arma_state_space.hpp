// Exact Gaussian likelihood of a zero-mean stationary ARMA(p,q) through a Kalman filter on its
// state-space form (Harvey 1989, section 3.4; Durbin and Koopman 2012, section 3.4):
//   x_t = phi_1 x_{t-1} + ... + phi_p x_{t-p} + e_t + theta_1 e_{t-1} + ... + theta_q e_{t-q}
//   state a_t of size r = max(p, q + 1):  a_{t+1} = T a_t + R e_{t+1},  x_t = a_t[0],
//   T = [phi | I; 0] (phi in the first column, ones on the super-diagonal),
//   R = (1, theta_1, ..., theta_{r-1})',  P_0 from the Lyapunov equation P = T P T' + R R'.
// The filter runs with var(e) = 1; the innovation variance then factors out of the likelihood:
//   F_t scaled innovation variances, v_t innovations, n samples,
//   sigma2_hat = sum v_t^2 / F_t / n, and for any sigma2
//   log L = -n/2 log(2 pi) - 1/2 sum log(sigma2 F_t) - 1/2 sum v_t^2 / (sigma2 F_t).
#pragma once

#include <span>
#include <vector>

namespace sensorflow::identification {

struct ArmaCoefficients {
    std::vector<double> ar; ///< phi_1..phi_p
    std::vector<double> ma; ///< theta_1..theta_q
};

struct ArmaInnovations {
    std::vector<double> innovations;      ///< v_t = x_t - E[x_t | x_<t]
    std::vector<double> scaled_variances; ///< F_t = var(v_t) / sigma2
    double sum_log_scaled_variances = 0.0;
    double sum_scaled_squares = 0.0; ///< sum v_t^2 / F_t
    std::size_t size() const { return innovations.size(); }
    double concentrated_sigma2() const;
    /// log L at the given innovation variance.
    double log_likelihood(double sigma2) const;
    /// log L at sigma2 = concentrated_sigma2() (the profile likelihood).
    double concentrated_log_likelihood() const;
    /// v_t / sqrt(sigma2 F_t): N(0, 1) and white when the model is right.
    std::vector<double> standardized(double sigma2) const;
};

/// Runs the filter. Throws DataError for NaN samples and ConfigError for a non-stationary AR
/// part (the stationary initial covariance does not exist). MA invertibility is not required
/// for the likelihood.
ArmaInnovations arma_innovations(std::span<const double> x, const ArmaCoefficients& model);

/// Autocovariances gamma_0..gamma_max_lag of the ARMA for innovation variance `sigma2`
/// (from the stationary state covariance).
std::vector<double> arma_autocovariance(const ArmaCoefficients& model, double sigma2,
                                        std::size_t max_lag);

} // namespace sensorflow::identification
