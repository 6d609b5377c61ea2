// align: a slow channel at a fast stream's times, against hand-computed values.
#include "timing_test_data.hpp"

#include <doctest/doctest.h>

#include <cmath>

using namespace sensorflow::testing;

namespace {

const char* align_graph = R"([graph]
connections = ["fast.g -> al.fast", "slow.temp -> al.slow", "al.out -> out.temp",
               "al.fast -> out.g"]
[blocks.fast]
type = "csv_source"
path = "fast.csv"
columns = ["g"]
time_column = "t"
[blocks.slow]
type = "csv_source"
path = "slow.csv"
columns = ["temp"]
time_column = "t"
units = ["degC"]
[blocks.al]
type = "align"
[blocks.out]
type = "csv_sink"
path = "o.csv"
columns = ["temp", "g"]
)";

struct Setup {
    std::filesystem::path dir = temp_folder();
    Setup(const std::vector<double>& slow_t, const std::vector<double>& slow_v) {
        write_timed_csv(dir / "fast.csv", "g", {0.0, 0.5, 1.0, 1.5, 2.0, 2.5}, {1, 2, 3, 4, 5, 6});
        write_timed_csv(dir / "slow.csv", "temp", slow_t, slow_v);
    }
    GraphOutcome run(const std::vector<std::string>& sets, std::size_t chunk = 1) const {
        return run_graph(align_graph, sets, chunk, false, dir);
    }
};

void check_rows(const std::filesystem::path& file, const std::vector<double>& temp) {
    const auto rows = read_csv_numbers(file);
    REQUIRE(rows.size() == temp.size());
    for (std::size_t i = 0; i < rows.size(); ++i) {
        CAPTURE(i);
        CHECK(rows[i][0] == doctest::Approx(0.5 * static_cast<double>(i)));
        CHECK(rows[i][1] == doctest::Approx(temp[i]).epsilon(1e-12));
        CHECK(rows[i][2] == static_cast<double>(i + 1));
    }
}

} // namespace

TEST_CASE("align: linear and hold against hand-computed values, any chunk size") {
    const Setup s({0.0, 1.0, 2.0, 3.0}, {10, 20, 40, 41});
    for (std::size_t chunk : {1u, 2u, 7u, 4096u}) {
        CAPTURE(chunk);
        const auto lin = s.run({}, chunk);
        REQUIRE_MESSAGE((lin.valid && lin.error.empty()), (lin.error + lin.diagnostics.format()));
        check_rows(s.dir / "o.csv", {10, 15, 20, 30, 40, 40.5});
        const auto hold = s.run({"al.method=hold"}, chunk);
        REQUIRE_MESSAGE((hold.valid && hold.error.empty()),
                        (hold.error + hold.diagnostics.format()));
        check_rows(s.dir / "o.csv", {10, 10, 20, 20, 40, 40});
    }
}

TEST_CASE("align: a slow channel that ends early or starts late") {
    const Setup ends({0.0, 1.0, 2.0}, {10, 20, 40});
    const auto e = ends.run({});
    CHECK(e.error.find("slow channel 'temp' ends at t = 2.0 s, but the fast stream goes on "
                       "(sample 5 at t = 2.5 s); set extrapolate = \"hold\"") != std::string::npos);
    CHECK(e.error.find("block 'al' (align)") != std::string::npos);
    CHECK_FALSE(std::filesystem::exists(ends.dir / "o.csv"));
    const auto h = ends.run({"al.extrapolate=hold"});
    REQUIRE_MESSAGE((h.valid && h.error.empty()), (h.error));
    check_rows(ends.dir / "o.csv", {10, 15, 20, 30, 40, 40});
    CHECK(figure(h.result, "al", "held_after_slow_end") == 1);

    const Setup late({0.4, 1.0, 3.0}, {7, 10, 30});
    const auto l = late.run({});
    CHECK(l.error.find("fast sample 0 at t = 0.0 s comes before the first sample of the slow "
                       "channel 'temp' (t = 0.4 s)") != std::string::npos);
    const auto lh = late.run({"al.extrapolate=hold"});
    REQUIRE_MESSAGE((lh.valid && lh.error.empty()), (lh.error));
    check_rows(late.dir / "o.csv", {7, 7.5, 10, 15, 20, 25});
}

TEST_CASE("align: a sparse column of the same file, and uniform streams") {
    const auto dir = temp_folder();
    // temperature every fourth row only (empty cells read as NaN and are skipped)
    write_file(dir / "data.csv", "t,g,temp\n0,1,20\n0.1,2,\n0.25,3,\n0.3,4,\n0.4,5,24\n0.5,6,\n"
                                 "0.6,7,\n0.7,8,\n0.8,9,22\n");
    for (std::size_t chunk : {1u, 2u, 3u, 4096u}) {
        CAPTURE(chunk);
        const auto o = run_graph(R"([graph]
connections = ["src.g -> al.fast", "src.temp -> al.slow", "al.out -> out.temp",
               "al.fast -> out.g"]
[blocks.src]
type = "csv_source"
path = "data.csv"
columns = ["g", "temp"]
time_column = "t"
[blocks.al]
type = "align"
[blocks.out]
type = "csv_sink"
path = "o.csv"
columns = ["temp", "g"]
)",
                                 {}, chunk, false, dir);
        REQUIRE_MESSAGE((o.valid && o.error.empty()), (o.error + o.diagnostics.format()));
        const auto rows = read_csv_numbers(dir / "o.csv");
        const double want[] = {20, 21, 22.5, 23, 24, 23.5, 23, 22.5, 22};
        REQUIRE(rows.size() == 9);
        for (std::size_t i = 0; i < 9; ++i) CHECK(rows[i][1] == doctest::Approx(want[i]));
    }

    // Uniform fast (10 Hz) and slow (1 Hz, from 0): a ramp interpolates to the same ramp.
    const auto u = run_graph(R"([graph]
connections = ["f -> al.fast", "s -> al.slow", "al.out -> d.a", "al.fast -> d.b", "d -> st"]
[blocks.f]
type = "ramp"
slope = 3.0
sample_rate_hz = 10.0
samples = 51
[blocks.s]
type = "ramp"
slope = 3.0
sample_rate_hz = 1.0
samples = 6
[blocks.al]
type = "align"
[blocks.d]
type = "subtract"
[blocks.st]
type = "stats"
)",
                             {}, 4, false, dir);
    REQUIRE_MESSAGE((u.valid && u.error.empty()), (u.error + u.diagnostics.format()));
    CHECK(figure(u.result, "st", "count") == 51);
    CHECK(std::fabs(figure(u.result, "st", "max")) < 1e-12);
    CHECK(std::fabs(figure(u.result, "st", "min")) < 1e-12);
}
