// `metrics`: how well an estimate follows a known truth, in streaming, constant memory.
//
// The error is e = estimate - truth (and r = raw - truth for the optional uncorrected input).
// Overall figures use every sample. The windowed figures look only at the static parts of the
// truth, because a step's transient says nothing about bias or noise and is judged separately:
//
//   static segment  a run of samples where the truth stays within static_tolerance of its first
//                   value, lasting at least min_static_s (known once it has lasted that long, so
//                   a segment's windows wait in a pending total until then)
//   windows         consecutive windows of window_s in each static segment, from transient_s
//                   after its start (the estimate's start-up or its answer to the step that
//                   began the segment) to lead_s before its end (a two-sided estimate, such as
//                   a smoother, answers a change before it happens); only complete windows count
//   slow part       each window's mean error: residual bias and drift
//   fast part       deviations from each window's mean, pooled over windows and the last,
//                   incomplete window of each segment: noise (with window_s longer than the
//                   segments, deviations from each segment's mean)
//   step            a jump of the truth from one static segment to the next, followed for
//                   step_window_s (or until the truth moves again) by a StepResponse; its RMS
//                   error over step_error_s on both sides of the jump is the step's cost with
//                   any anticipation counted
//
// Memory: one window's moments, one segment's pending totals, one step being followed, the
// figures of at most max_steps steps, and the last lead_s and step_error_s of errors (two rings
// sized by those parameters): nothing grows with the recording.
#pragma once

#include "ring.hpp"
#include "step_response.hpp"
#include "window_statistics.hpp"

#include <sensorflow/json.hpp>
#include <sensorflow/sdk.hpp>

#include <cmath>
#include <cstdint>
#include <limits>
#include <optional>
#include <string>
#include <vector>

namespace sensorflow::gyro {

class MetricsSink final : public Block {
public:
    static BlockSpec spec() {
        return BlockSpec(
                   "metrics",
                   "Error figures of an estimate against the truth: RMS and mean error, windowed "
                   "bias, drift removed and noise attenuation against the raw input, step "
                   "responses.\n\n"
                   "e = estimate - truth, r = raw - truth. rms_error, mean_error: over all "
                   "samples. Windowed figures use the static parts of the truth only (truth "
                   "within static_tolerance of a level for at least min_static_s), in consecutive "
                   "complete windows of window_s from transient_s after each change to lead_s "
                   "before the next one (or the end): "
                   "max_abs_window_mean_error = largest |window mean of e|; drift_rms_* = RMS of "
                   "the window means of e (estimate) and r (raw); drift_removed_percent = 100 (1 - "
                   "drift_rms_estimate / drift_rms_raw); noise_std_* = pooled std of the "
                   "deviations from each window's mean (the last, incomplete window of a segment "
                   "included); noise_attenuation_db = 20 log10("
                   "noise_std_raw / noise_std_estimate). Each jump of the truth between two "
                   "static segments is a step, followed for step_window_s: 10-90% rise time "
                   "(linear interpolation between samples), settling time into +-"
                   "settling_band_percent of the step around the new truth, overshoot beyond the "
                   "new truth in % of the step; the RMS error over step_error_s before and after "
                   "the jump. Printed, reported (batch summary columns) and "
                   "written as JSON. Streaming; memory does not depend on the length.")
            .on_missing(MissingPolicy::skip,
                        "a missing estimate or raw sample is left out of every figure and "
                        "counted (missing_estimate); the truth has no gaps (a missing truth "
                        "sample is an error naming it)")
            .input("estimate", "the corrected signal")
            .input("truth", "the true signal")
            .optional_input("raw", "the uncorrected measurement (drift removed, attenuation)")
            .uniform_rate_only()
            .param(ParamSpec::output_file("path", "JSON file to write the figures to"))
            .param(ParamSpec::real("window_s", "window of the bias, drift and noise figures")
                       .in_unit("s")
                       .default_to(60.0)
                       .above(0))
            .param(ParamSpec::real("min_static_s", "shortest run of constant truth counted as "
                                                   "static")
                       .in_unit("s")
                       .default_to(30.0)
                       .above(0))
            .param(ParamSpec::real("transient_s", "left out of the windows at the start of each "
                                                  "static segment")
                       .in_unit("s")
                       .default_to(10.0)
                       .at_least(0))
            .param(ParamSpec::real("lead_s", "left out of the windows before each change of the "
                                             "truth and before the end (for estimates that "
                                             "anticipate a change: smoothers)")
                       .in_unit("s")
                       .default_to(0.0)
                       .at_least(0))
            .param(ParamSpec::real("static_tolerance", "largest change of a constant truth "
                                                       "(truth unit)")
                       .default_to(0.0)
                       .at_least(0))
            .param(ParamSpec::real("step_window_s", "how long each step's response is followed")
                       .in_unit("s")
                       .default_to(60.0)
                       .above(0))
            .param(ParamSpec::real("step_error_s", "RMS error of a step over this long before "
                                                   "and after it")
                       .in_unit("s")
                       .default_to(1.0)
                       .above(0))
            .param(ParamSpec::real("settling_band_percent", "settling band, % of the step size")
                       .in_unit("%")
                       .default_to(1.0)
                       .above(0)
                       .below(100))
            .param(ParamSpec::integer("max_steps", "steps whose figures are kept and reported")
                       .default_to(10)
                       .at_least(0));
    }

    void start(StartContext& ctx) override {
        const Parameters& p = ctx.params();
        name_ = ctx.instance_name();
        has_raw_ = ctx.input_connected(raw_port);
        const StreamInfo& estimate = ctx.input(estimate_port);
        const StreamInfo& truth = ctx.input(truth_port);
        check_unit(p, "estimate", estimate, truth);
        if (has_raw_) check_unit(p, "raw", ctx.input(raw_port), truth);
        unit_ = truth.unit.empty() ? estimate.unit : truth.unit;
        names_[estimate_port] = estimate.name;
        names_[truth_port] = truth.name;
        if (has_raw_) names_[raw_port] = ctx.input(raw_port).name;
        fs_ = truth.sample_rate_hz;
        t0_ = truth.start_time_s;

        window_s_ = p.real("window_s");
        window_n_ = samples_in(p, "window_s");
        if (window_n_ < 2)
            p.fail("window_s",
                   "holds " + std::to_string(window_n_) + " sample(s) at " +
                       detail::format_real(fs_) + " Hz; a window needs at least 2",
                   "give a window of at least " + detail::format_real(2 / fs_) + " s");
        min_static_n_ = std::max<std::uint64_t>(1, samples_in(p, "min_static_s"));
        transient_n_ = samples_in(p, "transient_s");
        lead_.reset(samples_in(p, "lead_s"));
        recent_squares_.reset(std::max<std::uint64_t>(1, samples_in(p, "step_error_s")));
        step_window_n_ = std::max<std::uint64_t>(1, samples_in(p, "step_window_s"));
        tolerance_ = p.real("static_tolerance");
        band_ = p.real("settling_band_percent") / 100.0;
        max_steps_ = static_cast<std::size_t>(p.integer("max_steps"));
        min_static_s_ = p.real("min_static_s");
        transient_s_ = p.real("transient_s");
        lead_s_ = p.real("lead_s");
        step_error_s_ = p.real("step_error_s");

        if (p.has("path")) {
            json_.reset(p.string("path"));
            OutputFile::check_writable(json_.target(), p.where("path"));
            write_json_ = true;
        }
    }

    void process(ProcessContext& ctx) override {
        const auto estimate = ctx.in(estimate_port), truth = ctx.in(truth_port);
        const auto raw = has_raw_ ? ctx.in(raw_port) : std::span<const double>();
        const std::uint64_t first = ctx.in_position(truth_port);
        for (std::size_t i = 0; i < truth.size(); ++i)
            add(first + i, estimate[i], truth[i], has_raw_ ? raw[i] : nan);
    }

    void finish(FinishContext& ctx) override {
        end_segment();
        report_figures(ctx);
        print_lines(ctx);
        if (!write_json_) return;
        write_json();
        ctx.publish(json_);
    }

private:
    static constexpr std::size_t estimate_port = 0, truth_port = 1, raw_port = 2;
    static constexpr double nan = std::numeric_limits<double>::quiet_NaN();

    struct Window {
        Moments estimate, raw;
        std::uint64_t samples = 0;
    };
    struct Totals {
        WindowTotals estimate, raw;
        void merge(const Totals& o) {
            estimate.merge(o.estimate);
            raw.merge(o.raw);
        }
    };

    static void check_unit(const Parameters& p, const char* port, const StreamInfo& in,
                           const StreamInfo& truth) {
        if (!in.unit.empty() && !truth.unit.empty() && in.unit != truth.unit)
            throw ConfigError(std::string(port) + " is in '" + in.unit + "' but truth in '" +
                                  truth.unit + "': their difference means nothing",
                              p.block_location(), "connect streams of the same unit");
    }

    std::uint64_t samples_in(const Parameters& p, const char* name) const {
        return static_cast<std::uint64_t>(std::llround(p.real(name) * fs_));
    }

    double time_of(std::uint64_t k) const { return t0_ + static_cast<double>(k) / fs_; }

    void add(std::uint64_t k, double estimate, double truth, double raw) {
        if (!std::isfinite(truth))
            throw DataError("truth is not a finite number at sample " + std::to_string(k) +
                            " (t = " + detail::format_real(time_of(k)) + " s)");
        const double e = estimate - truth, r = raw - truth;
        overall_.estimate.add(e);
        if (has_raw_) overall_.raw.add(r);
        if (std::isnan(e)) ++missing_;
        ++samples_;

        if (!started_ || std::abs(truth - level_) > tolerance_) new_segment(k, truth);
        if (!segment_static_ && k - segment_start_ + 1 >= min_static_n_) {
            segment_static_ = true;
            totals_.merge(pending_);
            pending_ = {};
        }
        if (step_) {
            if (step_->samples() < step_window_n_) step_->add(estimate);
            if (step_error_.after < recent_squares_.capacity()) {
                ++step_error_.after;
                if (!std::isnan(e)) {
                    step_error_.sum += e * e;
                    ++step_error_.count;
                }
            }
            if (segment_static_ && step_->samples() >= step_window_n_) record_step();
        }
        recent_squares_.push(e * e);
        if (k - segment_start_ >= transient_n_) {
            // Held back lead_s: a sample counts only once the truth has stayed put that long.
            if (const auto oldest = lead_.push({e, r}))
                add_to_window(oldest->first, oldest->second);
        }
        previous_truth_ = truth;
    }

    void add_to_window(double e, double r) {
        window_.estimate.add(e);
        window_.raw.add(r);
        if (++window_.samples == window_n_) {
            Totals& into = segment_static_ ? totals_ : pending_;
            into.estimate.add_window(window_.estimate);
            into.raw.add_window(window_.raw);
            window_ = {};
        }
    }

    void new_segment(std::uint64_t k, double truth) {
        const bool after_static = started_ && segment_static_;
        started_ = true;
        end_segment();
        if (after_static) {
            step_.emplace(time_of(k), previous_truth_, truth, 1.0 / fs_, band_);
            step_error_ = {};
            recent_squares_.for_each([&](double square) {
                if (std::isnan(square)) return;
                step_error_.sum += square;
                ++step_error_.count;
            });
        }
        segment_start_ = k;
        level_ = truth;
        segment_static_ = false;
    }

    // A step is kept only when the level it reached was static; windows of a segment too short
    // to be static are dropped with it.
    void end_segment() {
        lead_.clear();
        if (segment_static_) {
            totals_.estimate.add_deviations(window_.estimate);
            totals_.raw.add_deviations(window_.raw);
        }
        if (step_ && segment_static_) record_step();
        step_.reset();
        pending_ = {};
        window_ = {};
    }

    void record_step() {
        ++steps_found_;
        if (steps_.size() < max_steps_) {
            StepFigures f = step_->result();
            f.rms_error = step_error_.count
                              ? std::sqrt(step_error_.sum / static_cast<double>(step_error_.count))
                              : nan;
            steps_.push_back(f);
        }
        step_.reset();
    }

    std::vector<Figure> figures() const {
        std::vector<Figure> f;
        const std::string u = unit_;
        f.push_back({"samples", static_cast<double>(samples_), ""});
        f.push_back({"missing_estimate", static_cast<double>(missing_), ""});
        f.push_back({"rms_error", overall_.estimate.rms(), u});
        f.push_back({"mean_error", overall_.estimate.mean_or_nan(), u});
        if (has_raw_) {
            f.push_back({"rms_error_raw", overall_.raw.rms(), u});
            f.push_back({"mean_error_raw", overall_.raw.mean_or_nan(), u});
        }
        f.push_back({"static_windows", static_cast<double>(totals_.estimate.windows), ""});
        f.push_back({"max_abs_window_mean_error", totals_.estimate.largest_abs_mean(), u});
        f.push_back({"drift_rms_estimate", totals_.estimate.rms_of_means(), u});
        if (has_raw_) {
            f.push_back({"drift_rms_raw", totals_.raw.rms_of_means(), u});
            f.push_back(
                {"drift_removed_percent",
                 100.0 * (1.0 - totals_.estimate.rms_of_means() / totals_.raw.rms_of_means()),
                 "%"});
        }
        f.push_back({"noise_std_estimate", totals_.estimate.pooled_std(), u});
        if (has_raw_) {
            f.push_back({"noise_std_raw", totals_.raw.pooled_std(), u});
            f.push_back(
                {"noise_attenuation_db",
                 20.0 * std::log10(totals_.raw.pooled_std() / totals_.estimate.pooled_std()),
                 "dB"});
        }
        f.push_back({"steps", static_cast<double>(steps_found_), ""});
        for (std::size_t i = 0; i < steps_.size(); ++i) {
            const std::string s = "step" + std::to_string(i + 1) + "_";
            const StepFigures& st = steps_[i];
            f.push_back({s + "time_s", st.time_s, "s"});
            f.push_back({s + "size", st.to - st.from, u});
            f.push_back({s + "rise_time_s", st.rise_time_s, "s"});
            f.push_back({s + "settling_time_s", st.settling_time_s, "s"});
            f.push_back({s + "overshoot_percent", st.overshoot_percent, "%"});
            f.push_back({s + "rms_error", st.rms_error, u});
        }
        return f;
    }

    void report_figures(FinishContext& ctx) const {
        for (const Figure& f : figures()) ctx.report(f.name, f.value, f.unit);
    }

    static std::string num(double v) { return detail::format_real(v); }

    void print_lines(FinishContext& ctx) const {
        const std::string u = unit_.empty() ? "" : " " + unit_;
        const std::string w = num(window_s_) + " s";
        ctx.print(name_ + ": rms error " + num(overall_.estimate.rms()) + u + ", mean error " +
                  num(overall_.estimate.mean_or_nan()) + u + ", largest " + w + " window mean " +
                  num(totals_.estimate.largest_abs_mean()) + u + " (" +
                  std::to_string(totals_.estimate.windows) + " static windows)");
        if (has_raw_) {
            ctx.print(
                name_ + ": drift (RMS of " + w + " means) raw " + num(totals_.raw.rms_of_means()) +
                u + ", estimate " + num(totals_.estimate.rms_of_means()) + u + ": " +
                num(100.0 * (1.0 - totals_.estimate.rms_of_means() / totals_.raw.rms_of_means())) +
                "% removed");
            ctx.print(
                name_ + ": noise (std about " + w + " window means) raw " +
                num(totals_.raw.pooled_std()) + u + ", estimate " +
                num(totals_.estimate.pooled_std()) + u + ": attenuation " +
                num(20.0 * std::log10(totals_.raw.pooled_std() / totals_.estimate.pooled_std())) +
                " dB");
        } else {
            ctx.print(name_ + ": noise (std about " + w + " window means) " +
                      num(totals_.estimate.pooled_std()) + u);
        }
        for (std::size_t i = 0; i < steps_.size(); ++i) {
            const StepFigures& s = steps_[i];
            ctx.print(name_ + ": step " + std::to_string(i + 1) + " at " + num(s.time_s) + " s (" +
                      num(s.from) + " -> " + num(s.to) + u + "): rise " + num(s.rise_time_s) +
                      " s, settling " +
                      (std::isnan(s.settling_time_s) ? "not within " + num(s.followed_s) + " s"
                                                     : num(s.settling_time_s) + " s") +
                      ", overshoot " + num(s.overshoot_percent) + "%, rms error " +
                      num(s.rms_error) + u + " within " + num(step_error_s_) + " s of it");
        }
        if (steps_found_ > steps_.size())
            ctx.print(name_ + ": " + std::to_string(steps_found_ - steps_.size()) +
                      " more step(s) not listed (max_steps)");
    }

    void write_json() {
        Json doc = {{"estimate", names_[estimate_port]},
                    {"truth", names_[truth_port]},
                    {"raw", has_raw_ ? Json(names_[raw_port]) : Json(nullptr)},
                    {"unit", unit_}};
        const std::pair<const char*, double> settings[] = {{"sample_rate_hz", fs_},
                                                           {"window_s", window_s_},
                                                           {"min_static_s", min_static_s_},
                                                           {"transient_s", transient_s_},
                                                           {"lead_s", lead_s_},
                                                           {"step_error_s", step_error_s_},
                                                           {"static_tolerance", tolerance_}};
        for (const auto& [key, value] : settings) set_number(doc, key, value);
        for (const Figure& f : figures()) {
            if (f.name.rfind("step", 0) == 0 && f.name != "steps") continue;
            set_number(doc, f.name, f.value);
        }
        Json steps = Json::array();
        for (const StepFigures& s : steps_) {
            Json step = Json::object();
            const std::pair<const char*, double> items[] = {
                {"time_s", s.time_s},
                {"from", s.from},
                {"to", s.to},
                {"rise_time_s", s.rise_time_s},
                {"settling_time_s", s.settling_time_s},
                {"overshoot_percent", s.overshoot_percent},
                {"rms_error", s.rms_error},
                {"followed_s", s.followed_s}};
            for (const auto& [key, value] : items) set_number(step, key, value);
            steps.push_back(std::move(step));
        }
        doc["step_responses"] = std::move(steps);
        json_.write(json_text(doc));
    }

    std::string name_, unit_, names_[3];
    bool has_raw_ = false, write_json_ = false;
    double fs_ = 1.0, t0_ = 0.0, window_s_ = 60.0, min_static_s_ = 30.0, transient_s_ = 10.0;
    double lead_s_ = 0.0, step_error_s_ = 1.0;
    std::uint64_t window_n_ = 2, min_static_n_ = 1, transient_n_ = 0, step_window_n_ = 1;
    double tolerance_ = 0.0, band_ = 0.01;
    std::size_t max_steps_ = 10;

    std::uint64_t samples_ = 0, missing_ = 0, steps_found_ = 0;
    struct {
        Moments estimate, raw;
    } overall_;
    std::uint64_t segment_start_ = 0;
    double level_ = 0.0, previous_truth_ = 0.0;
    bool started_ = false, segment_static_ = false;
    Window window_;
    Totals totals_, pending_;
    std::optional<StepResponse> step_;
    struct {
        double sum = 0.0;
        std::uint64_t count = 0;           ///< finite errors summed
        std::size_t after = 0;             ///< samples from the step on, seen so far
    } step_error_;                         ///< over step_error_s around the step
    Ring<std::pair<double, double>> lead_; ///< (e, r) held back lead_s
    Ring<double> recent_squares_;          ///< e^2 over the last step_error_s
    std::vector<StepFigures> steps_;
    OutputFile json_;
};

} // namespace sensorflow::gyro
