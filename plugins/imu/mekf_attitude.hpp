// `mekf_attitude`: the multiplicative extended Kalman filter on the attitude quaternion with
// gyro-bias states (Markley, "Attitude error representations for Kalman filtering", JGCD 2003;
// Markley and Crassidis, Fundamentals of Spacecraft Attitude Determination, ch. 6), on the real
// time steps; the equations are in docs/imu.md and the filter in mekf_filter.hpp. The
// accelerometer's weight falls to zero as |a| leaves gravity (motion inflates its noise instead
// of pulling the attitude). Outputs' standard deviations are those of the attitude error about
// the level frame's x, y and z (roll, pitch and yaw near level), degrees.
#pragma once

#include "attitude_outputs.hpp"
#include "imu_inputs.hpp"
#include "mekf_filter.hpp"

#include <cmath>
#include <numbers>

namespace sensorflow::imu {

/// The ports and parameters mekf_attitude and mekf_smoother share.
inline BlockSpec mekf_spec(BlockSpec spec) {
    return std::move(spec)
        .vector_input("gyro", "angular rate, body axes", 3)
        .vector_input("accel", "specific force, body axes (+1 g up at rest)", 3)
        .optional_vector_input("mag", "magnetic field, body axes (calibrated)", 3)
        .vector_output("quaternion", "w, x, y, z: body to level frame", 4)
        .vector_output("euler", "roll, pitch, yaw (Z-Y-X), degrees", 3)
        .output("yaw_unwrapped", "yaw, continuous through +-180 deg, degrees")
        .vector_output("bias", "gyro bias estimate, in the gyro's unit", 3)
        .vector_output("attitude_std",
                       "standard deviation of the attitude error about the level frame's x, y, "
                       "z (roll, pitch, yaw near level), degrees",
                       3)
        .param(ParamSpec::real("gyro_noise_density", "white rate noise, gyro unit/sqrt(Hz)")
                   .default_to(0.01)
                   .above(0))
        .param(ParamSpec::real("gyro_bias_walk", "bias random walk, gyro unit/sqrt(s)")
                   .default_to(1e-3)
                   .at_least(0))
        .param(ParamSpec::real("accel_noise",
                               "accelerometer direction noise per sample, as a fraction of gravity")
                   .default_to(0.01)
                   .above(0))
        .param(
            ParamSpec::real("mag_noise",
                            "magnetometer direction noise per sample, as a fraction of the field")
                .default_to(0.02)
                .above(0))
        .param(ParamSpec::real("gravity", "|a| at rest, in the accelerometer's unit")
                   .default_to(1.0)
                   .above(0))
        .param(ParamSpec::real("accel_tolerance", "relative deviation of |a| from gravity at "
                                                  "which the accelerometer stops counting")
                   .default_to(0.1)
                   .above(0))
        .param(ParamSpec::real("initial_attitude_std",
                               "of roll/pitch from the first accelerometer sample, degrees")
                   .default_to(5.0)
                   .above(0))
        .param(ParamSpec::real("initial_bias_std", "of the gyro bias, gyro unit")
                   .default_to(1.0)
                   .above(0))
        .param(ParamSpec::reals("initial_bias", "gyro bias to start from, gyro unit")
                   .default_to(Value::Array{0.0, 0.0, 0.0}));
}

/// What the MEKF blocks read in start(): the filter's settings, the rate unit's scale to rad/s,
/// and the outputs' metadata.
struct MekfSetup {
    MekfSettings settings;
    double rate_scale = 1.0;
    bool has_mag = false;
    SampleClock clock;

    static MekfSetup read(StartContext& ctx, const char* type) {
        const Parameters& p = ctx.params();
        MekfSetup m;
        m.rate_scale = radians_per_second(ctx, 0, type);
        MekfSettings& s = m.settings;
        s.gyro_density = p.real("gyro_noise_density") * m.rate_scale;
        s.bias_walk = p.real("gyro_bias_walk") * m.rate_scale;
        s.accel_noise = p.real("accel_noise");
        s.mag_noise = p.real("mag_noise");
        s.gravity = p.real("gravity");
        s.tolerance = p.real("accel_tolerance");
        s.attitude_std0 = p.real("initial_attitude_std") * std::numbers::pi / 180.0;
        s.bias_std0 = p.real("initial_bias_std") * m.rate_scale;
        const auto b = p.reals("initial_bias");
        if (b.size() != 3) p.fail("initial_bias", "needs three values");
        s.bias0 = Eigen::Vector3d(b[0], b[1], b[2]) * m.rate_scale;
        m.has_mag = ctx.input_connected(2);
        m.clock = SampleClock::of(ctx.input(0));
        declare_attitude_outputs(ctx, 0, 1, 2);
        for (std::size_t c = 0; c < 3; ++c) {
            ctx.output(3, c) = ctx.input(0, c);
            ctx.output(3, c).name = ctx.instance_name() + ".bias";
            ctx.output(4, c) = ctx.output(1, c);
            ctx.output(4, c).name = ctx.instance_name() + ".attitude_std";
        }
        return m;
    }

    double time(const ProcessContext& ctx, std::size_t i) const { return clock.at(ctx, i); }
    Eigen::Vector3d vector(const ProcessContext& ctx, std::size_t port, std::size_t i) const {
        if (port == 2 && !has_mag) return Eigen::Vector3d::Constant(missing_sample);
        return sample3(ctx, port, i);
    }
};

/// Writes sample i of bias and attitude_std (missing before the filter started).
inline void write_bias_and_std(ProcessContext& ctx, std::size_t i, bool started,
                               const Eigen::Vector3d& bias_in_unit,
                               const Eigen::Vector3d& std_deg) {
    for (std::size_t c = 0; c < 3; ++c) {
        const auto k = static_cast<Eigen::Index>(c);
        ctx.out(3, c)[i] = started ? bias_in_unit(k) : missing_sample;
        ctx.out(4, c)[i] = started ? std_deg(k) : missing_sample;
    }
}

class MekfAttitude final : public Block {
public:
    static BlockSpec spec() {
        return mekf_spec(
                   BlockSpec(
                       "mekf_attitude",
                       "Attitude from a 3-axis gyroscope and accelerometer (and magnetometer): "
                       "multiplicative EKF on the quaternion with gyro-bias states, on the real "
                       "time "
                       "steps; quaternion, roll/pitch/yaw and their standard deviations.\n\n"
                       "Body axes as complementary_attitude: +1 g on the axis that points up."))
            .on_missing(MissingPolicy::bridge,
                        "a missing gyro sample is bridged with the last valid rate; a missing "
                        "accelerometer or magnetometer sample is not used (the filter only "
                        "predicts)");
    }
    void start(StartContext& ctx) override {
        setup_ = MekfSetup::read(ctx, "mekf_attitude");
        filter_.emplace(setup_.settings, setup_.has_mag);
    }
    void process(ProcessContext& ctx) override {
        constexpr double deg = 180.0 / std::numbers::pi;
        for (std::size_t i = 0; i < ctx.in(0).size(); ++i) {
            filter_->step(setup_.time(ctx, i), setup_.vector(ctx, 0, i) * setup_.rate_scale,
                          setup_.vector(ctx, 1, i), setup_.vector(ctx, 2, i));
            const bool started = filter_->started();
            write_attitude(ctx, 0, 1, 2, i, started ? &filter_->attitude() : nullptr, yaw_,
                           have_yaw_);
            write_bias_and_std(ctx, i, started, filter_->bias() / setup_.rate_scale,
                               MekfFilter::level_std(filter_->attitude(), filter_->covariance()) *
                                   deg);
        }
    }

private:
    MekfSetup setup_;
    std::optional<MekfFilter> filter_;
    double yaw_ = 0.0;
    bool have_yaw_ = false;
};

} // namespace sensorflow::imu
