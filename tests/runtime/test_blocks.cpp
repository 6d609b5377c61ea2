// The first blocks against values computed by hand.
#include "graph_test_support.hpp"

#include <doctest/doctest.h>

#include <cmath>
#include <numbers>

using namespace sensorflow::testing;

namespace {
std::vector<std::vector<double>> run_to_csv(const std::string& blocks,
                                            const std::string& connections,
                                            const std::vector<std::string>& columns) {
    const auto dir = temp_folder();
    std::string cols;
    for (const auto& c : columns) cols += (cols.empty() ? "\"" : ", \"") + c + "\"";
    const std::string toml = "[graph]\nconnections = [" + connections + "]\n" + blocks +
                             "\n[blocks.out]\ntype = \"csv_sink\"\npath = \"o.csv\"\ncolumns = [" +
                             cols + "]\n";
    const GraphOutcome o = run_graph(toml, {}, 3, false, dir);
    REQUIRE_MESSAGE(o.valid, o.diagnostics.format());
    REQUIRE_MESSAGE(o.error.empty(), o.error);
    return read_csv_numbers(dir / "o.csv");
}
} // namespace

TEST_CASE("step, ramp, sine and constant") {
    const auto rows =
        run_to_csv(R"(
[blocks.st]
type = "step"
sample_rate_hz = 10.0
samples = 20
before = -1.0
after = 4.0
at_s = 0.75
[blocks.ra]
type = "ramp"
sample_rate_hz = 10.0
samples = 20
slope = 2.0
start_value = 1.0
[blocks.si]
type = "sine"
sample_rate_hz = 10.0
samples = 20
amplitude = 3.0
frequency_hz = 0.5
phase_rad = 0.25
offset = 1.0
[blocks.co]
type = "constant"
sample_rate_hz = 10.0
samples = 20
value = 2.5
)",
                   R"("st -> out.step", "ra -> out.ramp", "si -> out.sine", "co -> out.const")",
                   {"step", "ramp", "sine", "const"});
    REQUIRE(rows.size() == 20);
    for (std::size_t i = 0; i < rows.size(); ++i) {
        const double t = i / 10.0;
        CHECK(rows[i][0] == doctest::Approx(t));
        CHECK(rows[i][1] == (i < 8 ? -1.0 : 4.0)); // first sample at or after 0.75 s is i = 8
        CHECK(rows[i][2] == doctest::Approx(1.0 + 2.0 * t));
        CHECK(rows[i][3] == doctest::Approx(1.0 + 3.0 * std::sin(std::numbers::pi * t + 0.25)));
        CHECK(rows[i][4] == 2.5);
    }
}

TEST_CASE("gain, offset, add, subtract, multiply") {
    const auto rows = run_to_csv(
        R"(
[blocks.a]
type = "ramp"
samples = 9
slope = 100.0
start_value = -3.0
[blocks.b]
type = "constant"
samples = 9
value = 0.5
[blocks.g]
type = "gain"
k = -2.0
[blocks.o]
type = "offset"
c = 10.0
[blocks.add]
type = "add"
[blocks.sub]
type = "subtract"
[blocks.mul]
type = "multiply"
)",
        R"("a -> g -> out.g", "a -> o -> out.o", "a -> add.a", "b -> add.b", "add -> out.add",
"a -> sub.a", "b -> sub.b", "sub -> out.sub", "a -> mul.a", "b -> mul.b", "mul -> out.mul")",
        {"g", "o", "add", "sub", "mul"});
    REQUIRE(rows.size() == 9);
    for (std::size_t i = 0; i < rows.size(); ++i) {
        const double a = -3.0 + static_cast<double>(i);
        CHECK(rows[i][1] == doctest::Approx(-2.0 * a));
        CHECK(rows[i][2] == doctest::Approx(a + 10.0));
        CHECK(rows[i][3] == doctest::Approx(a + 0.5));
        CHECK(rows[i][4] == doctest::Approx(a - 0.5));
        CHECK(rows[i][5] == doctest::Approx(a * 0.5));
    }
}

TEST_CASE("stats of a known sequence, and white noise statistics") {
    const auto dir = temp_folder();
    const GraphOutcome o = run_graph(R"([graph]
connections = ["r -> s", "w -> ws"]
[blocks.r]
type = "ramp"
sample_rate_hz = 1.0
samples = 5
slope = 1.0
start_value = 1.0
[blocks.s]
type = "stats"
path = "s.json"
[blocks.w]
type = "white_noise"
samples = 200000
mean = 1.5
std_dev = 0.2
seed = 11
[blocks.ws]
type = "stats"
)",
                                     {}, 0, false, dir);
    REQUIRE(o.error.empty());
    // 1, 2, 3, 4, 5
    CHECK(figure(o.result, "s", "count") == 5);
    CHECK(figure(o.result, "s", "mean") == doctest::Approx(3.0));
    CHECK(figure(o.result, "s", "std") == doctest::Approx(std::sqrt(2.5)));
    CHECK(figure(o.result, "s", "min") == 1.0);
    CHECK(figure(o.result, "s", "max") == 5.0);
    CHECK(figure(o.result, "s", "rms") == doctest::Approx(std::sqrt(11.0)));
    CHECK(std::filesystem::exists(dir / "s.json"));
    // Standard errors: mean 0.2/sqrt(2e5) = 4.5e-4, std about 3.2e-4; allow 5 of them.
    CHECK(std::abs(figure(o.result, "ws", "mean") - 1.5) < 5 * 4.5e-4);
    CHECK(std::abs(figure(o.result, "ws", "std") - 0.2) < 5 * 3.2e-4);
}

TEST_CASE("simulators are reproducible from their seed and differ across seeds") {
    const char* g =
        "[graph]\nconnections=[\"w -> s\"]\n[blocks.w]\ntype=\"white_noise\"\nsamples=1000\n"
        "[blocks.s]\ntype=\"stats\"\n";
    const double m1 = figure(run_graph(g, {"w.seed=5"}).result, "s", "mean");
    const double m2 = figure(run_graph(g, {"w.seed=5"}, 13).result, "s", "mean");
    const double m3 = figure(run_graph(g, {"w.seed=6"}).result, "s", "mean");
    CHECK(m1 == m2);
    CHECK(m1 != m3);
}
