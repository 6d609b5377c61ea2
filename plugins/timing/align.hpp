// `align`: a slow channel (temperature at 1 Hz, say) brought onto the timestamps of a fast one,
// by holding its last value or by linear interpolation. The fast stream sets the timing and is
// passed through as a second output, so that both outputs feed an aligned block together.
// Independent inputs: the block keeps the two slow samples around the current fast time and
// consumes each input as far as it got. While it waits for the next slow sample it keeps the
// fast samples it was given (so that one source feeding both inputs, a sparse column, can read
// on): memory is bounded by the fast samples between two slow ones (at most 2^20, else a
// DataError).
#pragma once

#include "timing_common.hpp"

#include <cmath>
#include <cstdint>
#include <deque>
#include <string>

namespace sensorflow::timing {

class Align final : public Block {
public:
    static BlockSpec spec() {
        return BlockSpec(
                   "align",
                   "Brings a slow channel onto a fast stream's sample times (hold or linear "
                   "interpolation); passes the fast stream through beside it.\n\n"
                   "Both inputs may be uniform (time = start + n / rate) or irregular "
                   "(timestamps). `out` is the slow channel at every fast sample's time, with the "
                   "fast stream's timing and the slow channel's unit; `fast` is the fast stream "
                   "unchanged. NaN slow samples are skipped (a sparse CSV column works as a slow "
                   "channel). method = \"linear\" interpolates between the slow samples around "
                   "each fast time; \"hold\" takes the latest slow sample at or before it. A fast "
                   "sample before the first slow sample, or after the last one, is a DataError "
                   "naming its time, unless extrapolate = \"hold\" (the first or last slow value "
                   "is held). Slow times must increase.")
            .on_missing(MissingPolicy::bridge,
                        "missing slow samples are skipped: the slow channel is interpolated (or "
                        "held) across them from the valid samples on both sides; a missing fast "
                        "sample is passed through missing on `fast`, and `out` still gets the "
                        "slow channel at its time")
            .input("fast", "the stream whose sample times the output takes")
            .input("slow", "the channel to bring onto those times")
            .output("out", "the slow channel at the fast stream's times")
            .output("fast", "the fast stream, passed through")
            .param(ParamSpec::string("method", "how the slow channel is evaluated between its "
                                               "samples")
                       .default_to("linear")
                       .one_of({"linear", "hold"}))
            .param(ParamSpec::string("extrapolate",
                                     "fast samples outside the slow channel's time span: error, "
                                     "or hold its first / last value")
                       .default_to("error")
                       .one_of({"error", "hold"}))
            .independent_inputs();
    }

    void start(StartContext& ctx) override {
        const Parameters& p = ctx.params();
        linear_ = p.string("method") == "linear";
        hold_outside_ = p.string("extrapolate") == "hold";
        if (!ctx.input_connected(0) || !ctx.input_connected(1))
            throw ConfigError("align needs both its fast and its slow input connected",
                              p.block_location());
        fast_clock_ = SampleClock(ctx.input(0));
        slow_clock_ = SampleClock(ctx.input(1));
        fast_irregular_ = !ctx.input(0).is_uniform();
        const StreamInfo& fast = ctx.input(0);
        const StreamInfo& slow = ctx.input(1);
        for (std::size_t o = 0; o < 2; ++o) ctx.output(o) = fast;
        ctx.output(0).unit = slow.unit;
        ctx.output(0).name = slow.name.empty() ? std::string() : slow.name + "@" + fast.name;
        slow_name_ = slow.name.empty() ? std::string("slow") : slow.name;
    }

    void process(ProcessContext& ctx) override {
        const auto fast = ctx.in(0);
        const auto slow = ctx.in(1);
        const auto out = ctx.out(0), pass = ctx.out(1);
        const bool timed = fast_irregular_;
        std::size_t fi = 0, si = 0, n = 0;
        while (n < out.size() && (!pending_.empty() || fi < fast.size())) {
            const bool queued = !pending_.empty();
            const Pending f =
                queued ? pending_.front()
                       : Pending{fast_clock_.time(ctx, 0, fi), fast[fi], ctx.in_position(0) + fi};
            const double t = f.t;
            // Advance until b is the first slow sample at or after t (a the one before it).
            while (!(have_b_ && b_t_ >= t) && si < slow.size()) {
                const double st = slow_clock_.time(ctx, 1, si), sv = slow[si];
                ++si;
                if (std::isnan(sv)) continue;
                if (have_b_ && !(st > b_t_))
                    throw DataError("slow channel '" + slow_name_ + "': sample " +
                                    std::to_string(ctx.in_position(1) + si - 1) +
                                    " at t = " + detail::format_real(st) +
                                    " s does not come after the previous one (t = " +
                                    detail::format_real(b_t_) + " s)");
                a_t_ = b_t_;
                a_v_ = b_v_;
                have_a_ = have_b_;
                b_t_ = st;
                b_v_ = sv;
                have_b_ = true;
            }
            double y;
            if (have_b_ && b_t_ >= t) {
                if (t == b_t_)
                    y = b_v_;
                else if (!have_a_) { // before the first slow sample
                    if (!hold_outside_)
                        throw DataError("fast sample " + std::to_string(f.index) +
                                        " at t = " + detail::format_real(t) +
                                        " s comes before the first sample of the "
                                        "slow channel '" +
                                        slow_name_ + "' (t = " + detail::format_real(b_t_) +
                                        " s); set extrapolate = \"hold\" to hold its first value");
                    y = b_v_;
                    ++held_before_;
                } else if (linear_)
                    y = a_v_ + (b_v_ - a_v_) * ((t - a_t_) / (b_t_ - a_t_));
                else
                    y = a_v_;
            } else if (ctx.in_ended(1) && si == slow.size()) { // after the last slow sample
                if (!have_b_)
                    throw DataError("the slow channel '" + slow_name_ +
                                    "' has no samples (none, or only NaN) to align");
                if (!hold_outside_)
                    throw DataError("the slow channel '" + slow_name_ +
                                    "' ends at t = " + detail::format_real(b_t_) +
                                    " s, but the fast stream goes on "
                                    "(sample " +
                                    std::to_string(f.index) + " at t = " + detail::format_real(t) +
                                    " s); set extrapolate = \"hold\" to hold its last value");
                y = b_v_;
                ++held_after_;
            } else {
                // Waiting for the slow channel. Keep the fast samples given so far (so that a
                // source feeding both inputs can go on reading), up to a limit.
                if (pending_.size() + (fast.size() - fi) > max_pending)
                    throw DataError(
                        "the slow channel '" + slow_name_ +
                        "' has no sample after t = " + detail::format_real(have_b_ ? b_t_ : t) +
                        " s for more than " + std::to_string(max_pending) +
                        " fast samples (a slow channel that stopped?)");
                for (; fi < fast.size(); ++fi)
                    pending_.push_back(
                        {fast_clock_.time(ctx, 0, fi), fast[fi], ctx.in_position(0) + fi});
                break;
            }
            out[n] = y;
            pass[n] = f.v;
            if (timed) {
                ctx.out_time(0)[n] = t;
                ctx.out_time(1)[n] = t;
            }
            ++n;
            if (queued)
                pending_.pop_front();
            else
                ++fi;
        }
        ctx.consume(0, fi);
        ctx.consume(1, si);
        ctx.produce_all(n);
        written_ += n;
        if (ctx.in_ended(0) && fi == fast.size() && pending_.empty()) ctx.finish_stream();
    }

    void finish(FinishContext& ctx) override {
        ctx.report("samples", static_cast<double>(written_));
        ctx.report("held_before_slow_start", static_cast<double>(held_before_));
        ctx.report("held_after_slow_end", static_cast<double>(held_after_));
    }

private:
    struct Pending {
        double t, v;
        std::uint64_t index;
    };
    /// Fast samples held while waiting for the slow channel: 24 bytes each, 25 MB at most.
    static constexpr std::size_t max_pending = std::size_t{1} << 20;

    SampleClock fast_clock_, slow_clock_;
    bool linear_ = true, hold_outside_ = false, fast_irregular_ = false;
    std::string slow_name_;
    bool have_a_ = false, have_b_ = false;
    double a_t_ = 0.0, a_v_ = 0.0, b_t_ = 0.0, b_v_ = 0.0;
    std::deque<Pending> pending_;
    std::uint64_t written_ = 0, held_before_ = 0, held_after_ = 0;
};

} // namespace sensorflow::timing
