// `sampling_report`: what the timestamps of a stream really look like (count, duration, nominal
// rate, step percentiles, gaps), in constant memory whatever the length of the recording.
//
// Exact percentiles would need every step. Instead the steps go into a fixed histogram of
// ln(step / first step) with bins 0.001 wide (a factor of 1.001), 28,000 bins covering a factor
// of 1.2e6 either way (448 kB per instance). A percentile is the mean of the steps in the bin that
// holds its rank (nearest-rank definition), so it is within 0.1% of the exact value, and exact
// when the steps in that bin are all equal (a uniform stream). Min, max, mean and std of the step,
// and the longest gap with its time, are exact. The gap threshold is gap_factor x the median,
// rounded to the nearest bin edge (within 0.05%); gap count and total gap time are exact against
// that reported threshold.
#pragma once

#include "timing_common.hpp"

#include <sensorflow/json.hpp>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <tuple>
#include <utility>
#include <vector>

namespace sensorflow::timing {

/// Bounded-memory distribution of positive time steps (see the file comment for the precision).
class StepHistogram {
public:
    static constexpr double bin_width = 1e-3; ///< in ln(step / reference)
    static constexpr int half_bins = 14000;   ///< bins either side of the reference
    static constexpr double relative_precision = 1e-3;

    StepHistogram()
        : counts_(2 * half_bins, 0)
        , sums_(2 * half_bins, 0.0) {}

    void add(double step) {
        if (reference_ == 0.0) reference_ = step;
        const int k = bin_of(step);
        ++counts_[static_cast<std::size_t>(k)];
        sums_[static_cast<std::size_t>(k)] += step;
        ++count_;
    }
    std::uint64_t count() const { return count_; }

    /// Nearest-rank percentile (p in [0, 1]): the mean of the steps in the bin of rank ceil(p n).
    double quantile(double p) const {
        if (count_ == 0) return std::numeric_limits<double>::quiet_NaN();
        const auto rank = std::max<std::uint64_t>(
            1, static_cast<std::uint64_t>(std::ceil(p * static_cast<double>(count_))));
        std::uint64_t seen = 0;
        for (std::size_t k = 0; k < counts_.size(); ++k) {
            seen += counts_[k];
            if (seen >= rank) return sums_[k] / static_cast<double>(counts_[k]);
        }
        return sums_.back() / static_cast<double>(counts_.back());
    }

    /// The bin edge nearest to `value`, and the index of the first bin above it.
    struct Edge {
        double value = 0.0;
        std::size_t first_bin = 0;
    };
    Edge nearest_edge(double value) const {
        // Bin k spans reference * exp((k - half_bins -+ 0.5) * bin_width): edge e lies between
        // bins e - 1 and e.
        const double u = std::log(value / reference_) / bin_width + half_bins + 0.5;
        const double e = std::clamp(std::round(u), 0.0, 2.0 * half_bins);
        return {reference_ * std::exp((e - half_bins - 0.5) * bin_width),
                static_cast<std::size_t>(e)};
    }
    /// Count and sum of the steps in bins from `first_bin` on.
    std::pair<std::uint64_t, double> above(std::size_t first_bin) const {
        std::uint64_t n = 0;
        double sum = 0.0;
        for (std::size_t k = first_bin; k < counts_.size(); ++k) {
            n += counts_[k];
            sum += sums_[k];
        }
        return {n, sum};
    }

private:
    int bin_of(double step) const {
        const double x = std::floor(std::log(step / reference_) / bin_width + 0.5) + half_bins;
        return static_cast<int>(std::clamp(x, 0.0, 2.0 * half_bins - 1));
    }

    std::vector<std::uint64_t> counts_;
    std::vector<double> sums_;
    double reference_ = 0.0;
    std::uint64_t count_ = 0;
};

class SamplingReport final : public Block {
public:
    static BlockSpec spec() {
        return BlockSpec(
                   "sampling_report",
                   "Reports how a stream is really sampled: samples, duration, nominal rate, "
                   "step percentiles, gaps.\n\n"
                   "Steps are the differences of successive sample times (timestamps of irregular "
                   "streams; start + n / rate for uniform ones). Figures: samples, duration_s, "
                   "first_time_s, last_time_s, declared_rate_hz (what the stream claims), "
                   "nominal_rate_hz (1 / median step), step_min_s, step_p1_s, step_median_s, "
                   "step_p99_s, step_max_s, step_mean_s, step_std_s, gap_threshold_s "
                   "(gap_factor x median), gap_count (steps longer than the threshold), "
                   "gap_total_s, gap_longest_s, gap_longest_at_s (time of the sample that starts "
                   "the longest gap), non_increasing_steps (times that did not increase; left out "
                   "of the step statistics), nan_values (NaN samples). Memory is constant: the "
                   "percentiles come from a histogram of ln(step) with 0.1% bins, so they are "
                   "within 0.1% of the exact values (exact when the steps in a bin are equal); "
                   "min, max, mean, std and the longest gap are exact.")
            .on_missing(MissingPolicy::skip,
                        "a missing value still has its time, so it counts in the steps; the "
                        "missing values are counted (nan_values)")
            .input("in", "the stream to report on (uniform or irregular)")
            .param(ParamSpec::real("gap_factor",
                                   "a step longer than gap_factor x the median step is a gap")
                       .default_to(3.0)
                       .above(1.0))
            .param(ParamSpec::output_file("path", "JSON file to write the figures to"));
    }

    void start(StartContext& ctx) override {
        const Parameters& p = ctx.params();
        gap_factor_ = p.real("gap_factor");
        if (!(gap_factor_ > 1.0) || !std::isfinite(gap_factor_))
            p.fail("gap_factor", "must be a finite number above 1", "e.g. gap_factor = 3");
        const StreamInfo& in = ctx.input(0);
        clock_ = SampleClock(in);
        stream_ = in.name;
        declared_rate_ = in.sample_rate_hz;
        irregular_ = !in.is_uniform();
        if (p.has("path")) {
            json_.reset(p.string("path"));
            OutputFile::check_writable(json_.target(), p.where("path"));
            write_json_ = true;
        }
    }

    void process(ProcessContext& ctx) override {
        const auto in = ctx.in(0);
        for (std::size_t i = 0; i < in.size(); ++i) {
            if (std::isnan(in[i])) ++nan_values_;
            const double t = clock_.time(ctx, 0, i);
            ++samples_;
            if (samples_ == 1) {
                first_ = last_ = t;
                continue;
            }
            const double step = t - last_;
            if (!(step > 0.0) || !std::isfinite(step)) {
                ++non_increasing_;
                if (std::isfinite(t)) last_ = t;
                continue;
            }
            histogram_.add(step);
            ++steps_;
            const double d = step - step_mean_;
            step_mean_ += d / static_cast<double>(steps_);
            step_m2_ += d * (step - step_mean_);
            step_min_ = std::min(step_min_, step);
            if (step > step_max_) {
                step_max_ = step;
                step_max_at_ = last_;
            }
            last_ = t;
        }
    }

    void finish(FinishContext& ctx) override {
        const double nan = std::numeric_limits<double>::quiet_NaN();
        const bool any = steps_ > 0;
        const double median = histogram_.quantile(0.5);
        double threshold = nan, gap_total = 0.0, longest = 0.0, longest_at = nan;
        std::uint64_t gaps = 0;
        if (any) {
            const auto edge = histogram_.nearest_edge(gap_factor_ * median);
            threshold = edge.value;
            std::tie(gaps, gap_total) = histogram_.above(edge.first_bin);
            if (gaps > 0) {
                longest = step_max_;
                longest_at = step_max_at_;
            }
        }
        auto clamped = [&](double q) {
            return any ? std::clamp(histogram_.quantile(q), step_min_, step_max_) : nan;
        };
        const double duration = samples_ > 0 ? last_ - first_ : 0.0;
        const struct {
            const char* name;
            double value;
            const char* unit;
        } figures[] = {
            {"samples", static_cast<double>(samples_), ""},
            {"duration_s", duration, "s"},
            {"first_time_s", samples_ ? first_ : nan, "s"},
            {"last_time_s", samples_ ? last_ : nan, "s"},
            {"declared_rate_hz", declared_rate_, "Hz"},
            {"nominal_rate_hz", any ? 1.0 / median : nan, "Hz"},
            {"step_min_s", any ? step_min_ : nan, "s"},
            {"step_p1_s", clamped(0.01), "s"},
            {"step_median_s", clamped(0.5), "s"},
            {"step_p99_s", clamped(0.99), "s"},
            {"step_max_s", any ? step_max_ : nan, "s"},
            {"step_mean_s", any ? step_mean_ : nan, "s"},
            {"step_std_s", steps_ > 1 ? std::sqrt(step_m2_ / static_cast<double>(steps_ - 1)) : nan,
             "s"},
            {"gap_threshold_s", threshold, "s"},
            {"gap_count", static_cast<double>(gaps), ""},
            {"gap_total_s", gap_total, "s"},
            {"gap_longest_s", longest, "s"},
            {"gap_longest_at_s", longest_at, "s"},
            {"non_increasing_steps", static_cast<double>(non_increasing_), ""},
            {"nan_values", static_cast<double>(nan_values_), ""},
        };
        for (const auto& f : figures) ctx.report(f.name, f.value, f.unit);

        auto ms = [](double s) { return num(s * 1e3, 4) + " ms"; };
        ctx.print("stream '" + stream_ + "' (" + (irregular_ ? "irregular" : "uniform") +
                  "): " + std::to_string(samples_) + " samples over " + num(duration) + " s (t = " +
                  num(samples_ ? first_ : nan) + " .. " + num(samples_ ? last_ : nan) + " s)");
        if (any) {
            ctx.print("rate: nominal " + num(1.0 / median, 5) + " Hz (1 / median step), declared " +
                      num(declared_rate_, 5) + " Hz");
            ctx.print("step: min " + ms(step_min_) + ", p1 " + ms(clamped(0.01)) + ", median " +
                      ms(clamped(0.5)) + ", p99 " + ms(clamped(0.99)) + ", max " + ms(step_max_) +
                      " (percentiles within 0.1%)");
            std::string gap_line = "gaps (steps > " + num(gap_factor_, 3) +
                                   " x median = " + ms(threshold) + "): " + std::to_string(gaps);
            if (gaps > 0)
                gap_line += ", " + num(gap_total) + " s in total, longest " + num(longest, 4) +
                            " s at t = " + num(longest_at) + " s";
            ctx.print(gap_line);
        }
        if (non_increasing_ > 0)
            ctx.print("times that did not increase: " + std::to_string(non_increasing_) +
                      " (left out of the step statistics)");
        if (nan_values_ > 0) ctx.print("NaN samples: " + std::to_string(nan_values_));

        if (!write_json_) return;
        Json doc = {{"stream", stream_}, {"timing", irregular_ ? "irregular" : "uniform"}};
        set_number(doc, "gap_factor", gap_factor_);
        set_number(doc, "percentile_relative_precision", StepHistogram::relative_precision);
        for (const auto& f : figures) set_number(doc, f.name, f.value);
        json_.write(json_text(doc));
        ctx.publish(json_);
    }

private:
    SampleClock clock_;
    StepHistogram histogram_;
    double gap_factor_ = 3.0, declared_rate_ = 0.0;
    std::string stream_;
    bool irregular_ = false;
    std::uint64_t samples_ = 0, steps_ = 0, non_increasing_ = 0, nan_values_ = 0;
    double first_ = 0.0, last_ = 0.0;
    double step_mean_ = 0.0, step_m2_ = 0.0;
    double step_min_ = std::numeric_limits<double>::infinity(), step_max_ = 0.0;
    double step_max_at_ = 0.0;
    OutputFile json_;
    bool write_json_ = false;
};

} // namespace sensorflow::timing
