// Time faults in a recorded time column, under each bad_time policy: a wild value, a clock
// reset, duplicates, empty and infinite times; never a stall whatever their number; and a gap
// far beyond the recording reported by resample instead of filled.
#include "missing_data_support.hpp"

#include <doctest/doctest.h>

#include <cmath>
#include <limits>

using namespace sensorflow;
using namespace sensorflow::testing;

namespace {

const char* timed_graph = R"([graph]
connections = ["src.x -> out.x"]
[blocks.src]
type = "csv_source"
path = "data.csv"
columns = ["x"]
time_column = "t"
[blocks.out]
type = "csv_sink"
path = "o.csv"
columns = ["x"]
)";

std::filesystem::path timed_file(const std::vector<double>& t) {
    const auto dir = temp_folder();
    std::vector<double> x(t.size());
    for (std::size_t i = 0; i < x.size(); ++i) x[i] = static_cast<double>(i);
    write_columns(dir / "data.csv", {"t", "x"}, {t, x});
    return dir;
}

std::vector<double> regular_times(std::size_t n, double start = 0.0) {
    std::vector<double> t;
    for (std::size_t i = 0; i < n; ++i) t.push_back(start + static_cast<double>(i) / 100.0);
    return t;
}

bool increasing(const std::vector<double>& v) {
    for (std::size_t i = 1; i < v.size(); ++i)
        if (!(v[i] > v[i - 1])) return false;
    return true;
}

} // namespace

TEST_CASE("a wild time value: an error naming its line, or dropped alone") {
    auto t = regular_times(200);
    t[50] = 99999999999.0; // file line 52
    const auto dir = timed_file(t);
    const auto e = run_graph(timed_graph, {}, 0, false, dir);
    CHECK(e.error.find("data.csv:52: column 't': time 99999999999.0 s jumps ahead of the rows "
                       "around it") != std::string::npos);
    CHECK_FALSE(std::filesystem::exists(dir / "o.csv"));
    for (const char* policy : {"drop", "split"}) {
        for (std::size_t chunk : {1u, 3u, 4096u}) {
            CAPTURE(policy);
            CAPTURE(chunk);
            const auto o =
                run_graph(timed_graph, {std::string("src.bad_time=") + policy}, chunk, false, dir);
            REQUIRE_MESSAGE(o.error.empty(), o.error);
            CHECK(figure(o.result, "src", "time_wild") == 1);
            CHECK(figure(o.result, "src", "dropped_rows") == 1);
            const auto x = read_column(dir / "o.csv", "x");
            CHECK(x.size() == 199);
            CHECK(x[49] == 49);
            CHECK(x[50] == 51);
            CHECK(increasing(read_column(dir / "o.csv", "time_s")));
        }
    }
}

TEST_CASE("a clock reset: split starts a new segment after a missing sample; drop never stalls") {
    // 10000 rows, then the clock starts again from 0: more rows than a chunk holds (8192) fall
    // behind the last time, which once stopped the graph as "not making progress".
    auto t = regular_times(10000);
    const auto again = regular_times(10000, 0.005);
    t.insert(t.end(), again.begin(), again.end());
    const auto dir = timed_file(t);
    const auto e = run_graph(timed_graph, {}, 0, false, dir);
    CHECK(e.error.find("data.csv:10002: column 't': time 0.005 s goes back from the previous "
                       "row's 99.99 s (line 10001)") != std::string::npos);

    const auto d = run_graph(timed_graph, {"src.bad_time=drop"}, 0, false, dir);
    REQUIRE_MESSAGE(d.error.empty(), d.error);
    // Dropped until the times pass 99.99 s again: the last row, at 99.995 s, is kept.
    CHECK(figure(d.result, "src", "time_backward_dropped") == 9999);
    CHECK(read_column(dir / "o.csv", "x").size() == 10001);

    for (std::size_t chunk : {2u, 4096u}) {
        CAPTURE(chunk);
        const auto s = run_graph(timed_graph, {"src.bad_time=split"}, chunk, false, dir);
        REQUIRE_MESSAGE(s.error.empty(), s.error);
        CHECK(figure(s.result, "src", "clock_resets") == 1);
        const auto x = read_column(dir / "o.csv", "x");
        const auto time = read_column(dir / "o.csv", "time_s");
        REQUIRE(x.size() == 20001);
        CHECK(std::isnan(x[10000])); // the break between the segments
        CHECK(x[10001] == 10000);
        CHECK(increasing(time));
        CHECK(time[10000] == doctest::Approx(99.99 + 0.01));
        CHECK(time[10001] == doctest::Approx(99.99 + 0.02));
        CHECK(time[20000] - time[10001] == doctest::Approx(again.back() - again.front()));
        // The runtime reports the break like any missing sample.
        CHECK(figure(s.result, "out", "x.missing_samples") == 1);
    }
}

TEST_CASE("duplicates, empty and infinite times") {
    auto t = regular_times(100);
    t[10] = t[9];
    t[20] = std::numeric_limits<double>::quiet_NaN();
    t[30] = std::numeric_limits<double>::infinity();
    const auto dir = timed_file(t);
    const auto e = run_graph(timed_graph, {}, 0, false, dir);
    CHECK(e.error.find("data.csv:12: column 't': time 0.09 s repeats the previous row's") !=
          std::string::npos);
    const auto o = run_graph(timed_graph, {"src.bad_time=split"}, 0, false, dir);
    REQUIRE_MESSAGE(o.error.empty(), o.error);
    CHECK(figure(o.result, "src", "time_duplicates") == 1);
    CHECK(figure(o.result, "src", "time_invalid") == 2);
    CHECK(figure(o.result, "src", "clock_resets") == 0);
    CHECK(read_column(dir / "o.csv", "x").size() == 97);
    std::string printed;
    for (const auto& r : o.result.reports)
        for (const auto& l : r.lines) printed += l + "\n";
    CHECK(printed.find("data.csv:22: time nan: row dropped") != std::string::npos);
    CHECK(printed.find("data.csv:32: time inf: row dropped") != std::string::npos);
}

TEST_CASE("a real gap is not a wild value, and resample refuses to fill hours of clock fault") {
    auto t = regular_times(100);
    for (std::size_t i = 50; i < 100; ++i) t[i] += 30.0; // a 30 s dropout: real
    const auto dir = timed_file(t);
    const auto o = run_graph(timed_graph, {}, 0, false, dir);
    REQUIRE_MESSAGE(o.error.empty(), o.error);
    CHECK(read_column(dir / "o.csv", "x").size() == 100);
    CHECK(o.result.missing.size() == 1);
    CHECK(o.result.missing[0].time_gaps == 1);
    CHECK(o.result.missing[0].longest_time_gap_s == doctest::Approx(30.01));

    const char* resampled = R"([graph]
connections = ["src.x -> r -> out.x"]
[blocks.src]
type = "csv_source"
path = "data.csv"
columns = ["x"]
time_column = "t"
[blocks.r]
type = "resample"
rate_hz = 100.0
max_gap_s = 0.05
[blocks.out]
type = "csv_sink"
path = "o.csv"
columns = ["x"]
)";
    const auto filled = run_graph(resampled, {}, 0, false, dir);
    REQUIRE_MESSAGE(filled.error.empty(), filled.error);
    CHECK(figure(filled.result, "r", "gap_nan_samples") == doctest::Approx(3000).epsilon(0.001));
    // The last rows 11 hours later: a clock fault, reported with both samples, nothing written.
    auto far = regular_times(100);
    for (std::size_t i = 90; i < 100; ++i) far[i] += 40000.0;
    const auto far_dir = timed_file(far);
    const auto refused = run_graph(resampled, {}, 0, false, far_dir);
    CHECK(refused.error.find("sample 90 at t = 40000.9 s comes") != std::string::npos);
    CHECK(refused.error.find("more than max_fill_s = 3600 s") != std::string::npos);
    CHECK_FALSE(std::filesystem::exists(far_dir / "o.csv"));
    const auto allowed = run_graph(resampled, {"r.max_fill_s=50000"}, 0, false, far_dir);
    CHECK(allowed.error.empty());
}
