#include "sensorflow/identification/quasi_newton.hpp"

#include "sensorflow/errors.hpp"

#include <cmath>
#include <limits>

namespace sensorflow::identification {

Eigen::VectorXd numerical_gradient(const Objective& f, const Eigen::VectorXd& x) {
    const double step = std::cbrt(std::numeric_limits<double>::epsilon());
    Eigen::VectorXd g(x.size());
    Eigen::VectorXd probe = x;
    for (Eigen::Index i = 0; i < x.size(); ++i) {
        const double h = step * std::max(std::abs(x(i)), 1.0);
        probe(i) = x(i) + h;
        const double up = f(probe);
        probe(i) = x(i) - h;
        const double down = f(probe);
        probe(i) = x(i);
        g(i) = (up - down) / (2.0 * h);
    }
    return g;
}

Eigen::MatrixXd numerical_hessian(const Objective& f, const Eigen::VectorXd& x,
                                  const Eigen::VectorXd& scale) {
    const double step = std::pow(std::numeric_limits<double>::epsilon(), 0.25);
    const Eigen::Index n = x.size();
    Eigen::VectorXd h(n);
    for (Eigen::Index i = 0; i < n; ++i) h(i) = step * std::max(std::abs(x(i)), scale(i));
    Eigen::MatrixXd H(n, n);
    const double f0 = f(x);
    Eigen::VectorXd probe = x;
    auto at = [&](Eigen::Index i, double si, Eigen::Index j, double sj) {
        probe = x;
        probe(i) += si * h(i);
        probe(j) += sj * h(j);
        return f(probe);
    };
    for (Eigen::Index i = 0; i < n; ++i) {
        H(i, i) = (at(i, 1, i, 0) - 2.0 * f0 + at(i, -1, i, 0)) / (h(i) * h(i));
        for (Eigen::Index j = 0; j < i; ++j) {
            H(i, j) = (at(i, 1, j, 1) - at(i, 1, j, -1) - at(i, -1, j, 1) + at(i, -1, j, -1)) /
                      (4.0 * h(i) * h(j));
            H(j, i) = H(i, j);
        }
    }
    return H;
}

MinimizeResult minimize_bfgs(const Objective& f, const Eigen::VectorXd& x0,
                             const MinimizeOptions& options) {
    const Eigen::Index n = x0.size();
    MinimizeResult result{x0, f(x0), 0, false};
    if (!std::isfinite(result.value)) {
        throw ProcessingError("optimizer: objective is not finite at the starting point");
    }
    Eigen::MatrixXd inverse_hessian = Eigen::MatrixXd::Identity(n, n);
    Eigen::VectorXd g = numerical_gradient(f, result.x);
    for (; result.iterations < options.max_iterations; ++result.iterations) {
        if (g.lpNorm<Eigen::Infinity>() < options.gradient_tolerance) {
            result.converged = true;
            break;
        }
        Eigen::VectorXd direction = -inverse_hessian * g;
        if (direction.dot(g) >= 0.0) { // lost descent: restart from steepest descent
            inverse_hessian.setIdentity();
            direction = -g;
        }
        double alpha = 1.0;
        Eigen::VectorXd candidate;
        double value = std::numeric_limits<double>::infinity();
        const double slope = direction.dot(g);
        for (int backtrack = 0; backtrack < 60; ++backtrack, alpha *= 0.5) {
            candidate = result.x + alpha * direction;
            value = f(candidate);
            if (std::isfinite(value) && value <= result.value + 1e-4 * alpha * slope) break;
        }
        if (!std::isfinite(value) || value > result.value) break; // no progress possible
        const Eigen::VectorXd s = candidate - result.x;
        const Eigen::VectorXd g_next = numerical_gradient(f, candidate);
        const Eigen::VectorXd y = g_next - g;
        const double change = result.value - value;
        result.x = candidate;
        result.value = value;
        g = g_next;
        const double sy = s.dot(y);
        if (sy > 1e-12 * s.norm() * y.norm()) {
            const double rho = 1.0 / sy;
            const Eigen::MatrixXd I = Eigen::MatrixXd::Identity(n, n);
            inverse_hessian =
                (I - rho * s * y.transpose()) * inverse_hessian * (I - rho * y * s.transpose()) +
                rho * s * s.transpose();
        }
        if (change <= options.step_tolerance * std::max(std::abs(value), 1.0) &&
            g.lpNorm<Eigen::Infinity>() < 100.0 * options.gradient_tolerance) {
            result.converged = true;
            break;
        }
    }
    return result;
}

} // namespace sensorflow::identification
