// `mask`: marks samples in given time intervals as missing. It takes out what is known to be
// bad (a bump during a static test, a saturated stretch, a logger's dropout to rehearse), so
// that every block after it treats those samples by its missing-data policy instead of using
// them.
#pragma once

#include "timing_common.hpp"

#include <vector>

namespace sensorflow::timing {

class Mask final : public Block {
public:
    static BlockSpec spec() {
        return BlockSpec("mask",
                         "Marks the samples inside given time intervals as missing (NaN): known "
                         "bad stretches taken out, or a dropout rehearsed.\n\n"
                         "A sample at time t is missing when t0 <= t < t1 for one of the "
                         "intervals [t0, t1] (seconds, on the stream's own clock). Each block "
                         "downstream then treats it by its missing-data policy.")
            .on_missing(MissingPolicy::propagate,
                        "a missing input sample stays missing; the masked ones join it")
            .input("in", "the stream")
            .output("out", "the stream with the intervals missing")
            .param(ParamSpec::matrix("intervals_s",
                                     "[[t0, t1], ...]: the stretches to mark missing (t0 < t1)")
                       .in_unit("s")
                       .require());
    }

    void start(StartContext& ctx) override {
        const Parameters& p = ctx.params();
        clock_ = SampleClock(ctx.input(0));
        for (const Value& row : p.value("intervals_s").as_array()) {
            const std::vector<double> r = row.as_reals();
            if (r.size() != 2 || !(r[0] < r[1]))
                throw ConfigError("an interval is [t0, t1] with t0 < t1, not " + row.to_toml(),
                                  row.where().known() ? row.where() : p.where("intervals_s"));
            intervals_.push_back({r[0], r[1]});
        }
    }

    void process(ProcessContext& ctx) override {
        const auto in = ctx.in(0);
        const auto out = ctx.out(0);
        for (std::size_t i = 0; i < in.size(); ++i) {
            const double t = clock_.time(ctx, 0, i);
            bool inside = false;
            for (const Interval& iv : intervals_) inside = inside || (t >= iv.t0 && t < iv.t1);
            out[i] = inside ? missing_sample : in[i];
            masked_ += inside;
        }
    }

    void finish(FinishContext& ctx) override {
        ctx.report("masked_samples", static_cast<double>(masked_));
    }

private:
    struct Interval {
        double t0, t1;
    };
    SampleClock clock_;
    std::vector<Interval> intervals_;
    std::uint64_t masked_ = 0;
};

} // namespace sensorflow::timing
