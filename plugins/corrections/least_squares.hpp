// Least squares in bounded memory for the calibration fit: the design rows are never kept. The
// augmented matrix [D | y] is reduced block by block to its (m+1) x (m+1) upper-triangular R
// factor with Eigen's HouseholderQR on [R_so_far; next rows] (Q^T [D y] = R), so memory is
// O(m^2 + block), whatever the recording's length, and no normal equations are ever formed.
//
// One factor serves every nested model: if the columns are ordered so that a smaller model is a
// prefix of the columns, its R is the leading block of R, its Q^T y the leading entries of the
// last column, and its residual sum of squares the sum of squares of the remaining entries of
// that column (RSS_p = sum_{j >= m_p} R(j, m)^2, a sum of squares: no cancellation).
#pragma once

#include <Eigen/Dense>

#include <cmath>
#include <cstddef>
#include <span>

namespace sensorflow::corrections {

class LeastSquaresAccumulator {
public:
    explicit LeastSquaresAccumulator(std::size_t columns, std::size_t block_rows = 256)
        : m_(columns)
        , r_(Eigen::MatrixXd::Zero(static_cast<Eigen::Index>(columns + 1),
                                   static_cast<Eigen::Index>(columns + 1)))
        , rows_(static_cast<Eigen::Index>(block_rows), static_cast<Eigen::Index>(columns + 1)) {}

    std::size_t columns() const { return m_; }
    std::size_t count() const { return n_; }

    /// One observation: design row (columns() values) and response.
    void add(std::span<const double> row, double y) {
        const Eigen::Index i = static_cast<Eigen::Index>(pending_);
        for (std::size_t j = 0; j < m_; ++j) rows_(i, static_cast<Eigen::Index>(j)) = row[j];
        rows_(i, static_cast<Eigen::Index>(m_)) = y;
        ++n_;
        if (++pending_ == static_cast<std::size_t>(rows_.rows())) compress();
    }

    /// Folds another accumulator's observations into this one (same columns).
    void merge(const LeastSquaresAccumulator& other) {
        compress();
        LeastSquaresAccumulator copy = other;
        copy.compress();
        stack_and_reduce(copy.r_);
        n_ += other.n_;
    }

    /// The (m+1) x (m+1) upper-triangular factor of [D | y] over everything added.
    const Eigen::MatrixXd& r() {
        compress();
        return r_;
    }

    /// Residual sum of squares of the model made of the first `p` columns.
    double rss(std::size_t p) {
        compress();
        double s = 0.0;
        for (std::size_t j = p; j <= m_; ++j) {
            const double v = r_(static_cast<Eigen::Index>(j), static_cast<Eigen::Index>(m_));
            s += v * v;
        }
        return s;
    }

    /// ||R_p c - z_p||^2 + RSS_p: the sum of squared residuals of coefficients `c` (first p
    /// columns) over this accumulator's observations, without the observations.
    double sse(const Eigen::VectorXd& c) {
        compress();
        const Eigen::Index p = c.size();
        const Eigen::VectorXd fit = r_.topLeftCorner(p, p).triangularView<Eigen::Upper>() * c;
        return (fit - r_.col(static_cast<Eigen::Index>(m_)).head(p)).squaredNorm() +
               rss(static_cast<std::size_t>(p));
    }

private:
    void compress() {
        if (pending_ == 0) return;
        stack_and_reduce(rows_.topRows(static_cast<Eigen::Index>(pending_)));
        pending_ = 0;
    }
    template <class Rows>
    void stack_and_reduce(const Rows& rows) {
        const Eigen::Index k = static_cast<Eigen::Index>(m_ + 1);
        Eigen::MatrixXd stacked(k + rows.rows(), k);
        stacked << r_, rows;
        const Eigen::HouseholderQR<Eigen::MatrixXd> qr(stacked);
        const Eigen::Index keep = std::min(k, stacked.rows());
        r_.setZero();
        r_.topRows(keep) = qr.matrixQR().topRows(keep).triangularView<Eigen::Upper>();
    }

    std::size_t m_;
    Eigen::MatrixXd r_;
    Eigen::MatrixXd rows_;
    std::size_t pending_ = 0;
    std::size_t n_ = 0;
};

} // namespace sensorflow::corrections
