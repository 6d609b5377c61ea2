// integrate: trapezoids over random steps against exact integrals of polynomials.
#include "timing_test_data.hpp"

#include <doctest/doctest.h>

#include <cmath>

using namespace sensorflow::testing;

namespace {

const char* integrate_graph = R"([graph]
connections = ["src.x -> int -> out.x"]
[blocks.src]
type = "csv_source"
path = "data.csv"
columns = ["x"]
time_column = "t"
units = ["deg/s"]
[blocks.int]
type = "integrate"
[blocks.out]
type = "csv_sink"
path = "o.csv"
columns = ["x"]
)";

} // namespace

TEST_CASE("integrate: exact for a linear rate on random steps, any chunk size") {
    const auto t = irregular_times(3000, 0.3, 1e-4, 2e-2, 5);
    std::vector<double> v;
    for (double x : t) v.push_back(1.0 + 2.0 * x); // integral: x + x^2
    const auto dir = temp_folder();
    write_timed_csv(dir / "data.csv", "x", t, v);
    auto exact = [&](double x) { return (x + x * x) - (t[0] + t[0] * t[0]); };
    std::string reference;
    for (std::size_t chunk : {1u, 7u, 4096u}) {
        CAPTURE(chunk);
        const auto o = run_graph(integrate_graph, {}, chunk, false, dir);
        REQUIRE_MESSAGE((o.valid && o.error.empty()), (o.error + o.diagnostics.format()));
        const std::string text = file_text(dir / "o.csv");
        if (reference.empty()) reference = text;
        CHECK(text == reference);
        const auto rows = read_csv_numbers(dir / "o.csv");
        REQUIRE(rows.size() == t.size());
        double worst = 0;
        for (std::size_t i = 0; i < rows.size(); ++i) {
            CHECK(rows[i][0] == t[i]); // the runtime carries the timestamps
            worst = std::max(worst, std::fabs(rows[i][1] - exact(t[i])));
        }
        CHECK(worst < 1e-10);
        CHECK(figure(o.result, "int", "final_value") == doctest::Approx(exact(t.back())));
        CHECK(figure_unit(o.result, "int", "final_value") == "deg");
        CHECK(figure(o.result, "int", "duration_s") == doctest::Approx(t.back() - t.front()));
    }
}

TEST_CASE("integrate: a cubic within the trapezoid error bound; NaN skips intervals") {
    const auto t = irregular_times(2000, 0.0, 1e-3, 5e-3, 9);
    std::vector<double> v;
    for (double x : t) v.push_back(3 * x * x - x * x * x); // integral: x^3 - x^4 / 4
    auto F = [](double x) { return x * x * x - x * x * x * x / 4; };
    // |error| <= sum h^3 / 12 max |f''|, f'' = 6 - 6x
    double bound = 0;
    for (std::size_t i = 1; i < t.size(); ++i)
        bound += std::pow(t[i] - t[i - 1], 3) / 12 *
                 std::max(std::fabs(6 - 6 * t[i - 1]), std::fabs(6 - 6 * t[i]));
    const auto dir = temp_folder();
    write_timed_csv(dir / "data.csv", "x", t, v);
    const auto o = run_graph(integrate_graph, {"src.units=[\"m/s2\"]"}, 64, false, dir);
    REQUIRE_MESSAGE((o.valid && o.error.empty()), (o.error + o.diagnostics.format()));
    const double got = figure(o.result, "int", "final_value");
    CHECK(std::fabs(got - (F(t.back()) - F(t[0]))) <= bound);
    CHECK(std::fabs(got - (F(t.back()) - F(t[0]))) > 0.01 * bound);
    CHECK(figure_unit(o.result, "int", "final_value") == "m/s2*s");

    // Two missing samples: the output is missing there, and the integral bridges the gap with
    // the trapezoid from sample 99 to sample 102 (error at most h^3 / 12 max |f''| over it).
    v[100] = std::nan("");
    v[101] = std::nan("");
    write_timed_csv(dir / "data.csv", "x", t, v);
    const auto n = run_graph(integrate_graph, {}, 7, false, dir);
    REQUIRE_MESSAGE((n.valid && n.error.empty()), (n.error));
    const double h = t[102] - t[99];
    CHECK(figure(n.result, "int", "bridged_gaps") == 1);
    CHECK(figure(n.result, "int", "bridged_time_s") == doctest::Approx(h).scale(0));
    CHECK(std::fabs(figure(n.result, "int", "final_value") - (F(t.back()) - F(t[0]))) <=
          bound + std::pow(h, 3) / 12 * 6);
    const auto rows = read_csv_numbers(dir / "o.csv");
    CHECK(std::isnan(rows[100][1]));
    CHECK(std::isnan(rows[101][1]));
    CHECK(rows[102][1] == doctest::Approx(rows[99][1] + 0.5 * (v[99] + v[102]) * h).epsilon(1e-12));
    CHECK(printed(n.result, "int").find("1 gap of missing samples bridged") != std::string::npos);
}

TEST_CASE("integrate: uniform input, units, reference value printed") {
    const auto o = run_graph(R"([graph]
connections = ["r -> int -> n"]
[blocks.r]
type = "constant"
value = 36.0
sample_rate_hz = 100.0
samples = 1001
unit = "rad/s"
[blocks.int]
type = "integrate"
label = "z angle"
reference_value = 360.0
initial_value = 1.0
[blocks.n]
type = "null"
)");
    REQUIRE_MESSAGE((o.valid && o.error.empty()), (o.error + o.diagnostics.format()));
    CHECK(figure(o.result, "int", "final_value") == doctest::Approx(361.0));
    CHECK(figure_unit(o.result, "int", "final_value") == "rad");
    CHECK(figure(o.result, "int", "error_percent") == doctest::Approx(100.0 / 360.0).scale(0));
    CHECK(printed(o.result, "int").find("z angle: 361.0 rad (true 360 rad") != std::string::npos);
}
