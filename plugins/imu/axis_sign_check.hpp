// `axis_sign_check`: which signs of the gyroscope's axes agree with the accelerometer, found on
// a recording instead of trusted from a datasheet. For each of the eight sign choices s the
// direction of gravity seen by the accelerometer at the first quiet instant is carried along with
// the gyroscope alone (du/dt = -(s w) x u, exact rotation per time step), and compared with the
// accelerometer's direction at every later quiet instant (|a| within quiet_accel of its value at
// rest, |w| below quiet_rate). The right choice keeps the two together (a few degrees RMS from
// the gyro's drift); a wrong one drifts apart by tens of degrees as soon as the sensor turns
// about the wrong axis. The same holds whatever the accelerometer's own sign: u starts from it.
#pragma once

#include "imu_inputs.hpp"

#include <sensorflow/sdk.hpp>

#include <Eigen/Geometry>

#include <array>
#include <cmath>
#include <numbers>

namespace sensorflow::imu {

class AxisSignCheck final : public Block {
public:
    static BlockSpec spec() {
        return BlockSpec("axis_sign_check",
                         "Finds the gyroscope axis signs that agree with the accelerometer: "
                         "gravity carried by the gyro alone against the accelerometer at quiet "
                         "instants, for all eight sign choices; fails when `expect` is not the "
                         "best.\n\nFeed it a recording that turns about every axis, with the "
                         "gyro offsets removed.")
            .on_missing(MissingPolicy::bridge,
                        "a missing gyro sample is bridged with the last valid rate; a missing "
                        "accelerometer sample is not compared")
            .vector_input("gyro", "angular rate", 3)
            .vector_input("accel", "accelerometer", 3)
            .param(ParamSpec::real("quiet_accel", "a quiet instant's |a| differs from rest by "
                                                  "at most this fraction")
                       .default_to(0.02)
                       .above(0))
            .param(ParamSpec::real("quiet_rate", "and its |w| is below this, gyro unit")
                       .default_to(20.0)
                       .above(0))
            .param(ParamSpec::strings("expect", "the signs the graph uses, e.g. [\"-x\", \"-y\", "
                                                "\"z\"]: the run fails if another choice fits "
                                                "better"));
    }
    void start(StartContext& ctx) override {
        const Parameters& p = ctx.params();
        rate_scale_ = radians_per_second(ctx, 0, "axis_sign_check");
        quiet_accel_ = p.real("quiet_accel");
        quiet_rate_ = p.real("quiet_rate") * rate_scale_;
        if (p.has("expect")) {
            const auto expect = p.strings("expect");
            const char* axes = "xyz";
            if (expect.size() != 3)
                p.fail("expect", "needs three entries, e.g. [\"-x\", \"y\", \"z\"]");
            int choice = 0;
            for (int a = 0; a < 3; ++a) {
                const std::string& e = expect[static_cast<std::size_t>(a)];
                const bool negative = !e.empty() && e[0] == '-';
                const std::string axis =
                    !e.empty() && (e[0] == '-' || e[0] == '+') ? e.substr(1) : e;
                if (axis != std::string(1, axes[a]))
                    p.fail("expect",
                           "entry " + std::to_string(a + 1) + " must be " + axes[a] + " or -" +
                               axes[a] + ", not '" + e + "'",
                           "signs only: axis_map permutes axes");
                if (negative) choice |= 1 << a;
            }
            expected_ = choice;
        }
        clock_ = SampleClock::of(ctx.input(0));
    }
    void process(ProcessContext& ctx) override {
        for (std::size_t i = 0; i < ctx.in(0).size(); ++i) {
            const double t = clock_.at(ctx, i);
            step(t, sample3(ctx, 0, i) * rate_scale_, sample3(ctx, 1, i));
        }
    }
    void finish(FinishContext& ctx) override;

private:
    static Eigen::Vector3d signed_rate(int choice, const Eigen::Vector3d& w) {
        return {choice & 1 ? -w.x() : w.x(), choice & 2 ? -w.y() : w.y(),
                choice & 4 ? -w.z() : w.z()};
    }

    void step(double t, const Eigen::Vector3d& w, const Eigen::Vector3d& a) {
        const bool a_valid = a.allFinite() && a.norm() > 0;
        if (!started_) {
            if (!a_valid) return;
            // Rest: the first accelerometer sample with a gyro below the quiet rate.
            if (!(w.allFinite() && w.norm() < quiet_rate_)) return;
            rest_norm_ = a.norm();
            for (auto& u : up_) u = a.normalized();
            last_t_ = t;
            last_rate_ = w;
            started_ = true;
            return;
        }
        const double dt = std::max(0.0, t - last_t_);
        last_t_ = t;
        // The rate over the step: the previous sample's (bridging a missing one).
        for (int choice = 0; choice < 8; ++choice) {
            const Eigen::Vector3d omega = signed_rate(choice, last_rate_);
            const double angle = omega.norm() * dt;
            if (angle > 0)
                up_[static_cast<std::size_t>(choice)] =
                    Eigen::AngleAxisd(-angle, omega.normalized()) *
                    up_[static_cast<std::size_t>(choice)];
        }
        if (w.allFinite()) last_rate_ = w;
        if (!a_valid || !w.allFinite() || w.norm() >= quiet_rate_ ||
            std::abs(a.norm() / rest_norm_ - 1.0) > quiet_accel_)
            return;
        ++quiet_;
        const Eigen::Vector3d measured = a.normalized();
        for (int choice = 0; choice < 8; ++choice) {
            const double c =
                std::clamp(up_[static_cast<std::size_t>(choice)].dot(measured), -1.0, 1.0);
            const double angle = std::acos(c) * 180.0 / std::numbers::pi;
            sum_sq_[static_cast<std::size_t>(choice)] += angle * angle;
        }
    }

    static std::string choice_name(int choice) {
        std::string name;
        const char* axes = "xyz";
        for (int a = 0; a < 3; ++a) {
            if (a) name += " ";
            name += (choice >> a & 1 ? "-" : "");
            name += axes[a];
        }
        return name;
    }

    double rate_scale_ = 1.0, quiet_accel_ = 0.02, quiet_rate_ = 0.0;
    double last_t_ = 0.0, rest_norm_ = 1.0;
    bool started_ = false;
    SampleClock clock_;
    std::optional<int> expected_;
    std::uint64_t quiet_ = 0;
    std::array<Eigen::Vector3d, 8> up_{};
    std::array<double, 8> sum_sq_{};
    Eigen::Vector3d last_rate_ = Eigen::Vector3d::Zero();
};

inline void AxisSignCheck::finish(FinishContext& ctx) {
    if (quiet_ == 0)
        throw DataError("axis_sign_check found no quiet instant after the first (raise "
                        "quiet_accel or quiet_rate, or record pauses between the turns)");
    std::array<double, 8> rms{};
    int best = 0;
    for (int c = 0; c < 8; ++c) {
        rms[static_cast<std::size_t>(c)] =
            std::sqrt(sum_sq_[static_cast<std::size_t>(c)] / static_cast<double>(quiet_));
        if (rms[static_cast<std::size_t>(c)] < rms[static_cast<std::size_t>(best)]) best = c;
    }
    int second = best == 0 ? 1 : 0;
    for (int c = 0; c < 8; ++c)
        if (c != best && rms[static_cast<std::size_t>(c)] < rms[static_cast<std::size_t>(second)])
            second = c;
    ctx.report("quiet_instants", static_cast<double>(quiet_));
    for (int c = 0; c < 8; ++c) {
        std::string name = "rms_deg[" + choice_name(c) + "]";
        ctx.report(name, rms[static_cast<std::size_t>(c)], "deg");
    }
    ctx.report("best_rms_deg", rms[static_cast<std::size_t>(best)], "deg");
    ctx.report("second_rms_deg", rms[static_cast<std::size_t>(second)], "deg");
    char line[200];
    std::snprintf(line, sizeof line,
                  "gyro signs that fit the accelerometer: [%s] (%.2f deg RMS at %llu quiet "
                  "instants); next best [%s] (%.1f deg)",
                  choice_name(best).c_str(), rms[static_cast<std::size_t>(best)],
                  static_cast<unsigned long long>(quiet_), choice_name(second).c_str(),
                  rms[static_cast<std::size_t>(second)]);
    ctx.print(line);
    if (expected_ && *expected_ != best)
        throw DataError("the gyro signs [" + choice_name(*expected_) +
                        "] do not fit this "
                        "recording (" +
                        std::to_string(rms[static_cast<std::size_t>(*expected_)]) + " deg RMS); [" +
                        choice_name(best) + "] does (" +
                        std::to_string(rms[static_cast<std::size_t>(best)]) +
                        " deg): fix the axis_map before the gyro");
}

} // namespace sensorflow::imu
