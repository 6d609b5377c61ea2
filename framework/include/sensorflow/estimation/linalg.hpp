// Small dense linear-algebra helpers shared by the estimation library: the checks that keep a
// covariance a covariance, the discrete Lyapunov solve for stationary initial covariances, and the
// Van Loan discretization of a continuous (F, L, Qc) model.
#pragma once

#include "sensorflow/errors.hpp"
#include "sensorflow/estimation/separate_compilation.hpp"
#include "sensorflow/source_location.hpp"

#include <Eigen/Dense>

#include <cmath>
#include <complex>
#include <string>

namespace sensorflow::estimation {

using Matrix = Eigen::MatrixXd;
using Vector = Eigen::VectorXd;
using RowVector = Eigen::RowVectorXd;
/// A writable view of one row (of any matrix, fixed or dynamic): components write H rows into it.
using RowRef = Eigen::Ref<Eigen::RowVectorXd, 0, Eigen::InnerStride<>>;
using MatrixRef = Eigen::Ref<Eigen::MatrixXd>;

/// Tolerance used for "is this symmetric / positive semi-definite": relative to the largest entry,
/// so that covariances in rad^2/s^2 and in (deg/s)^2 are judged alike.
SENSORFLOW_ESTIMATION_INLINE double psd_tolerance(const Matrix& m);

/// Throws ConfigError unless `m` is square, finite, symmetric and positive semi-definite.
/// `what` names the matrix in the message ("Q of component 'gm'").
SENSORFLOW_ESTIMATION_INLINE void require_psd(const Matrix& m, const std::string& what,
                                              const SourceLocation& where = {});

/// Symmetrizes in place; keeps round-off from slowly making P asymmetric over millions of steps.
template <class Derived>
void symmetrize(Eigen::MatrixBase<Derived>& m) {
    m = (0.5 * (m + m.transpose())).eval();
}

/// Largest modulus of the eigenvalues of a square matrix.
SENSORFLOW_ESTIMATION_INLINE double spectral_radius(const Matrix& phi);

/// Solves P = Phi P Phi' + Q (the stationary covariance of x_{k+1} = Phi x_k + w_k, cov w = Q).
/// Uses the Kronecker form (I - Phi (x) Phi) vec(P) = vec(Q): exact, and component blocks are
/// small. The caller checks stationarity (spectral radius < 1) first.
SENSORFLOW_ESTIMATION_INLINE Matrix solve_discrete_lyapunov(const Matrix& phi, const Matrix& q);

/// Exact discretization of dx = F x dt + L dbeta, E[dbeta dbeta'] = Qc dt, over a period dt
/// (C. F. Van Loan, "Computing integrals involving the matrix exponential", 1978).
struct Discretization {
    Matrix phi;
    Matrix q;
};
SENSORFLOW_ESTIMATION_INLINE Discretization van_loan(const Matrix& f, const Matrix& l,
                                                     const Matrix& qc, double dt);

/// A square root G of a PSD matrix (G G' = M) that tolerates singular M (zero-noise states).
SENSORFLOW_ESTIMATION_INLINE Matrix psd_square_root(const Matrix& m);

} // namespace sensorflow::estimation

#if !defined(SENSORFLOW_ESTIMATION_COMPILED_ELSEWHERE) ||                                          \
    defined(SENSORFLOW_ESTIMATION_DEFINE_LINALG)
#include <unsupported/Eigen/MatrixFunctions>

namespace sensorflow::estimation {

SENSORFLOW_ESTIMATION_INLINE double psd_tolerance(const Matrix& m) {
    const double scale = m.size() == 0 ? 0.0 : m.cwiseAbs().maxCoeff();
    return 1e-10 * std::max(scale, 1e-300);
}

SENSORFLOW_ESTIMATION_INLINE void require_psd(const Matrix& m, const std::string& what,
                                              const SourceLocation& where) {
    if (m.rows() != m.cols())
        throw ConfigError(what + " must be square, it is " + std::to_string(m.rows()) + "x" +
                              std::to_string(m.cols()),
                          where);
    if (m.size() == 0) return;
    if (!m.allFinite()) throw ConfigError(what + " has a non-finite entry", where);
    const double tol = psd_tolerance(m);
    if ((m - m.transpose()).cwiseAbs().maxCoeff() > tol)
        throw ConfigError(what + " is not symmetric", where,
                          "a covariance must equal its transpose");
    Eigen::SelfAdjointEigenSolver<Matrix> eig(0.5 * (m + m.transpose()), Eigen::EigenvaluesOnly);
    const double smallest = eig.eigenvalues().minCoeff();
    if (smallest < -tol)
        throw ConfigError(what + " is not positive semi-definite (smallest eigenvalue " +
                              std::to_string(smallest) + ")",
                          where, "variances must be >= 0 and correlations within [-1, 1]");
}

SENSORFLOW_ESTIMATION_INLINE double spectral_radius(const Matrix& phi) {
    if (phi.size() == 0) return 0.0;
    Eigen::EigenSolver<Matrix> eig(phi, false);
    return eig.eigenvalues().cwiseAbs().maxCoeff();
}

SENSORFLOW_ESTIMATION_INLINE Matrix solve_discrete_lyapunov(const Matrix& phi, const Matrix& q) {
    const Eigen::Index n = phi.rows();
    Matrix kron(n * n, n * n);
    for (Eigen::Index i = 0; i < n; ++i)
        for (Eigen::Index j = 0; j < n; ++j) kron.block(i * n, j * n, n, n) = phi(i, j) * phi;
    const Matrix lhs = Matrix::Identity(n * n, n * n) - kron;
    // With column-major vec(), vec(Phi P Phi') = (Phi (x) Phi) vec(P); kron above is Phi (x) Phi.
    const Vector vec_q = Eigen::Map<const Vector>(q.data(), n * n);
    const Vector vec_p = lhs.partialPivLu().solve(vec_q);
    Matrix p = Eigen::Map<const Matrix>(vec_p.data(), n, n);
    symmetrize(p);
    return p;
}

SENSORFLOW_ESTIMATION_INLINE Discretization van_loan(const Matrix& f, const Matrix& l,
                                                     const Matrix& qc, double dt) {
    const Eigen::Index n = f.rows();
    Matrix m = Matrix::Zero(2 * n, 2 * n);
    m.topLeftCorner(n, n) = -f * dt;
    m.topRightCorner(n, n) = l * qc * l.transpose() * dt;
    m.bottomRightCorner(n, n) = f.transpose() * dt;
    const Matrix e = m.exp();
    Discretization out;
    out.phi = e.bottomRightCorner(n, n).transpose();
    out.q = out.phi * e.topRightCorner(n, n);
    symmetrize(out.q);
    return out;
}

SENSORFLOW_ESTIMATION_INLINE Matrix psd_square_root(const Matrix& m) {
    if (m.size() == 0) return m;
    Eigen::SelfAdjointEigenSolver<Matrix> eig(0.5 * (m + m.transpose()));
    const Vector root = eig.eigenvalues().cwiseMax(0.0).cwiseSqrt();
    return eig.eigenvectors() * root.asDiagonal();
}

} // namespace sensorflow::estimation
#endif
