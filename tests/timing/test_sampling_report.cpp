// sampling_report on generated irregular timestamps with known steps, and on a uniform stream.
#include "timing_test_data.hpp"

#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>

using namespace sensorflow::testing;

namespace {

const char* report_graph = R"([graph]
connections = ["src.x -> rep"]
[blocks.src]
type = "csv_source"
path = "data.csv"
columns = ["x"]
time_column = "t"
[blocks.rep]
type = "sampling_report"
path = "report.json"
)";

// Nearest-rank percentile of the steps, as the sink defines it.
double nearest_rank(std::vector<double> steps, double p) {
    std::sort(steps.begin(), steps.end());
    const auto rank = std::max<std::size_t>(
        1, static_cast<std::size_t>(std::ceil(p * static_cast<double>(steps.size()))));
    return steps[rank - 1];
}

} // namespace

TEST_CASE("sampling_report: counts, percentiles and gaps of irregular timestamps") {
    // 5000 samples, steps 1.8 .. 2.2 ms, gaps of 50 ms after 10 samples and one of 0.4 s.
    std::vector<std::size_t> gaps_after = {100, 400, 900, 1300, 1700, 2100, 2500, 2900, 3300, 3700};
    auto t = irregular_times(5000, 0.25, 1.8e-3, 2.2e-3, 7, gaps_after, 0.05);
    const double long_gap_start = t[4200];
    const double shift = 0.4 - (t[4201] - t[4200]);
    for (std::size_t i = 4201; i < t.size(); ++i) t[i] += shift;
    std::vector<double> v(t.size(), 1.0);
    v[17] = std::nan("");
    std::vector<double> steps;
    for (std::size_t i = 1; i < t.size(); ++i) steps.push_back(t[i] - t[i - 1]);

    const auto dir = temp_folder();
    write_timed_csv(dir / "data.csv", "x", t, v);
    for (std::size_t chunk : {1u, 7u, 4096u}) {
        CAPTURE(chunk);
        const auto o = run_graph(report_graph, {"src.missing=keep"}, chunk, false, dir);
        REQUIRE_MESSAGE((o.valid && o.error.empty()), (o.error + o.diagnostics.format()));
        const auto& r = o.result;
        CHECK(figure(r, "rep", "samples") == 5000);
        CHECK(figure(r, "rep", "duration_s") ==
              doctest::Approx(t.back() - t.front()).epsilon(1e-12));
        CHECK(figure(r, "rep", "first_time_s") == t.front());
        CHECK(figure(r, "rep", "last_time_s") == t.back());
        CHECK(figure(r, "rep", "step_min_s") == *std::min_element(steps.begin(), steps.end()));
        CHECK(figure(r, "rep", "step_max_s") == doctest::Approx(0.4).epsilon(1e-9));
        for (auto [name, p] :
             {std::pair{"step_p1_s", 0.01}, {"step_median_s", 0.5}, {"step_p99_s", 0.99}}) {
            CAPTURE(name);
            CHECK(figure(r, "rep", name) ==
                  doctest::Approx(nearest_rank(steps, p)).epsilon(1e-3).scale(0));
        }
        CHECK(figure(r, "rep", "nominal_rate_hz") ==
              doctest::Approx(1.0 / nearest_rank(steps, 0.5)).epsilon(1e-3));
        CHECK(figure(r, "rep", "gap_threshold_s") ==
              doctest::Approx(3 * nearest_rank(steps, 0.5)).epsilon(1.5e-3).scale(0));
        CHECK(figure(r, "rep", "gap_count") == 11);
        CHECK(figure(r, "rep", "gap_total_s") == doctest::Approx(10 * 0.05 + 0.4).epsilon(1e-9));
        CHECK(figure(r, "rep", "gap_longest_s") == doctest::Approx(0.4).epsilon(1e-9));
        CHECK(figure(r, "rep", "gap_longest_at_s") == long_gap_start);
        CHECK(figure(r, "rep", "nan_values") == 1);
        CHECK(figure(r, "rep", "non_increasing_steps") == 0);
        CHECK(figure_unit(r, "rep", "step_median_s") == "s");
        const std::string lines = printed(r, "rep");
        CHECK(lines.find("5000 samples") != std::string::npos);
        CHECK(lines.find("gaps (steps > 3 x median") != std::string::npos);
        const std::string json = file_text(dir / "report.json");
        CHECK(json.find("\"gap_count\": 11") != std::string::npos);
        CHECK(json.find("\"step_median_s\": ") != std::string::npos);
    }
}

TEST_CASE("sampling_report: a uniform stream has equal steps and no gaps") {
    const auto o = run_graph(R"([graph]
connections = ["s -> rep"]
[blocks.s]
type = "sine"
amplitude = 1.0
frequency_hz = 1.0
sample_rate_hz = 250.0
samples = 1000
[blocks.rep]
type = "sampling_report"
)");
    REQUIRE_MESSAGE((o.valid && o.error.empty()), (o.error + o.diagnostics.format()));
    CHECK(figure(o.result, "rep", "samples") == 1000);
    CHECK(figure(o.result, "rep", "step_median_s") ==
          doctest::Approx(0.004).epsilon(1e-12).scale(0));
    CHECK(figure(o.result, "rep", "nominal_rate_hz") == doctest::Approx(250).epsilon(1e-12));
    CHECK(figure(o.result, "rep", "declared_rate_hz") == 250);
    CHECK(figure(o.result, "rep", "duration_s") == doctest::Approx(999 * 0.004));
    CHECK(figure(o.result, "rep", "gap_count") == 0);
    CHECK(figure(o.result, "rep", "gap_longest_s") == 0);
}

TEST_CASE("sampling_report: a gap factor of 1 or less is refused at its parameter") {
    const auto d = graph_errors(R"([graph]
connections = ["s -> rep"]
[blocks.s]
type = "constant"
samples = 10
[blocks.rep]
type = "sampling_report"
gap_factor = 0.5
)");
    CHECK(d.format().find("graph.toml:8:") != std::string::npos);
    CHECK(d.format().find("gap_factor") != std::string::npos);
}
