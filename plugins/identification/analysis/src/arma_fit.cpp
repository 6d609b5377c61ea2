#include "sensorflow/identification/arma_fit.hpp"

#include "sensorflow/errors.hpp"
#include "sensorflow/identification/ar_estimation.hpp"
#include "sensorflow/identification/data_checks.hpp"
#include "sensorflow/identification/stationarity_transform.hpp"

#include <Eigen/Dense>

#include <algorithm>
#include <cmath>
#include <limits>
#include <optional>
#include <random>
#include <string>
#include <utility>

namespace sensorflow::identification {
namespace {

std::string order_name(unsigned p, unsigned q) {
    return "ARMA(" + std::to_string(p) + "," + std::to_string(q) + ")";
}

void check_arma_input(std::span<const double> x, unsigned p, unsigned q) {
    require_finite(x, order_name(p, q));
    require_length(x, minimum_samples_for(p + q + 1), order_name(p, q),
                   "fitting " + order_name(p, q));
    require_not_constant(x, order_name(p, q));
}

ArmaCoefficients coefficients_from_unconstrained(const Eigen::VectorXd& u, unsigned p, unsigned q) {
    const std::span<const double> all(u.data(), static_cast<std::size_t>(u.size()));
    return {constrain_stationary(all.subspan(0, p)), constrain_invertible(all.subspan(p, q))};
}

// Starting values must be strictly inside the admissible region; a Hannan-Rissanen estimate
// outside it (possible on short records) starts from white noise instead.
Eigen::VectorXd unconstrained_start(const ArmaCoefficients& start, unsigned p, unsigned q) {
    Eigen::VectorXd u = Eigen::VectorXd::Zero(p + q);
    if (!is_stationary(start.ar) || !is_invertible(start.ma)) return u;
    const auto u_ar = unconstrain_stationary(start.ar);
    const auto u_ma = unconstrain_invertible(start.ma);
    for (unsigned i = 0; i < p; ++i) u(i) = std::clamp(u_ar[i], -20.0, 20.0);
    for (unsigned j = 0; j < q; ++j) u(p + j) = std::clamp(u_ma[j], -20.0, 20.0);
    return u;
}

std::vector<double> shifted(std::span<const double> x, double shift) {
    std::vector<double> y(x.begin(), x.end());
    for (double& v : y) v -= shift;
    return y;
}

// log L over (ar..., ma..., sigma2 [, mean shift]); NaN outside the admissible region. `x` is
// the series minus its sample mean; the shift, when estimated, is the ML mean's distance from it.
double full_log_likelihood(std::span<const double> x, const Eigen::VectorXd& theta, unsigned p,
                           unsigned q, bool with_mean) {
    const double sigma2 = theta(p + q);
    ArmaCoefficients c{{theta.data(), theta.data() + p}, {theta.data() + p, theta.data() + p + q}};
    if (!(sigma2 > 0.0) || !is_stationary(c.ar)) return std::numeric_limits<double>::quiet_NaN();
    if (!with_mean) return arma_innovations(x, c).log_likelihood(sigma2);
    return arma_innovations(shifted(x, theta(p + q + 1)), c).log_likelihood(sigma2);
}

void attach_standard_errors(ArmaFit& fit, std::span<const double> x, bool with_mean,
                            double mean_shift, double data_scale) {
    const unsigned p = fit.model.p(), q = fit.model.q();
    const Eigen::Index size = p + q + 1 + (with_mean ? 1 : 0);
    Eigen::VectorXd theta(size), scale(size);
    for (unsigned i = 0; i < p; ++i) theta(i) = fit.model.coefficients.ar[i];
    for (unsigned j = 0; j < q; ++j) theta(p + j) = fit.model.coefficients.ma[j];
    theta(p + q) = fit.model.sigma2;
    scale.setOnes();
    scale(p + q) = fit.model.sigma2;
    if (with_mean) {
        theta(p + q + 1) = mean_shift;
        scale(p + q + 1) = data_scale;
    }
    const Eigen::MatrixXd H = numerical_hessian(
        [&](const Eigen::VectorXd& t) { return -full_log_likelihood(x, t, p, q, with_mean); },
        theta, scale);
    if (!H.allFinite()) {
        fit.standard_error_problem = "the estimate lies too close to the stationarity boundary "
                                     "for a numerical Hessian";
        return;
    }
    const Eigen::LLT<Eigen::MatrixXd> llt(H);
    if (llt.info() != Eigen::Success) {
        fit.standard_error_problem = "the information matrix is not positive definite (an "
                                     "over-parametrised model, e.g. cancelling AR and MA roots)";
        return;
    }
    const Eigen::MatrixXd covariance = llt.solve(Eigen::MatrixXd::Identity(H.rows(), H.cols()));
    for (Eigen::Index i = 0; i < covariance.rows(); ++i) {
        fit.standard_errors.push_back(std::sqrt(covariance(i, i)));
    }
}

} // namespace

HannanRissanenEstimate hannan_rissanen(std::span<const double> x, unsigned p, unsigned q) {
    check_arma_input(x, p, q);
    const std::size_t n = x.size();
    HannanRissanenEstimate estimate;
    std::vector<double> innovations(n, 0.0);
    std::size_t first = p; // first t with all regressors available
    if (q > 0) {
        const double log_n = std::log(static_cast<double>(n));
        const auto wanted =
            std::max<std::size_t>(static_cast<std::size_t>(log_n * log_n), 2 * std::max(p, q));
        // Burg takes at most n / 10 - 1 coefficients (10 samples per parameter, the mean's
        // included); asking for more failed every MA fit below 350 samples.
        estimate.long_ar_order =
            static_cast<unsigned>(std::max<std::size_t>(1, std::min(wanted, n / 10 - 1)));
        const auto long_ar = burg(x, estimate.long_ar_order, false).ar;
        for (std::size_t t = estimate.long_ar_order; t < n; ++t) {
            double e = x[t];
            for (std::size_t i = 0; i < long_ar.size(); ++i) e -= long_ar[i] * x[t - 1 - i];
            innovations[t] = e;
        }
        first = std::max<std::size_t>(p, estimate.long_ar_order + q);
    }
    if (p + q == 0) {
        double sum = 0.0;
        for (double v : x) sum += v * v;
        estimate.sigma2 = sum / static_cast<double>(n);
        return estimate;
    }
    const auto rows = static_cast<Eigen::Index>(n - first);
    Eigen::MatrixXd design(rows, p + q);
    Eigen::VectorXd target(rows);
    for (Eigen::Index r = 0; r < rows; ++r) {
        const std::size_t t = first + static_cast<std::size_t>(r);
        target(r) = x[t];
        for (unsigned i = 0; i < p; ++i) design(r, i) = x[t - 1 - i];
        for (unsigned j = 0; j < q; ++j) design(r, p + j) = innovations[t - 1 - j];
    }
    const Eigen::ColPivHouseholderQR<Eigen::MatrixXd> qr(design);
    if (qr.rank() < static_cast<Eigen::Index>(p + q)) {
        throw ProcessingError("Hannan-Rissanen: the regression on lagged values and innovations "
                              "is rank deficient for " +
                              order_name(p, q));
    }
    const Eigen::VectorXd beta = qr.solve(target);
    estimate.coefficients.ar.assign(beta.data(), beta.data() + p);
    estimate.coefficients.ma.assign(beta.data() + p, beta.data() + p + q);
    estimate.sigma2 = (target - design * beta).squaredNorm() / static_cast<double>(rows);
    return estimate;
}

ArmaFit fit_arma(std::span<const double> x_in, unsigned p, unsigned q,
                 const ArmaFitOptions& options) {
    check_arma_input(x_in, p, q);
    ArmaFit fit;
    double sample_mean = 0.0, spread = 0.0;
    for (double v : x_in) sample_mean += v;
    sample_mean /= static_cast<double>(x_in.size());
    for (double v : x_in) spread += (v - sample_mean) * (v - sample_mean);
    spread = std::sqrt(spread / static_cast<double>(x_in.size()));
    const bool with_mean = options.mean == ArmaMean::maximum_likelihood;
    fit.model.mean = options.mean == ArmaMean::zero ? 0.0 : sample_mean;
    const std::vector<double> centred = shifted(x_in, fit.model.mean);
    const std::span<const double> x(centred);
    const auto n = static_cast<double>(x.size());
    fit.sample_count = x.size();
    fit.start = hannan_rissanen(x, p, q);

    // The ML mean is optimised as a shift from the sample mean in units of the data's spread,
    // so that it is as well scaled as the partial autocorrelations.
    auto split = [&](const Eigen::VectorXd& u) {
        return std::pair{coefficients_from_unconstrained(u.head(p + q), p, q),
                         with_mean ? u(p + q) * spread : 0.0};
    };
    // A trial point so close to the unit circle that the Kalman recursion breaks down is
    // outside the admissible region for the optimiser (infinite cost: it steps back).
    auto objective = [&](const Eigen::VectorXd& u) {
        const auto [c, shift] = split(u);
        try {
            const ArmaInnovations inn =
                with_mean ? arma_innovations(shifted(x, shift), c) : arma_innovations(x, c);
            return -inn.concentrated_log_likelihood() / n;
        } catch (const Error&) { // lost positivity, or numerically not stationary
            return std::numeric_limits<double>::infinity();
        }
    };
    std::vector<Eigen::VectorXd> starts = {unconstrained_start(fit.start.coefficients, p, q),
                                           Eigen::VectorXd::Zero(p + q)};
    if (p > 0 && q > 0 && is_stationary(fit.start.coefficients.ar))
        starts.push_back(
            unconstrained_start({fit.start.coefficients.ar, std::vector<double>(q, 0.0)}, p, q));
    const std::size_t deterministic_starts = starts.size();
    // Mixed models of higher order on short records have several maxima more often: a few more
    // starts drawn inside the admissible region (partial autocorrelations in (-0.9, 0.9)),
    // seeded by the order so that the fit is reproducible. On long records Hannan-Rissanen,
    // a consistent estimator, starts in the global maximum's basin, and each start costs a
    // pass per likelihood evaluation: no random starts there.
    if (p > 0 && q > 0 && p + q >= 3 && x.size() <= options.random_start_max_samples) {
        std::mt19937_64 rng(1000003ull * p + q);
        const double edge = 0.9 / std::sqrt(1.0 - 0.9 * 0.9); // u of pacf 0.9
        std::uniform_real_distribution<double> pacf(-edge, edge);
        for (unsigned k = 0; k < options.random_starts; ++k) {
            Eigen::VectorXd u(p + q);
            for (Eigen::Index i = 0; i < u.size(); ++i) u(i) = pacf(rng);
            starts.push_back(u);
        }
    }
    std::optional<MinimizeResult> best;
    MinimizeResult last;
    for (std::size_t s = 0; s < starts.size(); ++s) {
        Eigen::VectorXd start = starts[s];
        if (with_mean) {
            start.conservativeResize(p + q + 1);
            start(p + q) = 0.0;
        }
        ++fit.starts;
        // A random start explores: a fifth of the iterations, enough to converge in a basin
        // (tens of iterations) but not to crawl along a ridge for the whole budget.
        MinimizeOptions optimizer = options.optimizer;
        if (s >= deterministic_starts)
            optimizer.max_iterations = std::max(20, optimizer.max_iterations / 5);
        try {
            last = minimize_bfgs(objective, start, optimizer);
        } catch (const Error&) {
            continue; // not finite at this start: the others remain
        }
        if (!last.converged || !std::isfinite(last.value)) continue;
        if (!best || last.value < best->value) best = last;
    }
    if (!best) {
        if (!std::isfinite(last.value))
            throw ProcessingError(order_name(p, q) +
                                  ": the likelihood is not finite at the optimum");
        throw ProcessingError(order_name(p, q) + ": maximum likelihood did not converge in " +
                              std::to_string(last.iterations) + " iterations from any of " +
                              std::to_string(fit.starts) + " starts");
    }
    fit.converged = true;
    fit.iterations = best->iterations;
    const auto [coefficients, shift] = split(best->x);
    fit.model.coefficients = coefficients;
    fit.model.mean += shift;
    const std::vector<double> residual_series = shifted(x, shift);
    const ArmaInnovations innovations = arma_innovations(residual_series, fit.model.coefficients);
    fit.model.sigma2 = innovations.concentrated_sigma2();
    require_finite_result(fit.model.sigma2, order_name(p, q) + " innovation variance");
    fit.log_likelihood = innovations.log_likelihood(fit.model.sigma2);
    const double k = p + q + 1 + (options.mean == ArmaMean::zero ? 0 : 1) +
                     static_cast<double>(options.removed_parameters);
    fit.bic = -2.0 * fit.log_likelihood + k * std::log(n);
    fit.aic = -2.0 * fit.log_likelihood + 2.0 * k;
    attach_standard_errors(fit, x, with_mean, shift, spread);
    fit.standardized_residuals = innovations.standardized(fit.model.sigma2);
    fit.whiteness =
        whiteness_diagnostics(fit.standardized_residuals, p + q, options.whiteness_lags);
    return fit;
}

OrderSelection select_arma_order(std::span<const double> x, unsigned max_p, unsigned max_q,
                                 const ArmaFitOptions& options) {
    check_arma_input(x, max_p, max_q);
    OrderSelection selection;
    bool have_best = false;
    for (unsigned p = 0; p <= max_p; ++p) {
        for (unsigned q = 0; q <= max_q; ++q) {
            ArmaFit fit;
            try {
                fit = fit_arma(x, p, q, options);
            } catch (const ProcessingError& e) {
                const double inf = std::numeric_limits<double>::infinity();
                selection.candidates.push_back({p, q, -inf, inf, e.what()});
                continue;
            }
            selection.candidates.push_back({p, q, fit.log_likelihood, fit.bic, {}});
            if (!have_best || fit.bic < selection.best.bic) {
                selection.best = std::move(fit);
                have_best = true;
            }
        }
    }
    if (!have_best) {
        throw ProcessingError("ARMA order selection: every candidate up to " +
                              order_name(max_p, max_q) +
                              " failed; first: " + selection.candidates.front().problem);
    }
    return selection;
}

} // namespace sensorflow::identification
