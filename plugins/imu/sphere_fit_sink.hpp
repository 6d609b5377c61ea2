// `sphere_fit`: the calibration fit of a 3-axis accelerometer or magnetometer, written as the
// file axis_correction reads. Points are window means of the input: for an accelerometer the
// static windows only (the largest per-axis standard deviation within the window at most
// static_max_std: imu_tk's detection of static intervals, without the gyroscope), so that the
// norm of each point is gravity; for a magnetometer every window of a tumbling recording (the
// field's norm does not depend on motion). Memory is bounded: past max_points, every other point
// is dropped and from then on only every 2^k-th window is kept (window_means.hpp).
#pragma once

#include "axis_calibration_file.hpp"
#include "norm_fit.hpp"
#include "window_means.hpp"

#include <sensorflow/sdk.hpp>

#include <algorithm>
#include <cmath>

namespace sensorflow::imu {

class SphereFit final : public Block {
public:
    static BlockSpec spec() {
        return BlockSpec("sphere_fit",
                         "Fits bias b and a lower-triangular M (scale and non-orthogonality) so "
                         "that |M (v - b)| is constant: an accelerometer on gravity (static "
                         "windows) or a magnetometer's hard and soft iron (every window); writes "
                         "the calibration axis_correction reads, with standard errors.")
            .on_missing(MissingPolicy::skip,
                        "a window holding a missing sample is left out (counted as skipped)")
            .vector_input("in", "the 3-axis signal", 3)
            .param(ParamSpec::output_file("path", "calibration TOML to write").require())
            .param(ParamSpec::string("points", "static: only windows at rest (accelerometer); "
                                               "all: every window (magnetometer)")
                       .default_to("static")
                       .one_of({"static", "all"}))
            .param(ParamSpec::real("window_s", "length of the windows whose means are the points")
                       .in_unit("s")
                       .default_to(0.25)
                       .above(0))
            .param(ParamSpec::real("static_max_std",
                                   "a window is static when no axis varies more than this "
                                   "(standard deviation, in the input's unit)")
                       .default_to(0.05)
                       .above(0))
            .param(ParamSpec::real("norm", "the norm the corrected points should have (default: "
                                           "1 for static points, in g; for all points the mean "
                                           "distance from the centre of their bounding box)")
                       .above(0))
            .param(ParamSpec::string("model", "full: b and lower-triangular M (9 parameters); "
                                              "scale: b and diagonal M (6)")
                       .default_to("full")
                       .one_of({"full", "scale"}))
            .param(ParamSpec::integer("max_points", "most points kept (memory bound)")
                       .default_to(100000)
                       .at_least(100));
    }
    void start(StartContext& ctx) override {
        const Parameters& p = ctx.params();
        static_only_ = p.string("points") == "static";
        windows_ = WindowMeans<3>(static_cast<std::size_t>(
            std::lround(p.real("window_s") * ctx.input(0).sample_rate_hz)));
        max_std_ = p.real("static_max_std");
        if (p.has("norm")) norm_ = p.real("norm");
        model_ = p.string("model") == "scale" ? NormModel::scale : NormModel::full;
        points_ = ThinnedPoints<Eigen::Vector3d>(static_cast<std::size_t>(p.integer("max_points")));
        unit_ = ctx.input(0).unit;
        out_.reset(p.string("path"));
        OutputFile::check_writable(out_.target(), p.where("path"));
        provenance_ = ctx.provenance();
    }
    void process(ProcessContext& ctx) override {
        const std::span<const double> in[3] = {ctx.in(0, 0), ctx.in(0, 1), ctx.in(0, 2)};
        for (std::size_t i = 0; i < in[0].size(); ++i) {
            if (!windows_.add({in[0][i], in[1][i], in[2][i]})) continue;
            ++window_count_;
            if (!windows_.valid()) {
                ++skipped_;
                continue;
            }
            if (static_only_ && windows_.largest_variance(0, 3) > max_std_ * max_std_) continue;
            points_.offer(Eigen::Vector3d(windows_.mean(0), windows_.mean(1), windows_.mean(2)));
        }
    }
    void finish(FinishContext& ctx) override;

private:
    bool static_only_ = true;
    WindowMeans<3> windows_;
    ThinnedPoints<Eigen::Vector3d> points_;
    std::uint64_t window_count_ = 0, skipped_ = 0;
    double max_std_ = 0.05;
    std::optional<double> norm_;
    NormModel model_ = NormModel::full;
    std::string unit_, provenance_;
    OutputFile out_;
};

inline void SphereFit::finish(FinishContext& ctx) {
    const std::vector<Eigen::Vector3d>& points = points_.points();
    const std::size_t parameters = model_ == NormModel::full ? 9 : 6;
    if (points.size() <= parameters)
        throw DataError("sphere_fit found " + std::to_string(points.size()) + " " +
                        (static_only_ ? "static " : "") + "windows in " +
                        std::to_string(window_count_) + "; the fit needs more than " +
                        std::to_string(parameters) +
                        (static_only_ ? " (raise static_max_std, shorten window_s, or record "
                                        "more orientations at rest)"
                                      : " (record longer)"));
    Eigen::Vector3d lo = points[0], hi = points[0];
    for (const auto& v : points) {
        lo = lo.cwiseMin(v);
        hi = hi.cwiseMax(v);
    }
    // Static points may cover few directions: start them at b = 0; a tumbling cloud at the
    // centre of its bounding box.
    const Eigen::Vector3d start =
        static_only_ ? Eigen::Vector3d::Zero() : Eigen::Vector3d((lo + hi) / 2);
    double mean_norm = 0.0;
    for (const auto& v : points) mean_norm += (v - start).norm();
    mean_norm /= static_cast<double>(points.size());
    const double radius = norm_ ? *norm_ : static_only_ ? 1.0 : mean_norm;
    const NormFit fit = fit_norm(points, radius, model_, start, radius / mean_norm);
    if (!fit.determined)
        throw DataError("sphere_fit: the " + std::to_string(points.size()) +
                        " points do not determine every parameter (they cover too few "
                        "directions); record more orientations, or use model = \"scale\"");

    auto triple = [](const Eigen::Vector3d& v) { return Value(Value::Array{v(0), v(1), v(2)}); };
    auto rows = [](const Eigen::Matrix3d& m) {
        std::array<std::array<double, 3>, 3> r{};
        for (int i = 0; i < 3; ++i)
            for (int j = 0; j < 3; ++j)
                r[static_cast<std::size_t>(i)][static_cast<std::size_t>(j)] = m(i, j);
        return r;
    };
    AxisCalibration calibration{unit_, {fit.bias(0), fit.bias(1), fit.bias(2)}, rows(fit.matrix)};
    const std::string text =
        axis_calibration_text("sphere_fit", provenance_, calibration,
                              {{"bias_std", triple(fit.bias_std)},
                               {"matrix_std", matrix_value(rows(fit.matrix_std))},
                               {"model", Value(model_ == NormModel::full ? "full" : "scale")},
                               {"norm", Value(radius)},
                               {"points", Value(static_cast<std::int64_t>(points.size()))},
                               {"windows", Value(static_cast<std::int64_t>(window_count_))},
                               {"rms_norm_error_before", Value(fit.rms_before)},
                               {"rms_norm_error_after", Value(fit.rms_after)},
                               {"converged", Value(fit.converged)}});
    out_.write(text);
    ctx.publish(out_);

    ctx.report("points", static_cast<double>(points.size()));
    ctx.report("skipped_windows", static_cast<double>(skipped_));
    ctx.report("rms_norm_error_before", fit.rms_before, unit_);
    ctx.report("rms_norm_error_after", fit.rms_after, unit_);
    const char* axes = "xyz";
    for (int a = 0; a < 3; ++a) {
        ctx.report(std::string("bias_") + axes[a], fit.bias(a), unit_);
        ctx.report(std::string("bias_") + axes[a] + "_std", fit.bias_std(a), unit_);
        ctx.report(std::string("scale_") + axes[a], fit.matrix(a, a));
        ctx.report(std::string("scale_") + axes[a] + "_std", fit.matrix_std(a, a));
    }
    char line[200];
    std::snprintf(line, sizeof line,
                  "sphere_fit: %zu points, |v| - %.6g rms %.4g -> %.4g %s, written to %s",
                  points.size(), radius, fit.rms_before, fit.rms_after, unit_.c_str(),
                  out_.target().string().c_str());
    ctx.print(line);
    for (int a = 0; a < 3; ++a) {
        std::snprintf(line, sizeof line, "  %c: bias %.6g +- %.2g %s, scale %.6f +- %.2g", axes[a],
                      fit.bias(a), fit.bias_std(a), unit_.c_str(), fit.matrix(a, a),
                      fit.matrix_std(a, a));
        ctx.print(line);
    }
}

} // namespace sensorflow::imu
