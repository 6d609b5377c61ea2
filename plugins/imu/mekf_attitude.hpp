// `mekf_attitude`: the multiplicative extended Kalman filter on the attitude quaternion with
// gyro-bias states (Markley, "Attitude error representations for Kalman filtering", JGCD 2003;
// Markley and Crassidis, Fundamentals of Spacecraft Attitude Determination, ch. 6), on the real
// time steps.
//
// The estimate is a quaternion q (body to level) and a bias b; the filter's state is the error
// x = (a, db): q_true = q (x) [1, a / 2], b_true = b + db, covariance P (6 x 6).
//   predict over dt with w = (gyro_k-1 + gyro_k) / 2 - b:   q <- q (x) exp(w dt / 2)
//     F = [[-[w]x, -I], [0, 0]],  Phi = I + F dt + F^2 dt^2 / 2,
//     Q = [[s_g^2 dt + s_b^2 dt^3 / 3, -s_b^2 dt^2 / 2], [., s_b^2 dt]]   (s_g: rate noise
//     density, s_b: bias random walk; both per sqrt(s), in rad)
//   update with a unit vector z (the accelerometer's a / |a| against up, the magnetometer's
//   m / |m| against the reference field), predicted h = R^T r:
//     H = [[h]x, 0],  R_z = s_z^2 I / w,  K = P H^T (H P H^T + R_z)^-1,
//     x = K (z - h),  q <- q (x) [1, a / 2] normalized,  b <- b + db,  P <- (I - K H) P (I - K H)^T
//     + K R_z K^T
// w is the accelerometer's weight (1 at |a| = gravity, 0 at accel_tolerance away): motion
// inflates its noise instead of pulling the attitude. The outputs' standard deviations are those
// of a expressed in the level frame (about x, y and z: roll, pitch and yaw near level), degrees.
#pragma once

#include "attitude_outputs.hpp"

#include <Eigen/Dense>
#include <Eigen/Geometry>

#include <cmath>
#include <numbers>

namespace sensorflow::imu {

class MekfAttitude final : public Block {
public:
    static BlockSpec spec() {
        return BlockSpec("mekf_attitude",
                         "Attitude from a 3-axis gyroscope and accelerometer (and magnetometer): "
                         "multiplicative EKF on the quaternion with gyro-bias states, on the real "
                         "time steps; quaternion, roll/pitch/yaw and their standard deviations.\n\n"
                         "Body axes as complementary_attitude: +1 g on the axis that points up.")
            .on_missing(MissingPolicy::bridge,
                        "a missing gyro sample is bridged with the last valid rate; a missing "
                        "accelerometer or magnetometer sample is not used (the filter only "
                        "predicts)")
            .vector_input("gyro", "angular rate, body axes", 3)
            .vector_input("accel", "specific force, body axes (+1 g up at rest)", 3)
            .optional_vector_input("mag", "magnetic field, body axes (calibrated)", 3)
            .vector_output("quaternion", "w, x, y, z: body to level frame", 4)
            .vector_output("euler", "roll, pitch, yaw (Z-Y-X), degrees", 3)
            .output("yaw_unwrapped", "yaw, continuous through +-180 deg, degrees")
            .vector_output("bias", "gyro bias estimate, in the gyro's unit", 3)
            .vector_output("attitude_std",
                           "standard deviation of the attitude error about "
                           "the level frame's x, y, z (roll, pitch, yaw near "
                           "level), degrees",
                           3)
            .param(ParamSpec::real("gyro_noise_density", "white rate noise, gyro unit/sqrt(Hz)")
                       .default_to(0.01)
                       .above(0))
            .param(ParamSpec::real("gyro_bias_walk", "bias random walk, gyro unit/sqrt(s)")
                       .default_to(1e-3)
                       .at_least(0))
            .param(ParamSpec::real("accel_noise", "accelerometer direction noise per sample, as "
                                                  "a fraction of gravity")
                       .default_to(0.01)
                       .above(0))
            .param(ParamSpec::real("mag_noise", "magnetometer direction noise per sample, as a "
                                                "fraction of the field")
                       .default_to(0.02)
                       .above(0))
            .param(ParamSpec::real("gravity", "|a| at rest, in the accelerometer's unit")
                       .default_to(1.0)
                       .above(0))
            .param(ParamSpec::real("accel_tolerance",
                                   "relative deviation of |a| from gravity at which the "
                                   "accelerometer stops counting")
                       .default_to(0.1)
                       .above(0))
            .param(ParamSpec::real("initial_attitude_std", "of roll/pitch from the first "
                                                           "accelerometer sample, degrees")
                       .default_to(5.0)
                       .above(0))
            .param(ParamSpec::real("initial_bias_std", "of the gyro bias, gyro unit")
                       .default_to(1.0)
                       .above(0))
            .param(ParamSpec::reals("initial_bias", "gyro bias to start from, gyro unit")
                       .default_to(Value::Array{0.0, 0.0, 0.0}));
    }
    void start(StartContext& ctx) override {
        const Parameters& p = ctx.params();
        const std::string& unit = ctx.input(0).unit;
        if (unit == "deg/s" || unit.empty())
            scale_ = std::numbers::pi / 180.0;
        else if (unit == "rad/s")
            scale_ = 1.0;
        else
            throw ConfigError("the gyro input is in " + unit +
                                  "; mekf_attitude takes deg/s or rad/s",
                              p.block_location(), "convert it with unit_convert");
        gyro_density_ = p.real("gyro_noise_density") * scale_;
        bias_walk_ = p.real("gyro_bias_walk") * scale_;
        accel_noise_ = p.real("accel_noise");
        mag_noise_ = p.real("mag_noise");
        gravity_ = p.real("gravity");
        tolerance_ = p.real("accel_tolerance");
        attitude_std0_ = p.real("initial_attitude_std") * std::numbers::pi / 180.0;
        bias_std0_ = p.real("initial_bias_std") * scale_;
        const auto b = p.reals("initial_bias");
        if (b.size() != 3) p.fail("initial_bias", "needs three values");
        bias_ = Eigen::Vector3d(b[0], b[1], b[2]) * scale_;
        has_mag_ = ctx.input_connected(2);
        uniform_ = ctx.input(0).is_uniform();
        period_ = ctx.input(0).sample_period_s();
        t0_ = ctx.input(0).start_time_s;
        declare_attitude_outputs(ctx, 0, 1, 2);
        for (std::size_t c = 0; c < 3; ++c) {
            ctx.output(3, c) = ctx.input(0, c);
            ctx.output(3, c).name = ctx.instance_name() + ".bias";
            ctx.output(4, c) = ctx.output(1, c);
            ctx.output(4, c).name = ctx.instance_name() + ".attitude_std";
        }
    }
    void process(ProcessContext& ctx) override {
        const std::size_t n = ctx.in(0).size();
        const auto time = ctx.in_time(0);
        for (std::size_t i = 0; i < n; ++i) {
            const double t =
                uniform_ ? t0_ + static_cast<double>(ctx.in_position(0) + i) * period_ : time[i];
            const Eigen::Vector3d gyro = read(ctx, 0, i) * scale_;
            const Eigen::Vector3d accel = read(ctx, 1, i);
            const Eigen::Vector3d mag =
                has_mag_ ? read(ctx, 2, i) : Eigen::Vector3d::Constant(missing_sample);
            step(t, gyro, accel, mag);
            write_attitude(ctx, 0, 1, 2, i, started_ ? &q_ : nullptr, yaw_, have_yaw_);
            const Eigen::Matrix3d to_level = q_.toRotationMatrix();
            const Eigen::Vector3d std_level =
                (to_level * p_.topLeftCorner<3, 3>() * to_level.transpose())
                    .diagonal()
                    .cwiseMax(0.0)
                    .cwiseSqrt() *
                180.0 / std::numbers::pi;
            for (std::size_t c = 0; c < 3; ++c) {
                const auto k = static_cast<Eigen::Index>(c);
                ctx.out(3, c)[i] = started_ ? bias_(k) / scale_ : missing_sample;
                ctx.out(4, c)[i] = started_ ? std_level(k) : missing_sample;
            }
        }
    }

private:
    using Matrix6 = Eigen::Matrix<double, 6, 6>;
    using Matrix36 = Eigen::Matrix<double, 3, 6>;

    static Eigen::Vector3d read(const ProcessContext& ctx, std::size_t port, std::size_t i) {
        return {ctx.in(port, 0)[i], ctx.in(port, 1)[i], ctx.in(port, 2)[i]};
    }
    static bool valid(const Eigen::Vector3d& v) { return v.allFinite() && v.norm() > 0; }
    static Eigen::Matrix3d cross(const Eigen::Vector3d& v) {
        Eigen::Matrix3d m;
        m << 0, -v.z(), v.y(), v.z(), 0, -v.x(), -v.y(), v.x(), 0;
        return m;
    }

    void initialize(const Eigen::Vector3d& accel, const Eigen::Vector3d& mag) {
        q_ = Eigen::Quaterniond::FromTwoVectors(accel.normalized(), Eigen::Vector3d::UnitZ());
        // Without a magnetometer the heading is the first sample's by definition (yaw relative
        // to the start), known exactly; an unknown heading would let the tilt updates move it
        // through the large, uncorrected cross-covariances.
        double yaw_std = 1e-6;
        if (valid(mag)) {
            const Eigen::Vector3d h = q_ * mag;
            q_ = Eigen::Quaterniond(
                     Eigen::AngleAxisd(std::atan2(h.y(), h.x()), Eigen::Vector3d::UnitZ())) *
                 q_;
            const Eigen::Vector3d level = q_ * mag.normalized();
            mag_reference_ = Eigen::Vector3d(std::hypot(level.x(), level.y()), 0, level.z());
            have_mag_reference_ = true;
            yaw_std = attitude_std0_;
        }
        q_.normalize();
        // The attitude error's covariance: tilt from the accelerometer, yaw as above (about the
        // level frame's z, expressed in the body).
        const Eigen::Matrix3d to_body = q_.conjugate().toRotationMatrix();
        const Eigen::Vector3d level_var(attitude_std0_ * attitude_std0_,
                                        attitude_std0_ * attitude_std0_, yaw_std * yaw_std);
        p_.setZero();
        p_.topLeftCorner<3, 3>() = to_body * level_var.asDiagonal() * to_body.transpose();
        p_.bottomRightCorner<3, 3>() = Eigen::Matrix3d::Identity() * bias_std0_ * bias_std0_;
        started_ = true;
    }

    void predict(double dt, const Eigen::Vector3d& rate) {
        if (dt <= 0) return;
        const Eigen::Vector3d w = rate - bias_;
        const double angle = w.norm() * dt;
        if (angle > 0) q_ = q_ * Eigen::Quaterniond(Eigen::AngleAxisd(angle, w.normalized()));
        q_.normalize();
        Matrix6 f = Matrix6::Zero();
        f.topLeftCorner<3, 3>() = -cross(w);
        f.topRightCorner<3, 3>() = -Eigen::Matrix3d::Identity();
        const Matrix6 phi = Matrix6::Identity() + f * dt + f * f * (dt * dt / 2);
        Matrix6 q = Matrix6::Zero();
        const double sg2 = gyro_density_ * gyro_density_, sb2 = bias_walk_ * bias_walk_;
        q.topLeftCorner<3, 3>().diagonal().setConstant(sg2 * dt + sb2 * dt * dt * dt / 3);
        q.topRightCorner<3, 3>().diagonal().setConstant(-sb2 * dt * dt / 2);
        q.bottomLeftCorner<3, 3>().diagonal().setConstant(-sb2 * dt * dt / 2);
        q.bottomRightCorner<3, 3>().diagonal().setConstant(sb2 * dt);
        p_ = phi * p_ * phi.transpose() + q;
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

    void step(double t, const Eigen::Vector3d& gyro, const Eigen::Vector3d& accel,
              const Eigen::Vector3d& mag) {
        if (!started_) {
            if (valid(accel) && (!has_mag_ || valid(mag))) initialize(accel, mag);
            last_t_ = t;
            if (gyro.allFinite()) last_rate_ = gyro;
            return;
        }
        // The rate over the step: the mean of its two ends (the last valid one across a gap).
        const Eigen::Vector3d previous = last_rate_;
        if (gyro.allFinite()) last_rate_ = gyro;
        predict(std::max(0.0, t - last_t_), (previous + last_rate_) / 2);
        last_t_ = t;
        if (valid(accel)) {
            const double deviation = std::abs(accel.norm() / gravity_ - 1.0);
            const double weight = 1.0 - deviation / tolerance_;
            if (weight > 0)
                update(accel.normalized(), Eigen::Vector3d::UnitZ(),
                       accel_noise_ * accel_noise_ / weight);
        }
        if (has_mag_ && valid(mag)) {
            if (!have_mag_reference_) {
                const Eigen::Vector3d level = q_ * mag.normalized();
                mag_reference_ = Eigen::Vector3d(std::hypot(level.x(), level.y()), 0, level.z());
                have_mag_reference_ = true;
            }
            update(mag.normalized(), mag_reference_.normalized(), mag_noise_ * mag_noise_);
        }
    }

    double scale_ = 1.0, gyro_density_ = 0, bias_walk_ = 0, accel_noise_ = 0.01, mag_noise_ = 0.02,
           gravity_ = 1.0, tolerance_ = 0.1, attitude_std0_ = 0.1, bias_std0_ = 0.02;
    double period_ = 0.0, t0_ = 0.0, last_t_ = 0.0, yaw_ = 0.0;
    bool has_mag_ = false, uniform_ = true, started_ = false, have_yaw_ = false,
         have_mag_reference_ = false;
    Eigen::Quaterniond q_ = Eigen::Quaterniond::Identity();
    Eigen::Vector3d bias_ = Eigen::Vector3d::Zero(), last_rate_ = Eigen::Vector3d::Zero();
    Eigen::Vector3d mag_reference_ = Eigen::Vector3d::UnitX();
    Matrix6 p_ = Matrix6::Identity();
};

} // namespace sensorflow::imu
