// `gyro_scale_fit`: the gyroscope's per-axis scale factors from a recording that turns about
// every axis with pauses, without a turntable: gravity carried by the scaled gyro alone must
// stay with the accelerometer at the quiet instants (imu_tk's gyro calibration, Tedaldi et al.
// 2014, with quiet instants in place of static intervals). Writes the calibration axis_correction
// reads (M = diag(s), b = 0).
//
// Residuals: r_k = u_k(s, a) x (a_k / |a_k|) at every quiet sample k, u carried with
// du/dt = -(s w) x u (exact rotation of each step's mean rate) from u_0(a), the first quiet
// sample's direction turned by the two small angles a about axes across it. The anchor is fitted
// with the scales: taken as measured, its one sample's noise would be in every residual and the
// standard errors a lower bound (they were, up to 8 of them off on simulated rests).
// Minimized by Levenberg-Marquardt; the Jacobian by forward differences, all carried in the same
// pass over the recording, which is kept in a scratch file (bounded memory; one pass per
// iteration). Standard errors: cluster-robust (sandwich) over the quiet stretches, (J^T J)^-1
// (sum_c g_c g_c^T) (J^T J)^-1 with g_c = J_c^T r_c, since the residuals of one stretch share
// their errors.
#pragma once

#include "axis_calibration_file.hpp"

#include "imu_inputs.hpp"

#include <sensorflow/estimation/spill_file.hpp>
#include <sensorflow/sdk.hpp>

#include <Eigen/Dense>
#include <Eigen/Geometry>

#include <array>
#include <cmath>
#include <memory>
#include <numbers>

namespace sensorflow::imu {

class GyroScaleFit final : public Block {
public:
    static BlockSpec spec() {
        return BlockSpec("gyro_scale_fit",
                         "Fits the gyroscope's per-axis scale factors so that gravity carried "
                         "by the gyro alone stays with the accelerometer at quiet instants; "
                         "writes the calibration axis_correction reads, with standard errors.\n\n"
                         "Feed it body-frame rates with the offsets removed (and the signs "
                         "axis_sign_check finds) from a recording that turns about every axis.")
            .on_missing(MissingPolicy::bridge,
                        "a missing gyro sample is bridged with the last valid rate; a missing "
                        "accelerometer sample is not compared")
            .vector_input("gyro", "angular rate, body axes, offsets removed", 3)
            .vector_input("accel", "accelerometer, body axes", 3)
            .param(ParamSpec::output_file("path", "calibration TOML to write").require())
            .param(ParamSpec::real("quiet_accel", "a quiet instant's |a| differs from rest by "
                                                  "at most this fraction")
                       .default_to(0.02)
                       .above(0))
            .param(ParamSpec::real("quiet_rate", "and its |w| is below this, gyro unit")
                       .default_to(20.0)
                       .above(0))
            .param(ParamSpec::strings("fit_axes",
                                      "the axes whose scale is fitted; the others keep 1 (an "
                                      "axis the recording only turns about while it is "
                                      "vertical is not determined: gravity does not move)")
                       .default_to(Value::Array{"x", "y", "z"}));
    }
    void start(StartContext& ctx) override {
        const Parameters& p = ctx.params();
        rate_scale_ = radians_per_second(ctx, 0, "gyro_scale_fit");
        unit_ = ctx.input(0).unit;
        quiet_accel_ = p.real("quiet_accel");
        quiet_rate_ = p.real("quiet_rate") * rate_scale_;
        clock_ = SampleClock::of(ctx.input(0));
        free_.fill(false);
        for (const std::string& axis : p.strings("fit_axes")) {
            if (axis != "x" && axis != "y" && axis != "z")
                p.fail("fit_axes", "names axes x, y and z, not '" + axis + "'",
                       "e.g. fit_axes = [\"x\", \"y\"]");
            free_[static_cast<std::size_t>(axis[0] - 'x')] = true;
        }
        if (free_ == std::array<bool, 3>{false, false, false})
            p.fail("fit_axes", "names no axis", "e.g. fit_axes = [\"x\", \"y\", \"z\"]");
        out_.reset(p.string("path"));
        OutputFile::check_writable(out_.target(), p.where("path"));
        provenance_ = ctx.provenance();
        if (!ctx.dry_run())
            spill_ = std::make_unique<estimation::SpillFile>(ctx.scratch_dir(), record_size);
    }
    void process(ProcessContext& ctx) override {
        const std::size_t n = ctx.in(0).size();
        buffer_.clear();
        for (std::size_t i = 0; i < n; ++i) {
            const double t = clock_.at(ctx, i);
            Eigen::Vector3d w = sample3(ctx, 0, i) * rate_scale_;
            const Eigen::Vector3d a = sample3(ctx, 1, i);
            const bool a_valid = a.allFinite() && a.norm() > 0;
            if (!w.allFinite()) w = last_rate_;
            if (!have_rest_ && a_valid && w.norm() < quiet_rate_) {
                rest_norm_ = a.norm();
                have_rest_ = true;
            }
            const bool quiet = have_rest_ && a_valid && w.norm() < quiet_rate_ &&
                               std::abs(a.norm() / rest_norm_ - 1.0) <= quiet_accel_;
            const double dt = started_ ? std::max(0.0, t - last_t_) : 0.0;
            started_ = true;
            last_t_ = t;
            last_rate_ = w;
            const double nan = missing_sample;
            const std::array<double, record_size> record{dt,
                                                         w.x(),
                                                         w.y(),
                                                         w.z(),
                                                         quiet ? a.x() : nan,
                                                         quiet ? a.y() : nan,
                                                         quiet ? a.z() : nan};
            buffer_.insert(buffer_.end(), record.begin(), record.end());
            quiet_count_ += quiet;
        }
        if (!buffer_.empty()) spill_->append(buffer_.size() / record_size, buffer_.data());
    }
    void finish(FinishContext& ctx) override;

private:
    static constexpr std::size_t record_size = 7; // dt, w (3), a (3; NaN when not quiet)

    // The fit's parameters: the three scales, then the anchor's two angles (rad).
    static constexpr int parameter_count = 5;
    using Parameters5 = Eigen::Matrix<double, parameter_count, 1>;
    using Matrix5 = Eigen::Matrix<double, parameter_count, parameter_count>;

    struct Pass {
        Matrix5 jtj = Matrix5::Zero();
        // Sum over the quiet stretches c of g_c g_c^T, g_c = sum over c of J_k^T r_k: the middle
        // of the cluster-robust covariance (the residuals of one stretch share their errors).
        Matrix5 meat = Matrix5::Zero();
        std::uint64_t stretches = 0;
        Parameters5 jtr = Parameters5::Zero();
        double cost = 0.0;
        std::uint64_t residuals = 0;
    };

    // The first quiet direction u turned by the angles (a0, a1) about two axes across it.
    static Eigen::Vector3d anchored(const Eigen::Vector3d& u, double a0, double a1) {
        const Eigen::Vector3d e0 = u.unitOrthogonal(), e1 = u.cross(e0);
        const Eigen::Vector3d angle = a0 * e0 + a1 * e1;
        const double norm = angle.norm();
        return norm > 0 ? Eigen::Vector3d(Eigen::AngleAxisd(norm, angle / norm) * u) : u;
    }

    // One pass over the recording for parameters p (and p + h e_j for the Jacobian). Gravity's
    // direction is anchored at the first quiet sample and carried by the scaled gyro alone to
    // every later quiet sample. Measured on the MPU6050 recordings this beats restarting at each
    // quiet stretch (imu_tk's static-to-static residuals: a hand-held "quiet" sample carries
    // linear acceleration, and one at each end of every motion biased the scales by 1-3 %) and
    // anchoring at the first stretch's mean direction (which left the z scale 15 % off).
    Pass evaluate(const Parameters5& p, bool jacobian) {
        constexpr double h = 1e-6;
        constexpr std::size_t max_tracks = parameter_count + 1;
        std::array<Parameters5, max_tracks> params;
        params.fill(p);
        for (int j = 0; j < parameter_count; ++j) params[static_cast<std::size_t>(j) + 1](j) += h;
        const std::size_t tracks = jacobian ? max_tracks : 1;
        std::array<Eigen::Vector3d, max_tracks> up;
        up.fill(Eigen::Vector3d::UnitZ());
        bool carrying = false;
        Eigen::Vector3d previous = Eigen::Vector3d::Zero();
        Pass pass;
        Parameters5 stretch = Parameters5::Zero();
        bool in_stretch = false;
        auto close_stretch = [&] {
            if (!in_stretch) return;
            pass.meat += stretch * stretch.transpose();
            ++pass.stretches;
            stretch.setZero();
            in_stretch = false;
        };
        std::vector<double> block;
        constexpr std::size_t block_records = 4096;
        for (std::size_t first = 0; first < spill_->size(); first += block_records) {
            const std::size_t count = std::min(block_records, spill_->size() - first);
            block.resize(count * record_size);
            spill_->read(first, count, block.data());
            for (std::size_t k = 0; k < count; ++k) {
                const double* r = block.data() + k * record_size;
                const Eigen::Vector3d w(r[1], r[2], r[3]), a(r[4], r[5], r[6]);
                const bool quiet = std::isfinite(r[4]);
                const Eigen::Vector3d mean = (previous + w) / 2;
                previous = w;
                if (!carrying) { // the first quiet sample: the anchor
                    if (!quiet) continue;
                    for (std::size_t j = 0; j < tracks; ++j)
                        up[j] = anchored(a.normalized(), params[j](3), params[j](4));
                    carrying = true;
                } else {
                    for (std::size_t j = 0; j < tracks; ++j) {
                        const Eigen::Vector3d omega = params[j].head<3>().cwiseProduct(mean);
                        const double angle = omega.norm() * r[0];
                        if (angle > 0)
                            up[j] = Eigen::AngleAxisd(-angle, omega.normalized()) * up[j];
                    }
                }
                if (!quiet) {
                    close_stretch();
                    continue;
                }
                const Eigen::Vector3d m = a.normalized();
                const Eigen::Vector3d base = up[0].cross(m);
                pass.cost += base.squaredNorm();
                pass.residuals += 3;
                in_stretch = true;
                if (!jacobian) continue;
                Eigen::Matrix<double, 3, parameter_count> j;
                for (int c = 0; c < parameter_count; ++c)
                    j.col(c) = (up[static_cast<std::size_t>(c) + 1].cross(m) - base) / h;
                pass.jtj += j.transpose() * j;
                pass.jtr += j.transpose() * base;
                stretch += j.transpose() * base;
            }
        }
        close_stretch();
        return pass;
    }

    Value fitted_axes() const {
        Value::Array names;
        for (std::size_t a = 0; a < 3; ++a)
            if (free_[a]) names.emplace_back(std::string(1, static_cast<char>('x' + a)));
        return Value(std::move(names));
    }
    // The normal equations with the fixed scales' rows and columns made zero (their step 0).
    Matrix5 restricted(const Matrix5& m) const {
        Matrix5 r = m;
        for (int i = 0; i < 3; ++i)
            if (!free_[static_cast<std::size_t>(i)]) {
                r.row(i).setZero();
                r.col(i).setZero();
            }
        return r;
    }

    std::array<bool, 3> free_{true, true, true}; // fit_axes
    double rate_scale_ = 1.0, quiet_accel_ = 0.02, quiet_rate_ = 0.0, rest_norm_ = 1.0;
    double last_t_ = 0.0;
    bool started_ = false, have_rest_ = false;
    SampleClock clock_;
    std::uint64_t quiet_count_ = 0;
    Eigen::Vector3d last_rate_ = Eigen::Vector3d::Zero();
    std::vector<double> buffer_;
    std::unique_ptr<estimation::SpillFile> spill_;
    std::string unit_, provenance_;
    OutputFile out_;
};

inline void GyroScaleFit::finish(FinishContext& ctx) {
    Parameters5 p;
    p << 1, 1, 1, 0, 0;
    if (quiet_count_ < 10 || evaluate(p, false).stretches < 3)
        throw DataError(
            "gyro_scale_fit found " + std::to_string(quiet_count_) +
            " quiet instants and fewer than three quiet stretches after the first; it needs "
            "pauses between turns about every axis "
            "(or raise quiet_accel, quiet_rate)");
    Pass pass = evaluate(p, true);
    const double cost_before = pass.cost;
    double lambda = 1e-3;
    int iterations = 0;
    for (; iterations < 50; ++iterations) {
        Matrix5 damped = restricted(pass.jtj);
        damped.diagonal() += lambda * pass.jtj.diagonal().cwiseMax(1e-12);
        Parameters5 step = damped.ldlt().solve(-pass.jtr);
        for (int i = 0; i < 3; ++i)
            if (!free_[static_cast<std::size_t>(i)]) step(i) = 0;
        const Pass trial = evaluate(p + step, false);
        if (std::isfinite(trial.cost) && trial.cost < pass.cost) {
            p += step;
            const bool small = step.norm() < 1e-9;
            pass = evaluate(p, true);
            lambda = std::max(lambda / 10, 1e-12);
            if (small) break;
        } else {
            lambda *= 10;
            if (lambda > 1e10) break;
        }
    }
    const double n = static_cast<double>(pass.residuals);
    // Cluster-robust (sandwich) covariance over the quiet stretches, with the small-sample
    // factor G / (G - 1).
    Matrix5 bread = restricted(pass.jtj);
    for (int i = 0; i < 3; ++i)
        if (!free_[static_cast<std::size_t>(i)]) bread(i, i) = 1;
    bread = restricted(bread.inverse()); // a fixed scale has no error
    const double g = static_cast<double>(pass.stretches);
    const Matrix5 cov = bread * pass.meat * bread * (g > 1 ? g / (g - 1) : 1.0);
    const Eigen::Vector3d std_error = cov.diagonal().head<3>().cwiseSqrt();
    const Eigen::Vector3d s = p.head<3>();
    const double rms_before = std::sqrt(cost_before / (n / 3)) * 180 / std::numbers::pi;
    const double rms_after = std::sqrt(pass.cost / (n / 3)) * 180 / std::numbers::pi;

    AxisCalibration calibration{unit_, {0, 0, 0}, {{{s(0), 0, 0}, {0, s(1), 0}, {0, 0, s(2)}}}};
    const std::string text = axis_calibration_text(
        "gyro_scale_fit", provenance_, calibration,
        {{"scale_std", Value(Value::Array{std_error(0), std_error(1), std_error(2)})},
         {"fit_axes", fitted_axes()},
         {"quiet_instants", Value(static_cast<std::int64_t>(quiet_count_))},
         {"rms_angle_before_deg", Value(rms_before)},
         {"rms_angle_after_deg", Value(rms_after)}});
    out_.write(text);
    ctx.publish(out_);

    const char* axes = "xyz";
    ctx.report("quiet_instants", static_cast<double>(quiet_count_));
    ctx.report("quiet_stretches", static_cast<double>(pass.stretches));
    ctx.report("rms_angle_before_deg", rms_before, "deg");
    ctx.report("rms_angle_after_deg", rms_after, "deg");
    for (int a = 0; a < 3; ++a) {
        ctx.report(std::string("scale_") + axes[a], s(a));
        ctx.report(std::string("scale_") + axes[a] + "_std", std_error(a));
    }
    char line[240];
    std::snprintf(line, sizeof line,
                  "gyro_scale_fit: %llu quiet instants, gravity misfit %.3f -> %.3f deg RMS; scale",
                  static_cast<unsigned long long>(quiet_count_), rms_before, rms_after);
    std::string text_line = line;
    for (int a = 0; a < 3; ++a) {
        if (free_[static_cast<std::size_t>(a)])
            std::snprintf(line, sizeof line, " %c %.5f +- %.2g,", axes[a], s(a), std_error(a));
        else
            std::snprintf(line, sizeof line, " %c 1 (not fitted),", axes[a]);
        text_line += line;
    }
    ctx.print(text_line + " written to " + out_.target().string());
}

} // namespace sensorflow::imu
