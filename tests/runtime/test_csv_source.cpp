// The csv and binary sources on good and bad files.
#include "graph_test_support.hpp"

#include <doctest/doctest.h>

#include <array>
#include <cmath>
#include <fstream>

using namespace sensorflow::testing;

namespace {
const char* csv_graph = R"([graph]
connections = ["src.b -> st.in"]
[blocks.src]
type = "csv_source"
path = "data.csv"
columns = ["b"]
sample_rate_hz = 10.0
[blocks.st]
type = "stats"
)";

const char* timed_graph = R"([graph]
connections = ["src.b -> out.b"]
[blocks.src]
type = "csv_source"
path = "data.csv"
columns = ["b"]
time_column = "t"
time_unit = "ms"
[blocks.out]
type = "csv_sink"
path = "o.csv"
columns = ["b"]
)";

// A graph with its one input file replaced by a list of them.
std::string reading_files(std::string graph, const std::string& files) {
    const std::string one_file = "path = \"data.csv\"";
    return graph.replace(graph.find(one_file), one_file.size(), "paths = " + files);
}

GraphOutcome run_on(const std::string& data, const std::vector<std::string>& sets = {},
                    const char* graph = csv_graph) {
    const auto dir = temp_folder();
    write_file(dir / "data.csv", data);
    return run_graph(graph, sets, 2, false, dir);
}
} // namespace

TEST_CASE("columns by name and by number, comments, CRLF, spaces") {
    const auto o = run_on("# a comment\r\na, b ,c\r\n1, 2.5 ,3\r\n\r\n4,-1e1,6\r\n7,  3 ,9");
    REQUIRE_MESSAGE(o.error.empty(), o.error);
    CHECK(figure(o.result, "st", "count") == 3);
    CHECK(figure(o.result, "st", "mean") == doctest::Approx((2.5 - 10 + 3) / 3));
    const auto n = run_on(
        "1,2\n3,4\n", {"src.header=false", "src.columns=[2]"},
        "[graph]\nconnections=[\"src.col2 -> st.in\"]\n[blocks.src]\ntype=\"csv_source\"\n"
        "path=\"data.csv\"\ncolumns=[\"b\"]\nsample_rate_hz=1.0\n[blocks.st]\ntype=\"stats\"\n");
    REQUIRE_MESSAGE(n.error.empty(), (n.error + n.diagnostics.format()));
    CHECK(figure(n.result, "st", "mean") == 3.0);
}

TEST_CASE("bad numbers and short rows name file, line and column") {
    CHECK(run_on("a,b\n1,2\n3,x7\n").error.find("data.csv:3: column 2 (b): not a number: 'x7'") !=
          std::string::npos);
    CHECK(
        run_on("a,b\n1,2\n3\n").error.find("data.csv:3: column 2 (b): the row has only 1 fields") !=
        std::string::npos);
    CHECK(run_on("a,b\n1,1e999\n").error.find("out of range") != std::string::npos);
}

TEST_CASE("missing values follow the policy") {
    CHECK(figure(run_on("a,b\n1,\n2,nan\n3,4\n").result, "st", "nan_count") == 2);
    CHECK(figure(run_on("a,b\n1,\n2,nan\n3,4\n", {"src.missing=skip_row"}).result, "st", "count") ==
          1);
    CHECK(run_on("a,b\n1,\n", {"src.missing=error"})
              .error.find("data.csv:2: column 2 (b): missing value") != std::string::npos);
}

TEST_CASE("empty file, unknown column, missing file, folder") {
    const auto empty = run_on("");
    CHECK(empty.diagnostics.format().find("file is empty") != std::string::npos);
    const auto unknown = run_on("a,c\n1,2\n");
    CHECK(unknown.diagnostics.format().find("column 'b' is not in") != std::string::npos);
    CHECK(unknown.diagnostics.format().find("columns: a, c") != std::string::npos);
    // Independent problems of one block come together (StartContext::problem).
    const auto many = run_on("a,b\n1,2\n", {"src.columns=[\"b\", 0]", "src.delimiter=;;",
                                            "src.units=[\"x\", \"y\", \"z\"]"});
    CHECK(many.diagnostics.size() == 3);
    CHECK(many.diagnostics.format().find("not 0") != std::string::npos);
    CHECK(many.diagnostics.format().find("delimiter: must be exactly one character") !=
          std::string::npos);
    CHECK(many.diagnostics.format().find("units: has 3 entries for 2 columns") !=
          std::string::npos);
    // Every unknown column in one pass.
    const auto both = run_on("x,y\n1,2\n", {"src.columns=[\"a\", \"b\"]"});
    CHECK(both.diagnostics.format().find("columns 'a', 'b' are not in") != std::string::npos);
    const auto dir = temp_folder();
    const auto missing = run_graph(csv_graph, {}, 0, true, dir);
    CHECK(missing.diagnostics.format().find("input file") != std::string::npos);
    std::filesystem::create_directory(dir / "data.csv");
    CHECK(run_graph(csv_graph, {}, 0, true, dir).diagnostics.format().find("is a folder") !=
          std::string::npos);
}

TEST_CASE("a time column makes an irregular stream and must increase") {
    const char* timed = timed_graph;
    const auto dir = temp_folder();
    write_file(dir / "data.csv", "t,b\n0,1\n10,2\n30,3\n31,4\n");
    const auto ok = run_graph(timed, {}, 3, false, dir);
    REQUIRE_MESSAGE(ok.error.empty(), (ok.error + ok.diagnostics.format()));
    const auto rows = read_csv_numbers(dir / "o.csv");
    REQUIRE(rows.size() == 4);
    CHECK(rows[2][0] == doctest::Approx(0.030).scale(0));
    CHECK(rows[3][0] == doctest::Approx(0.031).scale(0));

    write_file(dir / "data.csv", "t,b\n0,1\n10,2\n10,3\n5,4\n40,5\n");
    CHECK(run_graph(timed, {}, 3, false, dir)
              .error.find("data.csv:4: column 't': time 0.01 s repeats the previous row's") !=
          std::string::npos);
    const auto dropped = run_graph(timed, {"src.bad_time=drop"}, 3, false, dir);
    REQUIRE(dropped.error.empty());
    CHECK(figure(dropped.result, "src", "dropped_rows") == 2);
    CHECK(read_csv_numbers(dir / "o.csv").size() == 3);
}

TEST_CASE("binary source: float32 and float64, truncated files") {
    const auto dir = temp_folder();
    {
        std::ofstream f(dir / "d.bin", std::ios::binary);
        for (int i = 0; i < 10; ++i) {
            const double x = i, y = -2.0 * i;
            f.write(reinterpret_cast<const char*>(&x), 8);
            f.write(reinterpret_cast<const char*>(&y), 8);
        }
        std::ofstream g(dir / "f.bin", std::ios::binary);
        for (int i = 0; i < 10; ++i) {
            const float x = 0.5f * static_cast<float>(i);
            g.write(reinterpret_cast<const char*>(&x), 4);
        }
    }
    const char* graph = R"([graph]
connections = ["src.y -> st.in"]
[blocks.src]
type = "binary_source"
path = "d.bin"
channels = ["x", "y"]
sample_rate_hz = 10.0
[blocks.st]
type = "stats"
)";
    const auto o = run_graph(graph, {}, 3, false, dir);
    REQUIRE_MESSAGE(o.error.empty(), (o.error + o.diagnostics.format()));
    CHECK(figure(o.result, "st", "mean") == doctest::Approx(-9.0));
    const auto f = run_graph(
        graph,
        {"src.path=" + (dir / "f.bin").string(), "src.format=float32", "src.channels=[\"y\"]"}, 4,
        false, dir);
    REQUIRE(f.error.empty());
    CHECK(figure(f.result, "st", "mean") == doctest::Approx(2.25));
    std::filesystem::resize_file(dir / "d.bin", 10 * 16 - 3);
    CHECK(run_graph(graph, {}, 3, false, dir).diagnostics.format().find("not a whole number") !=
          std::string::npos);
}

TEST_CASE("csv_source reads RFC 4180 quoting, strtod's numbers, a BOM and decimal commas") {
    const auto dir = temp_folder();
    write_file(dir / "data.csv",
               "\xEF\xBB\xBF\"speed, m/s\",\"b\"\n\"1.5\",+2.5E+2\n \"2\" ,-1e-1\n3,\"x\"\"y\"\n");
    const char* graph = R"([graph]
connections = ["src.speed__m_s -> out.a", "src.b -> out.b"]
[blocks.src]
type = "csv_source"
path = "data.csv"
columns = ["speed, m/s", "b"]
sample_rate_hz = 1.0
[blocks.out]
type = "csv_sink"
path = "o.csv"
columns = ["a", "b"]
)";
    // Row 3's "x""y" is not a number: the error quotes it, with its line.
    const auto bad = run_graph(graph, {}, 0, false, dir);
    CHECK(bad.error.find("data.csv:4: column 2 (b): not a number: 'x\"\"y'") != std::string::npos);
    write_file(dir / "data.csv",
               "\xEF\xBB\xBF\"speed, m/s\",\"b\"\n\"1.5\",+2.5E+2\n \"2\" ,-1e-1\n");
    const auto ok = run_graph(graph, {}, 0, false, dir);
    REQUIRE_MESSAGE((ok.valid && ok.error.empty()), (ok.error + ok.diagnostics.format()));
    const auto rows = read_csv_numbers(dir / "o.csv");
    REQUIRE(rows.size() == 2);
    CHECK(rows[0][1] == 1.5);
    CHECK(rows[0][2] == 250.0);
    CHECK(rows[1][1] == 2.0);
    CHECK(rows[1][2] == -0.1);

    write_file(dir / "data.csv", "a;b\n1,5;2\n-0,25;1e3\n");
    const char* semicolons = R"([graph]
connections = ["src.a -> out.a", "src.b -> out.b"]
[blocks.src]
type = "csv_source"
path = "data.csv"
columns = ["a", "b"]
delimiter = ";"
decimal = "comma"
sample_rate_hz = 1.0
[blocks.out]
type = "csv_sink"
path = "o.csv"
columns = ["a", "b"]
)";
    const auto comma = run_graph(semicolons, {}, 0, false, dir);
    REQUIRE_MESSAGE((comma.valid && comma.error.empty()),
                    (comma.error + comma.diagnostics.format()));
    const auto c = read_csv_numbers(dir / "o.csv");
    REQUIRE(c.size() == 2);
    CHECK(c[0][1] == 1.5);
    CHECK(c[1][1] == -0.25);
    CHECK(c[1][2] == 1000.0);
    const auto clash = run_graph(semicolons, {"src.delimiter=,"}, 0, true, dir);
    CHECK(clash.diagnostics.format().find("a decimal comma needs another field delimiter") !=
          std::string::npos);
}

TEST_CASE("csv_source paths: several files are one recording, a missing sample at each seam") {
    const std::string three_files = "[\"a.csv\", \"b.csv\", \"c.csv\"]";
    const std::string timed = reading_files(timed_graph, three_files);
    const auto dir = temp_folder();
    write_file(dir / "a.csv", "t,b\n0,1\n10,2\n20,3\n");
    write_file(dir / "b.csv", "b,t\n4,0\n5,10\n"); // its clock starts again, columns reordered
    write_file(dir / "c.csv", "t,b\n500,6\n510,7\n");
    // Times go on one nominal step (10 ms, the first file's median) after the seam's sample.
    const std::vector<std::array<double, 2>> expected = {{0.000, 1},   {0.010, 2}, {0.020, 3},
                                                         {0.030, NAN}, {0.040, 4}, {0.050, 5},
                                                         {0.060, NAN}, {0.070, 6}, {0.080, 7}};
    for (std::size_t chunk : {1, 2, 3, 4096}) {
        CAPTURE(chunk);
        const auto ok = run_graph(timed, {}, chunk, false, dir);
        REQUIRE_MESSAGE(ok.error.empty(), (ok.error + ok.diagnostics.format()));
        CHECK(figure(ok.result, "src", "files") == 3);
        const auto rows = read_csv_numbers(dir / "o.csv");
        REQUIRE(rows.size() == expected.size());
        for (std::size_t i = 0; i < rows.size(); ++i) {
            CHECK(rows[i][0] == doctest::Approx(expected[i][0]).epsilon(1e-12));
            if (std::isnan(expected[i][1]))
                CHECK(std::isnan(rows[i][1]));
            else
                CHECK(rows[i][1] == expected[i][1]);
        }
    }

    // Without a time column: the same seams in a uniform stream.
    write_file(dir / "c.csv", "t,b\n500,6\n");
    const auto plain = run_graph(reading_files(csv_graph, three_files), {}, 2, false, dir);
    REQUIRE_MESSAGE(plain.error.empty(), (plain.error + plain.diagnostics.format()));
    CHECK(figure(plain.result, "st", "count") == 6);
    CHECK(figure(plain.result, "st", "nan_count") == 2);
    CHECK(figure(plain.result, "st", "mean") == doctest::Approx(21.0 / 6));
    CHECK(figure(plain.result, "st", "first") == 1);
    CHECK(figure(plain.result, "st", "last") == 6);
    // Rows skipped for a missing value are counted over all the files.
    write_file(dir / "a.csv", "t,b\n0,\n10,2\n");
    write_file(dir / "b.csv", "t,b\n0,4\n10,\n20,5\n");
    const auto skipping = run_graph(reading_files(csv_graph, "[\"a.csv\", \"b.csv\"]"),
                                    {"src.missing=skip_row"}, 2, false, dir);
    REQUIRE_MESSAGE(skipping.error.empty(), skipping.error);
    CHECK(figure(skipping.result, "src", "skipped_rows") == 2);
    CHECK(figure(skipping.result, "st", "count") == 3);

    // A column missing from a later file stops the run before it starts, naming that file.
    write_file(dir / "c.csv", "t,x\n500,6\n");
    const auto bad = run_graph(timed, {}, 0, true, dir);
    CHECK_FALSE(bad.valid);
    CHECK(bad.diagnostics.format().find("c.csv") != std::string::npos);
    CHECK(bad.diagnostics.format().find("column 'b' is not in") != std::string::npos);
    // A file of the list that is not there, and path with paths.
    const auto absent = run_graph(
        timed, {"src.paths=[\"" + (dir / "a.csv").string() + "\", \"d.csv\"]"}, 0, true, dir);
    CHECK(absent.diagnostics.format().find("d.csv' not found") != std::string::npos);
    const auto both = run_graph(timed, {"src.path=" + (dir / "a.csv").string()}, 0, true, dir);
    CHECK(both.diagnostics.format().find("path or paths, not both") != std::string::npos);
}
