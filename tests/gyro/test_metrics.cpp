// The metrics sink on small synthetic recordings whose figures are known by hand: step
// responses of a first-order lag (rise tau ln 9, settling tau ln 100) and of a second-order
// system (overshoot exp(-pi zeta / sqrt(1 - zeta^2))), biases, drift and noise ratios; the windowed
// figures also against a direct two-pass computation over the whole arrays.
#include "gyro_test_support.hpp"

#include <sensorflow/json.hpp>

#include <doctest/doctest.h>

#include <charconv>
#include <cmath>
#include <fstream>
#include <numbers>
#include <random>

using namespace sensorflow::testing;
using sensorflow::Json;

namespace {

struct Signals {
    std::vector<double> truth, estimate, raw;
};

void write_csv(const std::filesystem::path& file, const Signals& s) {
    std::ofstream out(file);
    out << "truth,estimate,raw\n";
    char buf[32];
    auto num = [&](double v) {
        return std::string(buf, std::to_chars(buf, buf + sizeof buf, v).ptr);
    };
    for (std::size_t k = 0; k < s.truth.size(); ++k)
        out << num(s.truth[k]) << ',' << num(s.estimate[k]) << ',' << num(s.raw[k]) << '\n';
}

struct MetricsRun {
    GraphOutcome outcome;
    std::filesystem::path dir;
    double operator()(const std::string& name) const { return figure(outcome.result, "m", name); }
    std::string json() const {
        std::ifstream in(dir / "metrics.json");
        return std::string(std::istreambuf_iterator<char>(in), {});
    }
};

MetricsRun run_metrics(const Signals& s, double fs, const std::string& params,
                       std::size_t chunk_size = 0) {
    MetricsRun run;
    run.dir = temp_folder();
    write_csv(run.dir / "signals.csv", s);
    const std::string graph =
        "[graph]\nconnections = [\"src.estimate -> m.estimate\", \"src.truth -> m.truth\", "
        "\"src.raw -> m.raw\"]\n[blocks.src]\ntype = \"csv_source\"\npath = \"signals.csv\"\n"
        "columns = [\"truth\", \"estimate\", \"raw\"]\nunits = [\"deg/s\", \"deg/s\", \"deg/s\"]\n"
        "sample_rate_hz = " +
        std::to_string(fs) + "\n[blocks.m]\ntype = \"metrics\"\npath = \"metrics.json\"\n" +
        params + "\n";
    run.outcome = run_graph(graph, {}, chunk_size, false, run.dir);
    REQUIRE_MESSAGE((run.outcome.valid && run.outcome.error.empty()),
                    (run.outcome.error + run.outcome.diagnostics.format()));
    return run;
}

/// Piecewise-constant truth: `levels[i]` for `seconds[i]` at `fs`.
std::vector<double> piecewise(const std::vector<double>& levels, const std::vector<double>& seconds,
                              double fs) {
    std::vector<double> x;
    for (std::size_t i = 0; i < levels.size(); ++i)
        for (long k = 0; k < std::lround(seconds[i] * fs); ++k) x.push_back(levels[i]);
    return x;
}

// The windowed figures computed directly over whole arrays (two passes per window), as the
// metrics block defines them: runs of equal truth of at least min_static_s, complete windows of
// window_s from transient_s after each run's start to lead_s before its end; the rest of that
// span counts for the noise.
struct WindowFigures {
    std::size_t windows = 0;
    double noise_std_estimate = 0, noise_std_raw = 0, drift_rms_estimate = 0, drift_rms_raw = 0,
           max_abs_mean = 0;
};

WindowFigures direct(const Signals& s, double fs, double window_s, double transient_s,
                     double min_static_s, double lead_s = 0.0) {
    const auto ln = static_cast<std::size_t>(std::lround(lead_s * fs));
    const auto wn = static_cast<std::size_t>(std::lround(window_s * fs));
    const auto tn = static_cast<std::size_t>(std::lround(transient_s * fs));
    const auto mn = static_cast<std::size_t>(std::lround(min_static_s * fs));
    WindowFigures f;
    double ss_e = 0, ss_r = 0, dof = 0, means_e = 0, means_r = 0;
    // Sums of squared deviations of e and r from their means over [a, b); returns the means.
    auto deviations = [&](std::size_t a, std::size_t b, double& me, double& mr) {
        me = mr = 0;
        for (std::size_t k = a; k < b; ++k) {
            me += s.estimate[k] - s.truth[k];
            mr += s.raw[k] - s.truth[k];
        }
        me /= static_cast<double>(b - a);
        mr /= static_cast<double>(b - a);
        for (std::size_t k = a; k < b; ++k) {
            ss_e += std::pow(s.estimate[k] - s.truth[k] - me, 2);
            ss_r += std::pow(s.raw[k] - s.truth[k] - mr, 2);
        }
        dof += static_cast<double>(b - a - 1);
    };
    const std::size_t n = s.truth.size();
    for (std::size_t i = 0; i < n;) {
        std::size_t j = i;
        while (j < n && s.truth[j] == s.truth[i]) ++j;
        if (j - i >= mn && j - i > tn + ln) {
            const std::size_t end = j - ln;
            std::size_t a = i + tn;
            for (; a + wn <= end; a += wn) {
                double me, mr;
                deviations(a, a + wn, me, mr);
                means_e += me * me;
                means_r += mr * mr;
                f.max_abs_mean = std::max(f.max_abs_mean, std::abs(me));
                ++f.windows;
            }
            double me, mr;
            if (a + 2 <= end) deviations(a, end, me, mr);
        }
        i = j;
    }
    const double w = static_cast<double>(f.windows);
    f.noise_std_estimate = std::sqrt(ss_e / dof);
    f.noise_std_raw = std::sqrt(ss_r / dof);
    f.drift_rms_estimate = std::sqrt(means_e / w);
    f.drift_rms_raw = std::sqrt(means_r / w);
    return f;
}

} // namespace

TEST_CASE("metrics: step response of a first-order lag") {
    // 0 -> 10 at 100 s, 10 -> 0 at 200 s, followed by y = to + (from - to) exp(-(t - t_s)/tau).
    // Rise 10-90%: tau ln 9; settling into 1%: tau ln 100; no overshoot. Linear interpolation
    // between samples leaves an error of order dt^2 / (8 tau) = 2.5e-5 s; checked within a tenth
    // of a sample (without interpolation the error would reach a whole sample).
    const double fs = 100, tau = 0.5, dt = 1 / fs;
    Signals s;
    s.truth = piecewise({0, 10, 0}, {100, 100, 100}, fs);
    double from = 0, at = 0;
    for (std::size_t k = 0; k < s.truth.size(); ++k) {
        if (k && s.truth[k] != s.truth[k - 1]) {
            from = s.truth[k - 1];
            at = static_cast<double>(k) * dt;
        }
        const double t = static_cast<double>(k) * dt;
        s.estimate.push_back(s.truth[k] + (from - s.truth[k]) * std::exp(-(t - at) / tau));
    }
    s.raw = s.truth;
    const auto m = run_metrics(s, fs, "");
    CHECK(m("steps") == 2);
    CHECK(m("step1_time_s") == rel(100.0).epsilon(1e-12));
    CHECK(m("step2_time_s") == rel(200.0).epsilon(1e-12));
    CHECK(m("step1_size") == 10.0);
    CHECK(m("step2_size") == -10.0);
    for (const char* step : {"step1_", "step2_"}) {
        CAPTURE(step);
        const std::string p = step;
        CHECK(std::abs(m(p + "rise_time_s") - tau * std::log(9.0)) < dt / 10);
        CHECK(std::abs(m(p + "settling_time_s") - tau * std::log(100.0)) < dt / 10);
        CHECK(m(p + "overshoot_percent") == 0.0);
    }
    // The error is -+10 exp(-j dt / tau) after each step: sum of squares 2 * 100 / (1 -
    // e^(-2dt/tau)) (the geometric series), mean 0 by symmetry of the two steps.
    const double n = static_cast<double>(s.truth.size());
    CHECK(m("rms_error") ==
          rel(std::sqrt(200.0 / (1 - std::exp(-2 * dt / tau)) / n)).epsilon(1e-6));
    CHECK(std::abs(m("mean_error")) < 1e-12);
    // Around each step (step_error_s = 1 s: 100 samples before, all exact, and 100 from the step
    // on): RMS of 10 exp(-j dt / tau), j = 0..99, over 200 samples.
    const double r = std::exp(-2 * dt / tau);
    const double step_rms = std::sqrt(100.0 * (1 - std::pow(r, 100)) / (1 - r) / 200.0);
    CHECK(m("step1_rms_error") == rel(step_rms).epsilon(1e-9));
    CHECK(m("step2_rms_error") == rel(step_rms).epsilon(1e-9));
    CHECK(m.json().find("\"rms_error\": ") != std::string::npos);
    // One complete 60 s window in each 100 s segment after the 10 s transient; the lag is settled
    // there (10 exp(-20) = 2e-8).
    CHECK(m("static_windows") == 3);
    CHECK(m("max_abs_window_mean_error") < 1e-7);
    // The raw input is the truth itself: no drift, no noise.
    CHECK(m("drift_rms_raw") == 0.0);
    CHECK(m("noise_std_raw") == 0.0);
}

TEST_CASE("metrics: a sampled step answers instantly") {
    // The truth as estimate: every crossing is at the step's first sample.
    Signals s;
    s.truth = piecewise({0, 100}, {40, 40}, 100);
    s.estimate = s.truth;
    s.raw = s.truth;
    const auto m = run_metrics(s, 100, "");
    CHECK(m("steps") == 1);
    CHECK(m("step1_time_s") == rel(40.0));
    CHECK(m("step1_rise_time_s") == 0.0);
    CHECK(m("step1_settling_time_s") == 0.0);
    CHECK(m("step1_overshoot_percent") == 0.0);
    CHECK(m("rms_error") == 0.0);
}

TEST_CASE("metrics: overshoot and settling of a second-order response") {
    // zeta = 0.5, omega_n = 2 pi rad/s: overshoot 100 exp(-pi zeta / sqrt(1 - zeta^2)) = 16.3%.
    // Sampling at 100 Hz misses the peak by at most y'' (dt/2)^2 / 2 ~ 5e-5 of the step. Rise and
    // settling are found on a 10 us grid of the continuous response (it stays in the 1% band
    // after 1.6 s: 1.155 exp(-pi t) < 0.01); checked within a tenth of a sample.
    const double fs = 100, zeta = 0.5, wn = 2 * std::numbers::pi, wd = wn * std::sqrt(1 - 0.25);
    auto y = [&](double t) {
        return 1 - std::exp(-zeta * wn * t) *
                       (std::cos(wd * t) + zeta / std::sqrt(1 - zeta * zeta) * std::sin(wd * t));
    };
    Signals s;
    s.truth = piecewise({0, 1}, {60, 60}, fs);
    for (std::size_t k = 0; k < s.truth.size(); ++k) {
        const double t = static_cast<double>(k) / fs - 60;
        s.estimate.push_back(t < 0 ? 0.0 : y(t));
    }
    s.raw = s.truth;
    const auto m = run_metrics(s, fs, "step_window_s = 30.0");
    const double overshoot = 100 * std::exp(-std::numbers::pi * zeta / std::sqrt(1 - zeta * zeta));
    CHECK(m("step1_overshoot_percent") == rel(overshoot).epsilon(0.001));
    double t10 = -1, t90 = -1, last_out = 0;
    for (int i = 0; i < 1000000; ++i) {
        const double t = i * 1e-5, v = y(t);
        if (t10 < 0 && v >= 0.1) t10 = t;
        if (t90 < 0 && v >= 0.9) t90 = t;
        if (std::abs(v - 1) > 0.01) last_out = t;
    }
    CHECK(std::abs(m("step1_rise_time_s") - (t90 - t10)) < 0.1 / fs);
    CHECK(std::abs(m("step1_settling_time_s") - last_out) < 0.1 / fs);
    // A tighter band takes longer; a band the response never stays in within the window is NaN.
    const auto tight = run_metrics(s, fs, "step_window_s = 30.0\nsettling_band_percent = 0.1");
    CHECK(tight("step1_settling_time_s") > m("step1_settling_time_s") + 0.3);
    const auto short_window =
        run_metrics(s, fs, "step_window_s = 1.0\nsettling_band_percent = 0.1");
    CHECK(std::isnan(short_window("step1_settling_time_s")));
    const Json short_json = Json::parse(short_window.json());
    CHECK(short_json["step_responses"][0]["settling_time_s"].is_null());
    CHECK(short_json["step_responses"][0]["non_finite"]["settling_time_s"] == "nan");
}

TEST_CASE("metrics: a known bias, its windows and the drift removed") {
    // Truth 0 for 200 s at 10 Hz; the estimate is biased by 0.1 up to 100 s and 0.5 after, the
    // raw input by twice that. Windows of 10 s from t = 0: 10 of mean 0.1 and 10 of 0.5.
    const double fs = 10;
    Signals s;
    s.truth = piecewise({0}, {200}, fs);
    for (std::size_t k = 0; k < s.truth.size(); ++k) {
        const double bias = k < 1000 ? 0.1 : 0.5;
        s.estimate.push_back(bias);
        s.raw.push_back(2 * bias);
    }
    const auto m = run_metrics(s, fs, "window_s = 10.0\ntransient_s = 0.0");
    CHECK(m("mean_error") == rel(0.3).epsilon(1e-12));
    CHECK(m("rms_error") == rel(std::sqrt(0.13)).epsilon(1e-12));
    CHECK(m("mean_error_raw") == rel(0.6).epsilon(1e-12));
    CHECK(m("static_windows") == 20);
    CHECK(m("max_abs_window_mean_error") == rel(0.5).epsilon(1e-12));
    CHECK(m("drift_rms_estimate") == rel(std::sqrt(0.13)).epsilon(1e-12));
    CHECK(m("drift_rms_raw") == rel(2 * std::sqrt(0.13)).epsilon(1e-12));
    CHECK(m("drift_removed_percent") == rel(50.0).epsilon(1e-10));
    CHECK(m("steps") == 0);
    // The default 10 s transient drops the first window: 9 of 0.1 and 10 of 0.5 remain.
    const auto d = run_metrics(s, fs, "window_s = 10.0");
    CHECK(d("static_windows") == 19);
    CHECK(d("drift_rms_estimate") == rel(std::sqrt((9 * 0.01 + 10 * 0.25) / 19.0)));
}

TEST_CASE("metrics: noise attenuation over static segments") {
    // Truth 0 then 5, 120 s each at 50 Hz; white noise n from a fixed generator.
    const double fs = 50;
    Signals s;
    s.truth = piecewise({0, 5}, {120, 120}, fs);
    std::mt19937_64 rng(42);
    std::normal_distribution<double> normal;
    std::vector<double> noise;
    for (std::size_t k = 0; k < s.truth.size(); ++k) noise.push_back(normal(rng));
    // Estimate noise a tenth of the raw one, plus a bias the window means take away: exactly
    // 20 dB whatever the windows.
    for (std::size_t k = 0; k < s.truth.size(); ++k) {
        s.raw.push_back(s.truth[k] + noise[k]);
        s.estimate.push_back(s.truth[k] + 0.1 * noise[k] + 0.3);
    }
    const auto exact = run_metrics(s, fs, "window_s = 20.0");
    CHECK(exact("noise_attenuation_db") == rel(20.0).epsilon(1e-9));
    CHECK(exact("noise_std_raw") == rel(1.0).epsilon(0.05)); // n = 10,000: se 0.7%

    // A drifting raw input, a slowly varying estimate error and a transient of 50 in the first
    // 3 s after each change (outside the windows, which start 5 s after): figures as computed
    // directly; the transient, were it counted, would make the estimate's noise std ~10.
    for (std::size_t k = 0; k < s.truth.size(); ++k) {
        const double t = static_cast<double>(k) / fs;
        const double since_change = std::fmod(t, 120.0);
        s.raw[k] = s.truth[k] + noise[k] + 0.002 * t;
        s.estimate[k] = s.truth[k] + 0.1 * noise[k] +
                        0.05 * std::sin(2 * std::numbers::pi * t / 100) +
                        (since_change < 3 ? 50.0 : 0.0);
    }
    const std::string params = "window_s = 20.0\ntransient_s = 5.0\nmin_static_s = 30.0";
    const auto m = run_metrics(s, fs, params);
    const WindowFigures f = direct(s, fs, 20, 5, 30);
    CHECK(f.windows == 10); // (120 - 5) / 20 = 5 complete windows per segment
    CHECK(m("static_windows") == 10);
    CHECK(m("noise_std_estimate") == rel(f.noise_std_estimate).epsilon(1e-10));
    CHECK(m("noise_std_raw") == rel(f.noise_std_raw).epsilon(1e-10));
    CHECK(m("noise_attenuation_db") ==
          rel(20 * std::log10(f.noise_std_raw / f.noise_std_estimate)).epsilon(1e-9));
    CHECK(m("drift_rms_estimate") == rel(f.drift_rms_estimate).epsilon(1e-10));
    CHECK(m("drift_rms_raw") == rel(f.drift_rms_raw).epsilon(1e-10));
    CHECK(m("max_abs_window_mean_error") == rel(f.max_abs_mean).epsilon(1e-10));
    CHECK(m("noise_std_estimate") < 0.2);
    // Windows longer than the segments: the noise is the deviation from each segment's mean
    // (after its transient), and there is no complete window for the slow part.
    const auto whole = run_metrics(s, fs, "window_s = 1000.0\ntransient_s = 5.0");
    const WindowFigures g = direct(s, fs, 1000, 5, 30);
    CHECK(whole("static_windows") == 0);
    CHECK(std::isnan(whole("drift_rms_estimate")));
    CHECK(whole("noise_std_estimate") == rel(g.noise_std_estimate).epsilon(1e-10));
    CHECK(whole("noise_std_raw") == rel(g.noise_std_raw).epsilon(1e-10));
    CHECK(whole("noise_std_raw") > m("noise_std_raw")); // the raw drift is no longer removed
    // Streaming: identical figures for any chunk size.
    for (std::size_t chunk : {1, 7, 4096}) {
        CAPTURE(chunk);
        const auto c = run_metrics(s, fs, params, chunk);
        for (const auto& r : m.outcome.result.reports)
            if (r.block == "m")
                for (const auto& fig : r.figures) {
                    CAPTURE(fig.name);
                    const double v = c(fig.name);
                    CHECK(((std::isnan(v) && std::isnan(fig.value)) || v == fig.value));
                }
    }
}

TEST_CASE("metrics: lead_s leaves out what a two-sided estimate anticipates") {
    // 0, 5, 0 for 100 s each at 50 Hz. The estimate: the truth, a tenth of the raw noise, and a
    // smoother's anticipation: 2 s before each change it moves halfway to the next level.
    const double fs = 50;
    Signals s;
    s.truth = piecewise({0, 5, 0}, {100, 100, 100}, fs);
    std::mt19937_64 rng(7);
    std::normal_distribution<double> normal;
    const std::size_t n = s.truth.size(), ahead = 100;
    for (std::size_t k = 0; k < n; ++k) {
        const double noise = normal(rng);
        double e = s.truth[k] + 0.1 * noise;
        const std::size_t next = std::min(n - 1, k + ahead);
        if (s.truth[next] != s.truth[k]) e += 0.5 * (s.truth[next] - s.truth[k]);
        s.estimate.push_back(e);
        s.raw.push_back(s.truth[k] + noise);
    }
    const std::string common = "window_s = 20.0\ntransient_s = 5.0\nmin_static_s = 30.0\n";
    const auto without = run_metrics(s, fs, common);
    const auto with = run_metrics(s, fs, common + "lead_s = 3.0");
    const WindowFigures f = direct(s, fs, 20, 5, 30, 3);
    CHECK(without("noise_std_estimate") > 0.25); // the anticipation counted as noise
    CHECK(with("static_windows") == f.windows);
    CHECK(f.windows == 12); // (100 - 5 - 3) / 20 = 4 per segment
    CHECK(with("noise_std_estimate") == rel(f.noise_std_estimate).epsilon(1e-10));
    CHECK(with("noise_std_raw") == rel(f.noise_std_raw).epsilon(1e-10));
    CHECK(with("drift_rms_estimate") == rel(f.drift_rms_estimate).epsilon(1e-10));
    CHECK(with("noise_std_estimate") < 0.11);
    CHECK(with("noise_attenuation_db") == rel(20.0).epsilon(0.01));
    // The step's RMS error counts the anticipation: 2 s at 2.5 within 3 s before and after.
    const auto wide = run_metrics(s, fs, common + "lead_s = 3.0\nstep_error_s = 3.0");
    CHECK(wide("step1_rms_error") == rel(2.5 * std::sqrt(2.0 / 6.0)).epsilon(0.01));
    // Streaming: the same figures for any chunk size.
    for (std::size_t chunk : {1, 7}) {
        CAPTURE(chunk);
        const auto c = run_metrics(s, fs, common + "lead_s = 3.0", chunk);
        CHECK(c("noise_std_estimate") == with("noise_std_estimate"));
        CHECK(c("step2_rms_error") == with("step2_rms_error"));
    }
}

TEST_CASE("metrics: short segments are neither static nor steps") {
    // 0 for 60 s, 1 for 10 s (shorter than min_static_s = 30), 0 for 60 s; the estimate is off
    // by 0.2 in the short segment only. Its windows are dropped and neither jump is a step.
    const double fs = 10;
    Signals s;
    s.truth = piecewise({0, 1, 0}, {60, 10, 60}, fs);
    for (std::size_t k = 0; k < s.truth.size(); ++k)
        s.estimate.push_back(s.truth[k] + (s.truth[k] == 1 ? 0.2 : 0.0));
    s.raw = s.estimate;
    const auto m = run_metrics(s, fs, "window_s = 10.0\ntransient_s = 0.0");
    CHECK(m("static_windows") == 12);
    CHECK(m("max_abs_window_mean_error") == 0.0);
    CHECK(m("steps") == 0);
    // A level held 40 s (static, but shorter than the 60 s step window) is followed until the
    // truth moves again.
    Signals held;
    held.truth = piecewise({0, 1, 0}, {60, 40, 60}, fs);
    held.estimate = held.truth;
    held.raw = held.truth;
    const auto h = run_metrics(held, fs, "");
    CHECK(h("steps") == 2);
    const Json held_json = Json::parse(h.json());
    CHECK(held_json["step_responses"][0]["followed_s"] == 40.0);
    CHECK(h("step2_time_s") == rel(100.0));
}

TEST_CASE("metrics: outputs, missing estimates, bad truth") {
    const double fs = 10;
    Signals s;
    s.truth = piecewise({0, 2}, {60, 60}, fs);
    s.estimate = s.truth;
    s.raw = s.truth;
    for (std::size_t k = 0; k < s.truth.size(); ++k) s.estimate[k] += 0.25;
    s.estimate[700] = std::nan("");
    const auto m = run_metrics(s, fs, "max_steps = 0");
    CHECK(m("missing_estimate") == 1);
    CHECK(m("mean_error") == rel(0.25).epsilon(1e-12));
    CHECK(m("steps") == 1);
    CHECK(std::isnan(m("step1_time_s"))); // counted, not listed
    const std::string json = m.json();
    for (const char* key :
         {"\"estimate\": \"estimate\"", "\"truth\": \"truth\"", "\"unit\": \"deg/s\"",
          "\"rms_error\": 0.25", "\"steps\": 1", "\"step_responses\": []"})
        CHECK_MESSAGE(json.find(key) != std::string::npos, key);
    bool printed = false;
    for (const auto& r : m.outcome.result.reports)
        for (const auto& line : r.lines)
            printed = printed || line.find("rms error 0.25") != std::string::npos;
    CHECK(printed);

    s.truth[300] = std::nan("");
    const auto dir = temp_folder();
    write_csv(dir / "signals.csv", s);
    const auto bad = run_graph(
        "[graph]\nconnections = [\"src.estimate -> m.estimate\", \"src.truth -> m.truth\"]\n"
        "[blocks.src]\ntype = \"csv_source\"\npath = \"signals.csv\"\ncolumns = [\"truth\", "
        "\"estimate\"]\nsample_rate_hz = 10.0\n[blocks.m]\ntype = \"metrics\"\npath = \"m.json\"\n",
        {}, 0, false, dir);
    CHECK(bad.error.find("truth is not a finite number at sample 300") != std::string::npos);
    CHECK_FALSE(std::filesystem::exists(dir / "m.json"));
}
