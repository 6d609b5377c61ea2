// pick, merge, norm and axis_map on the MPU6050 static_recording, against the same arithmetic done
// here on the file's columns.
#include "../runtime/graph_test_support.hpp"

#include <doctest/doctest.h>

#include <cmath>

using namespace sensorflow;
using namespace sensorflow::testing;
namespace fs = std::filesystem;

namespace {

const fs::path static_recording =
    fs::path(SENSORFLOW_SOURCE_DIR) / "data" / "mpu6050" / "static-10min.csv";

// Columns of the static_recording: time, gyro x y z, accel x y z, temperature.
const std::vector<std::vector<double>>& static_rows() {
    static const auto table = read_csv_numbers(static_recording);
    return table;
}

std::string accel_source() {
    return R"([blocks.src]
type = "csv_source"
path = ")" +
           static_recording.string() +
           R"("
sample_rate_hz = 100.0
streams = { accel = ["accel_x_g", "accel_y_g", "accel_z_g"] }
stream_units = { accel = "g" }
)";
}

std::vector<std::vector<double>> run_to_csv(const std::string& graph) {
    const fs::path folder = temp_folder();
    const GraphOutcome o = run_graph(graph + accel_source(), {}, 0, false, folder);
    REQUIRE_MESSAGE((o.valid && o.error.empty()), (o.error + o.diagnostics.format()));
    return read_csv_numbers(folder / "out.csv");
}

} // namespace

TEST_CASE("norm, pick and merge") {
    REQUIRE(static_rows().size() > 50000);
    const auto out = run_to_csv(R"([graph]
connections = ["src.accel -> n -> out.norm", "src.accel -> zx -> out.zx",
               "src.accel -> y -> m.b", "src.accel -> x -> m.a", "m -> out.m"]
[blocks.n]
type = "norm"
[blocks.zx]
type = "pick"
channels = ["z", "x"]
[blocks.y]
type = "pick"
channels = "y"
[blocks.x]
type = "pick"
channels = 0
[blocks.m]
type = "merge"
channels = ["a", "b"]
[blocks.out]
type = "csv_sink"
path = "out.csv"
columns = ["norm", "zx", "m"]
time = false
)");
    REQUIRE(out.size() == static_rows().size());
    for (std::size_t i = 0; i < out.size(); ++i) {
        const auto& r = static_rows()[i];
        const double x = r[4], y = r[5], z = r[6];
        REQUIRE(out[i][0] == std::sqrt(x * x + y * y + z * z));
        REQUIRE(out[i][1] == z);
        REQUIRE(out[i][2] == x);
        REQUIRE(out[i][3] == x);
        REQUIRE(out[i][4] == y);
    }
    // At rest the accelerometer reads about 1 g (data/mpu6050/README.md: 0.3 % to 3.7 % off).
    CHECK(std::abs(out[100][0] - 1.0) < 0.05);
}

TEST_CASE("axis_map: a signed permutation and a rotation") {
    const auto out = run_to_csv(R"([graph]
connections = ["src.accel -> p -> out.p", "src.accel -> r -> out.r"]
[blocks.p]
type = "axis_map"
axes = ["-x", "z", "y"]
[blocks.r]
type = "axis_map"
matrix = [[0.6, -0.8, 0.0], [0.8, 0.6, 0.0], [0.0, 0.0, 1.0]]
[blocks.out]
type = "csv_sink"
path = "out.csv"
columns = ["p", "r"]
time = false
)");
    REQUIRE(out.size() == static_rows().size());
    for (std::size_t i = 0; i < out.size(); i += 97) {
        const auto& r = static_rows()[i];
        const double x = r[4], y = r[5], z = r[6];
        REQUIRE(out[i][0] == -x);
        REQUIRE(out[i][1] == z);
        REQUIRE(out[i][2] == y);
        double rx = 0.6 * x;
        rx += -0.8 * y;
        double ry = 0.8 * x;
        ry += 0.6 * y;
        REQUIRE(out[i][3] == rx);
        REQUIRE(out[i][4] == ry);
        REQUIRE(out[i][5] == z);
    }
}

TEST_CASE("channel blocks' errors name the channels there are") {
    SUBCASE("pick of a channel the stream does not have") {
        const auto d = graph_errors(R"([graph]
connections = ["src.accel -> p -> out"]
[blocks.p]
type = "pick"
channels = ["x", "w"]
[blocks.out]
type = "stats"
)" + accel_source());
        REQUIRE(d.size() == 1);
        CHECK(d.items().front().message.find("no channel 'w'") != std::string::npos);
        CHECK(d.items().front().hint.find("x, y, z") != std::string::npos);
        CHECK(d.items().front().where.line == 5);
    }
    SUBCASE("axis_map with a matrix that is not a rotation, or an axis twice") {
        const auto d = graph_errors(R"([graph]
connections = ["src.accel -> a -> out", "src.accel -> b -> out2"]
[blocks.a]
type = "axis_map"
matrix = [[1.0, 0.1, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]]
[blocks.b]
type = "axis_map"
axes = ["x", "-x", "z"]
[blocks.out]
type = "stats"
[blocks.out2]
type = "stats"
)" + accel_source());
        REQUIRE(d.size() == 2);
        CHECK(d.format().find("not orthonormal") != std::string::npos);
        CHECK(d.format().find("sensor axis 'x' is used twice") != std::string::npos);
    }
}
