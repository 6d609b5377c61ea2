// `stats`: count, mean, standard deviation, min, max, RMS, first and last value of a stream (NaNs
// counted apart),
// printed and optionally written as JSON. Welford's update keeps the variance accurate for
// signals with a large mean.
#pragma once

#include <sensorflow/json.hpp>
#include <sensorflow/sdk.hpp>

#include <cmath>
#include <limits>

namespace sensorflow::sinks {

struct RunningStats {
    std::uint64_t count = 0, nan_count = 0;
    std::uint64_t gaps = 0, longest_gap = 0, gap = 0; // runs of missing samples
    double mean = 0.0, m2 = 0.0, sum_squares = 0.0, first = 0.0, last = 0.0;
    double min = std::numeric_limits<double>::infinity(),
           max = -std::numeric_limits<double>::infinity();

    void add(std::span<const double> values) {
        for (double v : values) {
            if (std::isnan(v)) {
                ++nan_count;
                if (gap++ == 0) ++gaps;
                longest_gap = std::max(longest_gap, gap);
                continue;
            }
            gap = 0;
            if (count++ == 0) first = v;
            last = v;
            const double delta = v - mean;
            mean += delta / static_cast<double>(count);
            m2 += delta * (v - mean);
            sum_squares += v * v;
            min = std::min(min, v);
            max = std::max(max, v);
        }
    }
    /// Sample standard deviation (n - 1), as numpy's std(ddof=1).
    double std_dev() const {
        return count > 1 ? std::sqrt(m2 / static_cast<double>(count - 1)) : 0.0;
    }
    double rms() const { return count ? std::sqrt(sum_squares / static_cast<double>(count)) : 0.0; }
};

class StatsSink final : public Block {
public:
    static BlockSpec spec() {
        return BlockSpec(
                   "stats",
                   "Count, mean, std, min, max, RMS, first and last value of a stream; printed "
                   "and optionally JSON.")
            .on_missing(MissingPolicy::skip,
                        "missing samples are left out of the figures and counted: nan_count, "
                        "missing_gaps (runs of missing samples) and longest_gap_samples")
            .input("in", "the stream")
            .param(ParamSpec::output_file("path", "JSON file to write the figures to"));
    }
    void start(StartContext& ctx) override {
        unit_ = ctx.input(0).unit;
        stream_ = ctx.input(0).name;
        if (ctx.params().has("path")) {
            json_.reset(ctx.params().string("path"));
            OutputFile::check_writable(json_.target(), ctx.params().where("path"));
            write_json_ = true;
        }
    }
    void process(ProcessContext& ctx) override { stats_.add(ctx.in(0)); }
    void finish(FinishContext& ctx) override {
        const double n = static_cast<double>(stats_.count);
        const bool any = stats_.count > 0;
        const double nan = std::numeric_limits<double>::quiet_NaN();
        const struct {
            const char* name;
            double value;
            bool has_unit;
        } figures[] = {{"count", n, false},
                       {"nan_count", static_cast<double>(stats_.nan_count), false},
                       {"missing_gaps", static_cast<double>(stats_.gaps), false},
                       {"longest_gap_samples", static_cast<double>(stats_.longest_gap), false},
                       {"mean", any ? stats_.mean : nan, true},
                       {"std", any ? stats_.std_dev() : nan, true},
                       {"min", any ? stats_.min : nan, true},
                       {"max", any ? stats_.max : nan, true},
                       {"rms", any ? stats_.rms() : nan, true},
                       {"first", any ? stats_.first : nan, true},
                       {"last", any ? stats_.last : nan, true}};
        for (const auto& f : figures) ctx.report(f.name, f.value, f.has_unit ? unit_ : "");
        if (!write_json_) return;
        Json doc = {{"stream", stream_}, {"unit", unit_}};
        for (const auto& f : figures) set_number(doc, f.name, f.value);
        json_.write(json_text(doc));
        ctx.publish(json_);
    }

private:
    RunningStats stats_;
    std::string unit_, stream_;
    OutputFile json_;
    bool write_json_ = false;
};

class NullSink final : public Block {
public:
    static BlockSpec spec() {
        return BlockSpec("null",
                         "Discards its input (for benchmarks and for checking a graph runs).")
            .on_missing(MissingPolicy::skip,
                        "discarded like every other sample (the runtime reports how many)")
            .input("in", "the stream");
    }
    void start(StartContext&) override {}
    void process(ProcessContext& ctx) override { count_ += ctx.in(0).size(); }
    void finish(FinishContext& ctx) override { ctx.report("samples", static_cast<double>(count_)); }

private:
    std::uint64_t count_ = 0;
};

} // namespace sensorflow::sinks
