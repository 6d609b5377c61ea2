// Deterministic sample-by-sample corrections (paper section 2.1: "corrections based on known
// mathematical relationships"): polynomial, scale_offset, clip, unit_convert.
#pragma once

#include "calibration_file.hpp"

#include <sensorflow/sdk.hpp>

#include <cmath>
#include <limits>
#include <numbers>
#include <optional>

namespace sensorflow::corrections {

/// y = sum_i c_i (x - centre)^i.
class Polynomial final : public Block {
public:
    static BlockSpec spec() {
        return BlockSpec("polynomial",
                         "Polynomial of the input: out = sum_i c_i (in - centre)^i (Horner).")
            .on_missing(MissingPolicy::propagate, "output missing exactly where the input is")
            .input("in", "x")
            .output("out", "the polynomial's value")
            .param(
                ParamSpec::reals("coefficients", "c_0, c_1, ... (constant term first)").require())
            .param(ParamSpec::real("centre", "x is taken relative to this value, in the input's "
                                             "unit")
                       .default_to(0.0))
            .param(ParamSpec::string("unit", "unit of the output (default: the input's)"));
    }
    void start(StartContext& ctx) override {
        const Parameters& p = ctx.params();
        c_ = p.reals("coefficients");
        if (c_.empty()) p.fail("coefficients", "needs at least one coefficient");
        centre_ = p.real("centre");
        if (p.has("unit")) ctx.output(0).unit = p.string("unit");
    }
    void process(ProcessContext& ctx) override {
        const auto in = ctx.in(0);
        const auto out = ctx.out(0);
        const double centre = centre_;
        for (std::size_t i = 0; i < in.size(); ++i) out[i] = polynomial_value(c_, in[i] - centre);
    }
    std::optional<ElementwiseStep> elementwise_step() const override {
        return ElementwiseStep::polynomial_of(c_, centre_);
    }

private:
    std::vector<double> c_;
    double centre_ = 0.0;
};

/// y = scale x + offset.
class ScaleOffset final : public Block {
public:
    static BlockSpec spec() {
        return BlockSpec("scale_offset",
                         "Linear correction out = scale in + offset (a fixed sensitivity and "
                         "bias).")
            .on_missing(MissingPolicy::propagate, "output missing exactly where the input is")
            .input("in", "signal")
            .output("out", "scale in + offset")
            .param(ParamSpec::real("scale", "the factor").default_to(1.0))
            .param(ParamSpec::real("offset", "added after scaling, in the output's unit")
                       .default_to(0.0))
            .param(ParamSpec::string("unit", "unit of the output (default: the input's)"));
    }
    void start(StartContext& ctx) override {
        scale_ = ctx.params().real("scale");
        offset_ = ctx.params().real("offset");
        if (ctx.params().has("unit")) ctx.output(0).unit = ctx.params().string("unit");
    }
    void process(ProcessContext& ctx) override {
        const auto in = ctx.in(0);
        const auto out = ctx.out(0);
        const double s = scale_, o = offset_;
        for (std::size_t i = 0; i < in.size(); ++i) out[i] = s * in[i] + o;
    }
    std::optional<ElementwiseStep> elementwise_step() const override {
        return ElementwiseStep::of(ElementwiseStep::Kind::affine, scale_, offset_);
    }

private:
    double scale_ = 1.0, offset_ = 0.0;
};

/// Saturation to [min, max], with a flag stream.
class Clip final : public Block {
public:
    static BlockSpec spec() {
        return BlockSpec("clip",
                         "Saturates the signal to [min, max]; `saturated` is 1 where a sample "
                         "was clipped, else 0 (NaN passes through unflagged).")
            .on_missing(MissingPolicy::propagate,
                        "both outputs missing exactly where the input is (a missing sample is "
                        "neither clipped nor counted)")
            .input("in", "signal")
            .output("out", "clipped signal")
            .output("saturated", "1 where the sample was clipped, 0 elsewhere")
            .param(ParamSpec::real("min", "lower limit, in the signal's unit (default: none)"))
            .param(ParamSpec::real("max", "upper limit, in the signal's unit (default: none)"));
    }
    void start(StartContext& ctx) override {
        const Parameters& p = ctx.params();
        if (!p.has("min") && !p.has("max"))
            throw ConfigError("clip needs min, max or both", p.block_location(),
                              "add min = ... and/or max = ...");
        lo_ = p.has("min") ? p.real("min") : -std::numeric_limits<double>::infinity();
        hi_ = p.has("max") ? p.real("max") : std::numeric_limits<double>::infinity();
        if (!(lo_ < hi_)) p.fail("max", "must be above min");
        ctx.output(1).unit = "";
        ctx.output(1).name = ctx.instance_name() + ".saturated";
    }
    void process(ProcessContext& ctx) override {
        const auto in = ctx.in(0);
        const auto out = ctx.out(0), flag = ctx.out(1);
        const double lo = lo_, hi = hi_;
        std::uint64_t n = 0;
        for (std::size_t i = 0; i < in.size(); ++i) {
            const double x = in[i];
            const bool clipped = x < lo || x > hi;
            out[i] = x < lo ? lo : (x > hi ? hi : x);
            flag[i] = is_missing(x) ? missing_sample : (clipped ? 1.0 : 0.0);
            n += clipped;
        }
        saturated_ += n;
    }
    // Fused only while `saturated` is unconnected; the fused pass counts into saturated_.
    std::optional<ElementwiseStep> elementwise_step() const override {
        return ElementwiseStep::clamp_of(lo_, hi_, &saturated_);
    }
    void finish(FinishContext& ctx) override {
        ctx.report("saturated_samples", static_cast<double>(saturated_));
    }

private:
    double lo_ = 0.0, hi_ = 0.0;
    mutable std::uint64_t saturated_ = 0; // the fused pass adds to it through the step
};

/// The unit conversions a sensor chain needs: rates, temperatures, accelerations.
struct Conversion {
    const char* from;
    const char* to;
    double scale, offset; ///< to = scale * from + offset
};

inline constexpr double standard_gravity = 9.80665; // m/s^2 per g (CGPM 1901)

inline const Conversion conversions[] = {
    {"deg/s", "rad/s", std::numbers::pi / 180.0, 0.0},
    {"rad/s", "deg/s", 180.0 / std::numbers::pi, 0.0},
    {"degC", "K", 1.0, 273.15},
    {"K", "degC", 1.0, -273.15},
    {"g", "m/s^2", standard_gravity, 0.0},
    {"m/s^2", "g", 1.0 / standard_gravity, 0.0},
};

class UnitConvert final : public Block {
public:
    static BlockSpec spec() {
        return BlockSpec("unit_convert",
                         "Converts between units and sets the stream's unit: deg/s <-> rad/s, "
                         "degC <-> K, g <-> m/s^2 (standard gravity 9.80665).")
            .on_missing(MissingPolicy::propagate, "output missing exactly where the input is")
            .input("in", "signal in `from` (or the stream's own unit)")
            .output("out", "signal in `to`")
            .param(ParamSpec::string("to", "target unit")
                       .require()
                       .one_of({"deg/s", "rad/s", "degC", "K", "g", "m/s^2"}))
            .param(ParamSpec::string("from", "source unit (default: the input stream's unit)")
                       .one_of({"deg/s", "rad/s", "degC", "K", "g", "m/s^2"}));
    }
    void start(StartContext& ctx) override {
        const Parameters& p = ctx.params();
        const std::string& stream_unit = ctx.input(0).unit;
        std::string from = p.has("from") ? p.string("from") : stream_unit;
        if (p.has("from") && !stream_unit.empty() && stream_unit != from)
            p.fail("from", "the input stream is in " + stream_unit + ", not " + from,
                   "drop `from`, or fix the source's unit");
        if (from.empty())
            throw ConfigError("the input stream has no unit", p.block_location(),
                              "say what it is with from = \"...\"");
        const std::string& to = p.string("to");
        if (from == to) {
            scale_ = 1.0;
            offset_ = 0.0;
        } else {
            const Conversion* found = nullptr;
            for (const Conversion& c : conversions)
                if (from == c.from && to == c.to) found = &c;
            if (!found)
                p.fail("to", "cannot convert " + from + " to " + to,
                       "supported: deg/s <-> rad/s, degC <-> K, g <-> m/s^2");
            scale_ = found->scale;
            offset_ = found->offset;
        }
        from_ = from;
        ctx.output(0).unit = to;
    }
    void process(ProcessContext& ctx) override {
        const auto in = ctx.in(0);
        const auto out = ctx.out(0);
        const double s = scale_, o = offset_;
        for (std::size_t i = 0; i < in.size(); ++i) out[i] = s * in[i] + o;
    }
    std::optional<ElementwiseStep> elementwise_step() const override {
        return ElementwiseStep::of(ElementwiseStep::Kind::affine, scale_, offset_);
    }
    std::vector<std::string> summary() const override {
        char buf[64];
        std::snprintf(buf, sizeof buf, "out = %.17g in + %.17g", scale_, offset_);
        return {from_ + " -> " + buf};
    }

private:
    double scale_ = 1.0, offset_ = 0.0;
    std::string from_;
};

/// a = (a_m - b(T)) / k(T), b and k polynomials in (T - T_ref).
class TemperatureCorrection final : public Block {
public:
    static BlockSpec spec() {
        return BlockSpec("temperature_correction",
                         "Removes a temperature-dependent offset and sensitivity: out = (in - "
                         "b(T)) / k(T), b and k polynomials in (T - t_ref_degc), from a "
                         "calibration file written by polyfit or from the coefficients given "
                         "here.")
            .on_missing(MissingPolicy::bridge,
                        "output missing where the signal is; a missing temperature is bridged "
                        "with the last valid one for up to hold_temperature_s (the temperature "
                        "changes slowly), beyond that the output is missing too")
            .input("in", "raw signal a_m")
            .input("temperature", "sensor temperature (same rate as in)", "degC")
            .output("out", "corrected signal a")
            .param(ParamSpec::input_file(
                "calibration", "TOML written by a polyfit sink ([temperature_calibration])"))
            .param(ParamSpec::real("t_ref_degc", "reference temperature of the polynomials")
                       .in_unit("degC"))
            .param(ParamSpec::reals("offset", "b_0, b_1, ...: offset coefficients, in the "
                                              "signal's unit / degC^i"))
            .param(ParamSpec::reals("sensitivity",
                                    "k_0, k_1, ...: sensitivity coefficients (default [1])"))
            .param(ParamSpec::real("hold_temperature_s",
                                   "longest gap in the temperature bridged with its last valid "
                                   "value (0: none)")
                       .in_unit("s")
                       .default_to(1.0)
                       .at_least(0));
    }
    void start(StartContext& ctx) override {
        const Parameters& p = ctx.params();
        if (p.has("calibration")) {
            for (const char* k : {"t_ref_degc", "offset", "sensitivity"})
                if (p.has(k)) p.fail(k, "is read from the calibration file; give one or the other");
            cal_ = read_calibration(p.string("calibration"), p.where("calibration"));
            const std::string& unit = ctx.input(0).unit;
            if (!cal_.signal_unit.empty() && !unit.empty() && unit != cal_.signal_unit)
                p.fail("calibration",
                       "the calibration is for a signal in " + cal_.signal_unit +
                           " but the input is in " + unit,
                       "convert the input with unit_convert, or use the matching calibration");
        } else {
            if (!p.has("offset"))
                throw ConfigError("temperature_correction needs a calibration file or offset "
                                  "coefficients",
                                  p.block_location(),
                                  "add calibration = \"fit.toml\", or offset = [b0, b1, ...] and "
                                  "t_ref_degc = ...");
            if (!p.has("t_ref_degc"))
                throw ConfigError("offset coefficients need t_ref_degc", p.where("offset"),
                                  "add t_ref_degc = ... (the centre of the polynomials)");
            cal_.t_ref_degc = p.real("t_ref_degc");
            cal_.offset = p.reals("offset");
            if (cal_.offset.empty()) p.fail("offset", "needs at least one coefficient");
            if (p.has("sensitivity")) cal_.sensitivity = p.reals("sensitivity");
            if (cal_.sensitivity.empty()) p.fail("sensitivity", "needs at least one coefficient");
            if (cal_.sensitivity[0] == 0.0)
                p.fail("sensitivity", "k_0 (the sensitivity at t_ref_degc) must not be zero");
        }
        constant_k_ = cal_.sensitivity.size() == 1;
        inv_k0_ = 1.0 / cal_.sensitivity[0];
        hold_samples_ = static_cast<std::uint64_t>(
            std::floor(p.real("hold_temperature_s") * ctx.input(1).sample_rate_hz));
        bridged_.resize(2 * ctx.chunk_size());
    }
    void process(ProcessContext& ctx) override {
        const auto a = ctx.in(0);
        const auto t = bridge_temperature(ctx.in(1));
        const auto out = ctx.out(0);
        const double tref = cal_.t_ref_degc;
        if (constant_k_) {
            const double inv_k = inv_k0_;
            for (std::size_t i = 0; i < a.size(); ++i)
                out[i] = (a[i] - polynomial_value(cal_.offset, t[i] - tref)) * inv_k;
        } else {
            for (std::size_t i = 0; i < a.size(); ++i) {
                const double x = t[i] - tref;
                out[i] = (a[i] - polynomial_value(cal_.offset, x)) /
                         polynomial_value(cal_.sensitivity, x);
            }
        }
    }
    std::vector<std::string> summary() const override {
        auto list = [](const std::vector<double>& c) {
            std::string s = "[";
            for (std::size_t i = 0; i < c.size(); ++i) {
                char buf[32];
                std::snprintf(buf, sizeof buf, "%.10g", c[i]);
                s += (i ? ", " : "") + std::string(buf);
            }
            return s + "]";
        };
        char tref[32];
        std::snprintf(tref, sizeof tref, "%.10g", cal_.t_ref_degc);
        return {"x = T - " + std::string(tref) + " degC: b = " + list(cal_.offset) +
                ", k = " + list(cal_.sensitivity)};
    }

    void finish(FinishContext& ctx) override {
        if (bridged_samples_ > 0)
            ctx.report("temperature_bridged_samples", static_cast<double>(bridged_samples_));
    }

private:
    // The temperature with gaps of up to hold_samples_ filled by the last valid value; the
    // span given when it has no gap to fill.
    std::span<const double> bridge_temperature(std::span<const double> t) {
        if (!any_missing(t) && t.size() > 0) { // one vectorized pass
            since_valid_ = 0;
            last_valid_ = t.back();
            return t;
        }
        if (bridged_.size() < t.size()) bridged_.resize(t.size());
        for (std::size_t k = 0; k < t.size(); ++k) {
            if (!is_missing(t[k])) {
                last_valid_ = t[k];
                since_valid_ = 0;
                bridged_[k] = t[k];
            } else if (++since_valid_ <= hold_samples_ && !is_missing(last_valid_)) {
                bridged_[k] = last_valid_;
                ++bridged_samples_;
            } else {
                bridged_[k] = missing_sample;
            }
        }
        return std::span<const double>(bridged_.data(), t.size());
    }

    Calibration cal_;
    bool constant_k_ = true;
    double inv_k0_ = 1.0;
    std::uint64_t hold_samples_ = 0, since_valid_ = 0, bridged_samples_ = 0;
    double last_valid_ = missing_sample;
    std::vector<double> bridged_;
};

/// Thermal-chamber profile: hold, ramp up, hold, ramp down, hold.
class ThermalRamp final : public Block {
public:
    static BlockSpec spec() {
        return BlockSpec("thermal_ramp",
                         "Simulated thermal-chamber temperature: low_degc -> high_degc -> "
                         "low_degc in straight ramps, with optional holds at each end (degC).")
            .output("out", "temperature, degC")
            .param(ParamSpec::real("sample_rate_hz", "sample rate")
                       .in_unit("Hz")
                       .default_to(10.0)
                       .above(0))
            .param(ParamSpec::real("low_degc", "start and end temperature")
                       .in_unit("degC")
                       .default_to(10.0))
            .param(ParamSpec::real("high_degc", "turning temperature")
                       .in_unit("degC")
                       .default_to(50.0))
            .param(ParamSpec::real("ramp_s", "duration of each ramp")
                       .in_unit("s")
                       .default_to(600.0)
                       .above(0))
            .param(ParamSpec::real("hold_s", "hold at low, at high and at low again")
                       .in_unit("s")
                       .default_to(0.0)
                       .at_least(0));
    }
    void start(StartContext& ctx) override {
        const Parameters& p = ctx.params();
        fs_ = p.real("sample_rate_hz");
        low_ = p.real("low_degc");
        high_ = p.real("high_degc");
        ramp_ = p.real("ramp_s");
        hold_ = p.real("hold_s");
        if (low_ == high_) p.fail("high_degc", "equals low_degc: there is no ramp");
        length_ = static_cast<std::uint64_t>(std::llround((2 * ramp_ + 3 * hold_) * fs_)) + 1;
        StreamInfo& out = ctx.output(0);
        out.sample_rate_hz = fs_;
        out.unit = "degC";
        out.name = ctx.instance_name();
        out.length = length_;
    }
    void process(ProcessContext& ctx) override {
        const auto out = ctx.out(0);
        const std::uint64_t first = ctx.out_position(0);
        const std::size_t n =
            static_cast<std::size_t>(std::min<std::uint64_t>(out.size(), length_ - first));
        for (std::size_t i = 0; i < n; ++i) out[i] = at(static_cast<double>(first + i) / fs_);
        ctx.produce(0, n);
        if (first + n >= length_) ctx.finish_stream();
    }

private:
    double at(double t) const {
        const double up0 = hold_, up1 = hold_ + ramp_, down0 = up1 + hold_, down1 = down0 + ramp_;
        if (t <= up0) return low_;
        if (t <= up1) return low_ + (high_ - low_) * (t - up0) / ramp_;
        if (t <= down0) return high_;
        if (t <= down1) return high_ - (high_ - low_) * (t - down0) / ramp_;
        return low_;
    }
    double fs_ = 10.0, low_ = 10.0, high_ = 50.0, ramp_ = 600.0, hold_ = 0.0;
    std::uint64_t length_ = 0;
};

} // namespace sensorflow::corrections
