// `integrate`: the running integral of a stream by the trapezoidal rule over its real time steps
// (timestamps of irregular streams, 1 / rate on uniform ones): angle from angular rate, velocity
// from acceleration. Exact for signals linear between samples.
#pragma once

#include "timing_common.hpp"

#include <cmath>
#include <cstdint>
#include <limits>
#include <optional>
#include <string>

namespace sensorflow::timing {

/// The unit of the integral over time: "deg/s" -> "deg", "x/s" -> "x", else "x*s".
inline std::string integrated_unit(const std::string& unit) {
    if (unit.empty()) return {};
    if (unit.size() > 2 && unit.compare(unit.size() - 2, 2, "/s") == 0)
        return unit.substr(0, unit.size() - 2);
    return unit + "*s";
}

class Integrate final : public Block {
public:
    static BlockSpec spec() {
        return BlockSpec("integrate",
                         "Running integral over time by the trapezoidal rule on the real time "
                         "steps (angle from angular rate).\n\n"
                         "out[0] = initial_value; out[i] = out[i-1] + (in[i-1] + in[i]) / 2 x "
                         "(t[i] - t[i-1]), with t the timestamps of an irregular stream or "
                         "n / rate for a uniform one. A missing (NaN) sample gives a missing "
                         "output; the integral bridges the gap with the trapezoid between the "
                         "valid samples on both sides (the gaps and the time bridged are "
                         "reported). Unit: \"deg/s\" gives \"deg\", "
                         "\"rad/s\" \"rad\", any \"x/s\" \"x\", other units \"unit*s\". Reports "
                         "the final value as the figure final_value and prints it (beside "
                         "reference_value, when given). Times must increase.")
            .on_missing(MissingPolicy::bridge,
                        "output missing while the input is; the integral goes on across the gap "
                        "by the trapezoid between the valid samples on both sides (exact for a "
                        "rate linear across the gap), and the gaps bridged are reported")
            .input("in", "the stream to integrate (a rate, say deg/s)")
            .output("out", "its running integral (say deg)")
            .param(ParamSpec::real("initial_value", "value of the integral at the first sample, "
                                                    "in the output unit")
                       .default_to(0.0))
            .param(ParamSpec::string("unit", "unit of the output (default: derived from the "
                                             "input's, see above)"))
            .param(ParamSpec::string("label", "name of the result in the printed line (default: "
                                              "the block's name)"))
            .param(ParamSpec::real("reference_value",
                                   "a known true final value (720 for two turns, say), printed "
                                   "and compared with the result (figure error_percent)"));
    }

    void start(StartContext& ctx) override {
        const Parameters& p = ctx.params();
        value_ = p.real("initial_value");
        if (!std::isfinite(value_)) p.fail("initial_value", "must be a finite number");
        const StreamInfo& in = ctx.input(0);
        period_ = in.is_uniform() ? 1.0 / in.sample_rate_hz : 0.0;
        unit_ = p.has("unit") ? p.string("unit") : integrated_unit(in.unit);
        ctx.output(0).unit = unit_;
        ctx.output(0).name = in.name.empty() ? std::string() : "integral of " + in.name;
        label_ = p.has("label") ? p.string("label") : ctx.instance_name();
        if (p.has("reference_value")) reference_ = p.real("reference_value");
    }

    void process(ProcessContext& ctx) override {
        const auto in = ctx.in(0);
        const auto out = ctx.out(0);
        // Locals in the loop, state back after it (architecture notes, section 8).
        double y = value_, pt = prev_t_, pv = prev_v_, seen = last_seen_t_;
        std::uint64_t pi = prev_index_;
        bool have = have_prev_, in_gap = in_gap_;
        for (std::size_t i = 0; i < in.size(); ++i) {
            const double v = in[i];
            const std::uint64_t index = ctx.in_position(0) + i;
            const double t = period_ > 0.0 ? 0.0 : ctx.in_time(0)[i];
            if (period_ == 0.0) {
                if (have_seen_ && !(t > seen))
                    throw DataError("sample " + std::to_string(index) +
                                    " at t = " + detail::format_real(t) +
                                    " s does not come after the previous one (t = " +
                                    detail::format_real(seen) + " s): times must increase");
                seen = t;
                have_seen_ = true;
            }
            if (is_missing(v)) {
                out[i] = missing_sample;
                in_gap = have;
                continue;
            }
            if (have) {
                const double dt =
                    period_ > 0.0 ? period_ * static_cast<double>(index - pi) : t - pt;
                y += 0.5 * (pv + v) * dt;
                duration_ += dt;
                if (in_gap) {
                    ++bridged_gaps_;
                    bridged_time_ += dt;
                }
            }
            in_gap = false;
            have = true;
            out[i] = y;
            pt = t;
            pv = v;
            pi = index;
        }
        value_ = y;
        prev_t_ = pt;
        prev_v_ = pv;
        prev_index_ = pi;
        last_seen_t_ = seen;
        have_prev_ = have;
        in_gap_ = in_gap;
    }

    void finish(FinishContext& ctx) override {
        ctx.report("final_value", value_, unit_);
        ctx.report("duration_s", duration_, "s");
        ctx.report("bridged_gaps", static_cast<double>(bridged_gaps_));
        ctx.report("bridged_time_s", bridged_time_, "s");
        const std::string u = unit_.empty() ? std::string() : " " + unit_;
        auto show = [](double v) { return std::fabs(v) >= 100.0 ? fixed(v, 1) : num(v, 4); };
        std::string line = label_ + ": " + show(value_) + u;
        if (reference_) {
            const double error = *reference_ != 0.0
                                     ? 100.0 * (value_ - *reference_) / std::fabs(*reference_)
                                     : std::numeric_limits<double>::quiet_NaN();
            ctx.report("reference_value", *reference_, unit_);
            ctx.report("error_percent", error, "%");
            line += " (true " + num(*reference_) + u + ", error " + fixed(error, 2) + "%)";
        }
        line += " over " + num(duration_) + " s";
        if (bridged_gaps_ > 0)
            line += "; " + std::to_string(bridged_gaps_) + (bridged_gaps_ == 1 ? " gap" : " gaps") +
                    " of missing samples bridged (" + num(bridged_time_) + " s)";
        ctx.print(line);
    }

private:
    double period_ = 0.0; // 1 / rate for uniform streams, 0 for timestamped ones
    double value_ = 0.0;
    bool have_prev_ = false, have_seen_ = false, in_gap_ = false;
    double prev_t_ = 0.0, prev_v_ = 0.0, last_seen_t_ = 0.0; // last valid sample; last time
    std::uint64_t prev_index_ = 0;
    double duration_ = 0.0, bridged_time_ = 0.0;
    std::uint64_t bridged_gaps_ = 0;
    std::string unit_, label_;
    std::optional<double> reference_;
};

} // namespace sensorflow::timing
