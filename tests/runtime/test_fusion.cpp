// Chains of sample-by-sample blocks run as one fused pass (runtime/elementwise_fusion.hpp): the
// results, the missing-data reports and the blocks' figures must be those of the blocks run one
// by one, bit for bit, at any chunk size.
#include "graph_test_support.hpp"

#include "runtime/plan_text.hpp"

#include <doctest/doctest.h>

#include <cmath>
#include <cstdio>
#include <sstream>

using namespace sensorflow;
using namespace sensorflow::testing;

namespace {

// An irregular recording with what breaks naive code: runs of missing samples (one across
// every chunk boundary of 7 and of 4096), infinities, signed zeros, a long time step.
std::filesystem::path fusion_recording() {
    const auto dir = temp_folder();
    std::string text = "t,x,y\n";
    double t = 0.0;
    for (int i = 0; i < 9000; ++i) {
        t += i == 5000 ? 0.5 : 0.01 + 0.002 * std::sin(0.37 * i);
        std::string x = std::to_string(40.0 * std::sin(0.01 * i) + 0.3 * std::cos(1.7 * i));
        std::string y = std::to_string(1.0 + 0.5 * std::cos(0.003 * i));
        if ((i >= 100 && i < 110) || (i >= 4090 && i < 4100) || i == 6 || i == 8191) x = "";
        if (i == 7000) x = "inf";
        if (i == 7001) x = "-inf";
        if (i == 7002) x = "-0.0";
        if (i == 2500 || (i >= 3000 && i < 3003)) y = "";
        char time[32];
        std::snprintf(time, sizeof time, "%.6f", t);
        text += std::string(time) + "," + x + "," + y + "\n";
    }
    write_file(dir / "data.csv", text);
    return dir;
}

const char* const source = "[blocks.src]\ntype = \"csv_source\"\npath = \"data.csv\"\n"
                           "columns = [\"x\", \"y\"]\nunits = [\"deg/s\", \"\"]\n"
                           "time_column = \"t\"\nsample_rate_hz = 100.0\n";

// Every fusable kind, the two-input ones entered at `a` and at `b`.
const std::string mixed_chain =
    std::string("[graph]\nconnections = [\"src.x -> g.in\", \"g -> o -> so -> p -> c\", "
                "\"c.out -> add.a\", \"src.y -> add.b\", \"src.y -> sub.a\", \"add -> sub.b\", "
                "\"sub -> mul.a\", \"src.y -> mul.b\", \"mul -> u\", \"u -> out.v\"]\n") +
    source +
    "[blocks.g]\ntype = \"gain\"\nk = 1.25\n"
    "[blocks.o]\ntype = \"offset\"\nc = -0.1\n"
    "[blocks.so]\ntype = \"scale_offset\"\nscale = 0.75\noffset = 0.2\n"
    "[blocks.p]\ntype = \"polynomial\"\ncoefficients = [0.1, 1.0, -0.02, 1e-4]\ncentre = 0.3\n"
    "[blocks.c]\ntype = \"clip\"\nmin = -20.0\nmax = 20.0\n"
    "[blocks.add]\ntype = \"add\"\n[blocks.sub]\ntype = \"subtract\"\n"
    "[blocks.mul]\ntype = \"multiply\"\n"
    "[blocks.u]\ntype = \"unit_convert\"\nto = \"rad/s\"\n"
    "[blocks.out]\ntype = \"csv_sink\"\npath = \"out.csv\"\ncolumns = [\"v\"]\n";

// Scales and shifts only: the fused pass's specialised loop.
const std::string affine_chain =
    std::string("[graph]\nconnections = [\"src.x -> g1 -> o1 -> g2 -> o2 -> so -> out.v\"]\n") +
    source +
    "[blocks.g1]\ntype = \"gain\"\nk = 1.25\n[blocks.o1]\ntype = \"offset\"\nc = 0.5\n"
    "[blocks.g2]\ntype = \"gain\"\nk = -0.75\n[blocks.o2]\ntype = \"offset\"\nc = -1.0\n"
    "[blocks.so]\ntype = \"scale_offset\"\nscale = 2.0\noffset = 0.0\n"
    "[blocks.out]\ntype = \"csv_sink\"\npath = \"out.csv\"\ncolumns = [\"v\"]\n";

struct Run {
    GraphOutcome outcome;
    std::string output, plan;
};

Run run(const std::filesystem::path& dir, const std::string& graph, bool fuse, std::size_t chunk,
        const std::vector<std::string>& overrides = {}) {
    write_file(dir / "graph.toml", graph);
    runtime::GraphRequest request;
    request.graph = dir / "graph.toml";
    request.options.output_dir = dir;
    request.options.chunk_size = chunk;
    request.options.fuse = fuse;
    request.options.overrides = overrides;
    Run r;
    r.outcome = run_graph_request(request);
    if (r.outcome.valid && r.outcome.error.empty()) r.output = file_text(dir / "out.csv");
    std::filesystem::remove(dir / "out.csv");
    request.options.dry_run = true;
    try {
        runtime::Plan plan = runtime::prepare_graph(request, built_plugins());
        std::ostringstream text;
        runtime::print_plan(plan, text);
        r.plan = text.str();
    } catch (const std::exception&) {
    }
    return r;
}

std::string missing_text(const runtime::RunResult& r) {
    std::string text;
    for (const auto& m : r.missing)
        text += m.block + " " + m.port + " " + m.stream + " " + std::to_string(m.missing) + " " +
                std::to_string(m.gaps) + " " + std::to_string(m.longest) + " " +
                std::to_string(m.first.index) + " " + std::to_string(m.longest_at.index) + " " +
                std::to_string(m.time_gaps) + "\n";
    return text;
}

// graph.toml in `dir`, strict about missing samples.
GraphOutcome strict_run(const std::filesystem::path& dir, bool fuse) {
    runtime::GraphRequest request;
    request.graph = dir / "graph.toml";
    request.options.output_dir = dir;
    request.options.strict_missing = true;
    request.options.fuse = fuse;
    return run_graph_request(request);
}

} // namespace

TEST_CASE("a fused chain gives the blocks' results bit for bit, at any chunk size") {
    const auto dir = fusion_recording();
    for (const std::string* graph : {&mixed_chain, &affine_chain}) {
        const Run apart = run(dir, *graph, false, 4096);
        REQUIRE_MESSAGE(apart.outcome.error.empty(),
                        (apart.outcome.error + apart.outcome.diagnostics.format()));
        INFO(apart.outcome.diagnostics.format());
        REQUIRE(apart.outcome.valid);
        REQUIRE(apart.output.size() > 9000 * 10);
        CHECK(apart.plan.find("fused") == std::string::npos);
        for (std::size_t chunk : {1, 7, 4096}) {
            CAPTURE(chunk);
            const Run fused = run(dir, *graph, true, chunk);
            REQUIRE(fused.outcome.error.empty());
            CHECK(fused.output == apart.output);
            CHECK(missing_text(fused.outcome.result) == missing_text(apart.outcome.result));
            if (graph == &mixed_chain) {
                CHECK(figure(fused.outcome.result, "c", "saturated_samples") ==
                      figure(apart.outcome.result, "c", "saturated_samples"));
                CHECK(figure(fused.outcome.result, "c", "saturated_samples") > 100);
            }
        }
    }
    // The reports are those of a run that met missing samples inside the chain too.
    const Run mixed = run(dir, mixed_chain, true, 4096);
    CHECK(missing_text(mixed.outcome.result).find("mul a sub.out") != std::string::npos);
    CHECK(mixed.plan.find("fused into one pass (--no-fuse runs them apart): g -> o -> so -> p -> "
                          "c -> add -> sub -> mul -> u") != std::string::npos);
}

TEST_CASE("only chains whose inner streams nobody else reads are fused") {
    const auto dir = fusion_recording();
    // A second reader of o's output, and clip's flag connected: the chain breaks at both.
    std::string graph = mixed_chain;
    const std::string tail = "\"u -> out.v\"]";
    graph.replace(graph.find(tail), tail.size(),
                  "\"u -> out.v\", \"o -> tap.v\", \"c.saturated -> flags.f\"]");
    graph += "[blocks.tap]\ntype = \"csv_sink\"\npath = \"tap.csv\"\ncolumns = [\"v\"]\n"
             "[blocks.flags]\ntype = \"csv_sink\"\npath = \"flags.csv\"\ncolumns = [\"f\"]\n";
    const Run fused = run(dir, graph, true, 7);
    REQUIRE_MESSAGE(fused.outcome.error.empty(), fused.outcome.error);
    CHECK(fused.plan.find(": g -> o\n") != std::string::npos);
    CHECK(fused.plan.find(": so -> p\n") != std::string::npos);
    CHECK(fused.plan.find(": add -> sub -> mul -> u\n") != std::string::npos);
    const std::string tap = file_text(dir / "tap.csv"), flags = file_text(dir / "flags.csv");
    const Run apart = run(dir, graph, false, 7);
    CHECK(fused.output == apart.output);
    CHECK(file_text(dir / "tap.csv") == tap);
    CHECK(file_text(dir / "flags.csv") == flags);
}

TEST_CASE("a strict run stops at the first missing sample of a fused chain's input") {
    const auto dir = fusion_recording();
    write_file(dir / "graph.toml", affine_chain);
    for (bool fuse : {true, false}) {
        const GraphOutcome o = strict_run(dir, fuse);
        INFO(o.error);
        CHECK(o.error.find("'src.x' has a missing (NaN) sample at sample 6") != std::string::npos);
        CHECK_FALSE(std::filesystem::exists(dir / "out.csv"));
    }
}

TEST_CASE("a strict run names the first stream of a fused chain that has a missing sample") {
    // 0 x inf is NaN: the chain's first inner stream gets the first missing sample.
    const auto dir = temp_folder();
    std::string text = "x\n";
    for (int i = 0; i < 50; ++i) text += i == 5 ? "inf\n" : std::to_string(0.1 * i) + "\n";
    write_file(dir / "data.csv", text);
    write_file(dir / "graph.toml",
               "[graph]\nconnections = [\"src.x -> g -> o -> g2 -> out.v\"]\n"
               "[blocks.src]\ntype = \"csv_source\"\npath = \"data.csv\"\ncolumns = [\"x\"]\n"
               "sample_rate_hz = 10.0\n[blocks.g]\ntype = \"gain\"\nk = 0.0\n"
               "[blocks.o]\ntype = \"offset\"\nc = 1.0\n[blocks.g2]\ntype = \"gain\"\nk = 2.0\n"
               "[blocks.out]\ntype = \"csv_sink\"\npath = \"out.csv\"\ncolumns = [\"v\"]\n");
    for (bool fuse : {true, false}) {
        CAPTURE(fuse);
        const GraphOutcome o = strict_run(dir, fuse);
        INFO(o.error);
        CHECK(o.error.find("'g.out' has a missing (NaN) sample at sample 5") != std::string::npos);
    }
}
