// Outputs as one transaction: a run's files appear together or not at all, a failure restores
// every previous file, temporaries never carry the target's name (so a 255-byte name works),
// nothing is left behind by an abandoned file, and a killed run's leftovers are removed by the
// next run.
#include "../runtime/graph_test_support.hpp"

#include <sensorflow/output_file.hpp>

#include <doctest/doctest.h>

#include <climits>
#include <unistd.h>

using namespace sensorflow;
using namespace sensorflow::testing;
namespace fs = std::filesystem;

namespace {

std::vector<std::string> hidden_files(const fs::path& dir) {
    std::vector<std::string> names;
    for (const auto& e : fs::recursive_directory_iterator(dir)) {
        const std::string name = e.path().filename().string();
        if (name.rfind(".sensorflow-", 0) == 0) names.push_back(name);
    }
    return names;
}

} // namespace

TEST_CASE("commit_all: every file appears, or every previous file stays as it was") {
    const fs::path dir = temp_folder();
    write_file(dir / "a.csv", "old a\n");
    fs::create_directories(dir / "blocked"); // a non-empty folder where an output would go
    write_file(dir / "blocked" / "inside", "x");
    OutputFile a(dir / "a.csv"), b(dir / "sub" / "b.json"), c(dir / "blocked");
    a.write("new a\n");
    b.write("{}\n");
    c.write("new c\n");
    OutputFile* all[] = {&a, &b, &c};
    try {
        OutputFile::commit_all(all);
        FAIL("renaming over a non-empty folder must fail");
    } catch (const Error& e) {
        CHECK(std::string(e.what()).find("every output of the run was left as it was") !=
              std::string::npos);
    }
    CHECK(file_text(dir / "a.csv") == "old a\n");
    CHECK(!fs::exists(dir / "sub" / "b.json"));
    CHECK(fs::is_directory(dir / "blocked"));
    CHECK(hidden_files(dir).empty());

    OutputFile a2(dir / "a.csv"), b2(dir / "sub" / "b.json");
    a2.write("new a\n");
    b2.write("{}\n");
    OutputFile* both[] = {&a2, &b2};
    OutputFile::commit_all(both);
    CHECK(file_text(dir / "a.csv") == "new a\n");
    CHECK(file_text(dir / "sub" / "b.json") == "{}\n");
    CHECK(hidden_files(dir).empty());
}

TEST_CASE("an abandoned output leaves nothing; a longest-possible name still commits") {
    const fs::path dir = temp_folder();
    {
        OutputFile f(dir / "never.csv");
        f.write(std::string(3 << 20, 'x')); // past the buffer: the temporary exists on disk
        CHECK(f.is_open());
    }
    CHECK(fs::is_empty(dir));
    const std::string longest(NAME_MAX, 'n');
    OutputFile f(dir / longest);
    f.write("1\n");
    f.commit();
    CHECK(file_text(dir / longest) == "1\n");
    CHECK(hidden_files(dir).empty());
    CHECK_THROWS_WITH_AS(OutputFile::check_writable(dir / (longest + "x"), {}),
                         doctest::Contains("at most 255"), ConfigError);
    CHECK_THROWS_WITH_AS(OutputFile::check_writable(dir / "..", {}),
                         doctest::Contains("names a folder"), ConfigError);
}

TEST_CASE("a killed run's temporaries are removed by the next run that writes there") {
    const fs::path dir = temp_folder();
    // pid_max is at most 2^22: no process has this id.
    write_file(dir / ".sensorflow-4194305-7f00.partial", "left by kill -9");
    const std::string live = ".sensorflow-" + std::to_string(::getpid()) + "-7f00.staged";
    write_file(dir / live, "a live run's");
    write_file(dir / ".sensorflow-notes", "not ours");
    const GraphOutcome o = run_graph(R"([graph]
connections = ["s -> f.x"]
[blocks.s]
type = "constant"
value = 1.0
samples = 10
[blocks.f]
type = "csv_sink"
path = "x.csv"
columns = ["x"]
)",
                                     {}, 0, false, dir);
    REQUIRE_MESSAGE(o.error.empty(), o.error);
    CHECK(!fs::exists(dir / ".sensorflow-4194305-7f00.partial"));
    CHECK(fs::exists(dir / live));
    CHECK(fs::exists(dir / ".sensorflow-notes"));
    REQUIRE(o.result.notes.size() == 1);
    CHECK(o.result.notes[0].find("removed 1 temporary file") != std::string::npos);
    CHECK(OutputFile::temp_owner(".sensorflow-123-ab.partial") == 123);
    CHECK(!OutputFile::temp_owner(".sensorflow-x-ab.partial"));
    CHECK(!OutputFile::temp_owner("sensorflow-123-ab.partial"));
}

TEST_CASE("output paths stay inside the output folder unless allowed") {
    const fs::path dir = temp_folder();
    const std::string graph = R"([graph]
connections = ["s -> f.x"]
[blocks.s]
type = "constant"
value = 1.0
samples = 10
[blocks.f]
type = "csv_sink"
path = "x.csv"
columns = ["x"]
)";
    for (const std::string& path : {std::string("../x.csv"), std::string("a/../../x.csv"),
                                    (dir / "abs.csv").string(), std::string(".")}) {
        CAPTURE(path);
        const auto d = graph_errors(graph, {"f.path=" + path});
        REQUIRE(d.size() >= 1);
        CHECK(d.format().find("outside the output folder") != std::string::npos);
    }
    CHECK(run_graph(graph, {"f.path=sub/./x.csv"}, 0, false, dir).error.empty());
    CHECK(fs::exists(dir / "sub" / "x.csv"));
}
