// `gyro_scale_fit`: the gyroscope's per-axis scale factors (model = "scale") or its whole matrix,
// scale and misalignment (model = "full"), from a recording that turns about every axis with
// pauses, without a turntable: gravity carried by the corrected gyro alone must stay with the
// accelerometer at the quiet instants (imu_tk's gyro calibration, Tedaldi et al. 2014, with quiet
// instants in place of static intervals). Writes the calibration axis_correction reads (M, b = 0).
//
// Residuals: r_k = u_k(M, a) x (a_k / |a_k|) at every quiet sample k, u carried with
// du/dt = -(M w) x u (exact rotation of each step's mean rate) from u_0(a), the first quiet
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
                         "Fits the gyroscope's per-axis scale factors (or its whole matrix, "
                         "misalignment included) so that gravity carried by the gyro alone stays "
                         "with the accelerometer at quiet instants; writes the calibration "
                         "axis_correction reads, with standard errors.\n\n"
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
            .param(ParamSpec::string("model", "scale: a diagonal M (per-axis scale factors); "
                                              "full: every entry of M (scale and misalignment)")
                       .default_to("scale")
                       .one_of({"scale", "full"}))
            .param(ParamSpec::strings("fit_axes",
                                      "the axes whose row of M is fitted; the others keep the "
                                      "identity's (an axis the recording only turns about "
                                      "while it is vertical is not determined: gravity does "
                                      "not move)")
                       .default_to(Value::Array{"x", "y", "z"}));
    }
    void start(StartContext& ctx) override {
        const Parameters& p = ctx.params();
        rate_scale_ = radians_per_second(ctx, 0, "gyro_scale_fit");
        unit_ = ctx.input(0).unit;
        quiet_accel_ = p.real("quiet_accel");
        quiet_rate_ = p.real("quiet_rate") * rate_scale_;
        clock_ = SampleClock::of(ctx.input(0));
        full_ = p.string("model") == "full";
        fitted_rows_.fill(false);
        for (const std::string& axis : p.strings("fit_axes")) {
            if (axis != "x" && axis != "y" && axis != "z")
                p.fail("fit_axes", "names axes x, y and z, not '" + axis + "'",
                       "e.g. fit_axes = [\"x\", \"y\"]");
            fitted_rows_[static_cast<std::size_t>(axis[0] - 'x')] = true;
        }
        if (fitted_rows_ == std::array<bool, 3>{false, false, false})
            p.fail("fit_axes", "names no axis", "e.g. fit_axes = [\"x\", \"y\", \"z\"]");
        free_.clear();
        for (int r = 0; r < 3; ++r)
            for (int c = 0; c < 3; ++c)
                if (fitted_rows_[static_cast<std::size_t>(r)] && (full_ || r == c))
                    free_.push_back(3 * r + c);
        free_.push_back(anchor_index);
        free_.push_back(anchor_index + 1);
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

    // The fit's parameters: M row by row, then the anchor's two angles (rad); free_ lists the
    // ones fitted, and the normal equations are over those alone.
    static constexpr int all_parameters = 11, anchor_index = 9;
    using FitParameters = Eigen::Matrix<double, all_parameters, 1>;
    using Vector = Eigen::Matrix<double, Eigen::Dynamic, 1, 0, all_parameters, 1>;
    using Matrix =
        Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, all_parameters, all_parameters>;

    static Eigen::Matrix3d matrix_of(const FitParameters& p) {
        Eigen::Matrix3d m;
        for (int r = 0; r < 3; ++r)
            for (int c = 0; c < 3; ++c) m(r, c) = p(3 * r + c);
        return m;
    }

    struct Pass {
        explicit Pass(Eigen::Index n)
            : jtj(Matrix::Zero(n, n))
            , meat(Matrix::Zero(n, n))
            , jtr(Vector::Zero(n)) {}
        Matrix jtj;
        // Sum over the quiet stretches c of g_c g_c^T, g_c = sum over c of J_k^T r_k: the middle
        // of the cluster-robust covariance (the residuals of one stretch share their errors).
        Matrix meat;
        Vector jtr;
        std::uint64_t stretches = 0;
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
    Pass evaluate(const FitParameters& p, bool jacobian) const {
        constexpr double h = 1e-6;
        const Eigen::Index n = static_cast<Eigen::Index>(free_.size());
        constexpr std::size_t max_tracks = all_parameters + 1;
        std::array<Eigen::Matrix3d, max_tracks> matrix;
        std::array<Eigen::Vector2d, max_tracks> anchor;
        const std::size_t tracks = jacobian ? free_.size() + 1 : 1;
        for (std::size_t j = 0; j < tracks; ++j) {
            FitParameters q = p;
            if (j > 0) q(free_[j - 1]) += h;
            matrix[j] = matrix_of(q);
            anchor[j] = q.tail<2>();
        }
        std::array<Eigen::Vector3d, max_tracks> up;
        up.fill(Eigen::Vector3d::UnitZ());
        bool carrying = false;
        Eigen::Vector3d previous = Eigen::Vector3d::Zero();
        Pass pass(n);
        Vector stretch = Vector::Zero(n);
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
                        up[j] = anchored(a.normalized(), anchor[j](0), anchor[j](1));
                    carrying = true;
                } else {
                    for (std::size_t j = 0; j < tracks; ++j) {
                        const Eigen::Vector3d omega = matrix[j] * mean;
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
                Eigen::Matrix<double, 3, Eigen::Dynamic, 0, 3, all_parameters> j(3, n);
                for (Eigen::Index c = 0; c < n; ++c)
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
            if (fitted_rows_[a]) names.emplace_back(std::string(1, static_cast<char>('x' + a)));
        return Value(std::move(names));
    }

    bool full_ = false;                                 // model
    std::array<bool, 3> fitted_rows_{true, true, true}; // fit_axes
    std::vector<int> free_;                             // indices of the fitted parameters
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
    FitParameters p = FitParameters::Zero();
    p(0) = p(4) = p(8) = 1.0; // M = I, the anchor as measured
    if (quiet_count_ < 10 || evaluate(p, false).stretches < 3)
        throw DataError(
            "gyro_scale_fit found " + std::to_string(quiet_count_) +
            " quiet instants and fewer than three quiet stretches after the first; it needs "
            "pauses between turns about every axis "
            "(or raise quiet_accel, quiet_rate)");
    Pass pass = evaluate(p, true);
    const double cost_before = pass.cost;
    double lambda = 1e-3;
    for (int iteration = 0; iteration < 50; ++iteration) {
        Matrix damped = pass.jtj;
        damped.diagonal() += lambda * pass.jtj.diagonal().cwiseMax(1e-12);
        const Vector step = damped.ldlt().solve(-pass.jtr);
        FitParameters trial_p = p;
        for (std::size_t k = 0; k < free_.size(); ++k)
            trial_p(free_[k]) += step(static_cast<Eigen::Index>(k));
        const Pass trial = evaluate(trial_p, false);
        if (std::isfinite(trial.cost) && trial.cost < pass.cost) {
            p = trial_p;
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
    // factor G / (G - 1); a parameter not fitted has no error.
    const Matrix bread = pass.jtj.inverse();
    const double g = static_cast<double>(pass.stretches);
    const Matrix cov = bread * pass.meat * bread * (g > 1 ? g / (g - 1) : 1.0);
    Eigen::Matrix3d matrix_std = Eigen::Matrix3d::Zero();
    for (std::size_t k = 0; k < free_.size(); ++k)
        if (free_[k] < anchor_index)
            matrix_std(free_[k] / 3, free_[k] % 3) =
                std::sqrt(cov(static_cast<Eigen::Index>(k), static_cast<Eigen::Index>(k)));
    const Eigen::Matrix3d m = matrix_of(p);
    const double rms_before = std::sqrt(cost_before / (n / 3)) * 180 / std::numbers::pi;
    const double rms_after = std::sqrt(pass.cost / (n / 3)) * 180 / std::numbers::pi;

    auto rows = [](const Eigen::Matrix3d& x) {
        std::array<std::array<double, 3>, 3> r{};
        for (int i = 0; i < 3; ++i)
            for (int j = 0; j < 3; ++j)
                r[static_cast<std::size_t>(i)][static_cast<std::size_t>(j)] = x(i, j);
        return r;
    };
    const Eigen::Vector3d scale_std = matrix_std.diagonal();
    AxisCalibration calibration{unit_, {0, 0, 0}, rows(m)};
    out_.write(axis_calibration_text(
        "gyro_scale_fit", provenance_, calibration,
        {{"matrix_std", matrix_value(rows(matrix_std))},
         {"scale_std", Value(Value::Array{scale_std(0), scale_std(1), scale_std(2)})},
         {"model", Value(full_ ? "full" : "scale")},
         {"fit_axes", fitted_axes()},
         {"quiet_instants", Value(static_cast<std::int64_t>(quiet_count_))},
         {"rms_angle_before_deg", Value(rms_before)},
         {"rms_angle_after_deg", Value(rms_after)}}));
    ctx.publish(out_);

    const char* axes = "xyz";
    ctx.report("quiet_instants", static_cast<double>(quiet_count_));
    ctx.report("quiet_stretches", static_cast<double>(pass.stretches));
    ctx.report("rms_angle_before_deg", rms_before, "deg");
    ctx.report("rms_angle_after_deg", rms_after, "deg");
    for (int a = 0; a < 3; ++a) {
        ctx.report(std::string("scale_") + axes[a], m(a, a));
        ctx.report(std::string("scale_") + axes[a] + "_std", matrix_std(a, a));
    }
    if (full_)
        for (int r = 0; r < 3; ++r)
            for (int c = 0; c < 3; ++c)
                if (r != c && fitted_rows_[static_cast<std::size_t>(r)]) {
                    const std::string name = std::string("matrix_") + axes[r] + axes[c];
                    ctx.report(name, m(r, c));
                    ctx.report(name + "_std", matrix_std(r, c));
                }
    char line[240];
    std::snprintf(line, sizeof line,
                  "gyro_scale_fit: %llu quiet instants, gravity misfit %.3f -> %.3f deg RMS; %s",
                  static_cast<unsigned long long>(quiet_count_), rms_before, rms_after,
                  full_ ? "rows of M" : "scale");
    std::string text = line;
    for (int a = 0; a < 3; ++a) {
        if (!fitted_rows_[static_cast<std::size_t>(a)]) {
            std::snprintf(line, sizeof line, " %c %s (not fitted),", axes[a],
                          full_ ? "row of I" : "1");
        } else if (full_) {
            std::snprintf(line, sizeof line, " %c (%.5f, %.5f, %.5f) +- (%.2g, %.2g, %.2g),",
                          axes[a], m(a, 0), m(a, 1), m(a, 2), matrix_std(a, 0), matrix_std(a, 1),
                          matrix_std(a, 2));
        } else {
            std::snprintf(line, sizeof line, " %c %.5f +- %.2g,", axes[a], m(a, a),
                          matrix_std(a, a));
        }
        text += line;
    }
    ctx.print(text + " written to " + out_.target().string());
}

} // namespace sensorflow::imu
