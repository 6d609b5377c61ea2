// `complementary_attitude`: Mahony's nonlinear complementary filter on SO(3) (Mahony, Hamel,
// Pflimlin, IEEE TAC 2008) with gyro-bias feedback, on the real time steps of the streams.
//
// Per step of dt seconds, with q the body-to-level rotation and v = R(q)^T e_z the estimated "up"
// in the body:
//   e     = w_a (a / |a|) x v  [+ w_m ((m / |m|) x (R^T h_ref) . v) v]  (the attitude error; the
//                                                       magnetometer's part only about "up")
//   b    <- b - k_i e dt                                              (the gyro-bias estimate)
//   omega = (gyro_k-1 + gyro_k) / 2 - b + k_p e
//   q    <- q (x) exp(omega dt / 2)                                   (exact for a constant rate)
// The accelerometer measures the specific force, which points up at rest (+1 g on the axis that
// points up: map a sensor that reads -1 g there with axis_map first). Its weight w_a falls
// linearly from 1 at |a| = gravity to 0 at |a| = gravity (1 +- accel_tolerance), so motion does
// not pull the attitude. h_ref is the field's horizontal and vertical parts in the level frame,
// taken from the first valid magnetometer sample; without a magnetometer the yaw is the
// gyroscope's alone.
#pragma once

#include "attitude_geometry.hpp"
#include "attitude_outputs.hpp"
#include "imu_inputs.hpp"

#include <Eigen/Geometry>

#include <cmath>
#include <numbers>

namespace sensorflow::imu {

class ComplementaryAttitude final : public Block {
public:
    static BlockSpec spec() {
        return BlockSpec(
                   "complementary_attitude",
                   "Attitude from a 3-axis gyroscope and accelerometer (and magnetometer): "
                   "Mahony's complementary filter with gyro-bias feedback, on the real time "
                   "steps; quaternion, roll/pitch/yaw in degrees and the unwrapped yaw.\n\n"
                   "Body axes: the accelerometer reads +1 g on the axis that points up at rest "
                   "(use axis_map for a sensor with other signs). The accelerometer's weight "
                   "falls to zero as |a| leaves gravity by accel_tolerance (motion).")
            .on_missing(MissingPolicy::bridge,
                        "a missing gyro sample is bridged with the last valid rate; a missing "
                        "accelerometer or magnetometer sample is not used; outputs are missing "
                        "only before the first valid sample")
            .vector_input("gyro", "angular rate, body axes", 3)
            .vector_input("accel", "specific force, body axes (+1 g up at rest)", 3)
            .optional_vector_input("mag", "magnetic field, body axes (calibrated)", 3)
            .vector_output("quaternion", "w, x, y, z: body to level frame", 4)
            .vector_output("euler", "roll, pitch, yaw (Z-Y-X), degrees", 3)
            .output("yaw_unwrapped", "yaw, continuous through +-180 deg, degrees")
            .vector_output("bias", "gyro bias estimate, in the gyro's unit", 3)
            .param(ParamSpec::real("kp", "proportional gain")
                       .in_unit("1/s")
                       .default_to(1.0)
                       .at_least(0))
            .param(ParamSpec::real("ki", "integral gain (bias feedback; 0: none)")
                       .in_unit("1/s^2")
                       .default_to(0.05)
                       .at_least(0))
            .param(ParamSpec::real("mag_weight", "weight of the magnetometer's error relative "
                                                 "to the accelerometer's")
                       .default_to(1.0)
                       .at_least(0))
            .param(ParamSpec::real("gravity", "|a| at rest, in the accelerometer's unit")
                       .default_to(1.0)
                       .above(0))
            .param(ParamSpec::real("accel_tolerance",
                                   "relative deviation of |a| from gravity at which the "
                                   "accelerometer stops counting")
                       .default_to(0.1)
                       .above(0))
            .param(ParamSpec::reals("initial_bias", "gyro bias to start from, gyro unit")
                       .default_to(Value::Array{0.0, 0.0, 0.0}));
    }
    void start(StartContext& ctx) override {
        const Parameters& p = ctx.params();
        rate_scale_ = radians_per_second(ctx, 0, "complementary_attitude");
        kp_ = p.real("kp");
        ki_ = p.real("ki");
        mag_weight_ = p.real("mag_weight");
        gravity_ = p.real("gravity");
        tolerance_ = p.real("accel_tolerance");
        const auto b = p.reals("initial_bias");
        if (b.size() != 3) p.fail("initial_bias", "needs three values");
        bias_ = Eigen::Vector3d(b[0], b[1], b[2]) * rate_scale_;
        has_mag_ = ctx.input_connected(2);
        clock_ = SampleClock::of(ctx.input(0));
        declare_attitude_outputs(ctx, 0, 1, 2);
        for (std::size_t c = 0; c < 3; ++c) {
            ctx.output(3, c) = ctx.input(0, c);
            ctx.output(3, c).name = ctx.instance_name() + ".bias";
        }
    }
    void process(ProcessContext& ctx) override {
        const std::size_t n = ctx.in(0).size();
        for (std::size_t i = 0; i < n; ++i) {
            const double t = clock_.at(ctx, i);
            const Eigen::Vector3d gyro = sample3(ctx, 0, i) * rate_scale_;
            const Eigen::Vector3d accel = sample3(ctx, 1, i);
            const Eigen::Vector3d mag =
                has_mag_ ? sample3(ctx, 2, i) : Eigen::Vector3d::Constant(missing_sample);
            step(t, gyro, accel, mag);
            write_attitude(ctx, 0, 1, 2, i, started_ ? &q_ : nullptr, yaw_, have_yaw_);
            for (int c = 0; c < 3; ++c)
                ctx.out(3, static_cast<std::size_t>(c))[i] =
                    started_ ? bias_(c) / rate_scale_ : missing_sample;
        }
    }

private:
    // The first valid accelerometer (and magnetometer) sample sets roll and pitch (and yaw).
    void initialize(const Eigen::Vector3d& accel, const Eigen::Vector3d& mag) {
        q_ = initial_attitude(accel, mag);
        if (valid_vector(mag)) {
            mag_reference_ = field_reference(q_, mag);
            have_mag_reference_ = true;
        }
        started_ = true;
    }

    void step(double t, const Eigen::Vector3d& gyro, const Eigen::Vector3d& accel,
              const Eigen::Vector3d& mag) {
        if (!started_) {
            if (valid_vector(accel) && (!has_mag_ || valid_vector(mag))) initialize(accel, mag);
            last_t_ = t;
            if (gyro.allFinite()) last_rate_ = gyro;
            return;
        }
        const double dt = std::max(0.0, t - last_t_);
        last_t_ = t;
        // The rate over the step: the mean of its two ends (the last valid one across a gap).
        const Eigen::Vector3d previous = last_rate_;
        if (gyro.allFinite()) last_rate_ = gyro;
        const Eigen::Vector3d rate = (previous + last_rate_) / 2;
        Eigen::Vector3d error = Eigen::Vector3d::Zero();
        const Eigen::Matrix3d to_body = q_.conjugate().toRotationMatrix();
        if (valid_vector(accel)) {
            const double weight = accel_weight(accel, gravity_, tolerance_);
            if (weight > 0)
                error += weight * accel.normalized().cross(to_body * Eigen::Vector3d::UnitZ());
        }
        if (has_mag_ && valid_vector(mag)) {
            if (!have_mag_reference_) {
                mag_reference_ = field_reference(q_, mag);
                have_mag_reference_ = true;
            }
            // Only the heading: the error's part about the estimated up, so that a magnetometer
            // (disturbed, or less well calibrated) never tilts the attitude.
            const Eigen::Vector3d up = to_body * Eigen::Vector3d::UnitZ();
            const Eigen::Vector3d e = mag.normalized().cross(to_body * mag_reference_);
            error += mag_weight_ * e.dot(up) * up;
        }
        bias_ -= ki_ * error * dt;
        const Eigen::Vector3d omega = rate - bias_ + kp_ * error;
        const double angle = omega.norm() * dt;
        if (angle > 0) q_ = q_ * Eigen::Quaterniond(Eigen::AngleAxisd(angle, omega.normalized()));
        q_.normalize();
    }

    double rate_scale_ = 1.0, kp_ = 1.0, ki_ = 0.05, mag_weight_ = 1.0, gravity_ = 1.0,
           tolerance_ = 0.1;
    double last_t_ = 0.0, yaw_ = 0.0;
    SampleClock clock_;
    bool has_mag_ = false, started_ = false, have_yaw_ = false, have_mag_reference_ = false;
    Eigen::Quaterniond q_ = Eigen::Quaterniond::Identity();
    Eigen::Vector3d bias_ = Eigen::Vector3d::Zero(), last_rate_ = Eigen::Vector3d::Zero();
    Eigen::Vector3d mag_reference_ = Eigen::Vector3d::UnitX();
};

} // namespace sensorflow::imu
