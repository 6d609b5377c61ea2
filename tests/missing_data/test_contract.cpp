// The contract itself: every shipped block declares its policy, `describe` and plans show it,
// the runtime counts what each block input met and reports it identically for any chunk size,
// and on_missing = "hold" / "fail" and strict runs do what they say.
#include "missing_data_support.hpp"

#include "runtime/plan_text.hpp"

#include <doctest/doctest.h>

#include <cmath>
#include <sstream>

using namespace sensorflow;
using namespace sensorflow::testing;

namespace {

const char* gain_graph = R"([graph]
connections = ["src.x -> g -> out.x"]
[blocks.src]
type = "csv_source"
path = "data.csv"
columns = ["x", "y"]
sample_rate_hz = 100.0
[blocks.g]
type = "gain"
k = 2.0
[blocks.out]
type = "csv_sink"
path = "o.csv"
columns = ["x"]
)";

std::filesystem::path gapped_folder(const GappedSignal& s) {
    const auto dir = temp_folder();
    write_columns(dir / "data.csv", {"x", "y"}, {s.gapped, s.clean});
    return dir;
}

} // namespace

TEST_CASE("every shipped block with inputs declares what it does with missing samples") {
    std::size_t checked = 0;
    for (const auto& [type, block] : built_plugins().blocks()) {
        const BlockSpec& spec = block.spec;
        if (spec.kind() == BlockKind::source) continue;
        CAPTURE(type);
        CHECK(spec.missing.policy != MissingPolicy::undeclared);
        CHECK(spec.missing.policy != MissingPolicy::hold); // the runtime's, never a block's
        CHECK(spec.missing.policy != MissingPolicy::fail);
        CHECK(spec.missing.doc.size() > 20);
        const ParamSpec* p = spec.find_param("on_missing");
        REQUIRE(p != nullptr);
        REQUIRE(p->default_value.has_value());
        CHECK(p->default_value->as_string() == missing_policy_name(spec.missing.policy));
        CHECK(p->choices.size() == 3);
        std::ostringstream text;
        runtime::print_block_spec(block, text);
        CHECK(text.str().find(std::string("missing samples: ") +
                              missing_policy_name(spec.missing.policy)) != std::string::npos);
        ++checked;
    }
    CHECK(checked >= 30);
}

TEST_CASE("split_at_restarts: pieces at the first valid sample after missing ones") {
    const double nan = missing_sample;
    const std::vector<double> x = {nan, 1, 2, nan, nan, 3, 4, nan};
    std::vector<std::string> pieces;
    bool after = false;
    split_at_restarts(
        std::span<const double>(x), after, [&](std::size_t b, std::size_t e, bool restart) {
            pieces.push_back(std::to_string(b) + "-" + std::to_string(e) + (restart ? "r" : ""));
        });
    CHECK(pieces == std::vector<std::string>{"0-1", "1-5r", "5-8r"});
    CHECK(after);
    // Cut anywhere, the restart points are the same.
    std::vector<std::size_t> restarts;
    after = false;
    for (std::size_t i = 0; i < x.size(); ++i)
        split_at_restarts(std::span<const double>(x).subspan(i, 1), after,
                          [&](std::size_t, std::size_t, bool restart) {
                              if (restart) restarts.push_back(i);
                          });
    CHECK(restarts == std::vector<std::size_t>{1, 5});
}

TEST_CASE("the run reports what each block input met, the same for every chunk size") {
    const GappedSignal s = gapped_signal();
    const auto dir = gapped_folder(s);
    std::string reference;
    for (std::size_t chunk : {1u, 7u, 4096u}) {
        CAPTURE(chunk);
        const auto o = run_graph(gain_graph, {}, chunk, false, dir);
        REQUIRE_MESSAGE((o.valid && o.error.empty()), (o.error + o.diagnostics.format()));
        REQUIRE(o.result.missing.size() == 2); // g.in and out.x
        const runtime::MissingDataReport& g = o.result.missing[0];
        CHECK(g.block == "g");
        CHECK(g.port == "in");
        CHECK(g.stream == "src.x");
        CHECK(g.policy == "propagate");
        CHECK(g.missing == 110);
        CHECK(g.gaps == 5);
        CHECK(g.longest == 100);
        CHECK(g.longest_at.index == 3000);
        CHECK(g.longest_at.time_s == doctest::Approx(30.0));
        CHECK(g.first.index == 0);
        CHECK(o.result.missing[1].stream == "g.out");
        CHECK(o.result.missing[1].missing == 110);
        CHECK(figure(o.result, "g", "in.missing_samples") == 110);
        CHECK(figure(o.result, "g", "in.missing_gaps") == 5);
        CHECK(figure(o.result, "g", "in.longest_gap_samples") == 100);
        std::string lines;
        for (const auto& r : o.result.missing)
            for (const auto& l : r.lines()) lines += l + "\n";
        CHECK(lines.find("110 samples missing in 5 gaps; first at sample 0 (t = 0 s), longest "
                         "100 samples at sample 3000 (t = 30 s)") != std::string::npos);
        if (reference.empty()) reference = lines;
        CHECK(lines == reference);
        // propagate: the output is missing exactly where the input is.
        CHECK(missing_positions(read_column(dir / "o.csv", "x")) == missing_positions(s.gapped));
    }
    // Nothing missing, nothing reported.
    write_columns(dir / "data.csv", {"x", "y"}, {s.clean, s.clean});
    const auto clean = run_graph(gain_graph, {}, 0, false, dir);
    REQUIRE(clean.error.empty());
    CHECK(clean.result.missing.empty());
}

TEST_CASE("on_missing = hold and fail, applied by the runtime; invalid choices") {
    const GappedSignal s = gapped_signal();
    const auto dir = gapped_folder(s);
    for (std::size_t chunk : {3u, 4096u}) {
        const auto held = run_graph(gain_graph, {"g.on_missing=hold"}, chunk, false, dir);
        REQUIRE_MESSAGE(held.error.empty(), held.error);
        const auto y = read_column(dir / "o.csv", "x");
        CHECK(missing_positions(y) == std::vector<std::size_t>{0, 1, 2, 3, 4}); // nothing before
        CHECK(y[1000] == 2 * s.clean[999]);
        CHECK(y[3099] == 2 * s.clean[2999]);
        CHECK(y[5999] == 2 * s.clean[5996]);
        CHECK(y[1001] == 2 * s.clean[1001]);
        CHECK(held.result.missing[0].policy == "hold");
        CHECK(held.result.missing[0].policy_text.find("last valid") != std::string::npos);
    }
    const auto failed = run_graph(gain_graph, {"g.on_missing=fail"}, 0, false, dir);
    CHECK(failed.error.find("input 'in' (from 'src.x'): sample 0 (t = 0 s) is missing") !=
          std::string::npos);
    CHECK_FALSE(std::filesystem::exists(dir / "o.csv.partial"));
    const auto bad = run_graph(gain_graph, {"g.on_missing=hodl"}, 0, true, dir);
    CHECK_FALSE(bad.valid);
    CHECK(bad.diagnostics.format().find("on_missing") != std::string::npos);
    CHECK(bad.diagnostics.format().find("hold") != std::string::npos);
}

TEST_CASE("strict runs: any missing sample is an error naming its stream and place") {
    const GappedSignal s = gapped_signal();
    auto v = s.clean;
    v[1234] = std::nan("");
    const auto dir = temp_folder();
    write_columns(dir / "data.csv", {"x", "y"}, {v, s.clean});
    const auto o = run_graph(gain_graph, {"graph.strict_missing=true"}, 0, false, dir);
    CHECK(o.error.find("'src.x' has a missing (NaN) sample at sample 1234 (t = 12.34 s)") !=
          std::string::npos);
    CHECK_FALSE(std::filesystem::exists(dir / "o.csv"));
    const std::string strict_graph =
        std::string(gain_graph).replace(0, 7, "[graph]\nstrict_missing = true");
    const auto in_file = run_graph(strict_graph, {}, 0, false, dir);
    CHECK(in_file.error.find("strict") != std::string::npos);
    const auto typo = run_graph(std::string(gain_graph).replace(0, 7, "[graph]\nstrict = true"), {},
                                0, true, dir);
    CHECK(typo.diagnostics.format().find("strict_missing") != std::string::npos);
}

TEST_CASE("plans show each block's policy; time gaps of irregular streams are reported") {
    const auto dir = temp_folder();
    std::vector<double> t, x;
    for (int i = 0; i < 1000; ++i) {
        t.push_back(i < 500 ? i * 0.01 : i * 0.01 + 1.0); // one second without samples
        x.push_back(std::sin(i * 0.01));
    }
    write_columns(dir / "data.csv", {"t", "x"}, {t, x});
    const char* graph = R"([graph]
connections = ["src.x -> lp -> n"]
[blocks.src]
type = "csv_source"
path = "data.csv"
columns = ["x"]
time_column = "t"
[blocks.lp]
type = "resample"
rate_hz = 100.0
max_gap_s = 0.05
[blocks.n]
type = "null"
)";
    const auto o = run_graph(graph, {}, 0, false, dir);
    REQUIRE_MESSAGE(o.error.empty(), o.error);
    REQUIRE(o.result.missing.size() == 2);
    CHECK(o.result.missing[0].time_gaps == 1);
    CHECK(o.result.missing[0].longest_time_gap_s == doctest::Approx(1.01));
    CHECK(o.result.missing[0].longest_time_gap_at.index == 499);
    // resample turned the hole into missing samples (its grid points in the gap): 100 of them.
    CHECK(o.result.missing[1].stream == "lp.out");
    CHECK(o.result.missing[1].missing == 100);

    runtime::GraphRequest request;
    request.graph = write_file(dir / "g.toml", graph);
    request.options.dry_run = true;
    const runtime::Plan plan = runtime::prepare_graph(request, built_plugins());
    std::ostringstream text;
    runtime::print_plan(plan, text);
    CHECK(text.str().find("missing samples: bridge: missing samples are skipped") !=
          std::string::npos);
    CHECK(text.str().find("on_missing = \"bridge\"   (default)") != std::string::npos);
}

TEST_CASE("the channels of one input that met the same missing samples are told once") {
    runtime::MissingDataReport x;
    x.block = "fit";
    x.type = "sphere_fit";
    x.port = "in[x]";
    x.stream = "src.accel[x]";
    x.policy = "skip";
    x.policy_text = "left out";
    x.missing = 4;
    x.gaps = 4;
    x.longest = 1;
    x.first = {10, 0.1};
    x.longest_at = {10, 0.1};
    x.listed = {{{10, 0.1}, 1}, {{20, 0.2}, 1}, {{30, 0.3}, 1}, {{40, 0.4}, 1}};
    x.time_gaps = 7; // a stream's time gaps come with its first channel only
    x.longest_time_gap_s = 0.25;
    runtime::MissingDataReport y = x, z = x;
    y.port = "in[y]";
    y.stream = "src.accel[y]";
    y.time_gaps = 0;
    z.port = "in[z]";
    z.stream = "src.accel[z]";
    z.time_gaps = 0;
    auto text = [](const std::vector<runtime::MissingDataReport>& r) {
        std::string all;
        for (const std::string& line : runtime::missing_data_text(r)) all += line + "\n";
        return all;
    };
    const std::string merged = text({x, y, z});
    CHECK(merged.find("missing data met by 1 block input(s):") == 0);
    CHECK(merged.find("fit (sphere_fit) input 'in[x,y,z]' from src.accel[x,y,z]: 4 samples") !=
          std::string::npos);
    CHECK(merged.find("7 time gaps") != std::string::npos);
    // A channel that met other samples is told apart, as is each block applied per channel.
    z.listed[3].start = {41, 0.41};
    CHECK(text({x, y, z}).find("missing data met by 2 block input(s)") == 0);
    runtime::MissingDataReport lp_x = x, lp_y = y;
    lp_x.block = "lp[x]";
    lp_x.port = lp_y.port = "in";
    lp_y.block = "lp[y]";
    CHECK(text({lp_x, lp_y}).find("lp[x,y] (sphere_fit) input 'in' from src.accel[x,y]") !=
          std::string::npos);
    CHECK(text({}).empty());
}
