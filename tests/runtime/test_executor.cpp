// The executor: chunking never changes results; fan-out, alignment, rate changes, whole-record
// output and end of stream behave as documented; a stuck block is reported, not waited for.
#include "graph_test_support.hpp"

#include <doctest/doctest.h>

using namespace sensorflow;
using namespace sensorflow::testing;

namespace {

// A graph with fan-out, a two-input block, decimation, interpolation and a whole-record block.
const char* mixed_graph = R"([graph]
connections = [
  "sig.out -> sum.a", "noise.out -> sum.b",
  "sum.out -> k.in", "sum.out -> dec.in", "sum.out -> rev.in",
  "k.out -> file.scaled", "sum.out -> file.raw", "k.out -> st.in",
  "dec.out -> rep.in", "rep.out -> dfile.x", "rev.out -> rfile.x",
]
[blocks.sig]
type = "sine"
samples = 10007
frequency_hz = 3.0
[blocks.noise]
type = "white_noise"
samples = 10007
seed = 3
[blocks.sum]
type = "add"
[blocks.k]
type = "gain"
k = 0.25
[blocks.dec]
type = "keep_every"
factor = 3
[blocks.rep]
type = "repeat"
factor = 2
[blocks.rev]
type = "reverse"
[blocks.st]
type = "stats"
[blocks.file]
type = "csv_sink"
path = "main.csv"
columns = ["raw", "scaled"]
[blocks.dfile]
type = "csv_sink"
path = "decimated.csv"
columns = ["x"]
[blocks.rfile]
type = "csv_sink"
path = "reversed.csv"
columns = ["x"]
)";

} // namespace

TEST_CASE("results are bit-identical for chunk sizes 1, 7 and 4096") {
    std::vector<std::array<std::string, 3>> outputs;
    std::vector<double> means;
    for (std::size_t chunk : {1u, 7u, 4096u}) {
        const auto dir = temp_folder();
        const GraphOutcome o = run_graph(mixed_graph, {}, chunk, false, dir);
        REQUIRE_MESSAGE(o.valid, o.diagnostics.format());
        REQUIRE_MESSAGE(o.error.empty(), o.error);
        outputs.push_back({file_text(dir / "main.csv"), file_text(dir / "decimated.csv"),
                           file_text(dir / "reversed.csv")});
        means.push_back(figure(o.result, "st", "mean"));
    }
    for (std::size_t i = 1; i < outputs.size(); ++i) {
        CHECK(outputs[i][0] == outputs[0][0]);
        CHECK(outputs[i][1] == outputs[0][1]);
        CHECK(outputs[i][2] == outputs[0][2]);
        CHECK(means[i] == means[0]);
    }
}

TEST_CASE("fan-out, decimation, interpolation and whole-record output carry the right samples") {
    const auto dir = temp_folder();
    const GraphOutcome o = run_graph(mixed_graph, {}, 64, false, dir);
    REQUIRE(o.error.empty());
    const auto main = read_csv_numbers(dir / "main.csv");
    const auto dec = read_csv_numbers(dir / "decimated.csv");
    const auto rev = read_csv_numbers(dir / "reversed.csv");
    REQUIRE(main.size() == 10007);
    for (std::size_t i = 0; i < main.size(); i += 97) {
        CHECK(main[i][2] == doctest::Approx(0.25 * main[i][1]).epsilon(1e-15).scale(0));
        CHECK(main[i][0] == doctest::Approx(i / 100.0));
    }
    // ceil(10007 / 3) kept samples, each repeated twice, at 100 / 3 * 2 Hz.
    REQUIRE(dec.size() == 2 * 3336);
    for (std::size_t j = 0; j < dec.size(); j += 41) CHECK(dec[j][1] == main[3 * (j / 2)][1]);
    CHECK(dec[1][0] == doctest::Approx(1.0 / (200.0 / 3.0)).scale(0));
    REQUIRE(rev.size() == main.size());
    for (std::size_t i = 0; i < rev.size(); i += 113)
        CHECK(rev[i][1] == main[main.size() - 1 - i][1]);
    CHECK(figure(o.result, "st", "count") == 10007);
}

TEST_CASE("aligned inputs of different lengths end with the shorter one") {
    const GraphOutcome o = run_graph(R"([graph]
connections = ["a.out -> s.a", "b.out -> s.b", "s.out -> st.in"]
[blocks.a]
type = "constant"
value = 1.0
samples = 1000
[blocks.b]
type = "constant"
value = 2.0
samples = 777
[blocks.s]
type = "add"
[blocks.st]
type = "stats"
)",
                                     {}, 100);
    REQUIRE(o.error.empty());
    CHECK(figure(o.result, "st", "count") == 777);
    CHECK(figure(o.result, "st", "mean") == 3.0);
}

TEST_CASE("independent inputs") {
    const auto dir = temp_folder();
    const GraphOutcome o = run_graph(R"([graph]
connections = ["a.out -> z.a", "b.out -> z.b", "z.out -> f.x"]
[blocks.a]
type = "ramp"
samples = 50
[blocks.b]
type = "constant"
value = -1.0
samples = 30
[blocks.z]
type = "zip"
[blocks.f]
type = "csv_sink"
path = "zip.csv"
columns = ["x"]
time = false
)",
                                     {}, 7, false, dir);
    REQUIRE_MESSAGE(o.error.empty(), o.error);
    const auto rows = read_csv_numbers(dir / "zip.csv");
    REQUIRE(rows.size() == 60);
    CHECK(rows[0][0] == 0.0);
    CHECK(rows[1][0] == -1.0);
    CHECK(rows[58][0] == doctest::Approx(0.29).scale(0));
}

// x - reverse(x): the branch straight from the source waits for the whole record; before the
// executor spilled it, any recording of two chunks or more stalled.
const char* joined_with_own_input = R"([graph]
connections = [
  "sig.out -> sum.a", "noise.out -> sum.b",
  "sum.out -> rev.in", "sum.out -> d.a", "rev.out -> d.b",
  "sum.out -> z.a", "rev.out -> z.b",
  "sum.out -> file.raw", "d.out -> file.diff", "z.out -> zfile.x",
]
[blocks.sig]
type = "sine"
samples = 10007
frequency_hz = 3.0
[blocks.noise]
type = "white_noise"
samples = 10007
seed = 3
[blocks.sum]
type = "add"
[blocks.rev]
type = "reverse"
[blocks.d]
type = "subtract"
[blocks.z]
type = "zip"
[blocks.file]
type = "csv_sink"
path = "diff.csv"
columns = ["raw", "diff"]
[blocks.zfile]
type = "csv_sink"
path = "zip.csv"
columns = ["x"]
time = false
)";

TEST_CASE("a branch that waits for a whole-record block spills to disk, same samples any chunk") {
    std::vector<std::string> diffs, zips;
    for (std::size_t chunk : {1u, 7u, 256u, 4096u, 20000u}) {
        CAPTURE(chunk);
        const auto dir = temp_folder();
        const GraphOutcome o = run_graph(joined_with_own_input, {}, chunk, false, dir);
        REQUIRE_MESSAGE(o.valid, o.diagnostics.format());
        REQUIRE_MESSAGE(o.error.empty(), o.error);
        const auto rows = read_csv_numbers(dir / "diff.csv");
        REQUIRE(rows.size() == 10007);
        for (std::size_t i = 0; i < rows.size(); i += 89)
            CHECK(rows[i][2] == rows[i][1] - rows[rows.size() - 1 - i][1]);
        const auto zipped = read_csv_numbers(dir / "zip.csv");
        REQUIRE(zipped.size() == 2 * 10007);
        for (std::size_t i = 0; i < rows.size(); i += 97) {
            CHECK(zipped[2 * i][0] == rows[i][1]);
            CHECK(zipped[2 * i + 1][0] == rows[rows.size() - 1 - i][1]);
        }
        diffs.push_back(file_text(dir / "diff.csv"));
        zips.push_back(file_text(dir / "zip.csv"));
        // A record that fits in the buffers never waits on disk; a longer one says it did.
        if (chunk >= 10007) {
            CHECK(o.result.notes.empty());
        } else {
            REQUIRE(!o.result.notes.empty());
            CHECK(o.result.notes[0].find("'sum.out'") != std::string::npos);
        }
    }
    for (std::size_t i = 1; i < diffs.size(); ++i) {
        CHECK(diffs[i] == diffs[0]);
        CHECK(zips[i] == zips[0]);
    }
}

TEST_CASE("x - filtfilt(x) runs, and its filtfilt equals the filter run alone") {
    const std::string source = R"(
[blocks.x]
type = "white_noise"
std_dev = 1.0
sample_rate_hz = 100.0
samples = 30011
seed = 5
[blocks.lp]
type = "butterworth"
cutoff_hz = 5.0
zero_phase = true
)";
    const auto joined = temp_folder(), alone = temp_folder();
    const GraphOutcome o = run_graph(R"([graph]
connections = ["x -> lp -> d.b", "x -> d.a", "x -> f.raw", "lp -> f.low", "d -> f.high"]
[blocks.d]
type = "subtract"
[blocks.f]
type = "csv_sink"
path = "split.csv"
columns = ["raw", "low", "high"]
)" + source,
                                     {}, 1000, false, joined);
    REQUIRE_MESSAGE(o.error.empty(), o.error);
    const GraphOutcome a = run_graph(R"([graph]
connections = ["x -> lp -> f.low"]
[blocks.f]
type = "csv_sink"
path = "low.csv"
columns = ["low"]
)" + source,
                                     {}, 1000, false, alone);
    REQUIRE_MESSAGE(a.error.empty(), a.error);
    const auto rows = read_csv_numbers(joined / "split.csv");
    const auto low = read_csv_numbers(alone / "low.csv");
    REQUIRE(rows.size() == 30011);
    REQUIRE(low.size() == rows.size());
    for (std::size_t i = 0; i < rows.size(); ++i) {
        CHECK(rows[i][2] == low[i][1]);
        CHECK(rows[i][3] == rows[i][1] - rows[i][2]);
    }
}

TEST_CASE("an irregular stream spills its timestamps with its samples") {
    const auto dir = temp_folder();
    std::string csv = "t,x\n";
    double t = 0;
    for (int i = 0; i < 3000; ++i) {
        t += 0.01 + 0.003 * (i % 7);
        csv += std::to_string(t) + "," + std::to_string(i * 0.5 - 100) + "\n";
    }
    write_file(dir / "irregular.csv", csv);
    const GraphOutcome o = run_graph(R"([graph]
connections = ["src.x -> rev.in", "src.x -> d.a", "rev.out -> d.b", "src.x -> f.raw",
               "d.out -> f.diff"]
[blocks.src]
type = "csv_source"
path = "irregular.csv"
columns = ["x"]
time_column = "t"
[blocks.rev]
type = "reverse"
[blocks.d]
type = "subtract"
[blocks.f]
type = "csv_sink"
path = "out.csv"
columns = ["raw", "diff"]
)",
                                     {}, 100, false, dir);
    REQUIRE_MESSAGE(o.valid, o.diagnostics.format());
    REQUIRE_MESSAGE(o.error.empty(), o.error);
    CHECK(!o.result.notes.empty());
    const auto in = read_csv_numbers(dir / "irregular.csv");
    const auto rows = read_csv_numbers(dir / "out.csv");
    REQUIRE(rows.size() == 3000);
    for (std::size_t i = 0; i < rows.size(); ++i) {
        CHECK(rows[i][0] == in[i][0]);
        CHECK(rows[i][2] == in[i][1] - in[rows.size() - 1 - i][1]);
    }
}

TEST_CASE("a block that makes no progress stops the run with its name") {
    const GraphOutcome o =
        run_graph("[graph]\nconnections=[\"s -> n\"]\n[blocks.s]\ntype=\"stuck\"\n"
                  "[blocks.n]\ntype=\"null\"\n");
    CHECK(o.valid);
    CHECK(o.error.find("stopped making progress") != std::string::npos);
    CHECK(o.error.find("'s'") != std::string::npos);
}

TEST_CASE("a failed run leaves no output file behind") {
    const auto dir = temp_folder();
    write_file(dir / "bad.csv", "t,x\n0,1\n1,2\n2,oops\n3,4\n");
    const GraphOutcome o = run_graph(R"([graph]
connections = ["src.x -> out.x"]
[blocks.src]
type = "csv_source"
path = "bad.csv"
columns = ["x"]
sample_rate_hz = 1.0
[blocks.out]
type = "csv_sink"
path = "out.csv"
columns = ["x"]
)",
                                     {}, 1, false, dir);
    CHECK(o.error.find("bad.csv:4: column 2 (x): not a number: 'oops'") != std::string::npos);
    std::size_t files = 0;
    for (const auto& entry : std::filesystem::directory_iterator(dir)) {
        files++;
        CHECK(entry.path().filename().string().find("out.csv") == std::string::npos);
    }
    CHECK(files == 2); // graph.toml and bad.csv
}

TEST_CASE("a block that leaves part of its output unwritten is caught in debug builds") {
    const auto o = run_graph(R"([graph]
connections = ["s -> h -> n"]
[blocks.s]
type = "constant"
value = 1.0
samples = 100
[blocks.h]
type = "half_writer"
[blocks.n]
type = "null"
)");
#ifndef NDEBUG
    CHECK(o.error.find("block 'h' (half_writer): output 'out' sample 50 was never written, "
                       "though the block produced 100 samples (plugin error)") !=
          std::string::npos);
#else
    CHECK(o.error.empty()); // release builds skip the check: it costs a pass per output
#endif
}

TEST_CASE("the plan states the length of a decimated stream; an empty block type is an error") {
    runtime::GraphRequest request;
    request.graph = write_file(temp_folder() / "g.toml", R"([graph]
connections = ["s -> d -> n"]
[blocks.s]
type = "constant"
value = 1.0
samples = 3000
sample_rate_hz = 100.0
[blocks.d]
type = "keep_every"
factor = 7
[blocks.n]
type = "null"
)");
    request.options.dry_run = true;
    const runtime::Plan plan = runtime::prepare_graph(request, built_plugins());
    REQUIRE(plan.blocks[1].name == "d");
    CHECK(plan.blocks[1].outputs[0].length == std::optional<std::uint64_t>(429)); // ceil(3000 / 7)
    const auto empty = graph_errors("[graph]\nconnections = [\"a -> b\"]\n[blocks.a]\ntype = "
                                    "\"\"\n[blocks.b]\ntype = \"null\"\n");
    CHECK(empty.format().find("block 'a' has an empty type") != std::string::npos);
    CHECK(empty.format().find("hint: write its type") != std::string::npos);
    const auto unknown = graph_errors("[graph]\nconnections = [\"a -> b\"]\n[blocks.a]\ntype = "
                                      "\"zzzzzzzzzzzzz\"\n[blocks.b]\ntype = \"null\"\n");
    CHECK(unknown.format().find("hint: (see `sensorflow blocks`)") != std::string::npos);
}

TEST_CASE("a block that says its output has no missing sample is believed, and checked in debug "
          "builds") {
    const auto dir = temp_folder();
    write_file(dir / "data.csv", "x\n1\n2\n\n4\n");
    const std::string graph = R"([graph]
connections = ["s -> c -> n"]
[blocks.s]
type = "csv_source"
path = "data.csv"
columns = ["x"]
sample_rate_hz = 1.0
[blocks.c]
type = "no_missing_claim"
[blocks.n]
type = "null"
)";
    const auto o = run_graph(graph, {}, 0, false, dir);
#ifndef NDEBUG
    CHECK(o.error.find("block 'c' (no_missing_claim): output 'out' has a missing sample though "
                       "the block said it had none (plugin error)") != std::string::npos);
#else
    // Release builds take the block's word: only the source's stream reports the gap.
    REQUIRE(o.error.empty());
    std::size_t reports = 0;
    for (const auto& m : o.result.missing) reports += m.block == "n" ? 1 : 0;
    CHECK(reports == 0);
#endif
}
