// The plugin loader on broken plugins: each failure is recorded with its reason.
#include "runtime/plugin_registry.hpp"

#include "graph_test_support.hpp"

#include <doctest/doctest.h>

using namespace sensorflow::runtime;

namespace {
std::string reason_for(const PluginRegistry& r, const std::string& part) {
    for (const auto& f : r.failed())
        if (f.file.string().find(part) != std::string::npos) return f.reason;
    return "<not failed>";
}
} // namespace

TEST_CASE("the built plugins load and declare the first blocks") {
    PluginRegistry r;
    r.load(SENSORFLOW_TEST_PLUGIN_DIR);
    CHECK(r.failed().empty());
    for (const char* type :
         {"csv_source", "binary_source", "white_noise", "constant", "step", "ramp", "sine", "gain",
          "offset", "add", "subtract", "multiply", "csv_sink", "null", "stats"})
        CHECK_MESSAGE(r.find(type) != nullptr, type);
}

TEST_CASE("wrong ABI, missing manifest, throwing spec, not a library") {
    PluginRegistry r;
    const std::string dir = SENSORFLOW_BAD_PLUGIN_DIR;
    r.load(dir + "/wrong_abi");
    r.load(dir + "/no_manifest");
    r.load(dir + "/throwing_spec");
    const auto fake = sensorflow::testing::temp_folder() / "libsensorflow_fake.so";
    sensorflow::testing::write_file(fake, "this is not an ELF file\n");
    r.load(fake);
    r.load(dir + "/does_not_exist");
    CHECK(reason_for(r, "wrong_abi").find("built for plugin ABI 999") != std::string::npos);
    CHECK(reason_for(r, "no_manifest").find("no symbol 'sensorflow_plugin_manifest'") !=
          std::string::npos);
    CHECK(reason_for(r, "throwing").find("spec exploded") != std::string::npos);
    CHECK(reason_for(r, "libsensorflow_fake.so").find("not a loadable shared library") !=
          std::string::npos);
    CHECK(reason_for(r, "does_not_exist").find("no such file") != std::string::npos);
    CHECK(r.loaded().empty());
}

TEST_CASE("two plugins declaring one block type is an error naming both files") {
    PluginRegistry r;
    r.load(SENSORFLOW_TEST_PLUGIN_DIR);
    r.load(std::string(SENSORFLOW_BAD_PLUGIN_DIR) + "/duplicate_gain");
    REQUIRE(r.conflicts().size() == 1);
    Diagnostics d;
    r.report_conflicts(d);
    const std::string text = d.format();
    CHECK(text.find("'gain'") != std::string::npos);
    CHECK(text.find("libsensorflow_arithmetic.so") != std::string::npos);
    CHECK(text.find("duplicate_gain/libsensorflow_bad_duplicate_gain.so") != std::string::npos);
}
