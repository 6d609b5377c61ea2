#include "sensorflow/identification/allan_noise_fit.hpp"

#include "sensorflow/errors.hpp"
#include "sensorflow/identification/data_checks.hpp"
#include "sensorflow/identification/nnls.hpp"

#include <cmath>
#include <limits>

namespace sensorflow::identification {
namespace {

bool enabled(const NoiseFitOptions& options, NoiseTerm term) {
    switch (term) {
    case NoiseTerm::quantization:
        return options.quantization;
    case NoiseTerm::angle_random_walk:
        return options.angle_random_walk;
    case NoiseTerm::bias_instability:
        return options.bias_instability;
    case NoiseTerm::rate_random_walk:
        return options.rate_random_walk;
    case NoiseTerm::rate_ramp:
        return options.rate_ramp;
    }
    return false;
}

struct WeightedProblem {
    Eigen::MatrixXd design; // weighted shapes, one column per enabled term
    Eigen::VectorXd target; // weighted measured variances
    Eigen::VectorXd weight;
    std::vector<NoiseTerm> columns;
};

// `expected` is the variance each point's weight is based on: the measured one first, then the
// fitted model's (see fit_allan_noise); `discrepancy2` the squared relative model discrepancy.
WeightedProblem weighted_problem(const AllanCurve& curve, const NoiseFitOptions& options,
                                 const std::vector<double>& expected, double discrepancy2) {
    WeightedProblem problem;
    for (NoiseTerm term : all_noise_terms) {
        if (enabled(options, term)) problem.columns.push_back(term);
    }
    const auto rows = static_cast<Eigen::Index>(curve.points.size());
    const auto cols = static_cast<Eigen::Index>(problem.columns.size());
    problem.design.resize(rows, cols);
    problem.target.resize(rows);
    problem.weight.resize(rows);
    for (Eigen::Index i = 0; i < rows; ++i) {
        const AllanPoint& point = curve.points[static_cast<std::size_t>(i)];
        problem.weight(i) = 1.0 / (std::sqrt(2.0 / point.edf + discrepancy2) *
                                   expected[static_cast<std::size_t>(i)]);
        problem.target(i) = problem.weight(i) * point.variance;
        for (Eigen::Index j = 0; j < cols; ++j) {
            problem.design(i, j) =
                problem.weight(i) * noise_term_allan_variance_shape(
                                        problem.columns[static_cast<std::size_t>(j)], point.tau_s);
        }
    }
    return problem;
}

struct Candidate {
    NnlsResult solution;
    double correlation_time_s = 0.0; // 0: no Gauss-Markov column
};

Candidate solve_with_gauss_markov(const AllanCurve& curve, const WeightedProblem& problem,
                                  double correlation_time_s) {
    Eigen::MatrixXd design(problem.design.rows(), problem.design.cols() + 1);
    design.leftCols(problem.design.cols()) = problem.design;
    for (Eigen::Index i = 0; i < design.rows(); ++i) {
        design(i, problem.design.cols()) =
            problem.weight(i) *
            gauss_markov_allan_variance(1.0, correlation_time_s,
                                        curve.points[static_cast<std::size_t>(i)].tau_s);
    }
    return {nnls(design, problem.target), correlation_time_s};
}

Candidate best_gauss_markov(const AllanCurve& curve, const WeightedProblem& problem,
                            const NoiseFitOptions& options) {
    const double lo = std::log(curve.points.front().tau_s * options.gauss_markov_scan_below);
    const double hi = std::log(curve.points.back().tau_s * options.gauss_markov_scan_above);
    if (!(hi > lo)) {
        throw ConfigError("Gauss-Markov correlation-time scan range is empty");
    }
    auto cost = [&](double log_t) {
        return solve_with_gauss_markov(curve, problem, std::exp(log_t)).solution.residual_norm;
    };
    // Scan 8 points per decade: the cost is not unimodal in T over the whole range (the hump
    // can trade places with a random walk or a white term), so bracket the global minimum first.
    const int steps = std::max(8, static_cast<int>(std::ceil((hi - lo) / std::log(10.0) * 8.0)));
    const double h = (hi - lo) / steps;
    int best_step = 0;
    double best_cost = std::numeric_limits<double>::infinity();
    for (int k = 0; k <= steps; ++k) {
        const double c = cost(lo + k * h);
        if (c < best_cost) {
            best_cost = c;
            best_step = k;
        }
    }
    double a = lo + std::max(best_step - 1, 0) * h;
    double b = lo + std::min(best_step + 1, steps) * h;
    const double golden = 0.5 * (std::sqrt(5.0) - 1.0);
    double c = b - golden * (b - a), d = a + golden * (b - a);
    double fc = cost(c), fd = cost(d);
    while (b - a > 1e-6) {
        if (fc < fd) {
            b = d;
            d = c;
            fd = fc;
            c = b - golden * (b - a);
            fc = cost(c);
        } else {
            a = c;
            c = d;
            fc = fd;
            d = a + golden * (b - a);
            fd = cost(d);
        }
    }
    return solve_with_gauss_markov(curve, problem, std::exp(0.5 * (a + b)));
}

// The squared relative discrepancy d^2 >= 0 with sum r_i^2 / (2 / edf_i + d^2) = dof, r_i the
// relative residuals: the share of the misfit that the estimator's own scatter does not explain
// (DerSimonian and Laird's between-study variance, as meta-analysis estimates it). 0 when the
// scatter explains it all.
double relative_discrepancy2(const std::vector<double>& residuals, const AllanCurve& curve,
                             double dof) {
    auto statistic = [&](double d2) {
        double sum = 0.0;
        for (std::size_t i = 0; i < residuals.size(); ++i)
            sum += residuals[i] * residuals[i] / (2.0 / curve.points[i].edf + d2);
        return sum;
    };
    if (!(dof > 0.0) || statistic(0.0) <= dof) return 0.0;
    double lo = 0.0, hi = 1e-12;
    while (statistic(hi) > dof && hi < 1e6) hi *= 4.0;
    for (int k = 0; k < 100 && hi - lo > 1e-6 * hi; ++k) {
        const double mid = 0.5 * (lo + hi);
        (statistic(mid) > dof ? lo : hi) = mid;
    }
    return 0.5 * (lo + hi);
}

} // namespace

NoiseFitResult fit_allan_noise(const AllanCurve& curve, const NoiseFitOptions& options) {
    if (curve.kind != AllanKind::overlapping) {
        throw ConfigError("noise-term fit needs an overlapping Allan curve: the term shapes "
                          "(3 Q^2 / tau^2, N^2 / tau, ...) are those of the Allan variance");
    }
    std::size_t parameters = options.gauss_markov ? 2 : 0;
    for (NoiseTerm term : all_noise_terms) parameters += enabled(options, term) ? 1 : 0;
    if (parameters == 0) throw ConfigError("noise-term fit: no term enabled");
    if (curve.points.size() < parameters + 1) {
        throw DataError("noise-term fit: " + std::to_string(curve.points.size()) +
                        " cluster times for " + std::to_string(parameters) +
                        " parameters; use a longer record or more points per decade");
    }
    std::vector<double> expected;
    for (const AllanPoint& point : curve.points) {
        if (!(point.variance > 0.0) || !std::isfinite(point.variance)) {
            throw DataError(
                "noise-term fit: Allan variance at tau = " + std::to_string(point.tau_s) +
                " s is " + std::to_string(point.variance) + "; cannot weight it");
        }
        expected.push_back(point.variance);
    }

    // Weights from the measured variances favour the points that scattered low, which biases
    // every term low by about 1 / edf (a few percent for the long cluster times). Re-weighting
    // with the fitted model's variances removes that (iteratively re-weighted least squares);
    // three rounds settle to well under the statistical error.
    WeightedProblem problem;
    Candidate fit;
    double discrepancy2 = 0.0;
    for (int round = 0; round < 6; ++round) {
        problem = weighted_problem(curve, options, expected, discrepancy2);
        fit = options.gauss_markov ? best_gauss_markov(curve, problem, options)
                                   : Candidate{nnls(problem.design, problem.target), 0.0};
        const Eigen::VectorXd modelled =
            problem.design * fit.solution.solution.head(problem.design.cols());
        for (std::size_t i = 0; i < expected.size(); ++i) {
            const auto ii = static_cast<Eigen::Index>(i);
            double variance = modelled(ii) / problem.weight(ii);
            if (fit.correlation_time_s > 0.0) {
                variance +=
                    fit.solution.solution(problem.design.cols()) *
                    gauss_markov_allan_variance(1.0, fit.correlation_time_s, curve.points[i].tau_s);
            }
            // A model that vanishes somewhere cannot weight that point; keep the measurement.
            if (variance > 0.0) expected[i] = variance;
        }
        std::vector<double> residuals;
        for (std::size_t i = 0; i < expected.size(); ++i)
            residuals.push_back(curve.points[i].variance / expected[i] - 1.0);
        discrepancy2 = relative_discrepancy2(residuals, curve,
                                             static_cast<double>(curve.points.size() - parameters));
    }
    const Eigen::VectorXd& c = fit.solution.solution;

    NoiseFitResult result;
    result.rate_unit = options.rate_unit;
    result.weighted_residual_norm = fit.solution.residual_norm;
    result.relative_discrepancy = std::sqrt(discrepancy2);
    for (std::size_t j = 0; j < problem.columns.size(); ++j) {
        const double value = std::sqrt(c(static_cast<Eigen::Index>(j)));
        switch (problem.columns[j]) {
        case NoiseTerm::quantization:
            result.values.quantization = value;
            break;
        case NoiseTerm::angle_random_walk:
            result.values.angle_random_walk = value;
            break;
        case NoiseTerm::bias_instability:
            result.values.bias_instability = value;
            break;
        case NoiseTerm::rate_random_walk:
            result.values.rate_random_walk = value;
            break;
        case NoiseTerm::rate_ramp:
            result.values.rate_ramp = value;
            break;
        }
    }
    if (options.gauss_markov) {
        const double sigma2 = c(static_cast<Eigen::Index>(problem.columns.size()));
        result.gauss_markov_fitted = sigma2 > 0.0;
        if (result.gauss_markov_fitted) {
            result.values.gauss_markov_sigma = std::sqrt(sigma2);
            result.values.gauss_markov_correlation_s = fit.correlation_time_s;
        }
    }
    for (NoiseTerm term : all_noise_terms) {
        const double value = result.values.value(term);
        require_finite_result(value, noise_term_name(term));
        result.terms.push_back(
            {term, enabled(options, term), noise_term_with_unit(term, value, options.rate_unit)});
    }
    for (const AllanPoint& point : curve.points) {
        double variance = 0.0;
        for (NoiseTerm term : all_noise_terms) {
            const double value = result.values.value(term);
            variance += value * value * noise_term_allan_variance_shape(term, point.tau_s);
        }
        if (result.gauss_markov_fitted) {
            variance +=
                gauss_markov_allan_variance(result.values.gauss_markov_sigma,
                                            result.values.gauss_markov_correlation_s, point.tau_s);
        }
        result.model_deviation.push_back(std::sqrt(variance));
    }
    result.discrete = discretize(result.values, curve.sample_rate_hz);
    return result;
}

} // namespace sensorflow::identification
