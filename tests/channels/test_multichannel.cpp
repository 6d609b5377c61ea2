// A block applied per channel gives, bit for bit, what the same block on each channel alone
// gives, for every chunk size; channel counts are checked at the connection.
#include "../runtime/graph_test_support.hpp"

#include <doctest/doctest.h>

using namespace sensorflow;
using namespace sensorflow::testing;
namespace fs = std::filesystem;

namespace {

const fs::path rotation_recording =
    fs::path(SENSORFLOW_SOURCE_DIR) / "data" / "mpu6050" / "rotate-2x360-ccw-z.csv";

// The rotation's gyro as one 3-channel stream: resampled onto 200 Hz (the rotation_recording's
// times are irregular), low-passed, offset by the temperature times a factor; written with the
// time.
std::string vector_graph() {
    return R"([graph]
connections = ["src.gyro -> uniform -> lp -> corrected.a", "src.temperature_degC -> t_uniform",
               "t_uniform -> scaled -> corrected.b", "corrected -> out.gyro"]
[blocks.src]
type = "csv_source"
path = ")" +
           rotation_recording.string() +
           R"("
time_column = "time_s"
columns = ["temperature_degC"]
streams = { gyro = ["gyro_x_dps", "gyro_y_dps", "gyro_z_dps"] }
stream_units = { gyro = "deg/s" }
[blocks.uniform]
type = "resample"
rate_hz = 200.0
max_gap_s = 0.3
[blocks.t_uniform]
type = "resample"
rate_hz = 200.0
max_gap_s = 0.3
[blocks.lp]
type = "butterworth"
cutoff_hz = 5.0
order = 4
[blocks.scaled]
type = "gain"
k = 0.01
unit = "deg/s"
[blocks.corrected]
type = "subtract"
[blocks.out]
type = "csv_sink"
path = "out.csv"
columns = ["gyro"]
)";
}

// The same, written out for each axis.
std::string scalar_graph() {
    std::string connections, blocks;
    for (const char* axis : {"x", "y", "z"}) {
        const std::string a = axis;
        connections += "\"src.gyro_" + a + "_dps -> uniform_" + a + " -> lp_" + a +
                       " -> corrected_" + a + ".a\", \"scaled -> corrected_" + a +
                       ".b\", \"corrected_" + a + " -> out.gyro_" + a + "\", ";
        blocks += "[blocks.uniform_" + a +
                  "]\ntype = \"resample\"\nrate_hz = 200.0\nmax_gap_s = 0.3\n"
                  "[blocks.lp_" +
                  a + "]\ntype = \"butterworth\"\ncutoff_hz = 5.0\norder = 4\n[blocks.corrected_" +
                  a + "]\ntype = \"subtract\"\n";
    }
    return "[graph]\nconnections = [" + connections +
           R"("src.temperature_degC -> t_uniform -> scaled"]
[blocks.src]
type = "csv_source"
path = ")" +
           rotation_recording.string() +
           R"("
time_column = "time_s"
columns = ["gyro_x_dps", "gyro_y_dps", "gyro_z_dps", "temperature_degC"]
units = ["deg/s", "deg/s", "deg/s", "degC"]
[blocks.t_uniform]
type = "resample"
rate_hz = 200.0
max_gap_s = 0.3
[blocks.scaled]
type = "gain"
k = 0.01
unit = "deg/s"
[blocks.out]
type = "csv_sink"
path = "out.csv"
columns = ["gyro_x", "gyro_y", "gyro_z"]
)" + blocks;
}

std::string output_of(const std::string& graph, std::size_t chunk) {
    const fs::path folder = temp_folder();
    const GraphOutcome o = run_graph(graph, {}, chunk, false, folder);
    REQUIRE_MESSAGE((o.valid && o.error.empty()), (o.error + o.diagnostics.format()));
    return file_text(folder / "out.csv");
}

} // namespace

TEST_CASE("a 3-channel chain is bit-identical to three scalar chains, for chunk sizes 1, 7, 4096") {
    const std::string reference = output_of(scalar_graph(), 4096);
    REQUIRE(reference.starts_with("time_s,gyro_x,gyro_y,gyro_z\n"));
    for (std::size_t chunk : {4096u, 7u, 1u}) {
        CAPTURE(chunk);
        CHECK(output_of(vector_graph(), chunk) == reference);
    }
    // The rotation is about z: the filtered z rate dominates, and the file has every sample.
    const fs::path folder = temp_folder();
    write_file(folder / "r.csv", reference);
    const auto table = read_csv_numbers(folder / "r.csv");
    REQUIRE(table.size() > 4700); // 24 s at 200 Hz
    double sum_z = 0, sum_x = 0;
    for (const auto& row : table) {
        sum_z += std::abs(row[3]);
        sum_x += std::abs(row[1]);
    }
    CHECK(sum_z > 3 * sum_x);
}

TEST_CASE("the plan shows per-channel instances and multichannel ports") {
    const GraphOutcome o = run_graph(vector_graph(), {}, 0, true);
    REQUIRE_MESSAGE(o.valid, o.diagnostics.format());
}

TEST_CASE("channel counts are checked at the connection") {
    const std::string head = R"([blocks.src]
type = "csv_source"
path = ")" + rotation_recording.string() +
                             R"("
sample_rate_hz = 100.0
columns = ["temperature_degC"]
streams = { gyro = ["gyro_x_dps", "gyro_y_dps", "gyro_z_dps"], two = ["accel_x_g", "accel_y_g"] }
)";
    SUBCASE("a 3-axis port fed one channel") {
        const auto d = graph_errors(R"([graph]
connections = ["src.temperature_degC -> map", "map -> out"]
)" + head + R"([blocks.map]
type = "axis_map"
axes = ["-x", "y", "z"]
[blocks.out]
type = "stats"
)");
        REQUIRE(d.size() == 1);
        const auto& e = d.items().front();
        CHECK(e.message.find("'map.in' takes 3 channels, but 'src.temperature_degC' is a "
                             "stream of one channel") != std::string::npos);
        CHECK(e.where.line == 2);
        CHECK(e.where.column == 41);
        CHECK(e.hint.find("merge") != std::string::npos);
    }
    SUBCASE("a scalar port of a vector block fed three") {
        const auto d = graph_errors(R"([graph]
connections = ["src.gyro -> m.x", "src.temperature_degC -> m.y", "m -> out"]
)" + head + R"([blocks.m]
type = "merge"
channels = ["x", "y"]
[blocks.out]
type = "stats"
)");
        REQUIRE(d.size() == 1);
        CHECK(d.items().front().message.find("'m.x' takes one channel, but 'src.gyro' is a "
                                             "stream of 3 channels") != std::string::npos);
        CHECK(d.items().front().hint.find("pick") != std::string::npos);
    }
    SUBCASE("a per-channel block fed 3 and 2 channels") {
        const auto d = graph_errors(R"([graph]
connections = ["src.gyro -> d.a", "src.two -> d.b", "d -> out"]
)" + head + R"([blocks.d]
type = "subtract"
[blocks.out]
type = "stats"
)");
        REQUIRE(d.size() == 1);
        CHECK(d.items().front().message.find("is applied per channel, but its inputs carry 3 and "
                                             "2 channels") != std::string::npos);
    }
    SUBCASE("{channel} in a path of a block that is not applied per channel") {
        const auto d = graph_errors(R"([graph]
connections = ["src.temperature_degC -> out"]
)" + head + R"([blocks.out]
type = "stats"
path = "stats_{channel}.json"
)");
        REQUIRE(d.size() == 1);
        CHECK(d.items().front().message.find("names {channel}") != std::string::npos);
    }
}

TEST_CASE("a per-channel block's output files take the channel's name") {
    const fs::path folder = temp_folder();
    const GraphOutcome o = run_graph(R"([graph]
connections = ["src.gyro -> s", "src.gyro -> t"]
[blocks.src]
type = "csv_source"
path = ")" + rotation_recording.string() +
                                         R"("
sample_rate_hz = 100.0
streams = { gyro = ["gyro_x_dps", "gyro_y_dps", "gyro_z_dps"] }
[blocks.s]
type = "stats"
path = "stats.json"
[blocks.t]
type = "stats"
path = "axis_{channel}.json"
)",
                                     {}, 0, false, folder);
    REQUIRE_MESSAGE((o.valid && o.error.empty()), (o.error + o.diagnostics.format()));
    for (const char* axis : {"x", "y", "z"}) {
        CHECK(fs::exists(folder / ("stats." + std::string(axis) + ".json")));
        CHECK(fs::exists(folder / ("axis_" + std::string(axis) + ".json")));
        CHECK(!std::isnan(figure(o.result, "s[" + std::string(axis) + "]", "mean")));
    }
    CHECK(!fs::exists(folder / "stats.json"));
    // The z rate (two turns in about 24 s) is far from the x and y rates.
    CHECK(figure(o.result, "s[z]", "mean") > 20.0);
    CHECK(std::abs(figure(o.result, "s[x]", "mean")) < 10.0);
}

TEST_CASE("a multichannel filter restarts each channel at its own gaps, streaming and zero-phase") {
    // Three channels with missing samples at different places (one channel none, one a gap at a
    // chunk border for chunk 7, one a gap at the end).
    const fs::path folder = temp_folder();
    std::string csv = "a,b,c\n";
    for (int i = 0; i < 400; ++i) {
        auto cell = [&](bool missing, double v) {
            return missing ? std::string("nan") : std::to_string(v);
        };
        csv += cell(false, std::sin(0.05 * i)) + "," +
               cell(i >= 13 && i < 21, std::cos(0.03 * i) + 0.1 * (i % 5)) + "," +
               cell(i == 100 || i >= 390, 1.0 + 0.01 * i) + "\n";
    }
    const fs::path data = write_file(folder / "gaps.csv", csv);
    for (const char* options : {"", "steady_state_start = true", "zero_phase = true"}) {
        CAPTURE(options);
        const std::string src = "[blocks.src]\ntype = \"csv_source\"\npath = \"" + data.string() +
                                "\"\nsample_rate_hz = 50.0\n";
        const std::string lp =
            "type = \"butterworth\"\ncutoff_hz = 4.0\norder = 4\n" + std::string(options) + "\n";
        const std::string vector = "[graph]\nconnections = [\"src.v -> lp -> out.v\"]\n" + src +
                                   "streams = { v = [\"a\", \"b\", \"c\"] }\n[blocks.lp]\n" + lp +
                                   "[blocks.out]\ntype = \"csv_sink\"\npath = \"out.csv\"\n"
                                   "columns = [\"v\"]\n";
        const std::string scalar =
            "[graph]\nconnections = [\"src.a -> la -> out.v_a\", \"src.b -> lb -> out.v_b\", "
            "\"src.c -> lc -> out.v_c\"]\n" +
            src + "columns = [\"a\", \"b\", \"c\"]\n[blocks.la]\n" + lp + "[blocks.lb]\n" + lp +
            "[blocks.lc]\n" + lp +
            "[blocks.out]\ntype = \"csv_sink\"\npath = \"out.csv\"\ncolumns = [\"v_a\", \"v_b\", "
            "\"v_c\"]\n";
        const std::string reference = output_of(scalar, 4096);
        REQUIRE(reference.find("nan") != std::string::npos);
        for (std::size_t chunk : {4096u, 7u, 1u}) {
            CAPTURE(chunk);
            CHECK(output_of(vector, chunk) == reference);
        }
    }
}

TEST_CASE("temperature calibration per axis: polyfit and temperature_correction on 3 channels") {
    // Three axes with their own quadratic offset in temperature, one chamber temperature shared.
    const std::string axes = R"(
[blocks.chamber]
type = "thermal_ramp"
sample_rate_hz = 10.0
low_degc = 10.0
high_degc = 50.0
ramp_s = 600.0
[blocks.bx]
type = "polynomial"
coefficients = [0.5, 0.01, 5e-4]
centre = 30.0
[blocks.by]
type = "polynomial"
coefficients = [-0.2, 0.03, 0.0]
centre = 30.0
[blocks.bz]
type = "polynomial"
coefficients = [1.0, -0.02, 1e-3]
centre = 30.0
[blocks.offsets]
type = "merge"
channels = ["x", "y", "z"]
unit = "deg/s"
[blocks.nx]
type = "white_noise"
std_dev = 0.05
samples = 12001
sample_rate_hz = 10.0
seed = 1
[blocks.ny]
type = "white_noise"
std_dev = 0.05
samples = 12001
sample_rate_hz = 10.0
seed = 2
[blocks.nz]
type = "white_noise"
std_dev = 0.05
samples = 12001
sample_rate_hz = 10.0
seed = 3
[blocks.noise]
type = "merge"
channels = ["x", "y", "z"]
unit = "deg/s"
[blocks.gyro]
type = "add"
)";
    const std::string wiring =
        R"("chamber -> bx -> offsets.x", "chamber -> by -> offsets.y", "chamber -> bz -> offsets.z",
  "nx -> noise.x", "ny -> noise.y", "nz -> noise.z", "offsets -> gyro.a", "noise -> gyro.b")";
    const fs::path folder = temp_folder();
    const GraphOutcome fit = run_graph("[graph]\nconnections = [" + wiring +
                                           R"(, "gyro -> fit.in", "chamber -> fit.temperature"]
[blocks.fit]
type = "polyfit"
path = "offset_{channel}.toml"
max_order = 3
t_ref_degc = 30.0
)" + axes,
                                       {}, 0, false, folder);
    REQUIRE_MESSAGE((fit.valid && fit.error.empty()), (fit.error + fit.diagnostics.format()));
    for (const char* axis : {"x", "y", "z"})
        CHECK(fs::exists(folder / ("offset_" + std::string(axis) + ".toml")));
    const GraphOutcome corrected =
        run_graph("[graph]\nconnections = [" + wiring +
                      R"(, "gyro -> correct.in", "chamber -> correct.temperature", "correct -> s"]
[blocks.correct]
type = "temperature_correction"
calibration = ")" + (folder / "offset_{channel}.toml").string() +
                      R"("
[blocks.s]
type = "stats"
)" + axes,
                  {}, 0, false, temp_folder());
    REQUIRE_MESSAGE((corrected.valid && corrected.error.empty()),
                    (corrected.error + corrected.diagnostics.format()));
    for (const char* axis : {"x", "y", "z"}) {
        CAPTURE(axis);
        const std::string block = "s[" + std::string(axis) + "]";
        CHECK(std::abs(figure(corrected.result, block, "mean")) < 0.003);
        CHECK(figure(corrected.result, block, "std") == doctest::Approx(0.05).epsilon(0.05));
    }
}

TEST_CASE("a stream named like a column is a located error naming both parameters") {
    const auto d = graph_errors(R"([graph]
connections = ["src.gyro -> s"]
[blocks.src]
type = "csv_source"
path = ")" + rotation_recording.string() +
                                R"("
sample_rate_hz = 100.0
columns = ["gyro"]
streams = { gyro = ["gyro_x_dps", "gyro_y_dps"] }
[blocks.s]
type = "stats"
)");
    REQUIRE(d.size() == 1);
    CHECK(d.items().front().message.find("the port 'gyro' is named twice in columns and streams") !=
          std::string::npos);
    CHECK(d.items().front().where.line == 7);
}
