// resample: a smooth signal on irregular times comes back within the interpolation error, long
// gaps become NaN exactly where they are, and results do not depend on the chunk size.
#include "timing_test_data.hpp"

#include <doctest/doctest.h>

#include <cmath>

using namespace sensorflow::testing;

namespace {

const char* resample_graph = R"([graph]
connections = ["src.x -> rs -> out.x"]
[blocks.src]
type = "csv_source"
path = "data.csv"
columns = ["x"]
time_column = "t"
[blocks.rs]
type = "resample"
rate_hz = 200.0
max_gap_s = 0.05
[blocks.out]
type = "csv_sink"
path = "o.csv"
columns = ["x"]
)";

double smooth(double t) {
    return std::sin(2 * M_PI * 1.3 * t) + 0.5 * t;
}

} // namespace

TEST_CASE("resample: interpolation error, NaN exactly in long gaps, chunk sizes") {
    // Steps 1 .. 3 ms from t = 0.5 s, and gaps of 0.2 s and 0.07 s (both over max_gap_s).
    auto t = irregular_times(4000, 0.5, 1e-3, 3e-3, 11, {1000, 2500}, 0.2);
    const double shift = 0.07 - (t[3201] - t[3200]);
    for (std::size_t i = 3201; i < t.size(); ++i) t[i] += shift;
    std::vector<double> v;
    for (double x : t) v.push_back(smooth(x));
    const auto dir = temp_folder();
    write_timed_csv(dir / "data.csv", "x", t, v);

    std::string reference;
    for (std::size_t chunk : {1u, 7u, 4096u}) {
        CAPTURE(chunk);
        const auto o = run_graph(resample_graph, {}, chunk, false, dir);
        REQUIRE_MESSAGE((o.valid && o.error.empty()), (o.error + o.diagnostics.format()));
        const std::string text = file_text(dir / "o.csv");
        if (reference.empty()) reference = text;
        CHECK(text == reference);
        if (chunk != 1) continue;

        const auto rows = read_csv_numbers(dir / "o.csv");
        // The source declares its first timestamp (0.5 s) as the stream's start: the grid runs
        // (first + k) / 200 from there up to the last sample.
        const auto first = static_cast<std::size_t>(std::ceil(t.front() * 200));
        REQUIRE(rows.size() == static_cast<std::size_t>(std::floor(t.back() * 200)) + 1 - first);
        // Interpolation error bound: h^2 / 8 max |f''| with h <= 3 ms, |f''| <= (2 pi 1.3)^2.
        const double bound = 3e-3 * 3e-3 / 8 * std::pow(2 * M_PI * 1.3, 2) * 1.01;
        std::size_t j = 0, nan_count = 0, leading = 0;
        double worst = 0;
        for (std::size_t k = 0; k < rows.size(); ++k) {
            const double g = static_cast<double>(first + k) / 200.0;
            CHECK(rows[k][0] == doctest::Approx(g).epsilon(1e-12));
            const double y = rows[k][1];
            if (g < t.front()) {
                CHECK(std::isnan(y));
                ++leading;
                continue;
            }
            while (t[j + 1] < g) ++j; // t[j] <= g <= t[j + 1]
            const bool on_sample = g == t[j] || g == t[j + 1];
            const bool in_gap = t[j + 1] - t[j] > 0.05 && !on_sample;
            CAPTURE(g);
            CHECK(std::isnan(y) == in_gap);
            if (std::isnan(y)) {
                ++nan_count;
                continue;
            }
            worst = std::max(worst, std::fabs(y - smooth(g)));
        }
        CHECK(leading == 0); // the grid starts at the first sample
        CHECK(worst < bound);
        CHECK(worst > 0);
        CHECK(figure(o.result, "rs", "gap_nan_samples") == static_cast<double>(nan_count));
        CHECK(figure(o.result, "rs", "leading_nan_samples") == 0);
        CHECK(figure(o.result, "rs", "gaps_over_max") == 3);
        // 0.2 s gaps hold 39 or 40 grid points, the 0.07 s one 13 or 14.
        CHECK(nan_count >= 2 * 39 + 13);
        CHECK(nan_count <= 2 * 40 + 14);
    }
}

TEST_CASE("resample: start_time_s, an exact grid hit, a uniform input, a uniform block after") {
    const auto dir = temp_folder();
    write_timed_csv(dir / "data.csv", "x", {0.1, 0.2, 0.35, 0.4}, {1.0, 2.0, 3.5, 4.0});
    const auto o =
        run_graph(resample_graph, {"rs.rate_hz=20", "rs.max_gap_s=0.2", "rs.start_time_s=0.1"}, 1,
                  false, dir);
    REQUIRE_MESSAGE((o.valid && o.error.empty()), (o.error + o.diagnostics.format()));
    const auto rows = read_csv_numbers(dir / "o.csv");
    REQUIRE(rows.size() == 7); // 0.1, 0.15, ..., 0.4
    const double want[] = {1.0, 1.5, 2.0, 2.5, 3.0, 3.5, 4.0};
    for (std::size_t k = 0; k < 7; ++k) {
        CHECK(rows[k][0] == doctest::Approx(0.1 + 0.05 * static_cast<double>(k)).scale(0));
        CHECK(rows[k][1] == doctest::Approx(want[k]).epsilon(1e-12));
    }
    // Uniform in (100 Hz ramp), 40 Hz out, then a gain (any uniform block).
    const auto u = run_graph(R"([graph]
connections = ["r -> rs -> g -> out.x"]
[blocks.r]
type = "ramp"
slope = 2.0
sample_rate_hz = 100.0
samples = 101
[blocks.rs]
type = "resample"
rate_hz = 40.0
max_gap_s = 0.05
[blocks.g]
type = "gain"
k = 1.0
[blocks.out]
type = "csv_sink"
path = "u.csv"
columns = ["x"]
)",
                             {}, 7, false, dir);
    REQUIRE_MESSAGE((u.valid && u.error.empty()), (u.error + u.diagnostics.format()));
    const auto ur = read_csv_numbers(dir / "u.csv");
    REQUIRE(ur.size() == 41);
    for (const auto& row : ur) CHECK(row[1] == doctest::Approx(2 * row[0]).epsilon(1e-12));
}

TEST_CASE("resample: bad parameters are refused at their place") {
    const auto dir = temp_folder();
    write_timed_csv(dir / "data.csv", "x", {0.1, 0.2}, {1.0, 2.0});
    for (const char* bad : {"0.0", "-0.5"}) {
        std::string g = resample_graph;
        g.replace(g.find("max_gap_s = 0.05"), 16, std::string("max_gap_s = ") + bad);
        const auto o = run_graph(g, {}, 0, true, dir);
        CHECK_FALSE(o.valid);
        const std::string d = o.diagnostics.format();
        CAPTURE(d);
        CHECK(d.find("graph.toml:11:") != std::string::npos);
        CHECK(d.find("max_gap_s") != std::string::npos);
    }
    CHECK_FALSE(std::filesystem::exists(dir / "o.csv"));
    const auto no_rate = graph_errors(R"([graph]
connections = ["s -> rs -> n"]
[blocks.s]
type = "constant"
samples = 10
[blocks.rs]
type = "resample"
max_gap_s = 1.0
[blocks.n]
type = "null"
)");
    CHECK(no_rate.format().find("rate_hz") != std::string::npos);
}

TEST_CASE("resample: times that go backwards are a DataError naming the sample") {
    const auto dir = temp_folder();
    // Through a uniform-timed stream we cannot go backwards, so feed a time column through the
    // csv_source's own check, which stops first and names the line.
    write_file(dir / "data.csv", "t,x\n0.1,1\n0.2,2\n0.15,3\n");
    const auto o = run_graph(resample_graph, {}, 0, false, dir);
    CHECK(o.error.find("data.csv:4: column 't': time 0.15 s goes back from the previous row's") !=
          std::string::npos);
    CHECK_FALSE(std::filesystem::exists(dir / "o.csv"));
}
