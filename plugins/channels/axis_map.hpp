// `axis_map`: a 3-axis stream from the sensor's axes to the body frame, body = R sensor, with R
// a signed permutation (axes = ["-x", "z", "y"]) or any 3x3 matrix (a measured misalignment).
// Zero entries of R are skipped, so a missing sample on one sensor axis does not spread to body
// axes that do not use it.
#pragma once

#include "channel_names.hpp"

#include <array>
#include <cmath>

namespace sensorflow::channels {

class AxisMap final : public Block {
public:
    static BlockSpec spec() {
        return BlockSpec(
                   "axis_map",
                   "Maps a 3-axis stream from sensor axes to body axes: body = R sensor, R a "
                   "signed permutation (axes) or a 3x3 matrix (matrix).\n\n"
                   "axes = [\"-x\", \"y\", \"z\"] reads: body x is minus sensor x, body y and "
                   "z are sensor y and z. A matrix must be orthonormal unless "
                   "orthonormal = false (a calibration's non-orthogonal axes).")
            .on_missing(MissingPolicy::propagate,
                        "a body axis is missing where a sensor axis it uses is")
            .vector_input("in", "the sensor's three axes", 3)
            .vector_output("out", "the body's three axes", 3)
            .param(ParamSpec::strings("axes", "body x, y, z as signed sensor axes, e.g. "
                                              "[\"-x\", \"y\", \"z\"]"))
            .param(ParamSpec::matrix("matrix", "R, row i giving body axis i"))
            .param(ParamSpec::boolean("orthonormal", "require R to be a rotation or reflection")
                       .default_to(true))
            .param(ParamSpec::strings("names", "names of the body axes")
                       .default_to(Value::Array{"x", "y", "z"}));
    }
    void start(StartContext& ctx) override {
        const Parameters& p = ctx.params();
        if (p.has("axes") == p.has("matrix"))
            throw ConfigError("axis_map needs one of axes or matrix", p.block_location(),
                              "e.g. axes = [\"-x\", \"y\", \"z\"]");
        if (p.has("axes"))
            read_axes(ctx);
        else
            read_matrix(p);
        const std::vector<std::string> names = p.strings("names");
        if (names.size() != 3) p.fail("names", "needs three names");
        for (std::size_t c = 1; c < 3; ++c)
            if (ctx.input(0, c).unit != ctx.input(0).unit)
                throw ConfigError("the sensor axes carry different units", p.block_location(),
                                  "convert them to one unit first");
        for (std::size_t i = 0; i < 3; ++i) {
            StreamInfo& s = ctx.output(0, i);
            s = ctx.input(0, i);
            s.channel = names[i];
        }
    }
    void process(ProcessContext& ctx) override {
        const std::array<std::span<const double>, 3> in{ctx.in(0, 0), ctx.in(0, 1), ctx.in(0, 2)};
        for (std::size_t i = 0; i < 3; ++i) {
            const auto out = ctx.out(0, i);
            bool first = true;
            for (std::size_t j = 0; j < 3; ++j) {
                const double r = r_[i][j];
                if (r == 0.0) continue;
                if (first)
                    for (std::size_t k = 0; k < out.size(); ++k) out[k] = r * in[j][k];
                else
                    for (std::size_t k = 0; k < out.size(); ++k) out[k] += r * in[j][k];
                first = false;
            }
        }
    }
    std::vector<std::string> summary() const override {
        std::vector<std::string> lines;
        for (const auto& row : r_)
            lines.push_back("R row: " + detail::format_real(row[0]) + " " +
                            detail::format_real(row[1]) + " " + detail::format_real(row[2]));
        return lines;
    }

private:
    void read_axes(const StartContext& ctx) {
        const Parameters& p = ctx.params();
        const Value& axes = p.value("axes");
        if (axes.as_array().size() != 3) p.fail("axes", "needs three entries, body x, y and z");
        std::array<bool, 3> used{};
        for (std::size_t i = 0; i < 3; ++i) {
            const Value& a = axes.as_array()[i];
            std::string name = a.as_string();
            double sign = 1.0;
            if (!name.empty() && (name[0] == '-' || name[0] == '+')) {
                sign = name[0] == '-' ? -1.0 : 1.0;
                name.erase(0, 1);
            }
            const std::size_t j = find_channel(ctx, 0, Value(name, a.where()));
            if (used[j])
                throw ConfigError("sensor axis '" + name + "' is used twice", a.where(),
                                  "each sensor axis goes to one body axis");
            used[j] = true;
            r_[i][j] = sign;
        }
    }
    void read_matrix(const Parameters& p) {
        const Value& m = p.value("matrix");
        const auto& rows = m.as_array();
        if (rows.size() != 3) p.fail("matrix", "must be 3 x 3");
        for (std::size_t i = 0; i < 3; ++i) {
            const std::vector<double> row = rows[i].as_reals();
            if (row.size() != 3) p.fail("matrix", "must be 3 x 3");
            for (std::size_t j = 0; j < 3; ++j) r_[i][j] = row[j];
        }
        if (!p.boolean("orthonormal")) return;
        for (std::size_t i = 0; i < 3; ++i)
            for (std::size_t j = 0; j < 3; ++j) {
                double dot = 0.0;
                for (std::size_t k = 0; k < 3; ++k) dot += r_[i][k] * r_[j][k];
                if (std::abs(dot - (i == j ? 1.0 : 0.0)) > 1e-6)
                    p.fail("matrix",
                           "is not orthonormal (rows " + std::to_string(i + 1) + " and " +
                               std::to_string(j + 1) + ": dot product " + detail::format_real(dot) +
                               ")",
                           "give a rotation, or set orthonormal = false for a calibration");
            }
    }

    std::array<std::array<double, 3>, 3> r_{};
};

} // namespace sensorflow::channels
