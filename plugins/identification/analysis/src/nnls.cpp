#include "sensorflow/identification/nnls.hpp"

#include "sensorflow/errors.hpp"

#include <limits>
#include <string>
#include <vector>

namespace sensorflow::identification {
namespace {

// Least squares on the passive columns only; the others stay at zero.
Eigen::VectorXd solve_on_passive_set(const Eigen::MatrixXd& A, const Eigen::VectorXd& b,
                                     const std::vector<bool>& passive) {
    std::vector<Eigen::Index> columns;
    for (Eigen::Index j = 0; j < A.cols(); ++j) {
        if (passive[static_cast<std::size_t>(j)]) columns.push_back(j);
    }
    Eigen::MatrixXd sub(A.rows(), static_cast<Eigen::Index>(columns.size()));
    for (std::size_t k = 0; k < columns.size(); ++k) {
        sub.col(static_cast<Eigen::Index>(k)) = A.col(columns[k]);
    }
    const Eigen::VectorXd z_sub = sub.colPivHouseholderQr().solve(b);
    Eigen::VectorXd z = Eigen::VectorXd::Zero(A.cols());
    for (std::size_t k = 0; k < columns.size(); ++k) {
        z(columns[k]) = z_sub(static_cast<Eigen::Index>(k));
    }
    return z;
}

} // namespace

NnlsResult nnls(const Eigen::MatrixXd& A, const Eigen::VectorXd& b) {
    if (A.rows() != b.size()) {
        throw ConfigError("nnls: matrix has " + std::to_string(A.rows()) + " rows but the " +
                          "right-hand side " + std::to_string(b.size()) + " entries");
    }
    if (!A.allFinite() || !b.allFinite()) {
        throw ProcessingError("nnls: matrix or right-hand side contains NaN or infinity");
    }
    const Eigen::Index n = A.cols();
    // Columns of a noise-term fit differ by twelve orders of magnitude (3 / tau^2 against
    // tau^2 / 2); unit columns make the tolerances meaningful. The constraint c >= 0 does not
    // change under a positive column scaling.
    Eigen::VectorXd column_scale = A.colwise().norm().transpose();
    for (Eigen::Index j = 0; j < n; ++j) {
        if (column_scale(j) == 0.0) column_scale(j) = 1.0;
    }
    const Eigen::MatrixXd As = A * column_scale.cwiseInverse().asDiagonal();
    std::vector<bool> passive(static_cast<std::size_t>(n), false);
    Eigen::VectorXd x = Eigen::VectorXd::Zero(n);
    const double tolerance = 10.0 * std::numeric_limits<double>::epsilon() *
                             static_cast<double>(std::max<Eigen::Index>(A.rows(), n)) *
                             std::max(b.norm(), std::numeric_limits<double>::min());
    const int max_outer = 3 * static_cast<int>(std::max<Eigen::Index>(n, 1));

    NnlsResult result;
    for (int outer = 0;; ++outer) {
        const Eigen::VectorXd gradient = As.transpose() * (b - As * x); // the dual vector w
        Eigen::Index entering = -1;
        double best = tolerance;
        for (Eigen::Index j = 0; j < n; ++j) {
            if (!passive[static_cast<std::size_t>(j)] && gradient(j) > best) {
                best = gradient(j);
                entering = j;
            }
        }
        if (entering < 0) break; // Kuhn-Tucker conditions hold
        if (outer >= max_outer) {
            throw ProcessingError("nnls: no convergence after " + std::to_string(outer) +
                                  " active-set changes");
        }
        passive[static_cast<std::size_t>(entering)] = true;
        ++result.iterations;

        for (;;) {
            Eigen::VectorXd z = solve_on_passive_set(As, b, passive);
            bool feasible = true;
            for (Eigen::Index j = 0; j < n; ++j) {
                if (passive[static_cast<std::size_t>(j)] && z(j) <= 0.0) feasible = false;
            }
            if (feasible) {
                x = z;
                break;
            }
            // Step from x towards z as far as feasibility allows; the blocking columns leave.
            double alpha = std::numeric_limits<double>::infinity();
            Eigen::Index blocking = -1;
            for (Eigen::Index j = 0; j < n; ++j) {
                if (passive[static_cast<std::size_t>(j)] && z(j) <= 0.0) {
                    const double step = x(j) / (x(j) - z(j));
                    if (step < alpha) {
                        alpha = step;
                        blocking = j;
                    }
                }
            }
            x += alpha * (z - x);
            for (Eigen::Index j = 0; j < n; ++j) {
                if (passive[static_cast<std::size_t>(j)] && (j == blocking || x(j) <= 0.0)) {
                    passive[static_cast<std::size_t>(j)] = false;
                    x(j) = 0.0;
                }
            }
        }
    }
    result.solution = x.cwiseQuotient(column_scale);
    result.residual_norm = (As * x - b).norm();
    return result;
}

} // namespace sensorflow::identification
