// Fit of the standard noise terms to a whole overlapping Allan variance curve.
//
// Model: s^2(tau) = sum_j c_j f_j(tau) [+ sigma^2 g(tau; T)], with c_j the squared terms and f_j
// their shapes (allan_noise_model.hpp), solved by non-negative least squares on the variance,
// each point weighted by 1 / (s^2 sqrt(2 / edf + d^2)): the chi-square estimate has relative
// standard deviation sqrt(2 / edf), and d is the relative discrepancy between model and curve
// that this scatter does not explain (estimated each round so that the weighted residuals have
// the chi-square of their degrees of freedom; 0 when the model fits within the scatter). With
// d = 0 this is the fit in relative error that trusts the well-averaged short cluster times
// most; a model that cannot follow the curve exactly (a real sensor's is never exactly the sum
// of the IEEE terms) gets d > 0, which caps any point's weight at 1 / d, so a few short cluster
// times with huge EDF cannot drag the curve away from all the others. s^2 in the weight is
// first the measured variance, then (five more rounds) the fitted model's, which removes the
// low bias that weighting by the noisy measurement itself causes. The Gauss-Markov correlation time
// T enters non-linearly: a log-spaced scan over T, each candidate solved by NNLS, then a
// golden-section refinement of log T around the best candidate.
#pragma once

#include "sensorflow/identification/allan_deviation.hpp"
#include "sensorflow/identification/allan_noise_model.hpp"

#include <string>
#include <vector>

namespace sensorflow::identification {

struct NoiseFitOptions {
    bool quantization = true;
    bool angle_random_walk = true;
    bool bias_instability = true;
    bool rate_random_walk = true;
    bool rate_ramp = true;
    bool gauss_markov = false;
    /// Range scanned for T, as multiples of the shortest and longest cluster time on the curve.
    double gauss_markov_scan_below = 1.0;
    double gauss_markov_scan_above = 1.0;
    std::string rate_unit; ///< e.g. "deg/s"; only used for the reported units
};

struct ReportedNoiseTerm {
    NoiseTerm term = NoiseTerm::angle_random_walk;
    bool fitted = false;       ///< enabled in the options
    QuantityWithUnit quantity; ///< value 0 when NNLS dropped the term
};

struct NoiseFitResult {
    NoiseTermValues values;
    std::vector<ReportedNoiseTerm> terms; ///< the five standard terms, in NoiseTerm order
    bool gauss_markov_fitted = false;
    std::string rate_unit;
    double weighted_residual_norm = 0.0;
    double relative_discrepancy = 0.0;   ///< d above (0.01: the model misses by ~1 % beyond noise)
    std::vector<double> model_deviation; ///< fitted deviation at each curve point
    DiscreteNoiseModel discrete;         ///< for the curve's sample rate
};

/// Throws ConfigError when the curve is not an overlapping Allan curve or no term is enabled,
/// DataError when it has fewer points than free parameters (or any point has zero variance).
NoiseFitResult fit_allan_noise(const AllanCurve& curve, const NoiseFitOptions& options = {});

} // namespace sensorflow::identification
