// The linear Kalman filter step, templated on the state size N (fixed sizes 1..8 keep everything on
// the stack; Eigen::Dynamic preallocates once) and the measurement size M (1: a scalar measurement,
// whose innovation covariance is a number; Eigen::Dynamic: any size). Every temporary is a member,
// every product is written with noalias() into one, so a step never allocates.
//
// Conventions: the state starts as x0|0, P0|0; each sample is predict (x = Phi x, P = Phi P Phi' +
// Q) then update. The update uses the Joseph form P = (I - K H) P (I - K H)' + K R K' and
// symmetrizes P. It is evaluated with the same factors but without forming I - K H: A = (I - K H)
// P = P - K (P H')' (P is symmetric), then A (I - K H)' + K R K' = A - (A H' - K R) K'. That costs
// O(N^2 M) instead of O(N^3), and keeps what the Joseph form is for: the result stays a symmetric
// positive semi-definite sum even when K is not exactly the optimal gain. A vector measurement is
// solved with the Cholesky factor of S (never an inverse); a scalar one divides by S. Missing (NaN)
// measurement elements are handled without resizing anything: their H row and R row/column are
// zeroed and R_ii set to 1, which gives exactly the update with the reduced measurement (K's column
// for them is zero).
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

/// Sums over the updates since the last reset_totals().
struct FilterTotals {
    std::size_t observed_samples = 0; ///< updates with at least one measurement element
    double nis_sum = 0.0;             ///< the sum of the per-sample NIS
    double log_likelihood = 0.0;      ///< the sum of the per-sample log-likelihoods
};

/// The logarithm of a product of positive factors, kept as a mantissa and a binary exponent: one
/// multiplication per factor instead of one logarithm, renormalized only when the mantissa leaves
/// [2^-500, 2^500]. It makes the total log-likelihood cost nothing per sample.
class LogProduct {
public:
    void multiply(double factor) {
        // An extreme factor is split first, so that the product can neither overflow nor
        // underflow (S may be tiny or huge in unusual units).
        if (!(factor > 0x1p-500 && factor < 0x1p500)) {
            int e = 0;
            factor = std::frexp(factor, &e);
            exponent_ += e;
        }
        mantissa_ *= factor;
        if (!(mantissa_ > 0x1p-500 && mantissa_ < 0x1p500)) renormalize();
    }
    double log() const {
        return std::log(mantissa_) + static_cast<double>(exponent_) * std::numbers::ln2;
    }

private:
    void renormalize() {
        int e = 0;
        mantissa_ = std::frexp(mantissa_, &e);
        exponent_ += e;
    }
    double mantissa_ = 1.0;
    long long exponent_ = 0;
};

template <int N, int M = Eigen::Dynamic>
class KalmanCore {
    static_assert(M == 1 || M == Eigen::Dynamic, "the measurement size is 1 or dynamic");

public:
    using StateVector = Eigen::Matrix<double, N, 1>;
    using StateMatrix = Eigen::Matrix<double, N, N>;
    using ObservationMatrix = Eigen::Matrix<double, M, N>;
    using MeasurementVector = Eigen::Matrix<double, M, 1>;
    using MeasurementMatrix = Eigen::Matrix<double, M, M>;
    using GainMatrix = Eigen::Matrix<double, N, M>;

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
        , u_(n, m)
        , tmp_(n, n)
        , w_(m)
        , xp_(n)
        , llt_(m) {
        if (M == 1 && m != 1)
            throw std::logic_error("KalmanCore<N, 1> takes one measurement, not " +
                                   std::to_string(m));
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
    MeasurementMatrix& r() { return r_; }
    /// Innovation and its covariance of the last update (entries of missing elements undefined).
    const MeasurementVector& innovation() const { return v_; }
    const MeasurementMatrix& innovation_covariance() const { return s_; }

    /// Only one triangle of Phi P Phi' is computed and mirrored: half the second product, and the
    /// predicted P (an output, and the RTS smoother's input) is exactly symmetric.
    void predict() {
        xp_.noalias() = phi_ * x_;
        x_ = xp_;
        tmp_.noalias() = phi_ * p_;
        const Eigen::Index n = p_.rows();
        for (Eigen::Index j = 0; j < n; ++j)
            for (Eigen::Index i = 0; i <= j; ++i) {
                const double v = tmp_.row(i).dot(phi_.row(j)) + q_(i, j);
                p_(i, j) = v;
                p_(j, i) = v;
            }
    }

    /// Updates with measurement z (measurement_size() values, NaN = missing). `sample` only
    /// names the sample in a ProcessingError. The per-sample log-likelihood (a logarithm) is
    /// computed only when asked for; totals() has the sum either way.
    UpdateResult update(const double* z, std::size_t sample, bool log_likelihood = true) {
        UpdateResult result;
        if constexpr (M == 1)
            result = update_scalar(z[0], sample, log_likelihood);
        else
            result = update_vector(z, sample, log_likelihood);
        if (result.observed > 0) {
            ++observed_samples_;
            observed_values_ += result.observed;
            nis_sum_ += result.nis;
        }
        return result;
    }

    FilterTotals totals() const {
        const double n = static_cast<double>(observed_values_);
        return {observed_samples_, nis_sum_,
                -0.5 * (n * std::log(2.0 * std::numbers::pi) + determinants_.log() + nis_sum_)};
    }
    void reset_totals() {
        observed_samples_ = observed_values_ = 0;
        nis_sum_ = 0.0;
        determinants_ = {};
    }

private:
    UpdateResult update_scalar(double z, std::size_t sample, bool log_likelihood) {
        UpdateResult result;
        if (std::isnan(z)) {
            symmetrize_p();
            return result;
        }
        result.observed = 1;
        const double v = z - h_.dot(x_);
        pht_.noalias() = p_ * h_.transpose();
        const double r = r_(0, 0);
        const double s = h_.dot(pht_.col(0)) + r;
        if (!(s > 0.0) || !std::isfinite(s)) throw not_positive_definite(sample);
        v_(0) = v;
        s_(0, 0) = s;
        k_ = pht_ / s;
        x_ += v * k_;

        p_.noalias() -= k_ * pht_.transpose();
        u_.noalias() = p_ * h_.transpose();
        u_ -= r * k_;
        p_.noalias() -= u_ * k_.transpose();
        symmetrize_p();

        determinants_.multiply(s);
        result.nis = v * v / s;
        if (log_likelihood)
            result.log_likelihood =
                -0.5 * (std::log(2.0 * std::numbers::pi) + std::log(s) + result.nis);
        return result;
    }

    UpdateResult update_vector(const double* z, std::size_t sample, bool log_likelihood) {
        const Eigen::Index m = h_.rows();
        UpdateResult result;
        for (Eigen::Index i = 0; i < m; ++i) result.observed += std::isnan(z[i]) ? 0 : 1;
        if (result.observed == 0) {
            symmetrize_p();
            return result;
        }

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
        const MeasurementMatrix& r = complete ? r_ : masked_r_;

        for (Eigen::Index i = 0; i < m; ++i)
            v_(i) = std::isnan(z[i]) ? 0.0 : z[i] - h.row(i).dot(x_);
        pht_.noalias() = p_ * h.transpose();
        s_.noalias() = h * pht_;
        s_ += r;
        llt_.compute(s_);
        if (llt_.info() != Eigen::Success || !(llt_.matrixLLT().diagonal().minCoeff() > 0.0))
            throw not_positive_definite(sample);
        kt_ = llt_.solve(pht_.transpose());
        k_ = kt_.transpose();
        x_.noalias() += k_ * v_;

        p_.noalias() -= k_ * pht_.transpose();
        u_.noalias() = p_ * h.transpose();
        u_.noalias() -= k_ * r;
        p_.noalias() -= u_ * k_.transpose();
        symmetrize_p();

        // Missing elements have S_ii = 1: they add nothing to the determinant.
        for (Eigen::Index i = 0; i < m; ++i)
            determinants_.multiply(llt_.matrixLLT()(i, i) * llt_.matrixLLT()(i, i));
        w_ = llt_.solve(v_);
        result.nis = v_.dot(w_);
        if (log_likelihood) {
            const double log_det = 2.0 * llt_.matrixLLT().diagonal().array().log().sum();
            result.log_likelihood =
                -0.5 * (static_cast<double>(result.observed) * std::log(2.0 * std::numbers::pi) +
                        log_det + result.nis);
        }
        return result;
    }

    static ProcessingError not_positive_definite(std::size_t sample) {
        return ProcessingError("sample " + std::to_string(sample) +
                               ": the innovation covariance S = H P H' + R is not positive "
                               "definite (R has a zero variance on an observed state, or P "
                               "lost definiteness); check R and Q");
    }

    void symmetrize_p() {
        const Eigen::Index n = p_.rows();
        for (Eigen::Index j = 1; j < n; ++j)
            for (Eigen::Index i = 0; i < j; ++i) {
                const double mean = 0.5 * (p_(i, j) + p_(j, i));
                p_(i, j) = mean;
                p_(j, i) = mean;
            }
    }

    StateVector x_;
    StateMatrix p_, phi_, q_;
    ObservationMatrix h_;
    MeasurementMatrix r_;
    ObservationMatrix masked_h_;
    MeasurementMatrix masked_r_;
    MeasurementVector v_;
    MeasurementMatrix s_;
    GainMatrix pht_;
    ObservationMatrix kt_;
    GainMatrix k_, u_;
    StateMatrix tmp_;
    MeasurementVector w_;
    StateVector xp_;
    Eigen::LLT<MeasurementMatrix> llt_;
    std::size_t observed_samples_ = 0, observed_values_ = 0;
    double nis_sum_ = 0.0;
    LogProduct determinants_;
};

} // namespace sensorflow::estimation
