#include "sensorflow/identification/arma_validation.hpp"

#include "sensorflow/errors.hpp"
#include "sensorflow/identification/ar_estimation.hpp"
#include "sensorflow/identification/data_checks.hpp"

namespace sensorflow::identification {

ArmaValidation validate_arma(const ArmaModel& model, std::span<const double> x,
                             std::size_t whiteness_lags) {
    require_finite(x, "ARMA validation");
    require_length(x, minimum_samples_for(model.p() + model.q() + 1), "ARMA validation",
                   "validating the model");
    require_not_constant(x, "ARMA validation");
    if (!(model.sigma2 > 0.0)) {
        throw ConfigError("ARMA validation: the model's innovation variance must be positive");
    }
    std::vector<double> centred(x.begin(), x.end());
    for (double& v : centred) v -= model.mean;
    const ArmaInnovations innovations = arma_innovations(centred, model.coefficients);

    ArmaValidation validation;
    validation.sample_count = x.size();
    validation.log_likelihood = innovations.log_likelihood(model.sigma2);
    validation.log_likelihood_per_sample =
        validation.log_likelihood / static_cast<double>(x.size());
    validation.variance_ratio = innovations.concentrated_sigma2() / model.sigma2;
    require_finite_result(validation.log_likelihood, "validation log-likelihood");
    validation.standardized_residuals = innovations.standardized(model.sigma2);
    validation.whiteness = whiteness_diagnostics(validation.standardized_residuals,
                                                 model.p() + model.q(), whiteness_lags);
    return validation;
}

} // namespace sensorflow::identification
