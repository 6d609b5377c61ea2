// sphere_fit on the MPU6050's magnetometer tumbling through all orientations, against
// scipy.optimize.least_squares on the same model (tests/reference/imu/); axis_correction with the
// file it writes; errors.
#include "../runtime/graph_test_support.hpp"

#include <doctest/doctest.h>

#include <cmath>

using namespace sensorflow;
using namespace sensorflow::testing;
namespace fs = std::filesystem;

namespace {

const fs::path source_dir = SENSORFLOW_SOURCE_DIR;
const fs::path compass = source_dir / "data" / "mpu6050" / "full-sphere-compass.csv";

std::string compass_source() {
    return "[blocks.src]\ntype = \"csv_source\"\npath = \"" + compass.string() +
           "\"\ntime_column = \"time_s\"\nstreams = { mag = [\"mag_x\", \"mag_y\", \"mag_z\"] }\n"
           "stream_units = { mag = \"gauss\" }\n";
}

std::vector<double> reference() {
    const auto rows =
        read_csv_numbers(source_dir / "tests" / "reference" / "imu" / "sphere_fit_mag.csv");
    REQUIRE(rows.size() == 1);
    REQUIRE(rows[0].size() == 12);
    return rows[0];
}

} // namespace

TEST_CASE("sphere_fit: the magnetometer's hard and soft iron as scipy finds them") {
    const fs::path out = temp_folder();
    // window_s far below one sample period: every sample is a point, as in the reference.
    const GraphOutcome fit =
        run_graph("[graph]\nconnections = [\"src.mag -> fit\"]\n" + compass_source() +
                      "[blocks.fit]\ntype = \"sphere_fit\"\npath = "
                      "\"mag.toml\"\npoints = \"all\"\nwindow_s = 1e-6\n",
                  {}, 0, false, out);
    REQUIRE_MESSAGE((fit.valid && fit.error.empty()), (fit.error + fit.diagnostics.format()));
    const auto ref = reference();
    const char* axes[] = {"x", "y", "z"};
    for (int a = 0; a < 3; ++a) {
        CAPTURE(a);
        CHECK(std::abs(figure(fit.result, "fit", std::string("bias_") + axes[a]) - ref[a]) < 1e-7);
        CHECK(figure(fit.result, "fit", std::string("bias_") + axes[a] + "_std") > 0);
    }
    CHECK(std::abs(figure(fit.result, "fit", "scale_x") - ref[3]) < 1e-7);
    CHECK(std::abs(figure(fit.result, "fit", "scale_y") - ref[5]) < 1e-7);
    CHECK(std::abs(figure(fit.result, "fit", "scale_z") - ref[8]) < 1e-7);
    CHECK(std::abs(figure(fit.result, "fit", "rms_norm_error_after") - ref[9]) < 1e-9);

    // The file corrects the recording: the norm's relative spread drops from about 14 % to the
    // reference's 0.46 % (goal: below 1 %).
    const GraphOutcome corrected = run_graph(
        "[graph]\nconnections = [\"src.mag -> cor -> n -> after\", \"src.mag -> n0 -> before\"]\n" +
            compass_source() + "[blocks.cor]\ntype = \"axis_correction\"\ncalibration = \"" +
            (out / "mag.toml").string() +
            "\"\n[blocks.n]\ntype = \"norm\"\n[blocks.n0]\ntype = \"norm\"\n"
            "[blocks.after]\ntype = \"stats\"\n[blocks.before]\ntype = \"stats\"\n",
        {}, 0, false, temp_folder());
    REQUIRE_MESSAGE((corrected.valid && corrected.error.empty()),
                    (corrected.error + corrected.diagnostics.format()));
    const double before =
        figure(corrected.result, "before", "std") / figure(corrected.result, "before", "mean");
    const double after =
        figure(corrected.result, "after", "std") / figure(corrected.result, "after", "mean");
    CHECK(before == doctest::Approx(ref[10]).epsilon(1e-9));
    CHECK(after == doctest::Approx(ref[11]).epsilon(1e-4));
    CHECK(after < 0.01);
}

TEST_CASE("sphere_fit and axis_correction errors") {
    SUBCASE("too few static windows") {
        const GraphOutcome o =
            run_graph("[graph]\nconnections = [\"src.mag -> fit\"]\n" + compass_source() +
                          "[blocks.fit]\ntype = \"sphere_fit\"\npath = \"m.toml\"\n"
                          "static_max_std = 1e-9\n",
                      {}, 0, false, temp_folder());
        CHECK(o.error.find("sphere_fit found 0 static windows") != std::string::npos);
        CHECK(o.error.find("raise static_max_std") != std::string::npos);
    }
    SUBCASE("a calibration file that is not one") {
        const fs::path folder = temp_folder();
        write_file(folder / "bad.toml", "[axis_calibration]\nbias = [1.0, 2.0]\nmatrix = []\n");
        const auto d =
            graph_errors("[graph]\nconnections = [\"src.mag -> cor -> s\"]\n" + compass_source() +
                         "[blocks.cor]\ntype = \"axis_correction\"\ncalibration = \"" +
                         (folder / "bad.toml").string() + "\"\n[blocks.s]\ntype = \"stats\"\n");
        REQUIRE(d.size() == 1);
        CHECK(d.items().front().message.find("'bias' must be a list of three numbers") !=
              std::string::npos);
        CHECK(d.items().front().where.file.ends_with("bad.toml"));
        CHECK(d.items().front().where.line == 2);
    }
}

TEST_CASE(
    "attitude blocks: a gyro in another unit and a 1-channel accelerometer are located errors") {
    const std::string source = R"([blocks.src]
type = "csv_source"
path = ")" + (source_dir / "data" / "mpu6050" / "rotate-2x360-ccw-z.csv").string() +
                               R"("
time_column = "time_s"
columns = ["accel_z_g"]
units = ["g"]
streams = { gyro = ["gyro_x_dps", "gyro_y_dps", "gyro_z_dps"], accel = ["accel_x_g", "accel_y_g", "accel_z_g"] }
stream_units = { gyro = "g", accel = "g" }
)";
    for (const char* type : {"complementary_attitude", "mekf_attitude", "mekf_smoother"}) {
        CAPTURE(type);
        const auto d = graph_errors(std::string("[graph]\nconnections = [\"src.gyro -> att.gyro\", "
                                                "\"src.accel_z_g -> att.accel\", "
                                                "\"att.euler -> out\"]\n") +
                                    source + "[blocks.att]\ntype = \"" + type +
                                    "\"\n[blocks.out]\ntype = \"stats\"\n");
        REQUIRE(d.size() == 1);
        CHECK(d.items().front().message.find("'att.accel' takes 3 channels, but "
                                             "'src.accel_z_g' is a stream of one channel") !=
              std::string::npos);
        CHECK(d.items().front().where.line == 2);
        const auto u = graph_errors(std::string("[graph]\nconnections = [\"src.gyro -> att.gyro\", "
                                                "\"src.accel -> att.accel\", "
                                                "\"att.euler -> out\"]\n") +
                                    source + "[blocks.att]\ntype = \"" + type +
                                    "\"\n[blocks.out]\ntype = \"stats\"\n");
        REQUIRE(u.size() == 1);
        CHECK(u.items().front().message.find("the gyro input is in g") != std::string::npos);
        CHECK(u.items().front().hint.find("unit_convert") != std::string::npos);
    }
}
