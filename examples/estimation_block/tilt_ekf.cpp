// `tilt_ekf`: the tilt angle of a board about one horizontal axis, from a gyro on that axis and an
// accelerometer axis in the plane of rotation, with both sensors' offsets estimated on the way. An
// example of an out-of-tree block that uses the SDK's estimation library: an extended Kalman filter
// with a nonlinear measurement, Jacobians by automatic differentiation, and process noise from the
// library's exact discretization of a continuous noise model. See README.md for a walk-through.
#include <sensorflow/estimation/extended_kalman_filter.hpp>
#include <sensorflow/estimation/linalg.hpp>
#include <sensorflow/sdk.hpp>

#include <cmath>
#include <cstdint>
#include <limits>
#include <numbers>
#include <optional>
#include <span>
#include <string>
#include <vector>

namespace example {

using namespace sensorflow;
namespace est = sensorflow::estimation;

class TiltEkf final : public Block {
public:
    // States: angle (deg), gyro offset (deg/s), accelerometer offset (m/s^2). One measurement.
    using Ekf = est::ExtendedKalmanFilter<3, 1>;

    // 1. The declaration. Noise figures are stated as a datasheet or an Allan deviation plot gives
    //    them (densities), so that they do not change meaning with the sample rate.
    static BlockSpec spec() {
        return BlockSpec(
                   "tilt_ekf",
                   "Tilt angle from a gyro and one accelerometer axis, with both offsets estimated "
                   "(extended Kalman filter).\n\n"
                   "The gyro measures w + b_g; the angle follows d(angle)/dt = rate - b_g. The "
                   "accelerometer axis, in the plane of rotation, measures g sin(angle) + b_a. "
                   "Both offsets are random walks. The angle is not wrapped: like an integrated "
                   "gyro, it counts whole turns. The accelerometer offset is observable only when "
                   "the angle changes (a tumble): on a static board only g sin(angle) + b_a is "
                   "seen, and the offset's reported std is then too small.")
            .input("rate", "gyro rate about the tilt axis", "deg/s")
            .input("accel", "accelerometer axis in the plane of rotation", "m/s^2")
            .output("angle", "estimated tilt angle, deg")
            .output("angle_std", "its standard deviation, deg")
            .output("gyro_bias", "estimated gyro offset, deg/s")
            .output("accel_bias", "estimated accelerometer offset, m/s^2")
            .on_missing(MissingPolicy::skip,
                        "a missing accelerometer sample skips the update (the gyro carries the "
                        "angle alone); a missing gyro rate stops the run with its place (the "
                        "angle cannot be propagated through it)")
            .param(ParamSpec::real("gravity", "local gravity (9.780 at the equator, 9.832 at "
                                              "the poles)")
                       .in_unit("m/s^2")
                       .default_to(9.80665)
                       .at_least(9.7)
                       .at_most(9.9))
            .param(ParamSpec::real("gyro_noise_density",
                                   "gyro white noise (angle random walk); a sample's std is "
                                   "density x sqrt(sample rate)")
                       .in_unit("deg/s/sqrt(Hz)")
                       .default_to(0.005)
                       .above(0)
                       .at_most(10))
            .param(ParamSpec::real("gyro_bias_random_walk",
                                   "how fast the gyro offset wanders (rate random walk)")
                       .in_unit("deg/s/sqrt(s)")
                       .default_to(1e-4)
                       .at_least(0)
                       .at_most(1))
            .param(ParamSpec::real("accel_noise_density",
                                   "accelerometer white noise; a sample's std is density x "
                                   "sqrt(sample rate)")
                       .in_unit("m/s^2/sqrt(Hz)")
                       .default_to(0.002)
                       .above(0)
                       .at_most(10))
            .param(ParamSpec::real("accel_bias_random_walk",
                                   "how fast the accelerometer offset wanders")
                       .in_unit("m/s^2/sqrt(s)")
                       .default_to(0.0)
                       .at_least(0)
                       .at_most(1))
            .param(ParamSpec::real("initial_angle", "angle at the start of the record")
                       .in_unit("deg")
                       .default_to(0.0)
                       .at_least(-180)
                       .at_most(180))
            .param(ParamSpec::real("initial_angle_std", "uncertainty of initial_angle")
                       .in_unit("deg")
                       .default_to(5.0)
                       .above(0)
                       .at_most(60))
            .param(ParamSpec::real("initial_gyro_bias_std",
                                   "prior uncertainty of the gyro offset (0: known to be 0)")
                       .in_unit("deg/s")
                       .default_to(1.0)
                       .at_least(0)
                       .at_most(100))
            .param(ParamSpec::real("initial_accel_bias_std",
                                   "prior uncertainty of the accelerometer offset (0: known to "
                                   "be 0)")
                       .in_unit("m/s^2")
                       .default_to(0.5)
                       .at_least(0)
                       .at_most(5))
            .param(ParamSpec::integer("iterations",
                                      "measurement updates per sample: 1 is the EKF, more the "
                                      "iterated EKF")
                       .default_to(1)
                       .at_least(1)
                       .at_most(20))
            .uniform_rate_only();
    }

    // 2. start(): the filter is built here, once the sample period is known.
    void start(StartContext& ctx) override {
        const Parameters& p = ctx.params();
        const double rate_hz = ctx.input(0).sample_rate_hz;
        const double dt = 1.0 / rate_hz;
        const double g = p.real("gravity");

        // A single accelerometer axis sees the same g sin(angle) at angle and 180 - angle; only the
        // gyro, integrated from a start on the right side of 90 deg, tells them apart. A prior
        // that spans +-90 deg lets the first updates pull the angle onto the mirror branch.
        const double angle0 = p.real("initial_angle");
        const double angle0_std = p.real("initial_angle_std");
        if (std::abs(std::abs(angle0) - 90.0) < 3.0 * angle0_std)
            p.fail("initial_angle_std",
                   "initial_angle +- 3 x initial_angle_std (" + detail::format_real(angle0) +
                       " +- " + detail::format_real(3.0 * angle0_std) +
                       " deg) reaches +-90 deg, where one accelerometer axis cannot tell the "
                       "angle from 180 deg minus it",
                   "state the start angle more precisely, or start the record away from +-90 deg");

        // The gyro rate is the transition's input, so the transition is linear in the state; the
        // autodiff Jacobian still saves writing F by hand, and stays right when the model grows
        // (a gyro scale-factor state would make it nonlinear).
        auto f = [dt](const auto& x, std::span<const double> u) {
            using S = typename std::decay_t<decltype(x)>::Scalar;
            Eigen::Matrix<S, 3, 1> next;
            next(0) = x(0) + (S(u[0]) - x(1)) * S(dt);
            next(1) = x(1);
            next(2) = x(2);
            return next;
        };
        auto h = [g](const auto& x) {
            using S = typename std::decay_t<decltype(x)>::Scalar;
            using std::sin; // AutoDiffScalar's sin is found by argument-dependent lookup
            return Eigen::Matrix<S, 1, 1>(S(g) * sin(x(0) * S(std::numbers::pi / 180.0)) + x(2));
        };

        // Continuous noise model: the angle takes the gyro's white noise, each offset its own
        // random walk. Its exact discretization couples them: the gyro offset's wander during a
        // step has already moved the angle by the end of it, which a diagonal Q would miss.
        Eigen::Matrix3d drift = Eigen::Matrix3d::Zero();
        drift(0, 1) = -1.0;
        const Eigen::Vector3d density(p.real("gyro_noise_density"), p.real("gyro_bias_random_walk"),
                                      p.real("accel_bias_random_walk"));
        const Eigen::Matrix3d qc = density.cwiseAbs2().asDiagonal();
        const est::Discretization d = est::van_loan(drift, Eigen::Matrix3d::Identity(), qc, dt);

        // A white noise of density n sampled at fs has a per-sample variance of n^2 fs.
        Ekf::MeasurementMatrix r;
        r(0, 0) = std::pow(p.real("accel_noise_density"), 2) * rate_hz;

        const Ekf::State x0(angle0, 0.0, 0.0);
        const Eigen::Vector3d sd0(angle0_std, p.real("initial_gyro_bias_std"),
                                  p.real("initial_accel_bias_std"));
        const Ekf::StateMatrix p0 = sd0.cwiseAbs2().asDiagonal();
        iterations_ = static_cast<int>(p.integer("iterations"));
        ekf_.emplace(est::autodiff_transition<3>(f), est::autodiff_observation<3, 1>(h),
                     Ekf::StateMatrix(d.q), r, x0, p0, Ekf::Options{.iterations = iterations_});

        angle_step_std_ = std::sqrt(d.q(0, 0));
        r_std_ = std::sqrt(r(0, 0));
        ctx.output(0).unit = "deg";
        ctx.output(1).unit = "deg";
        ctx.output(2).unit = "deg/s";
        ctx.output(3).unit = "m/s^2";
        previous_rate_.reset();
        nis_sum_ = 0.0;
        updates_ = 0;
    }

    // 3. process(): predict with the gyro, update with the accelerometer, sample by sample. The
    //    filter object carries the state from chunk to chunk.
    void process(ProcessContext& ctx) override {
        const auto rate = ctx.in(0);
        const auto accel = ctx.in(1);
        const auto angle = ctx.out(0), angle_std = ctx.out(1);
        const auto gyro_bias = ctx.out(2), accel_bias = ctx.out(3);
        Ekf& ekf = *ekf_;
        for (std::size_t i = 0; i < rate.size(); ++i) {
            const std::uint64_t sample = ctx.in_position(0) + i;
            if (!std::isfinite(rate[i]))
                throw DataError("sample " + std::to_string(sample) + ": the gyro rate is " +
                                detail::format_real(rate[i]) +
                                "; the angle cannot be propagated through a gap (fill or cut it "
                                "upstream)");
            // The prior is the state at the first sample, so the first sample is only an update;
            // each later step integrates the rate from the previous sample to this one.
            if (previous_rate_) {
                const double u = 0.5 * (*previous_rate_ + rate[i]);
                ekf.predict(std::span<const double>(&u, 1));
            }
            previous_rate_ = rate[i];
            // A NaN acceleration makes the update a no-op: the gyro carries the angle alone.
            const est::UpdateResult result = ekf.update(Ekf::Measurement(accel[i]), sample);
            if (result.observed > 0) {
                nis_sum_ += result.nis;
                ++updates_;
            }
            angle[i] = ekf.x()(0);
            angle_std[i] = std::sqrt(ekf.p()(0, 0));
            gyro_bias[i] = ekf.x()(1);
            accel_bias[i] = ekf.x()(2);
        }
    }

    // 4. finish(): the offsets as calibration figures, and the mean normalised innovation squared:
    //    about 1 when the noise parameters describe the sensors, far above 1 when they understate
    //    the noise, below 1 when they overstate it.
    void finish(FinishContext& ctx) override {
        if (!ekf_) return;
        const Ekf& ekf = *ekf_;
        ctx.report("gyro_bias", ekf.x()(1), "deg/s");
        ctx.report("gyro_bias_std", std::sqrt(ekf.p()(1, 1)), "deg/s");
        ctx.report("accel_bias", ekf.x()(2), "m/s^2");
        ctx.report("accel_bias_std", std::sqrt(ekf.p()(2, 2)), "m/s^2");
        ctx.report("angle_std", std::sqrt(ekf.p()(0, 0)), "deg");
        ctx.report("nis_mean", updates_ > 0 ? nis_sum_ / static_cast<double>(updates_)
                                            : std::numeric_limits<double>::quiet_NaN());
    }

    // What `sensorflow validate` prints for the block: the noise the densities mean per sample.
    std::vector<std::string> summary() const override {
        if (!ekf_) return {};
        return {"per sample: angle noise std " + detail::format_real(angle_step_std_) +
                    " deg, accelerometer noise std " + detail::format_real(r_std_) + " m/s^2",
                "update iterations per sample: " + std::to_string(iterations_)};
    }

private:
    std::optional<Ekf> ekf_;
    std::optional<double> previous_rate_;
    double nis_sum_ = 0.0;
    std::uint64_t updates_ = 0;
    double angle_step_std_ = 0.0, r_std_ = 0.0;
    int iterations_ = 1;
};

} // namespace example

// 5. Registration.
SENSORFLOW_PLUGIN("tilt_example", sensorflow::block<example::TiltEkf>())
