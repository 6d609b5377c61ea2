// The declared policies of the blocks that are not prefilters, one family at a time: stateless
// blocks propagate, corrections bridge a missing temperature for a while, estimators only
// predict and say so, sinks leave missing samples out and count them.
#include "missing_data_support.hpp"

#include <doctest/doctest.h>

#include <cmath>
#include <fstream>
#include <random>

using namespace sensorflow;
using namespace sensorflow::testing;

namespace {

std::string source_block() {
    return "[blocks.src]\ntype = \"csv_source\"\npath = \"data.csv\"\ncolumns = [\"x\", \"y\", "
           "\"temp\"]\nunits = [\"deg/s\", \"deg/s\", \"degC\"]\nsample_rate_hz = 100.0\n";
}

std::filesystem::path recording(const GappedSignal& s, const std::vector<double>& temperature) {
    const auto dir = temp_folder();
    write_columns(dir / "data.csv", {"x", "y", "temp"}, {s.gapped, s.clean, temperature});
    return dir;
}

std::vector<double> constant_temperature(std::size_t n) {
    return std::vector<double>(n, 30.0);
}

} // namespace

TEST_CASE("stateless blocks propagate: missing exactly where an input is") {
    const GappedSignal s = gapped_signal();
    const auto dir = recording(s, constant_temperature(s.clean.size()));
    const char* blocks[][2] = {
        {"gain", "k = 3.0"},
        {"offset", "c = 1.5"},
        {"polynomial", "coefficients = [1.0, 2.0, 0.5]"},
        {"scale_offset", "scale = 2.0\noffset = 1.0"},
        {"clip", "min = -0.5\nmax = 0.5"},
        {"unit_convert", "to = \"rad/s\""},
        {"mask", "intervals_s = [[40.0, 41.0]]"},
    };
    for (const auto& [type, params] : blocks) {
        CAPTURE(type);
        const std::string graph =
            "[graph]\nconnections = [\"src.x -> b.in\", \"b.out -> out.b\"]\n" + source_block() +
            "[blocks.b]\ntype = \"" + type + "\"\n" + params +
            "\n[blocks.out]\ntype = \"csv_sink\"\npath = \"o.csv\"\n"
            "columns = [\"b\"]\n";
        const auto o = run_graph(graph, {}, 0, false, dir);
        REQUIRE_MESSAGE((o.valid && o.error.empty()), (o.error + o.diagnostics.format()));
        const auto y = read_column(dir / "o.csv", "b");
        auto expected = s.gapped;
        if (std::string(type) == "mask")
            for (std::size_t i = 4000; i < 4100; ++i) expected[i] = std::nan("");
        CHECK(missing_positions(y) == missing_positions(expected));
    }
    // Two inputs: missing where either is; clip's flag output too.
    auto other = s.clean;
    other[4321] = std::nan("");
    write_columns(dir / "data.csv", {"x", "y", "temp"}, {s.gapped, other, s.clean});
    const auto o = run_graph("[graph]\nconnections = [\"src.x -> d.a\", \"src.y -> d.b\", "
                             "\"d -> c\", \"c.out -> out.v\", \"c.saturated -> out.f\"]\n" +
                                 source_block() +
                                 "[blocks.d]\ntype = \"subtract\"\n[blocks.c]\ntype = "
                                 "\"clip\"\nmax = 0.01\n[blocks.out]\ntype = \"csv_sink\"\n"
                                 "path = \"o.csv\"\ncolumns = [\"v\", \"f\"]\n",
                             {}, 0, false, dir);
    REQUIRE_MESSAGE(o.error.empty(), o.error);
    auto expected = missing_positions(s.gapped);
    expected.insert(std::lower_bound(expected.begin(), expected.end(), 4321u), 4321u);
    CHECK(missing_positions(read_column(dir / "o.csv", "v")) == expected);
    CHECK(missing_positions(read_column(dir / "o.csv", "f")) == expected);
    CHECK(figure(o.result, "d", "b.missing_samples") == 1);
    CHECK(figure(o.result, "d", "a.missing_samples") == 110);
}

TEST_CASE("temperature_correction: a short temperature dropout is bridged, a long one is not") {
    const GappedSignal s = gapped_signal();
    std::vector<double> temperature(s.clean.size());
    for (std::size_t i = 0; i < temperature.size(); ++i)
        temperature[i] = 25.0 + 0.001 * static_cast<double>(i);
    auto dropped = temperature;
    for (std::size_t i = 2000; i < 2050; ++i) dropped[i] = std::nan(""); // 0.5 s: bridged
    for (std::size_t i = 4000; i < 4300; ++i) dropped[i] = std::nan(""); // 3 s: 1 s bridged
    const auto dir = temp_folder();
    write_columns(dir / "data.csv", {"x", "y", "temp"}, {s.clean, s.clean, dropped});
    const std::string graph = "[graph]\nconnections = [\"src.y -> tc.in\", \"src.temp -> "
                              "tc.temperature\", \"tc -> out.c\"]\n" +
                              source_block() +
                              "[blocks.tc]\ntype = \"temperature_correction\"\nt_ref_degc = "
                              "25.0\noffset = [0.1, 0.02]\n[blocks.out]\ntype = \"csv_sink\"\n"
                              "path = \"o.csv\"\ncolumns = [\"c\"]\n";
    const auto o = run_graph(graph, {}, 0, false, dir);
    REQUIRE_MESSAGE((o.valid && o.error.empty()), (o.error + o.diagnostics.format()));
    const auto c = read_column(dir / "o.csv", "c");
    std::vector<std::size_t> expected;
    for (std::size_t i = 4100; i < 4300; ++i) expected.push_back(i);
    CHECK(missing_positions(c) == expected);
    // Bridged with the last valid temperature: b(T) = 0.1 + 0.02 (T - 25).
    CHECK(c[2049] == doctest::Approx(s.clean[2049] - (0.1 + 0.02 * (temperature[1999] - 25.0))));
    CHECK(c[2050] == doctest::Approx(s.clean[2050] - (0.1 + 0.02 * (temperature[2050] - 25.0))));
    CHECK(figure(o.result, "tc", "temperature_bridged_samples") == 150);
    CHECK(figure(o.result, "tc", "temperature.missing_samples") == 350);
    // hold_temperature_s = 0: a missing temperature gives a missing output.
    const auto strict = run_graph(graph, {"tc.hold_temperature_s=0"}, 0, false, dir);
    REQUIRE(strict.error.empty());
    CHECK(missing_positions(read_column(dir / "o.csv", "c")).size() == 350);
}

TEST_CASE("kalman and pseudo_model_ekf only predict through gaps, say so, and settle after") {
    const GappedSignal s = gapped_signal();
    const auto dir = recording(s, constant_temperature(s.clean.size()));
    const std::string kalman =
        "type = \"kalman\"\nmodel = { signal = [{ type = \"random_walk\", variance_per_step = "
        "1e-3 }], noise = [{ type = \"white\", variance = 2.5e-3 }] }\n"
        "outputs = [\"signal\", \"signal_std\"]";
    const std::string ekf = "type = \"pseudo_model_ekf\"\nmodel = { noise = [{ type = "
                            "\"gauss_markov\", tau_s = 5.0, sigma = 0.01 }] }\noutputs = "
                            "[\"signal\", \"signal_std\"]\nsignal_variance_per_step = 1e-3\n"
                            "measurement_variance = 2.5e-3\nsensitivity = 1.0";
    for (const std::string& estimator : {kalman, ekf}) {
        CAPTURE(estimator);
        const std::string graph =
            "[graph]\nconnections = [\"src.x -> ex\", \"src.y -> ey\", \"ex.signal -> out.x\", "
            "\"ex.signal_std -> out.sx\", \"ey.signal -> out.y\"]\n" +
            source_block() + "[blocks.ex]\n" + estimator + "\n[blocks.ey]\n" + estimator +
            "\n[blocks.out]\ntype = \"csv_sink\"\npath = \"o.csv\"\ncolumns = [\"x\", \"sx\", "
            "\"y\"]\n";
        const auto o = run_graph(graph, {}, 0, false, dir);
        REQUIRE_MESSAGE((o.valid && o.error.empty()), (o.error + o.diagnostics.format()));
        CHECK(figure(o.result, "ex", "predicted_only_samples") == 110);
        CHECK(figure(o.result, "ex", "longest_prediction_samples") == 100);
        CHECK(figure(o.result, "ey", "predicted_only_samples") == 0);
        const auto x = read_column(dir / "o.csv", "x");
        const auto sx = read_column(dir / "o.csv", "sx");
        // The prediction is an estimate (never missing), with a standard deviation that grows
        // through the gap and shrinks again after it.
        CHECK(missing_positions(x).empty());
        CHECK(sx[3099] > 2 * sx[2999]);
        CHECK(sx[3200] < 1.1 * sx[2999]);
        // One second after each gap the estimate is the gap-free one's to well within the noise.
        const auto y = read_column(dir / "o.csv", "y");
        CHECK(largest_difference_after(x, y, s.gapped, 100) < 0.005);
    }
}

TEST_CASE("sinks leave missing samples out and count them") {
    const GappedSignal s = gapped_signal();
    const auto dir = recording(s, constant_temperature(s.clean.size()));
    const std::string graph = "[graph]\nconnections = [\"src.x -> st\", \"src.x -> out.x\", "
                              "\"src.y -> out.y\", \"src.x -> m.estimate\", \"src.y -> "
                              "m.truth\", \"src.x -> off\"]\n" +
                              source_block() +
                              "[blocks.st]\ntype = \"stats\"\n"
                              "[blocks.out]\ntype = \"csv_sink\"\npath = \"o.csv\"\n"
                              "columns = [\"x\", \"y\"]\nmissing_as = \"empty\"\n"
                              "[blocks.m]\ntype = \"metrics\"\nwindow_s = 5.0\n"
                              "[blocks.off]\ntype = \"offset_estimate\"\npath = \"off.toml\"\n"
                              "target_block = \"o\"\ntarget_param = \"c\"\n";
    const auto o = run_graph(graph, {}, 0, false, dir);
    REQUIRE_MESSAGE((o.valid && o.error.empty()), (o.error + o.diagnostics.format()));
    CHECK(figure(o.result, "st", "nan_count") == 110);
    CHECK(figure(o.result, "st", "count") == 5890);
    CHECK(figure(o.result, "st", "missing_gaps") == 5);
    CHECK(figure(o.result, "st", "longest_gap_samples") == 100);
    double sum = 0;
    for (double v : s.gapped)
        if (!std::isnan(v)) sum += v;
    CHECK(figure(o.result, "st", "mean") == doctest::Approx(sum / 5890).epsilon(1e-12));
    CHECK(figure(o.result, "off", "mean") == doctest::Approx(sum / 5890).epsilon(1e-12));
    CHECK(figure(o.result, "m", "missing_estimate") == 110);
    CHECK(figure(o.result, "m", "rms_error") == 0.0);
    // missing_as = "empty": an empty cell, which csv_source reads back as missing.
    const std::string text = [&] {
        std::ifstream in(dir / "o.csv");
        return std::string(std::istreambuf_iterator<char>(in), {});
    }();
    CHECK(text.find("\n0,,") != std::string::npos);
    CHECK(text.find("nan") == std::string::npos);
    CHECK(missing_positions(read_column(dir / "o.csv", "x")) == missing_positions(s.gapped));
}

TEST_CASE("polyfit leaves out samples with a missing signal or temperature") {
    std::vector<double> t, a, a_gapped, t_gapped;
    for (int i = 0; i < 3000; ++i) {
        const double temp = 20.0 + 0.01 * i;
        t.push_back(temp);
        a.push_back(0.5 + 0.03 * (temp - 30.0) + 0.001 * std::sin(i * 0.7));
    }
    a_gapped = a;
    t_gapped = t;
    for (int i = 100; i < 200; ++i) a_gapped[i] = std::nan("");
    for (int i = 1500; i < 1510; ++i) t_gapped[i] = std::nan("");
    const auto dir = temp_folder();
    write_columns(dir / "data.csv", {"a", "t", "ag", "tg"}, {a, t, a_gapped, t_gapped});
    const char* graph = R"([graph]
connections = ["src.ag -> g.in", "src.tg -> g.temperature", "src.a -> r.in", "src.t -> r.temperature"]
[blocks.src]
type = "csv_source"
path = "data.csv"
columns = ["a", "t", "ag", "tg"]
units = ["deg/s", "degC", "deg/s", "degC"]
sample_rate_hz = 10.0
[blocks.g]
type = "polyfit"
path = "g.toml"
order = 1
[blocks.r]
type = "polyfit"
path = "r.toml"
order = 1
)";
    const auto o = run_graph(graph, {}, 0, false, dir);
    REQUIRE_MESSAGE((o.valid && o.error.empty()), (o.error + o.diagnostics.format()));
    CHECK(figure(o.result, "g", "skipped_samples") == 110);
    CHECK(figure(o.result, "g", "samples") == 2890);
    CHECK(figure(o.result, "g", "offset_1") == doctest::Approx(0.03).epsilon(1e-3));
    CHECK(figure(o.result, "g", "offset_1") ==
          doctest::Approx(figure(o.result, "r", "offset_1")).epsilon(1e-3));
}

TEST_CASE("kalman on timestamps across a 30 s time gap: discretized for it, then back") {
    // An irregular stream whose logger stopped for 30 s: no missing value, but a long time step.
    // The filter discretizes its model for that step, so its uncertainty grows by the random
    // walk over 30 s, not over one nominal period, and comes back after a few updates.
    std::vector<double> t, x;
    std::mt19937_64 rng(2);
    std::normal_distribution<double> noise(0.0, 0.05);
    for (int i = 0; i < 4000; ++i) {
        t.push_back(i < 2000 ? i * 0.01 : i * 0.01 + 30.0);
        x.push_back(1.0 + noise(rng));
    }
    const auto dir = temp_folder();
    write_columns(dir / "data.csv", {"t", "x"}, {t, x});
    const char* graph = R"([graph]
connections = ["src.x -> kf", "kf.signal -> out.s", "kf.signal_std -> out.sd"]
[blocks.src]
type = "csv_source"
path = "data.csv"
columns = ["x"]
time_column = "t"
[blocks.kf]
type = "kalman"
outputs = ["signal", "signal_std"]
model = { signal = [{ type = "random_walk", name = "level", q = 1e-4 }], noise = [{ type = "white", variance = 2.5e-3 }] }
[blocks.out]
type = "csv_sink"
path = "o.csv"
columns = ["s", "sd"]
)";
    const auto o = run_graph(graph, {}, 0, false, dir);
    REQUIRE_MESSAGE((o.valid && o.error.empty()), (o.error + o.diagnostics.format()));
    const auto sd = read_column(dir / "o.csv", "sd");
    const auto s = read_column(dir / "o.csv", "s");
    CHECK(missing_positions(s).empty());
    // Before the gap the std is at its steady state; the 30 s step adds q 30 s = 3e-3 of
    // random-walk variance, which the first update then pulls down towards R = 2.5e-3.
    const double steady = sd[1999];
    CHECK(sd[2000] > 3 * steady);
    CHECK(sd[2000] < std::sqrt(2.5e-3));
    CHECK(sd[3999] == doctest::Approx(steady).epsilon(0.05));
    CHECK(std::abs(s[3999] - 1.0) < 0.02);
    CHECK(o.result.missing.size() == 1);
    CHECK(o.result.missing[0].time_gaps == 1);
    CHECK(o.result.missing[0].longest_time_gap_s == doctest::Approx(30.01));
    CHECK(std::isnan(figure(o.result, "kf", "longest_time_step_s")));

    // Stated per step, the walk ignores the 30 s: the run says so.
    std::string per_step_graph = graph;
    per_step_graph.replace(per_step_graph.find("q = 1e-4"), 8, "variance_per_step = 1e-6");
    const auto per_step = run_graph(per_step_graph, {}, 0, false, dir);
    REQUIRE_MESSAGE(per_step.error.empty(), (per_step.error + per_step.diagnostics.format()));
    CHECK(figure(per_step.result, "kf", "longest_time_step_s") == doctest::Approx(30.01));
    std::string printed;
    for (const auto& r : per_step.result.reports)
        for (const auto& l : r.lines) printed += l + "\n";
    CHECK(printed.find("level are stated per step: across it their uncertainty grew by one step "
                       "only") != std::string::npos);
}
