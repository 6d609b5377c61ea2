// A small unconstrained minimiser for smooth objectives of a few parameters: BFGS with central-
// difference gradients and a backtracking Armijo line search (Nocedal and Wright 2006,
// algorithm 6.1), and a central-difference Hessian for standard errors.
#pragma once

#include <Eigen/Dense>

#include <functional>

namespace sensorflow::identification {

using Objective = std::function<double(const Eigen::VectorXd&)>;

struct MinimizeOptions {
    int max_iterations = 500;
    double gradient_tolerance = 1e-7; ///< on the infinity norm of the gradient
    double step_tolerance = 1e-12;    ///< relative change of the objective
};

struct MinimizeResult {
    Eigen::VectorXd x;
    double value = 0.0;
    int iterations = 0;
    bool converged = false;
};

/// Minimises f from x0. A non-finite value inside the line search is treated as "too far" (the
/// step shrinks); a non-finite value at x0 throws ProcessingError.
MinimizeResult minimize_bfgs(const Objective& f, const Eigen::VectorXd& x0,
                             const MinimizeOptions& options = {});

/// Central-difference gradient with steps h_i = cbrt(eps) max(|x_i|, 1).
Eigen::VectorXd numerical_gradient(const Objective& f, const Eigen::VectorXd& x);

/// Central-difference Hessian with steps h_i = eps^(1/4) max(|x_i|, scale_i); symmetric.
Eigen::MatrixXd numerical_hessian(const Objective& f, const Eigen::VectorXd& x,
                                  const Eigen::VectorXd& scale);

} // namespace sensorflow::identification
