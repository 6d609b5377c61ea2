// `imu_simulator`: a 3-axis gyroscope, accelerometer and magnetometer on a known attitude
// trajectory, with the errors the calibration blocks estimate, so that calibrations and
// attitude filters are tested against truth.
//
// Trajectory: `positions` rests at `positions` orientations (the first level, the others drawn
// uniformly on the sphere of attitudes) for rest_s each, turning between them in turn_s about the
// body axis of the relative rotation with a sin^2-shaped rate; `tumble` turns continuously, rate
// axis i = amplitude_i sin(2 pi f_i t + i). The attitude q is integrated from the true rate
// (exactly, at each step's midpoint), so rate and attitude agree to rounding.
//
// Measurements (raw = A true + b + noise, the model that sphere_fit and axis_correction invert
// with M = A^-1):
//   gyro  = A_g w + b_g + r(t) + n_g   r: bias random walk (gyro_bias_walk, deg/s/sqrt(s)),
//                                       n_g white, gyro_noise_density (deg/s/sqrt(Hz))
//   accel = A_a R^T (0, 0, 1 g) + b_a + n_a     (the specific force at rest: no linear motion)
//   mag   = A_m R^T field + b_m + n_m
// With drop_fraction > 0 samples are left out at random and the streams carry timestamps.
#pragma once

#include <sensorflow/sdk.hpp>

#include <Eigen/Geometry>

#include <cmath>
#include <numbers>
#include <random>

namespace sensorflow::imu {

class ImuSimulator final : public Block {
public:
    static BlockSpec spec() {
        auto vector3 = [](std::string name, std::string doc) {
            return ParamSpec::reals(std::move(name), std::move(doc))
                .default_to(Value::Array{0.0, 0.0, 0.0});
        };
        return BlockSpec("imu_simulator",
                         "A 3-axis gyroscope, accelerometer and magnetometer on a known attitude "
                         "trajectory (rest at random orientations, or tumbling), with bias, "
                         "scale, misalignment and noise, and the truth.")
            .variable_production()
            .vector_output("gyro", "measured rate, deg/s", 3)
            .vector_output("accel", "measured specific force, g (+1 g up at rest)", 3)
            .vector_output("mag", "measured field, gauss", 3)
            .vector_output("true_quaternion", "body to level frame (w, x, y, z)", 4)
            .vector_output("true_euler", "roll, pitch, yaw (Z-Y-X), degrees", 3)
            .vector_output("true_rate", "true angular rate, deg/s", 3)
            .param(ParamSpec::real("sample_rate_hz", "sample rate")
                       .in_unit("Hz")
                       .default_to(100.0)
                       .above(0))
            .param(ParamSpec::real("duration_s", "length (default: the trajectory's)")
                       .in_unit("s")
                       .above(0))
            .param(ParamSpec::integer("seed", "random seed").default_to(1).at_least(0))
            .param(ParamSpec::string("trajectory", "positions or tumble")
                       .default_to("positions")
                       .one_of({"positions", "tumble"}))
            .param(ParamSpec::integer("positions", "orientations to rest in")
                       .default_to(12)
                       .at_least(1))
            .param(ParamSpec::real("rest_s", "rest at each").in_unit("s").default_to(3.0).above(0))
            .param(
                ParamSpec::real("turn_s", "turn between two").in_unit("s").default_to(2.0).above(0))
            .param(ParamSpec::reals("tumble_amplitude_dps", "tumble: rate amplitude per axis")
                       .default_to(Value::Array{60.0, 45.0, 90.0}))
            .param(ParamSpec::reals("tumble_frequency_hz", "tumble: rate frequency per axis")
                       .default_to(Value::Array{0.11, 0.07, 0.05}))
            .param(vector3("gyro_bias_dps", "gyro bias b_g"))
            .param(ParamSpec::matrix("gyro_matrix", "gyro A_g (scale, misalignment)"))
            .param(ParamSpec::real("gyro_noise_density", "white rate noise, deg/s/sqrt(Hz)")
                       .default_to(0.01)
                       .at_least(0))
            .param(ParamSpec::real("gyro_bias_walk", "bias random walk, deg/s/sqrt(s)")
                       .default_to(0.0)
                       .at_least(0))
            .param(vector3("accel_bias_g", "accelerometer bias b_a"))
            .param(ParamSpec::matrix("accel_matrix", "accelerometer A_a"))
            .param(ParamSpec::real("accel_noise_g", "accelerometer white noise per sample, g")
                       .default_to(0.003)
                       .at_least(0))
            .param(ParamSpec::reals("field_gauss", "the field in the level frame (x, y, z up)")
                       .default_to(Value::Array{0.2, 0.0, -0.45}))
            .param(vector3("mag_bias_gauss", "magnetometer hard iron b_m"))
            .param(ParamSpec::matrix("mag_matrix", "magnetometer soft iron A_m"))
            .param(ParamSpec::real("mag_noise_gauss", "magnetometer white noise per sample, gauss")
                       .default_to(0.002)
                       .at_least(0))
            .param(ParamSpec::real("drop_fraction",
                                   "fraction of samples left out at random (irregular timestamps)")
                       .default_to(0.0)
                       .at_least(0)
                       .below(1));
    }

    void start(StartContext& ctx) override {
        const Parameters& p = ctx.params();
        rate_hz_ = p.real("sample_rate_hz");
        dt_ = 1.0 / rate_hz_;
        rng_.seed(static_cast<std::uint64_t>(p.integer("seed")));
        tumble_ = p.string("trajectory") == "tumble";
        rest_s_ = p.real("rest_s");
        turn_s_ = p.real("turn_s");
        const auto positions = static_cast<std::size_t>(p.integer("positions"));
        amplitude_ = vector(p, "tumble_amplitude_dps") * deg_;
        frequency_ = vector(p, "tumble_frequency_hz");
        gyro_bias_ = vector(p, "gyro_bias_dps") * deg_;
        accel_bias_ = vector(p, "accel_bias_g");
        mag_bias_ = vector(p, "mag_bias_gauss");
        field_ = vector(p, "field_gauss");
        gyro_matrix_ = matrix(p, "gyro_matrix");
        accel_matrix_ = matrix(p, "accel_matrix");
        mag_matrix_ = matrix(p, "mag_matrix");
        gyro_noise_ = p.real("gyro_noise_density") * std::sqrt(rate_hz_) * deg_;
        bias_walk_ = p.real("gyro_bias_walk") * std::sqrt(dt_) * deg_;
        accel_noise_ = p.real("accel_noise_g");
        mag_noise_ = p.real("mag_noise_gauss");
        drop_ = p.real("drop_fraction");

        // The orientations to rest in: the first level, then uniform random rotations.
        poses_.push_back(Eigen::Quaterniond::Identity());
        std::normal_distribution<double> normal;
        for (std::size_t i = 1; i < positions; ++i) {
            Eigen::Vector4d v(normal(rng_), normal(rng_), normal(rng_), normal(rng_));
            v.normalize();
            poses_.emplace_back(v(0), v(1), v(2), v(3));
        }
        const double natural = tumble_ ? 60.0
                                       : static_cast<double>(positions) * rest_s_ +
                                             static_cast<double>(positions - 1) * turn_s_;
        const double duration = p.has("duration_s") ? p.real("duration_s") : natural;
        length_ = static_cast<std::uint64_t>(std::llround(duration * rate_hz_));
        if (length_ == 0) p.fail("duration_s", "the recording would have no sample");

        const char* units[] = {"deg/s", "g", "gauss", "", "deg", "deg/s"};
        for (std::size_t port = 0; port < ctx.output_count(); ++port)
            for (std::size_t c = 0; c < ctx.output_channels(port); ++c) {
                StreamInfo& s = ctx.output(port, c);
                s.sample_rate_hz = rate_hz_;
                s.unit = units[port];
                s.timing = drop_ > 0 ? Timing::irregular : Timing::uniform;
                s.length = drop_ > 0 ? std::nullopt : std::optional<std::uint64_t>(length_);
                s.channel = port == 3   ? std::string(1, "wxyz"[c])
                            : port == 4 ? std::vector<std::string>{"roll", "pitch", "yaw"}[c]
                                        : std::string(1, "xyz"[c]);
            }
        q_ = poses_[0];
    }

    void process(ProcessContext& ctx) override {
        const std::size_t room = ctx.out(0).size();
        std::size_t n = 0;
        std::uniform_real_distribution<double> uniform;
        std::normal_distribution<double> normal;
        while (n < room && tick_ < length_) {
            const double t = static_cast<double>(tick_) * dt_;
            const Eigen::Vector3d w = true_rate(t);
            // Every tick draws the same numbers whether or not it is kept: the chunk size and
            // drop_fraction do not change the other samples.
            const Eigen::Vector3d ng(normal(rng_), normal(rng_), normal(rng_));
            const Eigen::Vector3d na(normal(rng_), normal(rng_), normal(rng_));
            const Eigen::Vector3d nm(normal(rng_), normal(rng_), normal(rng_));
            const Eigen::Vector3d nb(normal(rng_), normal(rng_), normal(rng_));
            const bool keep = uniform(rng_) >= drop_;
            if (keep) {
                const Eigen::Matrix3d to_body = q_.conjugate().toRotationMatrix();
                const Eigen::Vector3d gyro =
                    (gyro_matrix_ * w + gyro_bias_ + walk_ + gyro_noise_ * ng) / deg_;
                const Eigen::Vector3d accel = accel_matrix_ * (to_body * Eigen::Vector3d::UnitZ()) +
                                              accel_bias_ + accel_noise_ * na;
                const Eigen::Vector3d mag =
                    mag_matrix_ * (to_body * field_) + mag_bias_ + mag_noise_ * nm;
                for (std::size_t c = 0; c < 3; ++c) {
                    const auto k = static_cast<Eigen::Index>(c);
                    ctx.out(0, c)[n] = gyro(k);
                    ctx.out(1, c)[n] = accel(k);
                    ctx.out(2, c)[n] = mag(k);
                    ctx.out(5, c)[n] = w(k) / deg_;
                }
                const double qv[4] = {q_.w(), q_.x(), q_.y(), q_.z()};
                for (std::size_t c = 0; c < 4; ++c) ctx.out(3, c)[n] = qv[c];
                const double x = q_.x(), y = q_.y(), z = q_.z(), qw = q_.w();
                ctx.out(4, 0)[n] = std::atan2(2 * (qw * x + y * z), 1 - 2 * (x * x + y * y)) / deg_;
                ctx.out(4, 1)[n] = std::asin(std::clamp(2 * (qw * y - z * x), -1.0, 1.0)) / deg_;
                ctx.out(4, 2)[n] = std::atan2(2 * (qw * z + x * y), 1 - 2 * (y * y + z * z)) / deg_;
                if (drop_ > 0)
                    for (std::size_t port = 0; port < 6; ++port) ctx.out_time(port)[n] = t;
                ++n;
            }
            // To the next tick: the attitude by the rate at the step's midpoint, exactly.
            const Eigen::Vector3d mid = true_rate(t + dt_ / 2);
            const double angle = mid.norm() * dt_;
            if (angle > 0) q_ = q_ * Eigen::Quaterniond(Eigen::AngleAxisd(angle, mid.normalized()));
            q_.normalize();
            walk_ += bias_walk_ * nb;
            ++tick_;
        }
        ctx.produce_all(n);
        if (tick_ == length_) ctx.finish_stream();
    }

private:
    static Eigen::Vector3d vector(const Parameters& p, const char* name) {
        const auto v = p.reals(name);
        if (v.size() != 3) p.fail(name, "needs three values");
        return {v[0], v[1], v[2]};
    }
    static Eigen::Matrix3d matrix(const Parameters& p, const char* name) {
        Eigen::Matrix3d m = Eigen::Matrix3d::Identity();
        if (!p.has(name)) return m;
        const auto& rows = p.value(name).as_array();
        if (rows.size() != 3) p.fail(name, "must be 3 x 3");
        for (std::size_t i = 0; i < 3; ++i) {
            const auto r = rows[i].as_reals();
            if (r.size() != 3) p.fail(name, "must be 3 x 3");
            for (std::size_t j = 0; j < 3; ++j)
                m(static_cast<Eigen::Index>(i), static_cast<Eigen::Index>(j)) = r[j];
        }
        return m;
    }

    // The true body rate at time t (rad/s).
    Eigen::Vector3d true_rate(double t) const {
        if (tumble_) {
            Eigen::Vector3d w;
            for (int i = 0; i < 3; ++i)
                w(i) = amplitude_(i) * std::sin(2 * std::numbers::pi * frequency_(i) * t + i);
            return w;
        }
        const double period = rest_s_ + turn_s_;
        const auto leg = static_cast<std::size_t>(t / period);
        const double into = t - static_cast<double>(leg) * period - rest_s_;
        if (leg + 1 >= poses_.size() || into <= 0 || into >= turn_s_)
            return Eigen::Vector3d::Zero();
        const Eigen::AngleAxisd rel(poses_[leg].conjugate() * poses_[leg + 1]);
        // sin^2 profile: the rate's integral over the turn is the turn's angle.
        const double profile =
            std::numbers::pi / (2 * turn_s_) * std::sin(std::numbers::pi * into / turn_s_);
        return rel.axis() * rel.angle() * profile;
    }

    static constexpr double deg_ = std::numbers::pi / 180.0;
    double rate_hz_ = 100, dt_ = 0.01, rest_s_ = 3, turn_s_ = 2, gyro_noise_ = 0, bias_walk_ = 0,
           accel_noise_ = 0, mag_noise_ = 0, drop_ = 0;
    bool tumble_ = false;
    std::uint64_t length_ = 0, tick_ = 0;
    std::mt19937_64 rng_;
    std::vector<Eigen::Quaterniond> poses_;
    Eigen::Quaterniond q_ = Eigen::Quaterniond::Identity();
    Eigen::Vector3d amplitude_, frequency_, gyro_bias_, accel_bias_, mag_bias_, field_;
    Eigen::Vector3d walk_ = Eigen::Vector3d::Zero();
    Eigen::Matrix3d gyro_matrix_, accel_matrix_, mag_matrix_;
};

} // namespace sensorflow::imu
