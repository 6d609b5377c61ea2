// The fit behind accelerometer and magnetometer calibration: bias b and lower-triangular M with
// |M (v_i - b)| = r for every point v_i (gravity at rest: r = 1 g; the local field while
// tumbling: an ellipsoid made a sphere, magcal's hard iron b and soft iron M). Least squares on
// the norm residuals e_i = |M (v_i - b)| - r by Levenberg-Marquardt with the analytic Jacobian;
// standard errors from sigma^2 (J^T J)^-1, sigma^2 = RSS / (n - p) (they assume independent
// points: window means, not raw samples of a slow motion).
#pragma once

#include <Eigen/Dense>

#include <array>
#include <cmath>
#include <optional>
#include <vector>

namespace sensorflow::imu {

enum class NormModel {
    scale, ///< b and a diagonal M: 6 parameters
    full   ///< b and a lower-triangular M (scale and non-orthogonality): 9 parameters
};

struct NormFit {
    Eigen::Vector3d bias = Eigen::Vector3d::Zero();
    Eigen::Matrix3d matrix = Eigen::Matrix3d::Identity();
    Eigen::Vector3d bias_std = Eigen::Vector3d::Zero();
    Eigen::Matrix3d matrix_std = Eigen::Matrix3d::Zero();
    double rms_before = 0.0, rms_after = 0.0; ///< of |v| - r and of the fitted residuals
    int iterations = 0;
    bool converged = false;
    /// False when J^T J is singular at the solution: the points do not determine every parameter
    /// (too few orientations, e.g. no axis ever near vertical).
    bool determined = true;
};

namespace detail_fit {

// Parameters: b (3), then M's free entries row by row (diagonal only for NormModel::scale).
inline std::vector<std::array<int, 2>> matrix_entries(NormModel model) {
    if (model == NormModel::scale) return {{0, 0}, {1, 1}, {2, 2}};
    return {{0, 0}, {1, 0}, {1, 1}, {2, 0}, {2, 1}, {2, 2}};
}

inline void unpack(const Eigen::VectorXd& p, NormModel model, Eigen::Vector3d& b,
                   Eigen::Matrix3d& m) {
    b = p.head<3>();
    m.setZero();
    const auto entries = matrix_entries(model);
    for (std::size_t k = 0; k < entries.size(); ++k)
        m(entries[k][0], entries[k][1]) = p(3 + static_cast<Eigen::Index>(k));
}

// Residuals and Jacobian at p.
inline double evaluate(const std::vector<Eigen::Vector3d>& points, double radius,
                       const Eigen::VectorXd& p, NormModel model, Eigen::VectorXd& r,
                       Eigen::MatrixXd* jacobian) {
    Eigen::Vector3d b;
    Eigen::Matrix3d m;
    unpack(p, model, b, m);
    const auto entries = matrix_entries(model);
    const Eigen::Index n = static_cast<Eigen::Index>(points.size());
    r.resize(n);
    if (jacobian) jacobian->resize(n, p.size());
    for (Eigen::Index i = 0; i < n; ++i) {
        const Eigen::Vector3d d = points[static_cast<std::size_t>(i)] - b;
        const Eigen::Vector3d u = m * d;
        const double norm = u.norm();
        r(i) = norm - radius;
        if (!jacobian) continue;
        const Eigen::Vector3d g = norm > 0 ? Eigen::Vector3d(u / norm) : Eigen::Vector3d::Zero();
        jacobian->row(i).head<3>() = -(g.transpose() * m);
        for (std::size_t k = 0; k < entries.size(); ++k)
            (*jacobian)(i, 3 + static_cast<Eigen::Index>(k)) = g(entries[k][0]) * d(entries[k][1]);
    }
    return r.squaredNorm();
}

} // namespace detail_fit

/// Fits the points; `start_bias` and `start_scale` (M = scale I) start the iteration.
inline NormFit fit_norm(const std::vector<Eigen::Vector3d>& points, double radius, NormModel model,
                        const Eigen::Vector3d& start_bias, double start_scale) {
    using namespace detail_fit;
    const auto entries = matrix_entries(model);
    const Eigen::Index np = 3 + static_cast<Eigen::Index>(entries.size());
    Eigen::VectorXd p = Eigen::VectorXd::Zero(np);
    p.head<3>() = start_bias;
    for (std::size_t k = 0; k < entries.size(); ++k)
        if (entries[k][0] == entries[k][1]) p(3 + static_cast<Eigen::Index>(k)) = start_scale;

    NormFit fit;
    Eigen::VectorXd r;
    Eigen::MatrixXd j;
    {
        double s = 0;
        for (const auto& v : points) s += (v.norm() - radius) * (v.norm() - radius);
        fit.rms_before = std::sqrt(s / static_cast<double>(points.size()));
    }
    double cost = evaluate(points, radius, p, model, r, &j);
    double lambda = 1e-3;
    for (fit.iterations = 0; fit.iterations < 200; ++fit.iterations) {
        const Eigen::MatrixXd jtj = j.transpose() * j;
        const Eigen::VectorXd grad = j.transpose() * r;
        Eigen::MatrixXd damped = jtj;
        damped.diagonal() += lambda * jtj.diagonal().cwiseMax(1e-12);
        const Eigen::VectorXd step = damped.ldlt().solve(-grad);
        Eigen::VectorXd r_new;
        const Eigen::VectorXd trial = p + step;
        const double cost_new = evaluate(points, radius, trial, model, r_new, nullptr);
        if (std::isfinite(cost_new) && cost_new < cost) {
            const bool small =
                step.norm() <= 1e-12 * (p.norm() + 1e-12) || cost - cost_new <= 1e-15 * cost;
            p = trial;
            cost = evaluate(points, radius, p, model, r, &j);
            lambda = std::max(lambda / 10, 1e-12);
            if (small) {
                fit.converged = true;
                break;
            }
        } else {
            lambda *= 10;
            if (lambda > 1e12) {
                fit.converged = true; // no step decreases the cost: a minimum
                break;
            }
        }
    }
    unpack(p, model, fit.bias, fit.matrix);
    const Eigen::Index n = static_cast<Eigen::Index>(points.size());
    fit.rms_after = std::sqrt(cost / static_cast<double>(n));
    const Eigen::MatrixXd jtj = j.transpose() * j;
    Eigen::JacobiSVD<Eigen::MatrixXd> svd(jtj);
    const auto& sv = svd.singularValues();
    fit.determined = n > np && sv(np - 1) > 1e-10 * sv(0);
    if (fit.determined) {
        const double sigma2 = cost / static_cast<double>(n - np);
        const Eigen::MatrixXd cov = sigma2 * jtj.inverse();
        for (int i = 0; i < 3; ++i) fit.bias_std(i) = std::sqrt(cov(i, i));
        for (std::size_t k = 0; k < entries.size(); ++k) {
            const Eigen::Index q = 3 + static_cast<Eigen::Index>(k);
            fit.matrix_std(entries[k][0], entries[k][1]) = std::sqrt(cov(q, q));
        }
    }
    return fit;
}

} // namespace sensorflow::imu
