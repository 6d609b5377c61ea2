// ARMA(p,q) identification: Hannan-Rissanen start, exact maximum likelihood through the Kalman
// filter (arma_state_space.hpp), numerical-Hessian standard errors, BIC order selection and
// residual whiteness.
//
// The optimiser works on unconstrained parameters mapped through partial autocorrelations
// (stationarity_transform.hpp), so every trial model is stationary and invertible; the
// innovation variance is concentrated out of the likelihood and recovered in closed form. The
// maximum is the same as with sigma2 as a free parameter (as statsmodels' ARIMA fits it).
#pragma once

#include "sensorflow/identification/arma_state_space.hpp"
#include "sensorflow/identification/autocorrelation.hpp"
#include "sensorflow/identification/quasi_newton.hpp"

#include <span>
#include <string>
#include <vector>

namespace sensorflow::identification {

/// A fitted model: x_t - mean follows the ARMA with innovation variance sigma2.
struct ArmaModel {
    ArmaCoefficients coefficients;
    double sigma2 = 0.0;
    double mean = 0.0; ///< subtracted before filtering (0 with ArmaMean::zero)
    unsigned p() const { return static_cast<unsigned>(coefficients.ar.size()); }
    unsigned q() const { return static_cast<unsigned>(coefficients.ma.size()); }
};

struct HannanRissanenEstimate {
    ArmaCoefficients coefficients;
    double sigma2 = 0.0;
    unsigned long_ar_order = 0; ///< 0 for pure AR (plain least squares)
};

/// Hannan and Rissanen (1982): a long AR by Burg of order max(floor(ln(n)^2), 2 max(p, q)),
/// at most n / 10 - 1 (Burg's limit of 10 samples per parameter), gives innovation estimates; x_t
/// is then regressed by least squares (QR) on x_{t-1..t-p} and those innovations at t-1..t-q. No
/// demeaning. Not guaranteed stationary.
HannanRissanenEstimate hannan_rissanen(std::span<const double> x, unsigned p, unsigned q);

/// The series' mean: taken as zero, the sample mean removed first, or estimated jointly with
/// the coefficients by exact maximum likelihood (statsmodels' ARIMA trend = "c"). Sample and ML
/// means count as one parameter in AIC and BIC.
enum class ArmaMean { zero, sample, maximum_likelihood };

struct ArmaFitOptions {
    ArmaMean mean = ArmaMean::zero;
    /// Parameters removed before the fit (a detrend's polynomial), counted in AIC and BIC.
    unsigned removed_parameters = 0;
    std::size_t whiteness_lags = 0; ///< 0: whiteness_diagnostics' default
    /// Further starts, drawn at random inside the admissible region, for mixed models with
    /// p + q >= 3 on records of at most random_start_max_samples (see ArmaFit::starts).
    unsigned random_starts = 6;
    std::size_t random_start_max_samples = 2000;
    MinimizeOptions optimizer;
};

struct ArmaFit {
    ArmaModel model;
    HannanRissanenEstimate start;
    /// For ar..., ma..., sigma2 (and the mean, last, with ArmaMean::maximum_likelihood) from
    /// the inverse of the negative numerical Hessian of log L;
    /// empty when that Hessian is not negative definite (standard_error_problem says why).
    std::vector<double> standard_errors;
    std::string standard_error_problem;
    std::size_t sample_count = 0;
    double log_likelihood = 0.0;
    double bic = 0.0; ///< -2 log L + k ln n, k = p + q + 1 (+ the mean, + removed_parameters)
    double aic = 0.0; ///< -2 log L + 2 k
    bool converged = false;
    int iterations = 0;
    /// The optimiser starts from Hannan-Rissanen, from white noise and (p, q > 0) from the
    /// Hannan-Rissanen AR part without MA (and ArmaFitOptions::random_starts more for larger
    /// mixed models): the likelihood of a mixed model can have several maxima, and one start
    /// stops at whichever is nearest. The best converged one is kept.
    unsigned starts = 0;
    std::vector<double> standardized_residuals;
    WhitenessDiagnostics whiteness;
};

/// Throws ConfigError for orders that make no model, DataError for NaN (naming the first),
/// constant or too-short data (10 samples per parameter), ProcessingError for a non-finite
/// likelihood or a fit that did not converge.
ArmaFit fit_arma(std::span<const double> x, unsigned p, unsigned q,
                 const ArmaFitOptions& options = {});

struct OrderCandidate {
    unsigned p = 0, q = 0;
    double log_likelihood = 0.0;
    double bic = 0.0;
    std::string problem; ///< why the fit failed (then log_likelihood and bic are infinite)
};

struct OrderSelection {
    std::vector<OrderCandidate> candidates; ///< every (p, q) tried, in order p then q
    ArmaFit best;                           ///< the lowest BIC
};

/// Fits every ARMA(p, q) with p <= max_p, q <= max_q (including white noise, p = q = 0) and
/// keeps the lowest BIC. A candidate whose fit fails numerically is recorded with its problem
/// and skipped; ProcessingError only when every candidate fails.
OrderSelection select_arma_order(std::span<const double> x, unsigned max_p, unsigned max_q,
                                 const ArmaFitOptions& options = {});

} // namespace sensorflow::identification
