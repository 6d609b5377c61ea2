// Every JSON file is valid JSON whatever its strings and numbers hold: quotes and control
// characters in units are escaped, and non-finite figures are null with a "non_finite" note.
#include "../runtime/graph_test_support.hpp"

#include <sensorflow/json.hpp>

#include <doctest/doctest.h>

using namespace sensorflow;
using namespace sensorflow::testing;
namespace fs = std::filesystem;

namespace {

Json parse_file(const fs::path& p) {
    return Json::parse(file_text(p)); // throws on invalid JSON
}

} // namespace

TEST_CASE("stats and sampling_report write valid JSON for hostile units and infinite values") {
    const fs::path dir = temp_folder();
    const GraphOutcome o = run_graph(R"([graph]
connections = ["s -> st", "s -> rep"]
[blocks.s]
type = "constant"
value = inf
samples = 10
unit = "in\"H2O\t\\ \u0001"
[blocks.st]
type = "stats"
path = "stats.json"
[blocks.rep]
type = "sampling_report"
path = "report.json"
)",
                                     {}, 0, false, dir);
    REQUIRE_MESSAGE(o.valid, o.diagnostics.format());
    REQUIRE_MESSAGE(o.error.empty(), o.error);
    const Json stats = parse_file(dir / "stats.json");
    CHECK(stats["unit"] == "in\"H2O\t\\ \u0001");
    CHECK(stats["count"] == 10.0);
    CHECK(stats["mean"].is_null());
    CHECK(stats["non_finite"].contains("mean"));
    CHECK(stats["non_finite"]["max"] == "inf");
    CHECK(!stats["non_finite"].contains("count"));
    const Json report = parse_file(dir / "report.json");
    CHECK(report["timing"] == "uniform");
}

TEST_CASE("JSON text: invalid UTF-8 is replaced, not a failure; NaN and -inf are named") {
    Json doc = {{"name", std::string("bad \xff byte")}};
    set_number(doc, "a", std::nan(""));
    set_number(doc, "b", -HUGE_VAL);
    set_number(doc, "c", 2.5);
    const Json back = Json::parse(json_text(doc));
    CHECK(back["name"].get<std::string>().find("bad ") == 0);
    CHECK(back["a"].is_null());
    CHECK(back["non_finite"]["a"] == "nan");
    CHECK(back["non_finite"]["b"] == "-inf");
    CHECK(back["c"] == 2.5);
}
