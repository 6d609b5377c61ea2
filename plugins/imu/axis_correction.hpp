// `axis_correction`: corrected = M (raw - b), the 3-axis calibration sphere_fit writes (or one
// given here). Zero entries of M are skipped, so a missing sample on one axis does not spread to
// corrected axes that do not use it.
#pragma once

#include "axis_calibration_file.hpp"

#include <array>

namespace sensorflow::imu {

class AxisCorrection final : public Block {
public:
    static BlockSpec spec() {
        return BlockSpec("axis_correction",
                         "Corrects a 3-axis signal: out = M (in - b), bias b and matrix M (scale, "
                         "non-orthogonality) from a sphere_fit calibration file or given here.")
            .on_missing(MissingPolicy::propagate,
                        "a corrected axis is missing where a raw axis it uses is")
            .vector_input("in", "raw 3-axis signal", 3)
            .vector_output("out", "corrected 3-axis signal", 3)
            .param(ParamSpec::input_file("calibration",
                                         "TOML written by sphere_fit ([axis_calibration])"))
            .param(ParamSpec::reals("bias", "b, in the input's unit"))
            .param(ParamSpec::matrix("matrix", "M, 3 x 3 (default: identity)"));
    }
    void start(StartContext& ctx) override {
        const Parameters& p = ctx.params();
        if (p.has("calibration")) {
            for (const char* k : {"bias", "matrix"})
                if (p.has(k)) p.fail(k, "is read from the calibration file; give one or the other");
            cal_ = read_axis_calibration_for(p, "calibration", ctx.input(0).unit);
        } else {
            if (!p.has("bias") && !p.has("matrix"))
                throw ConfigError("axis_correction needs a calibration file, or bias and matrix",
                                  p.block_location(), "e.g. calibration = \"accel.toml\"");
            if (p.has("bias")) {
                const auto b = p.reals("bias");
                if (b.size() != 3) p.fail("bias", "needs three values");
                cal_.bias = {b[0], b[1], b[2]};
            }
            if (p.has("matrix")) {
                const auto& rows = p.value("matrix").as_array();
                if (rows.size() != 3) p.fail("matrix", "must be 3 x 3");
                for (std::size_t i = 0; i < 3; ++i) {
                    const auto r = rows[i].as_reals();
                    if (r.size() != 3) p.fail("matrix", "must be 3 x 3");
                    cal_.matrix[i] = {r[0], r[1], r[2]};
                }
            }
        }
    }
    void process(ProcessContext& ctx) override {
        const std::array<std::span<const double>, 3> in{ctx.in(0, 0), ctx.in(0, 1), ctx.in(0, 2)};
        const std::size_t n = in[0].size();
        for (std::size_t i = 0; i < 3; ++i) {
            const auto out = ctx.out(0, i);
            std::fill(out.begin(), out.end(), 0.0);
            for (std::size_t j = 0; j < 3; ++j) {
                const double m = cal_.matrix[i][j], b = cal_.bias[j];
                if (m == 0.0) continue;
                for (std::size_t k = 0; k < n; ++k) out[k] += m * (in[j][k] - b);
            }
        }
    }
    std::vector<std::string> summary() const override {
        std::vector<std::string> lines{
            "bias: " + Value(Value::Array{cal_.bias[0], cal_.bias[1], cal_.bias[2]}).to_toml()};
        for (const auto& r : cal_.matrix)
            lines.push_back("M row: " + Value(Value::Array{r[0], r[1], r[2]}).to_toml());
        return lines;
    }

private:
    AxisCalibration cal_;
};

} // namespace sensorflow::imu
