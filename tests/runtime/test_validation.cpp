// Every kind of graph error, each with the file, line and column it points at.
#include "graph_test_support.hpp"

#include <doctest/doctest.h>

using namespace sensorflow;
using sensorflow::testing::graph_errors;

namespace {

const runtime::Diagnostic* find(const runtime::Diagnostics& d, const std::string& text) {
    for (const auto& item : d.items())
        if (item.message.find(text) != std::string::npos) return &item;
    return nullptr;
}

void check_at(const runtime::Diagnostics& d, const std::string& text, unsigned line,
              unsigned column, const std::string& hint = {}) {
    const runtime::Diagnostic* item = find(d, text);
    INFO("looking for '" << text << "' in:\n" << d.format());
    REQUIRE(item != nullptr);
    CHECK(item->where.line == line);
    CHECK(item->where.column == column);
    CHECK(item->where.file.ends_with("graph.toml"));
    if (!hint.empty()) CHECK(item->hint.find(hint) != std::string::npos);
}

const char* valid_graph = R"([graph]
connections = ["src.out -> k.in", "k.out -> sink.in"]

[blocks.src]
type = "sine"
samples = 100

[blocks.k]
type = "gain"
k = 2.0

[blocks.sink]
type = "stats"
)";

} // namespace

TEST_CASE("a valid graph has no errors") {
    const auto d = graph_errors(valid_graph);
    CHECK_MESSAGE(d.empty(), d.format());
}

TEST_CASE("malformed TOML is located") {
    const auto d =
        graph_errors("[graph]\nconnections = [\"a -> b\"\n\n[blocks.a]\ntype = \"sine\"\n");
    REQUIRE(d.size() == 1);
    CHECK(d.items()[0].message.find("malformed TOML") != std::string::npos);
    CHECK(d.items()[0].where.line >= 2);
}

TEST_CASE("unknown block type suggests the nearest one") {
    std::string g = valid_graph;
    g.replace(g.find("type = \"gain\""), 13, "type = \"gian\"");
    const auto d = graph_errors(g);
    check_at(d, "unknown block type 'gian'", 9, 8, "did you mean 'gain'?");
}

TEST_CASE("unknown parameter suggests the nearest one") {
    std::string g = valid_graph;
    g.replace(g.find("samples = 100"), 13, "sampels = 100");
    check_at(graph_errors(g), "has no parameter 'sampels'", 6, 1, "did you mean 'samples'?");
}

TEST_CASE("wrong type, out of range, not one of the choices") {
    std::string g = valid_graph;
    g.replace(g.find("k = 2.0"), 7, "k = \"two\"");
    check_at(graph_errors(g), "k.k must be a number", 10, 5);

    std::string r = valid_graph;
    r.replace(r.find("samples = 100"), 13, "samples = 0");
    check_at(graph_errors(r), "src.samples = 0 is out of range", 6, 11, "1.0 <= samples");

    const auto c = graph_errors(
        std::string(valid_graph) +
            "\n[blocks.f]\ntype = \"csv_source\"\npath = \"graph.toml\"\ncolumns = [\"a\"]\n"
            "missing = \"skip_rows\"\nsample_rate_hz = 1.0\n"
            "[blocks.fs]\ntype = \"null\"\n",
        {});
    check_at(c, "is not one of", 19, 11, "did you mean 'skip_row'?");
}

TEST_CASE("missing required parameter, unconnected input, no sink") {
    const auto d =
        graph_errors("[blocks.f]\ntype = \"sphere_fit\"\n\n[blocks.s]\ntype = \"stats\"\n");
    check_at(d, "needs parameter 'path'", 1, 9);
    check_at(d, "input 's.in' is not connected", 4, 9, "graph.connections");

    const auto n = graph_errors("[blocks.src]\ntype = \"sine\"\n");
    check_at(n, "has no sink", 1, 1);
}

TEST_CASE("connections: unknown block and port, direction, fed twice") {
    const char* g = R"([graph]
connections = ["src.out -> k.in", "k.out -> snik.in", "k.output -> sink.in", "src.out -> k.in", "sink.in -> k.out"]

[blocks.src]
type = "sine"

[blocks.k]
type = "gain"

[blocks.sink]
type = "stats"
)";
    const auto d = graph_errors(g);
    check_at(d, "no block named 'snik'", 2, 45, "did you mean 'sink'?");
    check_at(d, "has no output 'output'", 2, 56, "did you mean 'out'?");
    check_at(d, "input 'k.in' is fed twice", 2, 90, "2:28");
    check_at(d, "has no output 'in'", 2, 98, "connections go from an output to an input");
}

TEST_CASE("a cycle names its blocks") {
    const char* g = R"([graph]
connections = ["src.out -> mix.a", "mix.out -> k1.in", "k1.out -> k2.in", "k2.out -> mix.b", "k2.out -> sink.in"]

[blocks.src]
type = "sine"

[blocks.mix]
type = "add"

[blocks.k1]
type = "gain"

[blocks.k2]
type = "gain"

[blocks.sink]
type = "stats"
)";
    const auto d = graph_errors(g);
    const runtime::Diagnostic* item = find(d, "cycle");
    REQUIRE(item != nullptr);
    INFO(item->message);
    CHECK(item->message.find("k1 -> k2 -> mix -> k1") != std::string::npos);
    CHECK(item->where.line == 2);
}

TEST_CASE("unit mismatch across an edge and rate mismatch at a multi-input block") {
    const char* g = R"([graph]
connections = ["a.out -> sum.a", "b.out -> sum.b", "sum.out -> sink.in"]

[blocks.a]
type = "sine"
sample_rate_hz = 100.0

[blocks.b]
type = "sine"
sample_rate_hz = 50.0

[blocks.sum]
type = "add"

[blocks.sink]
type = "stats"
)";
    check_at(graph_errors(g), "sample-rate mismatch at 'sum'", 2, 44, "resample");

    const char* u = R"([graph]
connections = ["a.out -> sum.a", "b.out -> sum.b", "sum.out -> sink.in"]
[blocks.a]
type = "sine"
unit = "deg/s"
[blocks.b]
type = "sine"
unit = "rad/s"
[blocks.sum]
type = "add"
[blocks.sink]
type = "stats"
)";
    check_at(graph_errors(u), "unit mismatch", 9, 9, "unit_convert");

    // A port that declares its unit: the edge into it is checked by the planner.
    const char* port = R"([graph]
connections = ["temp.out -> sink.temperature"]
[blocks.temp]
type = "constant"
unit = "K"
[blocks.sink]
type = "celsius_sink"
)";
    check_at(graph_errors(port),
             "unit mismatch: 'temp.out' carries K but 'sink.temperature' expects degC", 2, 29,
             "unit_convert");
    CHECK(graph_errors(port, {"temp.unit=degC"}).empty());
}

TEST_CASE("all errors are reported at once") {
    const char* g = R"([graph]
connections = ["src.out -> k.in", "k.out -> sink.in"]
[blocks.src]
type = "sine"
samples = -1
[blocks.k]
type = "gain"
gain = 2
[blocks.sink]
type = "statz"
)";
    const auto d = graph_errors(g);
    CHECK(d.size() >= 3);
    CHECK(find(d, "out of range"));
    CHECK(find(d, "no parameter 'gain'"));
    CHECK(find(d, "unknown block type 'statz'"));
    // A rejected block does not make its neighbours' inputs look unconnected.
    CHECK(!find(d, "is not connected"));
}

TEST_CASE("overrides from the command line") {
    CHECK(graph_errors(valid_graph, {"k.k=3"}).empty());
    const auto d = graph_errors(valid_graph, {"k.kk=3", "kk.k=1", "k.k=abc", "nodot"});
    CHECK(find(d, "has no parameter 'kk'"));
    CHECK(find(d, "no block named 'kk'"));
    CHECK(find(d, "k.k must be a number"));
    CHECK(find(d, "must look like block.param=value"));
    const runtime::Diagnostic* item = find(d, "k.k must be a number");
    REQUIRE(item);
    CHECK(item->where.file == "--set k.k=abc");
}

TEST_CASE("chunk size and graph keys") {
    CHECK(find(
        graph_errors(std::string("[graph]\nchunk_size = 0\n") + std::string(valid_graph).substr(8)),
        "chunk_size must be an integer"));
    const auto d =
        graph_errors("[grpah]\n[blocks.src]\ntype = \"sine\"\n[blocks.s]\ntype=\"null\"\n");
    CHECK(find(d, "unknown top-level key 'grpah'"));
    CHECK(find(d, "unknown top-level key")->hint.find("did you mean 'graph'?") !=
          std::string::npos);
}

TEST_CASE("a block's own configuration error is located at its parameter") {
    std::string g = valid_graph;
    g.replace(g.find("samples = 100"), 13, "samples = 100\nfrequency_hz = 80.0");
    check_at(graph_errors(g), "Nyquist", 7, 16);
}

TEST_CASE("parameter files are merged, and located when wrong") {
    const auto dir = sensorflow::testing::temp_folder();
    sensorflow::testing::write_file(dir / "calibration.toml", "[blocks.k]\nk = 4.0\n");
    std::string g = valid_graph;
    g.replace(0, 8, "[graph]\ninclude = [\"calibration.toml\"]\n");
    auto ok = sensorflow::testing::run_graph(g, {}, 0, false, dir);
    REQUIRE_MESSAGE(ok.valid, ok.diagnostics.format());
    CHECK(sensorflow::testing::figure(ok.result, "sink", "max") ==
          doctest::Approx(4.0).epsilon(1e-3));
    // --set still wins over an included value.
    auto set = sensorflow::testing::run_graph(g, {"k.k=1"}, 0, false, dir);
    CHECK(sensorflow::testing::figure(set.result, "sink", "max") ==
          doctest::Approx(1.0).epsilon(1e-3));

    sensorflow::testing::write_file(dir / "calibration.toml",
                                    "[blocks.kk]\nk = 4.0\n[blocks.k]\nkay = 1\n");
    const auto bad = sensorflow::testing::run_graph(g, {}, 0, true, dir).diagnostics;
    const auto* unknown_block = find(bad, "the graph has no block 'kk'");
    REQUIRE(unknown_block);
    CHECK(unknown_block->where.file.ends_with("calibration.toml"));
    CHECK(unknown_block->where.line == 1);
    const auto* unknown_param = find(bad, "has no parameter 'kay'");
    REQUIRE(unknown_param);
    CHECK(unknown_param->where.line == 4);

    std::filesystem::remove(dir / "calibration.toml");
    const auto missing = sensorflow::testing::run_graph(g, {}, 0, true, dir).diagnostics;
    const auto* m = find(missing, "included file");
    REQUIRE(m);
    CHECK(m->where.line == 2);
    CHECK(m->hint.find("run that graph first") != std::string::npos);
}

TEST_CASE("--set takes one value: text after it on another line is an error, quoted printably") {
    const auto d = graph_errors(R"([graph]
connections = ["s -> n"]
[blocks.s]
type = "constant"
value = 1.0
samples = 10
[blocks.n]
type = "null"
)",
                                {"s.samples=10\nx = 3"});
    REQUIRE(d.size() == 1);
    const std::string text = d.format();
    CHECK(text.find("--set s.samples=10\\nx = 3: error: the value of --set s.samples runs over "
                    "more than one line") != std::string::npos);
    CHECK(text.find('\n') == text.find("\n  hint")); // no raw newline before the hint
    CHECK(runtime::printable("a\tb\x01\x7f") == "a\\tb\\x01\\x7f");
}

TEST_CASE("two outputs on one path, and a port named twice, are errors at validation") {
    const auto d = graph_errors(R"([graph]
connections = ["s -> a", "s -> b", "s -> c.x"]
[blocks.s]
type = "constant"
value = 1.0
samples = 10
[blocks.a]
type = "stats"
path = "s.json"
[blocks.b]
type = "stats"
path = "s.json"
[blocks.c]
type = "csv_sink"
path = "c.csv"
columns = ["x", "x"]
)");
    const std::string text = d.format();
    CHECK(text.find(":12:8: error: 'b' writes '") != std::string::npos);
    CHECK(text.find("s.json', as 'a' does (") != std::string::npos);
    CHECK(text.find("one result would be lost") != std::string::npos);
    CHECK(text.find(":16:11: error: 'c': the port 'x' is named twice in columns") !=
          std::string::npos);
}
