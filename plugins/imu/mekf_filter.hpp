// The multiplicative EKF behind mekf_attitude and mekf_smoother (equations in docs/imu.md): a
// quaternion q (body to level) and gyro bias b, with the error state x = (a, db),
// q_true = q (x) [1, a / 2], b_true = b + db, covariance P. step() takes one sample; after it,
// predicted() holds the prediction of that step (before its updates) for a smoother.
#pragma once

#include "attitude_geometry.hpp"

#include <Eigen/Dense>
#include <Eigen/Geometry>

#include <cmath>

namespace sensorflow::imu {

struct MekfSettings {
    double gyro_density = 0.0;  ///< rad/s/sqrt(Hz)
    double bias_walk = 0.0;     ///< rad/s/sqrt(s)
    double accel_noise = 0.01;  ///< direction noise per sample, fraction of gravity
    double mag_noise = 0.02;    ///< direction noise per sample, fraction of the field
    double gravity = 1.0;       ///< |a| at rest, accelerometer unit
    double tolerance = 0.1;     ///< relative |a| deviation at which the accelerometer stops
    double attitude_std0 = 0.1; ///< rad, roll and pitch at the first sample
    double bias_std0 = 0.02;    ///< rad/s
    Eigen::Vector3d bias0 = Eigen::Vector3d::Zero();
};

class MekfFilter {
public:
    using Matrix6 = Eigen::Matrix<double, 6, 6>;

    struct Prediction {
        Eigen::Quaterniond q = Eigen::Quaterniond::Identity();
        Eigen::Vector3d bias = Eigen::Vector3d::Zero();
        Matrix6 covariance = Matrix6::Identity();
        Matrix6 transition = Matrix6::Identity(); ///< Phi from the previous step to this one
    };

    explicit MekfFilter(MekfSettings s, bool has_mag)
        : s_(s)
        , has_mag_(has_mag)
        , bias_(s.bias0) {}

    /// One sample at time t: rate (rad/s; NaN: bridged), accelerometer and magnetometer (NaN:
    /// not used; the magnetometer only when the filter has one).
    void step(double t, const Eigen::Vector3d& gyro, const Eigen::Vector3d& accel,
              const Eigen::Vector3d& mag) {
        if (!started_) {
            if (valid_vector(accel) && (!has_mag_ || valid_vector(mag))) initialize(accel, mag);
            last_t_ = t;
            if (gyro.allFinite()) last_rate_ = gyro;
            predicted_ = {q_, bias_, p_, Matrix6::Identity()};
            return;
        }
        // The rate over the step: the mean of its two ends (the last valid one across a gap).
        const Eigen::Vector3d previous = last_rate_;
        if (gyro.allFinite()) last_rate_ = gyro;
        predict(std::max(0.0, t - last_t_), (previous + last_rate_) / 2);
        last_t_ = t;
        if (valid_vector(accel)) {
            const double weight = accel_weight(accel, s_.gravity, s_.tolerance);
            if (weight > 0)
                update(accel.normalized(), Eigen::Vector3d::UnitZ(),
                       s_.accel_noise * s_.accel_noise / weight);
        }
        if (has_mag_ && valid_vector(mag)) {
            if (!have_mag_reference_) {
                mag_reference_ = field_reference(q_, mag);
                have_mag_reference_ = true;
            }
            update(mag.normalized(), mag_reference_, s_.mag_noise * s_.mag_noise);
        }
    }

    bool started() const { return started_; }
    const Eigen::Quaterniond& attitude() const { return q_; }
    const Eigen::Vector3d& bias() const { return bias_; }
    const Matrix6& covariance() const { return p_; }
    const Prediction& predicted() const { return predicted_; }

    /// The attitude error's standard deviations about the level frame's axes, for P of q.
    static Eigen::Vector3d level_std(const Eigen::Quaterniond& q, const Matrix6& p) {
        const Eigen::Matrix3d r = q.toRotationMatrix();
        return (r * p.topLeftCorner<3, 3>() * r.transpose()).diagonal().cwiseMax(0.0).cwiseSqrt();
    }

    static Eigen::Matrix3d cross(const Eigen::Vector3d& v) {
        Eigen::Matrix3d m;
        m << 0, -v.z(), v.y(), v.z(), 0, -v.x(), -v.y(), v.x(), 0;
        return m;
    }

private:
    using Matrix36 = Eigen::Matrix<double, 3, 6>;

    void initialize(const Eigen::Vector3d& accel, const Eigen::Vector3d& mag) {
        q_ = initial_attitude(accel, mag);
        // Without a magnetometer the heading is the first sample's by definition (yaw relative
        // to the start), known exactly; an unknown heading would let the tilt updates move it
        // through the large, uncorrected cross-covariances.
        double yaw_std = 1e-6;
        if (valid_vector(mag)) {
            mag_reference_ = field_reference(q_, mag);
            have_mag_reference_ = true;
            yaw_std = s_.attitude_std0;
        }
        // The attitude error's covariance: tilt from the accelerometer, yaw as above (about the
        // level frame's z, expressed in the body).
        const Eigen::Matrix3d to_body = q_.conjugate().toRotationMatrix();
        const Eigen::Vector3d level_var(s_.attitude_std0 * s_.attitude_std0,
                                        s_.attitude_std0 * s_.attitude_std0, yaw_std * yaw_std);
        p_.setZero();
        p_.topLeftCorner<3, 3>() = to_body * level_var.asDiagonal() * to_body.transpose();
        p_.bottomRightCorner<3, 3>() = Eigen::Matrix3d::Identity() * s_.bias_std0 * s_.bias_std0;
        started_ = true;
    }

    void predict(double dt, const Eigen::Vector3d& rate) {
        Matrix6 phi = Matrix6::Identity();
        if (dt > 0) {
            const Eigen::Vector3d w = rate - bias_;
            const double angle = w.norm() * dt;
            if (angle > 0) q_ = q_ * Eigen::Quaterniond(Eigen::AngleAxisd(angle, w.normalized()));
            q_.normalize();
            Matrix6 f = Matrix6::Zero();
            f.topLeftCorner<3, 3>() = -cross(w);
            f.topRightCorner<3, 3>() = -Eigen::Matrix3d::Identity();
            phi += f * dt + f * f * (dt * dt / 2);
            Matrix6 q = Matrix6::Zero();
            const double sg2 = s_.gyro_density * s_.gyro_density, sb2 = s_.bias_walk * s_.bias_walk;
            q.topLeftCorner<3, 3>().diagonal().setConstant(sg2 * dt + sb2 * dt * dt * dt / 3);
            q.topRightCorner<3, 3>().diagonal().setConstant(-sb2 * dt * dt / 2);
            q.bottomLeftCorner<3, 3>().diagonal().setConstant(-sb2 * dt * dt / 2);
            q.bottomRightCorner<3, 3>().diagonal().setConstant(sb2 * dt);
            p_ = phi * p_ * phi.transpose() + q;
        }
        predicted_ = {q_, bias_, p_, phi};
    }

    // One unit-vector measurement z of the reference direction `reference` (level frame).
    void update(const Eigen::Vector3d& z, const Eigen::Vector3d& reference, double variance) {
        const Eigen::Vector3d h = q_.conjugate() * reference;
        Matrix36 hm = Matrix36::Zero();
        hm.leftCols<3>() = cross(h);
        const Eigen::Matrix3d r = Eigen::Matrix3d::Identity() * variance;
        const Eigen::Matrix3d s = hm * p_ * hm.transpose() + r;
        const Eigen::Matrix<double, 6, 3> k =
            p_ * hm.transpose() * s.ldlt().solve(Eigen::Matrix3d::Identity());
        const Eigen::Matrix<double, 6, 1> x = k * (z - h);
        const Eigen::Vector3d a = x.head<3>();
        q_ = q_ * Eigen::Quaterniond(1.0, a.x() / 2, a.y() / 2, a.z() / 2);
        q_.normalize();
        bias_ += x.tail<3>();
        const Matrix6 ikh = Matrix6::Identity() - k * hm;
        p_ = ikh * p_ * ikh.transpose() + k * r * k.transpose();
    }

    MekfSettings s_;
    bool has_mag_ = false, started_ = false, have_mag_reference_ = false;
    double last_t_ = 0.0;
    Eigen::Quaterniond q_ = Eigen::Quaterniond::Identity();
    Eigen::Vector3d bias_ = Eigen::Vector3d::Zero(), last_rate_ = Eigen::Vector3d::Zero();
    Eigen::Vector3d mag_reference_ = Eigen::Vector3d::UnitX();
    Matrix6 p_ = Matrix6::Identity();
    Prediction predicted_;
};

} // namespace sensorflow::imu
