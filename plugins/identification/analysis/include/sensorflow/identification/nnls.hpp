// Non-negative least squares, min ||A c - b|| subject to c >= 0 (Lawson and Hanson, "Solving
// Least Squares Problems", 1974, algorithm NNLS, chapter 23). Noise-term fits need it: every
// Allan-variance term is a square (Q^2, N^2, ...), and an unconstrained fit happily returns
// negative squares when the terms overlap.
#pragma once

#include <Eigen/Dense>

namespace sensorflow::identification {

struct NnlsResult {
    Eigen::VectorXd solution;
    double residual_norm = 0.0; ///< ||A c - b||
    int iterations = 0;
};

/// Throws ConfigError for mismatched sizes and ProcessingError for non-finite input or when the
/// active-set iteration does not terminate within 3 * columns outer iterations (it always does
/// in exact arithmetic; the limit turns a numerical cycle into a message instead of a hang).
NnlsResult nnls(const Eigen::MatrixXd& A, const Eigen::VectorXd& b);

} // namespace sensorflow::identification
