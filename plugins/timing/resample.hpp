// `resample`: an irregular (or uniform) stream onto a uniform grid at rate_hz by linear
// interpolation between the two input samples around each grid time. An interval between input
// samples longer than max_gap_s gives NaN on the grid points inside it: no data is invented.
// Memory is constant: the block keeps only the previous input sample and consumes input only as
// far as it could write output (an independent-input block, so a long gap at a high rate can
// span many chunks of output).
#pragma once

#include "timing_common.hpp"

#include <cmath>
#include <cstdint>
#include <limits>

namespace sensorflow::timing {

class Resample final : public Block {
public:
    static BlockSpec spec() {
        return BlockSpec(
                   "resample",
                   "Brings a stream (irregular or uniform) onto a uniform grid at rate_hz by "
                   "linear interpolation; gaps longer than max_gap_s become NaN.\n\n"
                   "Grid time k is start + k / rate_hz, where start is start_time_s when given, "
                   "otherwise the first multiple of 1 / rate_hz at or after the input stream's "
                   "declared start time. Grid points before the first input sample are NaN; the "
                   "grid ends at the last grid point not after the last input sample. A grid point "
                   "inside an interval between input samples longer than max_gap_s is NaN (a grid "
                   "point on an input sample takes that sample's value). A first sample more than "
                   "1000 x "
                   "max_gap_s after the grid start (say, Unix-time stamps) is a DataError asking "
                   "for start_time_s. A missing (NaN) input sample is skipped: the interval runs "
                   "between the valid samples around it. An interval longer than max_fill_s is a "
                   "DataError naming both samples (a clock fault, not a dropout, or raise "
                   "max_fill_s). The output is uniform, so every uniform-rate block "
                   "can follow. Input times must increase (a DataError names the sample).")
            .on_missing(MissingPolicy::bridge,
                        "missing samples are skipped: a grid point is interpolated between the "
                        "valid samples around it when they are at most max_gap_s apart, and "
                        "missing otherwise")
            .input("in", "the stream to resample")
            .output("out", "the stream on the uniform grid")
            .param(ParamSpec::real("rate_hz", "sample rate of the output grid")
                       .in_unit("Hz")
                       .above(0.0)
                       .require())
            .param(ParamSpec::real("max_gap_s",
                                   "longest interval between input samples that is interpolated; "
                                   "grid points in longer intervals are NaN")
                       .in_unit("s")
                       .above(0.0)
                       .require())
            .param(ParamSpec::real("max_fill_s",
                                   "longest interval between input samples that is filled with "
                                   "missing grid points; a longer one stops the run")
                       .in_unit("s")
                       .default_to(3600.0)
                       .above(0.0))
            .param(ParamSpec::real("start_time_s", "time of the first grid point (default: see "
                                                   "above)")
                       .in_unit("s"))
            .independent_inputs();
    }

    void start(StartContext& ctx) override {
        const Parameters& p = ctx.params();
        rate_ = p.real("rate_hz");
        if (!(rate_ > 0.0) || !std::isfinite(rate_))
            p.fail("rate_hz", "must be a positive sample rate", "e.g. rate_hz = 500");
        max_gap_ = p.real("max_gap_s");
        if (!(max_gap_ > 0.0) || !std::isfinite(max_gap_))
            p.fail("max_gap_s",
                   "must be a positive time (a gap threshold of " + detail::format_real(max_gap_) +
                       " s would call every interval a gap)",
                   "e.g. max_gap_s = 0.05 (a few nominal sample periods)");
        max_fill_ = p.real("max_fill_s");
        if (max_fill_ < max_gap_)
            p.fail("max_fill_s",
                   "must be at least max_gap_s (" + detail::format_real(max_gap_) + " s)");
        const StreamInfo& in = ctx.input(0);
        clock_ = SampleClock(in);
        if (p.has("start_time_s")) {
            offset_ = p.real("start_time_s");
            base_ = 0;
        } else {
            // First multiple of the grid period at or after the declared start, robust to
            // rounding (0.3 * 10 is 3.0000000000000004).
            offset_ = 0.0;
            double k = std::ceil(in.start_time_s * rate_);
            if ((k - 1.0) / rate_ >= in.start_time_s) k -= 1.0;
            base_ = static_cast<std::int64_t>(k);
        }
        StreamInfo& out = ctx.output(0);
        out.timing = Timing::uniform;
        out.sample_rate_hz = rate_;
        out.start_time_s = grid(0);
        out.length.reset();
    }

    void process(ProcessContext& ctx) override {
        const auto in = ctx.in(0);
        const auto out = ctx.out(0);
        const double nan = std::numeric_limits<double>::quiet_NaN();
        std::size_t i = 0, n = 0;
        while (i < in.size()) {
            const double t = clock_.time(ctx, 0, i), v = in[i];
            if (is_missing(v) && std::isfinite(t)) { // bridged by the samples around it
                ++i;
                ++skipped_;
                continue;
            }
            if (!have_prev_) {
                if (!std::isfinite(t))
                    throw DataError("sample " + std::to_string(ctx.in_position(0) + i) +
                                    " has no valid time (" + detail::format_real(t) + ")");
                if (t - grid(0) > leading_limit * max_gap_)
                    throw DataError(
                        "the first sample is at t = " + detail::format_real(t) + " s, " +
                        num(t - grid(0)) + " s after the grid start (" +
                        detail::format_real(grid(0)) +
                        " s, from the stream's declared start): that would be a long run of NaN; "
                        "set start_time_s to start the grid near the first sample");
                while (n < out.size() && grid(k_) < t) {
                    out[n++] = nan;
                    ++k_;
                    ++leading_nan_;
                }
                if (grid(k_) < t) break; // output full
                prev_t_ = t;
                prev_v_ = v;
                have_prev_ = true;
                ++i;
                continue;
            }
            if (!(t > prev_t_))
                throw DataError("sample " + std::to_string(ctx.in_position(0) + i) +
                                " at t = " + detail::format_real(t) +
                                " s does not come after the previous one (t = " +
                                detail::format_real(prev_t_) + " s): input times must increase");
            const double dt = t - prev_t_;
            if (dt > max_fill_)
                throw DataError(
                    "sample " + std::to_string(ctx.in_position(0) + i) +
                    " at t = " + detail::format_real(t) + " s comes " + num(dt) +
                    " s after the previous valid one (t = " + detail::format_real(prev_t_) +
                    " s), more than max_fill_s = " + num(max_fill_) +
                    " s: a clock fault rather than a dropout? (csv_source's "
                    "bad_time policies drop or split such rows; raise max_fill_s "
                    "to fill it with missing samples)");
            const bool gap = dt > max_gap_;
            while (n < out.size() && grid(k_) <= t) {
                const double g = grid(k_);
                double y;
                if (g == t)
                    y = v;
                else if (g == prev_t_)
                    y = prev_v_;
                else if (gap) {
                    y = nan;
                    ++gap_nan_;
                } else
                    y = prev_v_ + (v - prev_v_) * ((g - prev_t_) / dt);
                out[n++] = y;
                ++k_;
            }
            if (grid(k_) <= t) break; // output full; this interval goes on next call
            if (gap) {
                ++gaps_;
                longest_gap_ = std::max(longest_gap_, dt);
            }
            prev_t_ = t;
            prev_v_ = v;
            ++i;
        }
        ctx.consume(0, i);
        if (ctx.in_ended(0) && i == in.size()) {
            // A grid point exactly on the last sample (or the only one) is still owed.
            if (have_prev_ && n < out.size() && grid(k_) <= prev_t_) {
                out[n++] = prev_v_;
                ++k_;
            }
            if (!(have_prev_ && grid(k_) <= prev_t_)) ctx.finish_stream();
        }
        ctx.produce(0, n);
        written_ += n;
    }

    void finish(FinishContext& ctx) override {
        ctx.report("output_samples", static_cast<double>(written_));
        ctx.report("leading_nan_samples", static_cast<double>(leading_nan_));
        ctx.report("gap_nan_samples", static_cast<double>(gap_nan_));
        ctx.report("gaps_over_max", static_cast<double>(gaps_));
        ctx.report("longest_gap_s", longest_gap_, "s");
        ctx.report("skipped_missing_samples", static_cast<double>(skipped_));
        if (gap_nan_ + leading_nan_ > 0 || gaps_ > 0)
            ctx.print(std::to_string(written_) + " samples at " + num(rate_) + " Hz; " +
                      std::to_string(gaps_) + " input gaps longer than " + num(max_gap_) +
                      " s (longest " + num(longest_gap_) + " s) gave " + std::to_string(gap_nan_) +
                      " NaN samples; " + std::to_string(leading_nan_) +
                      " NaN samples before the first input sample");
    }

private:
    static constexpr double leading_limit = 1000.0; // x max_gap_s of NaN before the first sample

    double grid(std::uint64_t k) const {
        return offset_ + static_cast<double>(base_ + static_cast<std::int64_t>(k)) / rate_;
    }

    SampleClock clock_;
    double rate_ = 1.0, max_gap_ = 1.0, max_fill_ = 3600.0, offset_ = 0.0;
    std::int64_t base_ = 0;
    std::uint64_t k_ = 0; // next grid index
    bool have_prev_ = false;
    double prev_t_ = 0.0, prev_v_ = 0.0;
    std::uint64_t written_ = 0, leading_nan_ = 0, gap_nan_ = 0, gaps_ = 0, skipped_ = 0;
    double longest_gap_ = 0.0;
};

} // namespace sensorflow::timing
