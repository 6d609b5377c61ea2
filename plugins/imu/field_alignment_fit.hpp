// `field_alignment_fit`: the rotation that takes a magnetometer into the accelerometer's axes.
// At rest the accelerometer sees gravity and the magnetometer the local field, both fixed in the
// world, so the angle between them (90 deg plus the field's dip) is the same in every
// orientation: f_i . R m_i = c for unit vectors f_i, m_i at every static window i. That
// determines all three angles of R once the recording holds many orientations (for a small
// change d of R, the residual moves by d . ((R m_i) x f_i), and R m_i x f_i, the field's
// horizontal "west" in the body, turns with the body). An ellipsoid fit alone cannot: its M is
// fixed only up to a rotation (sphere_fit makes it lower triangular), and the magnetometer chip
// need not be square with the accelerometer.
//
// The magnetometer is read raw and corrected first by `calibration` (sphere_fit's file); the file
// written composes both, bias b and matrix R M, so that one axis_correction takes the raw field
// into the accelerometer's axes. Gauss-Newton with Levenberg-Marquardt damping on (d, c), R <-
// exp(d) R; standard errors from sigma^2 (J^T J)^-1 (window means as independent points).
#pragma once

#include "axis_calibration_file.hpp"
#include "window_means.hpp"

#include <sensorflow/sdk.hpp>

#include <Eigen/Dense>
#include <Eigen/Geometry>

#include <cmath>
#include <numbers>

namespace sensorflow::imu {

class FieldAlignmentFit final : public Block {
public:
    static BlockSpec spec() {
        return BlockSpec("field_alignment_fit",
                         "Fits the rotation that takes the magnetometer into the accelerometer's "
                         "axes from the constant angle between the field and gravity at rest; "
                         "writes the magnetometer calibration composed with it (what "
                         "axis_correction reads), with standard errors.\n\n"
                         "Feed it the accelerometer and the raw magnetometer on the same sample "
                         "times (align) from a recording that turns through many orientations "
                         "with pauses.")
            .on_missing(MissingPolicy::skip,
                        "a window holding a missing sample is left out (counted as skipped)")
            .vector_input("accel",
                          "accelerometer (any sign convention: only its direction "
                          "counts)",
                          3)
            .vector_input("mag", "magnetometer, raw (corrected here by calibration)", 3)
            .param(ParamSpec::output_file("path", "calibration TOML to write").require())
            .param(ParamSpec::input_file("calibration",
                                         "the magnetometer's hard- and soft-iron calibration "
                                         "(sphere_fit's file); without it the field is taken "
                                         "as calibrated"))
            .param(ParamSpec::real("window_s", "length of the windows whose means are the points")
                       .in_unit("s")
                       .default_to(0.25)
                       .above(0))
            .param(ParamSpec::real("static_max_std",
                                   "a window is static when no accelerometer axis varies more "
                                   "than this (standard deviation, in its unit)")
                       .default_to(0.05)
                       .above(0))
            .param(ParamSpec::integer("max_points", "most points kept (memory bound)")
                       .default_to(100000)
                       .at_least(100));
    }
    void start(StartContext& ctx) override {
        const Parameters& p = ctx.params();
        if (p.has("calibration")) {
            field_ = read_axis_calibration_for(p, "calibration", ctx.input(1).unit);
        } else {
            field_.unit = ctx.input(1).unit;
        }
        for (int r = 0; r < 3; ++r) {
            bias_(r) = field_.bias[static_cast<std::size_t>(r)];
            for (int c = 0; c < 3; ++c)
                matrix_(r, c) =
                    field_.matrix[static_cast<std::size_t>(r)][static_cast<std::size_t>(c)];
        }
        windows_ = WindowMeans<6>(static_cast<std::size_t>(
            std::lround(p.real("window_s") * ctx.input(0).sample_rate_hz)));
        max_variance_ = std::pow(p.real("static_max_std"), 2);
        points_ = ThinnedPoints<Pair>(static_cast<std::size_t>(p.integer("max_points")));
        out_.reset(p.string("path"));
        OutputFile::check_writable(out_.target(), p.where("path"));
        provenance_ = ctx.provenance();
    }
    void process(ProcessContext& ctx) override {
        const std::size_t n = ctx.in(0).size();
        for (std::size_t i = 0; i < n; ++i) {
            const Eigen::Vector3d mag =
                matrix_ *
                (Eigen::Vector3d(ctx.in(1, 0)[i], ctx.in(1, 1)[i], ctx.in(1, 2)[i]) - bias_);
            if (!windows_.add(
                    {ctx.in(0, 0)[i], ctx.in(0, 1)[i], ctx.in(0, 2)[i], mag.x(), mag.y(), mag.z()}))
                continue;
            ++window_count_;
            if (!windows_.valid()) {
                ++skipped_;
                continue;
            }
            if (windows_.largest_variance(0, 3) > max_variance_) continue;
            const Eigen::Vector3d f(windows_.mean(0), windows_.mean(1), windows_.mean(2));
            const Eigen::Vector3d m(windows_.mean(3), windows_.mean(4), windows_.mean(5));
            if (f.norm() > 0 && m.norm() > 0) points_.offer({f.normalized(), m.normalized()});
        }
    }
    void finish(FinishContext& ctx) override;

private:
    struct Pair {
        Eigen::Vector3d accel, mag; // unit vectors
    };
    struct Fit {
        Eigen::Matrix3d rotation = Eigen::Matrix3d::Identity();
        double cosine = 0.0, rss = 0.0;
        Eigen::Matrix4d jtj = Eigen::Matrix4d::Zero();
    };

    // Residuals f . R m - c, their sum of squares and J^T J at (R, c); the step's normal
    // equations' right side in `jtr` when asked.
    double evaluate(const Eigen::Matrix3d& rotation, double cosine, Eigen::Matrix4d* jtj,
                    Eigen::Vector4d* jtr) const {
        double rss = 0.0;
        if (jtj) jtj->setZero();
        if (jtr) jtr->setZero();
        for (const Pair& p : points_.points()) {
            const Eigen::Vector3d v = rotation * p.mag;
            const double r = p.accel.dot(v) - cosine;
            rss += r * r;
            if (!jtj) continue;
            Eigen::Vector4d j;
            j.head<3>() = v.cross(p.accel);
            j(3) = -1.0;
            *jtj += j * j.transpose();
            *jtr += j * r;
        }
        return rss;
    }

    Fit fit() const {
        Fit f;
        for (const Pair& p : points_.points()) f.cosine += p.accel.dot(p.mag);
        f.cosine /= static_cast<double>(points_.points().size());
        Eigen::Vector4d jtr;
        f.rss = evaluate(f.rotation, f.cosine, &f.jtj, &jtr);
        double lambda = 1e-3;
        for (int iteration = 0; iteration < 100; ++iteration) {
            Eigen::Matrix4d damped = f.jtj;
            damped.diagonal() += lambda * f.jtj.diagonal().cwiseMax(1e-12);
            const Eigen::Vector4d step = damped.ldlt().solve(-jtr);
            const Eigen::Vector3d d = step.head<3>();
            const Eigen::Matrix3d trial =
                (d.norm() > 0 ? Eigen::AngleAxisd(d.norm(), d.normalized()).toRotationMatrix()
                              : Eigen::Matrix3d::Identity()) *
                f.rotation;
            const double rss = evaluate(trial, f.cosine + step(3), nullptr, nullptr);
            if (std::isfinite(rss) && rss < f.rss) {
                const bool small = step.norm() < 1e-12 || f.rss - rss <= 1e-15 * f.rss;
                f.rotation = trial;
                f.cosine += step(3);
                f.rss = evaluate(f.rotation, f.cosine, &f.jtj, &jtr);
                lambda = std::max(lambda / 10, 1e-12);
                if (small) break;
            } else {
                lambda *= 10;
                if (lambda > 1e12) break; // no step lowers the cost: a minimum
            }
        }
        return f;
    }

    AxisCalibration field_;
    Eigen::Vector3d bias_ = Eigen::Vector3d::Zero();
    Eigen::Matrix3d matrix_ = Eigen::Matrix3d::Identity();
    WindowMeans<6> windows_;
    double max_variance_ = 0.0025;
    ThinnedPoints<Pair> points_;
    std::uint64_t window_count_ = 0, skipped_ = 0;
    std::string provenance_;
    OutputFile out_;
};

inline void FieldAlignmentFit::finish(FinishContext& ctx) {
    const std::size_t n = points_.points().size();
    if (n < 20)
        throw DataError("field_alignment_fit found " + std::to_string(n) + " static windows in " +
                        std::to_string(window_count_) +
                        "; the fit needs at least 20 in many orientations (raise "
                        "static_max_std, shorten window_s, or record more pauses)");
    const Fit f = fit();
    // Windows in one orientation leave a direction of J^T J at the noise's level (about 1e-6 of
    // the largest); many orientations put every direction within a few tens of it.
    Eigen::SelfAdjointEigenSolver<Eigen::Matrix4d> eigen(f.jtj);
    if (eigen.eigenvalues()(0) <= 1e-4 * eigen.eigenvalues()(3))
        throw DataError("field_alignment_fit: the " + std::to_string(n) +
                        " static windows do not determine the rotation (too few orientations); "
                        "record the sensor at rest in more directions");
    const Eigen::Matrix4d covariance = f.rss / static_cast<double>(n - 4) * f.jtj.inverse();
    constexpr double deg = 180.0 / std::numbers::pi;
    const Eigen::AngleAxisd angle_axis(f.rotation);
    const Eigen::Vector3d rotation_vector = angle_axis.angle() * angle_axis.axis() * deg;
    const Eigen::Vector3d rotation_std = covariance.diagonal().head<3>().cwiseSqrt() * deg;
    const double angle = std::acos(std::clamp(f.cosine, -1.0, 1.0)) * deg;
    const double angle_std =
        std::sqrt(covariance(3, 3)) / std::sqrt(std::max(1e-300, 1 - f.cosine * f.cosine)) * deg;
    double rss_before = 0.0, mean_before = 0.0;
    for (const Pair& p : points_.points()) mean_before += p.accel.dot(p.mag);
    mean_before /= static_cast<double>(n);
    for (const Pair& p : points_.points())
        rss_before += std::pow(p.accel.dot(p.mag) - mean_before, 2);
    const double rms_before = std::sqrt(rss_before / static_cast<double>(n));
    const double rms_after = std::sqrt(f.rss / static_cast<double>(n));

    AxisCalibration written = field_;
    const Eigen::Matrix3d composed = f.rotation * matrix_;
    for (std::size_t r = 0; r < 3; ++r)
        for (std::size_t c = 0; c < 3; ++c)
            written.matrix[r][c] =
                composed(static_cast<Eigen::Index>(r), static_cast<Eigen::Index>(c));
    auto triple = [](const Eigen::Vector3d& v) { return Value(Value::Array{v(0), v(1), v(2)}); };
    out_.write(axis_calibration_text("field_alignment_fit", provenance_, written,
                                     {{"rotation_vector_deg", triple(rotation_vector)},
                                      {"rotation_std_deg", triple(rotation_std)},
                                      {"field_gravity_angle_deg", Value(angle)},
                                      {"field_gravity_angle_std_deg", Value(angle_std)},
                                      {"points", Value(static_cast<std::int64_t>(n))},
                                      {"windows", Value(static_cast<std::int64_t>(window_count_))},
                                      {"rms_cosine_before", Value(rms_before)},
                                      {"rms_cosine_after", Value(rms_after)}}));
    ctx.publish(out_);

    ctx.report("points", static_cast<double>(n));
    ctx.report("skipped_windows", static_cast<double>(skipped_));
    ctx.report("rotation_deg", angle_axis.angle() * deg, "deg");
    const char* axes = "xyz";
    for (int a = 0; a < 3; ++a) {
        ctx.report(std::string("rotation_") + axes[a] + "_deg", rotation_vector(a), "deg");
        ctx.report(std::string("rotation_") + axes[a] + "_std_deg", rotation_std(a), "deg");
    }
    ctx.report("field_gravity_angle_deg", angle, "deg");
    ctx.report("field_gravity_angle_std_deg", angle_std, "deg");
    ctx.report("rms_cosine_before", rms_before);
    ctx.report("rms_cosine_after", rms_after);
    char line[260];
    std::snprintf(line, sizeof line,
                  "field_alignment_fit: %zu static windows; the magnetometer turned by %.3f deg "
                  "(rotation vector %.3f, %.3f, %.3f +- %.2g, %.2g, %.2g deg); field-gravity "
                  "angle %.3f +- %.2g deg; cosine spread %.4g -> %.4g; written to %s",
                  n, angle_axis.angle() * deg, rotation_vector(0), rotation_vector(1),
                  rotation_vector(2), rotation_std(0), rotation_std(1), rotation_std(2), angle,
                  angle_std, rms_before, rms_after, out_.target().string().c_str());
    ctx.print(line);
}

} // namespace sensorflow::imu
