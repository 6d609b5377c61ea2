// The linear Kalman filter step, templated on the state size (fixed sizes 1..8 keep everything on
// the stack; Eigen::Dynamic preallocates once). Every temporary is a member, every product is
// written with noalias() into one, so a step never allocates.
//
// Conventions: the state starts as x0|0, P0|0; each sample is predict (x = Phi x, P = Phi P Phi' +
// Q) then update. The update uses the Joseph form P = (I - K H) P (I - K H)' + K R K', symmetrizes
// P and solves with the Cholesky factor of S (never an inverse). Missing (NaN) measurement elements
// are handled without resizing anything: their H row and R row/column are zeroed and R_ii set to 1,
// which gives exactly the update with the reduced measurement (K's column for them is zero).
#pragma once

#include "sensorflow/errors.hpp"
#include "sensorflow/estimation/linalg.hpp"

#include <cmath>
#include <limits>
#include <numbers>
#include <string>

namespace sensorflow::estimation {

struct UpdateResult {
    std::size_t observed = 0; ///< measurement elements used (0: prediction only)
    double nis = std::numeric_limits<double>::quiet_NaN(); ///< v' S^-1 v
    double log_likelihood =
        0.0; ///< -0.5 (n log 2 pi + log det S + v' S^-1 v), statsmodels' llf_obs
};

template <int N>
class KalmanCore {
public:
    using StateVector = Eigen::Matrix<double, N, 1>;
    using StateMatrix = Eigen::Matrix<double, N, N>;
    using ObservationMatrix = Eigen::Matrix<double, Eigen::Dynamic, N>;
    using GainMatrix = Eigen::Matrix<double, N, Eigen::Dynamic>;
    using GainTransposed = Eigen::Matrix<double, Eigen::Dynamic, N>;

    KalmanCore(Eigen::Index n, Eigen::Index m)
        : x_(n)
        , p_(n, n)
        , phi_(n, n)
        , q_(n, n)
        , h_(m, n)
        , r_(m, m)
        , masked_h_(m, n)
        , masked_r_(m, m)
        , v_(m)
        , s_(m, m)
        , pht_(n, m)
        , kt_(m, n)
        , k_(n, m)
        , ikh_(n, n)
        , tmp_(n, n)
        , kr_(n, m)
        , w_(m)
        , xp_(n)
        , llt_(m) {
        x_.setZero();
        p_.setZero();
        phi_.setIdentity();
        q_.setZero();
        h_.setZero();
        r_.setZero();
        v_.setZero();
        s_.setZero();
    }

    Eigen::Index state_size() const { return x_.rows(); }
    Eigen::Index measurement_size() const { return h_.rows(); }

    StateVector& x() { return x_; }
    const StateVector& x() const { return x_; }
    StateMatrix& p() { return p_; }
    const StateMatrix& p() const { return p_; }
    StateMatrix& phi() { return phi_; }
    StateMatrix& q() { return q_; }
    ObservationMatrix& h() { return h_; }
    const ObservationMatrix& h() const { return h_; }
    Matrix& r() { return r_; }
    /// Innovation and its covariance of the last update (entries of missing elements undefined).
    const Vector& innovation() const { return v_; }
    const Matrix& innovation_covariance() const { return s_; }

    void predict() {
        xp_.noalias() = phi_ * x_;
        x_ = xp_;
        tmp_.noalias() = phi_ * p_;
        p_.noalias() = tmp_ * phi_.transpose();
        p_ += q_;
        symmetrize_p();
    }

    /// Updates with measurement z (measurement_size() values, NaN = missing). `sample` only
    /// names the sample in a ProcessingError.
    UpdateResult update(const double* z, std::size_t sample) {
        const Eigen::Index m = h_.rows();
        UpdateResult result;
        for (Eigen::Index i = 0; i < m; ++i) result.observed += std::isnan(z[i]) ? 0 : 1;
        if (result.observed == 0) return result;

        const bool complete = result.observed == static_cast<std::size_t>(m);
        if (!complete) {
            masked_h_ = h_;
            masked_r_ = r_;
            for (Eigen::Index i = 0; i < m; ++i)
                if (std::isnan(z[i])) {
                    masked_h_.row(i).setZero();
                    masked_r_.row(i).setZero();
                    masked_r_.col(i).setZero();
                    masked_r_(i, i) = 1.0;
                }
        }
        const ObservationMatrix& h = complete ? h_ : masked_h_;
        const Matrix& r = complete ? r_ : masked_r_;

        for (Eigen::Index i = 0; i < m; ++i)
            v_(i) = std::isnan(z[i]) ? 0.0 : z[i] - h.row(i).dot(x_);
        pht_.noalias() = p_ * h.transpose();
        s_.noalias() = h * pht_;
        s_ += r;
        llt_.compute(s_);
        if (llt_.info() != Eigen::Success || !(llt_.matrixLLT().diagonal().minCoeff() > 0.0))
            throw ProcessingError("sample " + std::to_string(sample) +
                                  ": the innovation covariance S = H P H' + R is not positive "
                                  "definite (R has a zero variance on an observed state, or P "
                                  "lost definiteness); check R and Q");
        kt_ = llt_.solve(pht_.transpose());
        k_ = kt_.transpose();
        x_.noalias() += k_ * v_;

        ikh_.setIdentity();
        ikh_.noalias() -= k_ * h;
        tmp_.noalias() = ikh_ * p_;
        p_.noalias() = tmp_ * ikh_.transpose();
        kr_.noalias() = k_ * r;
        p_.noalias() += kr_ * k_.transpose();
        symmetrize_p();

        w_ = llt_.solve(v_);
        result.nis = v_.dot(w_);
        const double log_det = 2.0 * llt_.matrixLLT().diagonal().array().log().sum();
        result.log_likelihood =
            -0.5 * (static_cast<double>(result.observed) * std::log(2.0 * std::numbers::pi) +
                    log_det + result.nis);
        return result;
    }

private:
    void symmetrize_p() {
        tmp_ = p_.transpose();
        p_ = 0.5 * (p_ + tmp_);
    }

    StateVector x_;
    StateMatrix p_, phi_, q_;
    ObservationMatrix h_;
    Matrix r_;
    ObservationMatrix masked_h_;
    Matrix masked_r_;
    Vector v_;
    Matrix s_;
    GainMatrix pht_;
    GainTransposed kt_;
    GainMatrix k_;
    StateMatrix ikh_, tmp_;
    GainMatrix kr_;
    Vector w_;
    StateVector xp_;
    Eigen::LLT<Matrix> llt_;
};

} // namespace sensorflow::estimation
