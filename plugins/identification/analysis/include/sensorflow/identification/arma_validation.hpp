// Validation of an identified ARMA on other batches (the paper's "validated through comparison
// with several batches of empirical data"): the model is held fixed, the other record is
// filtered through it, and its likelihood and residual whiteness say whether it still fits.
#pragma once

#include "sensorflow/identification/arma_fit.hpp"

namespace sensorflow::identification {

struct ArmaValidation {
    std::size_t sample_count = 0;
    double log_likelihood = 0.0;            ///< at the model's own sigma2 and mean
    double log_likelihood_per_sample = 0.0; ///< comparable across records of any length
    /// Innovation variance this record would want, over the model's: near 1 when it fits.
    double variance_ratio = 0.0;
    std::vector<double> standardized_residuals;
    WhitenessDiagnostics whiteness;
};

/// Throws DataError for NaN (first index), constant or too-short records.
ArmaValidation validate_arma(const ArmaModel& model, std::span<const double> x,
                             std::size_t whiteness_lags = 0);

} // namespace sensorflow::identification
