// The graphs of graphs/imu on the MPU6050 recordings: figures the README quotes, identical for
// chunk sizes 1, 7 and 4096.
#include "../runtime/graph_test_support.hpp"

#include <doctest/doctest.h>

#include <cmath>
#include <numbers>

using namespace sensorflow;
using namespace sensorflow::testing;
namespace fs = std::filesystem;

namespace {

const fs::path imu_graphs = fs::path(SENSORFLOW_SOURCE_DIR) / "graphs" / "imu";

GraphOutcome run_ok(const std::string& graph, const fs::path& out,
                    const std::vector<std::string>& overrides = {}, std::size_t chunk = 0) {
    GraphOutcome o = run_graph_file(imu_graphs / graph, out, overrides, chunk);
    REQUIRE_MESSAGE((o.valid && o.error.empty()), (o.error + o.diagnostics.format()));
    return o;
}

struct TiltAgreement {
    std::size_t quiet = 0;
    double filter_rms = 0, gyro_only_rms = 0, ekf_rms = 0, smoother_rms = 0;
};

// The attitude's "up" (R^T e_z from roll and pitch) against the accelerometer's direction at the
// quiet instants: |a| within 2 % of its first value, |w| below 20 deg/s (the data README's test).
TiltAgreement tilt_agreement(const fs::path& csv) {
    const auto rows = read_csv_numbers(csv);
    REQUIRE(rows.size() > 3000);
    // time, filter roll pitch yaw, gyro_only roll pitch yaw, accel x y z, rate x y z,
    // ekf roll pitch yaw, ekf_std x y z, smoothed roll pitch yaw
    const double rest = std::hypot(rows[0][7], rows[0][8], rows[0][9]);
    constexpr double rad = std::numbers::pi / 180.0;
    auto angle_to_accel = [&](const std::vector<double>& r, std::size_t first) {
        const double roll = r[first] * rad, pitch = r[first + 1] * rad;
        const double up[3] = {-std::sin(pitch), std::sin(roll) * std::cos(pitch),
                              std::cos(roll) * std::cos(pitch)};
        const double norm = std::hypot(r[7], r[8], r[9]);
        const double c = (up[0] * r[7] + up[1] * r[8] + up[2] * r[9]) / norm;
        return std::acos(std::clamp(c, -1.0, 1.0)) / rad;
    };
    TiltAgreement t;
    for (const auto& r : rows) {
        const double a = std::hypot(r[7], r[8], r[9]), w = std::hypot(r[10], r[11], r[12]);
        if (std::abs(a / rest - 1) >= 0.02 || w >= 20) continue;
        ++t.quiet;
        t.filter_rms += std::pow(angle_to_accel(r, 1), 2);
        t.gyro_only_rms += std::pow(angle_to_accel(r, 4), 2);
        t.ekf_rms += std::pow(angle_to_accel(r, 13), 2);
        t.smoother_rms += std::pow(angle_to_accel(r, 19), 2);
    }
    t.ekf_rms = std::sqrt(t.ekf_rms / static_cast<double>(t.quiet));
    t.smoother_rms = std::sqrt(t.smoother_rms / static_cast<double>(t.quiet));
    t.filter_rms = std::sqrt(t.filter_rms / static_cast<double>(t.quiet));
    t.gyro_only_rms = std::sqrt(t.gyro_only_rms / static_cast<double>(t.quiet));
    return t;
}

} // namespace

TEST_CASE("axis_signs.toml: the gyro signs that fit are -x -y z, and a wrong expectation fails") {
    const auto o = run_ok("axis_signs.toml", temp_folder());
    CHECK(figure(o.result, "check", "quiet_instants") > 800);
    CHECK(figure(o.result, "check", "best_rms_deg") < 4.0);
    CHECK(figure(o.result, "check", "rms_deg[-x -y z]") ==
          figure(o.result, "check", "best_rms_deg"));
    CHECK(figure(o.result, "check", "second_rms_deg") > 5.0);
    // The data README's stated convention (gyro x flipped only) is off by tens of degrees.
    CHECK(figure(o.result, "check", "rms_deg[-x y z]") > 30.0);
    const auto wrong = run_graph_file(imu_graphs / "axis_signs.toml", temp_folder(),
                                      {"check.expect=[\"-x\", \"y\", \"z\"]"});
    CHECK(wrong.error.find("the gyro signs [-x y z] do not fit this recording") !=
          std::string::npos);
    CHECK(wrong.error.find("[-x -y z] does") != std::string::npos);
}

TEST_CASE("attitude.toml: the filter agrees with gravity better than the gyro alone") {
    const fs::path calibrated = temp_folder();
    run_ok("accelerometer_fit.toml", calibrated);
    const std::string accel_calibration =
        "accel_calibration.calibration=" + (calibrated / "accel_calibration.toml").string();
    std::string reference;
    for (std::size_t chunk : {4096u, 7u, 1u}) {
        CAPTURE(chunk);
        const fs::path out = temp_folder();
        run_ok("attitude.toml", out, {accel_calibration}, chunk);
        const std::string text = file_text(out / "attitude.csv");
        if (reference.empty()) {
            reference = text;
            const TiltAgreement t = tilt_agreement(out / "attitude.csv");
            MESSAGE("quiet instants " << t.quiet << ": complementary " << t.filter_rms
                                      << " deg RMS, EKF " << t.ekf_rms << ", smoother "
                                      << t.smoother_rms << ", gyro alone " << t.gyro_only_rms);
            CHECK(t.quiet > 850);
            // With the accelerometer as it reads (no calibration) these were 2.30, 1.83, 1.73
            // and 1.71 deg.
            CHECK(t.gyro_only_rms < 2.25); // 2.18 deg: the offsets removed, the signs that fit
            CHECK(t.filter_rms < 1.6);     // 1.51 deg
            CHECK(t.ekf_rms < 1.45);       // 1.39 deg
            CHECK(t.ekf_rms < t.filter_rms);
            // The smoother is within 0.02 deg of the EKF here (1.41): against the
            // accelerometer, which both trust at these instants, it has nothing to gain. On
            // simulated truth it is below the filter (test_imu_truth.cpp).
            CHECK(std::abs(t.smoother_rms - t.ekf_rms) < 0.05);
        } else {
            CHECK(text == reference);
        }
    }
}

TEST_CASE("turn_z.toml: two turns, integrated and filtered") {
    const auto o = run_ok("turn_z.toml", temp_folder());
    const double integral = figure(o.result, "angle[z]", "final_value");
    const double filtered = figure(o.result, "yaw_stats", "max");
    MESSAGE("integrated " << integral << " deg, filter's largest yaw " << filtered << " deg");
    // Truth 720 deg; without a gyro scale calibration both are 1-2 % short (data README).
    CHECK(integral == doctest::Approx(706.22).epsilon(1e-4));
    CHECK(filtered == doctest::Approx(714.88).epsilon(1e-4));
}

TEST_CASE("magnetometer graphs: the fit, then the norm's spread below 1 %") {
    const fs::path out = temp_folder();
    const auto fit = run_ok("magnetometer_fit.toml", out);
    CHECK(figure(fit.result, "fit", "points") == 546);
    CHECK(figure(fit.result, "fit", "bias_y_std") < 1e-3);
    // The check reads the calibration beside the graph (where the README's command writes it);
    // here it is in the test's output folder.
    const auto check = run_ok("magnetometer_check.toml", out,
                              {"correct.calibration=" + (out / "mag_calibration.toml").string()});
    const double before =
        figure(check.result, "before", "std") / figure(check.result, "before", "mean");
    const double after =
        figure(check.result, "after", "std") / figure(check.result, "after", "mean");
    MESSAGE("norm spread " << before << " -> " << after);
    CHECK(before > 0.13);
    CHECK(after < 0.006);
}

TEST_CASE("gyro_scale_fit.toml on roll and tilt, checked on the four two-turn recordings") {
    const fs::path out = temp_folder();
    run_ok("accelerometer_fit.toml", out);
    const std::string accel_calibration =
        "accel_calibration.calibration=" + (out / "accel_calibration.toml").string();
    const auto fit = run_ok("gyro_scale_fit.toml", out, {accel_calibration});
    CHECK(figure(fit.result, "fit", "quiet_instants") == 872);
    CHECK(figure(fit.result, "fit", "scale_x") == doctest::Approx(1.01211).epsilon(1e-4));
    CHECK(figure(fit.result, "fit", "scale_y") == doctest::Approx(0.99064).epsilon(1e-4));
    CHECK(figure(fit.result, "fit", "scale_x_std") > 0.001);
    // z is not fitted (fit_axes): gravity does not see a turn about the vertical.
    CHECK(figure(fit.result, "fit", "scale_z") == 1.0);
    CHECK(figure(fit.result, "fit", "scale_z_std") == 0.0);
    // Fitted anyway, it is 0.77, where the z turn asks about 1.02: 9 of its standard errors.
    const auto all_axes = run_ok("gyro_scale_fit.toml", temp_folder(),
                                 {accel_calibration, "fit.fit_axes=[\"x\", \"y\", \"z\"]"});
    CHECK(figure(all_axes.result, "fit", "scale_z") == doctest::Approx(0.7744).epsilon(1e-3));
    const auto bad_axis = run_graph_file(imu_graphs / "gyro_scale_fit.toml", temp_folder(),
                                         {accel_calibration, "fit.fit_axes=[\"x\", \"w\"]"});
    CHECK(bad_axis.diagnostics.format().find("names axes x, y and z, not 'w'") !=
          std::string::npos);
    CHECK(figure(fit.result, "fit", "rms_angle_after_deg") <
          figure(fit.result, "fit", "rms_angle_before_deg"));
    const fs::path data = fs::path(SENSORFLOW_SOURCE_DIR) / "data" / "mpu6050";
    // Truth 720 deg each; the y turn reads negative: in the accelerometer's frame it is about -y.
    const std::vector<std::tuple<std::string, std::string, double>> turns = {
        {"z", "angle[z]", 706.22}, // no z scale: the offsets removed only (-1.9 %)
        {"x-forward", "angle[x]", 715.90},
        {"x-up", "angle[x]", 717.40},
        {"y-left", "angle[y]", -720.73}};
    for (const auto& [recording, channel, expected] : turns) {
        CAPTURE(recording);
        const auto turn =
            run_ok("turn.toml", temp_folder(),
                   {"scale.calibration=" + (out / "gyro_scale.toml").string(),
                    "src.path=" + (data / ("rotate-2x360-ccw-" + recording + ".csv")).string()});
        const double angle = figure(turn.result, channel, "final_value");
        MESSAGE(recording << ": " << angle << " deg");
        CHECK(angle == doctest::Approx(expected).epsilon(1e-4));
        if (recording != "z") CHECK(std::abs(std::abs(angle) / 720 - 1) < 0.015);
    }

    // model = "full" (misalignment too, rows x and y): the misfit drops to 1.64 deg, the x turns
    // come out 1.0-1.3 % short and y 0.1 %; the walk-through keeps the scales.
    const fs::path full = temp_folder();
    const auto full_fit =
        run_ok("gyro_scale_fit.toml", full, {accel_calibration, "fit.model=full"});
    CHECK(figure(full_fit.result, "fit", "rms_angle_after_deg") <
          figure(fit.result, "fit", "rms_angle_after_deg"));
    CHECK(figure(full_fit.result, "fit", "matrix_xz") == doctest::Approx(0.03383).epsilon(1e-3));
    CHECK(figure(full_fit.result, "fit", "matrix_xz_std") > 0.001);
    const std::vector<std::tuple<std::string, std::string, double>> full_turns = {
        {"x-forward", "angle[x]", 711.00},
        {"x-up", "angle[x]", 712.65},
        {"y-left", "angle[y]", -719.32}};
    for (const auto& [recording, channel, expected] : full_turns) {
        CAPTURE(recording);
        const auto turn =
            run_ok("turn.toml", temp_folder(),
                   {"scale.calibration=" + (full / "gyro_scale.toml").string(),
                    "src.path=" + (data / ("rotate-2x360-ccw-" + recording + ".csv")).string()});
        const double angle = figure(turn.result, channel, "final_value");
        CHECK(angle == doctest::Approx(expected).epsilon(1e-4));
        CHECK(std::abs(std::abs(angle) / 720 - 1) < 0.015);
    }
}

TEST_CASE(
    "accelerometer graphs: a fit on five moving recordings, |a| within 0.5 % of 1 g at rest") {
    const fs::path out = temp_folder();
    const auto fit = run_ok("accelerometer_fit.toml", out);
    CHECK(figure(fit.result, "src", "files") == 5);
    CHECK(figure(fit.result, "fit", "points") == 60);
    CHECK(figure(fit.result, "fit", "skipped_windows") == 4); // one window at each file's seam
    CHECK(figure(fit.result, "fit", "rms_norm_error_after") < 0.003);
    const std::string calibration = file_text(out / "accel_calibration.toml");
    const fs::path out7 = temp_folder();
    run_ok("accelerometer_fit.toml", out7, {}, 7);
    const std::string text7 = file_text(out7 / "accel_calibration.toml");
    // The files differ only in their provenance line, which names the output folder.
    CHECK(text7.substr(text7.find("[axis_calibration]")) ==
          calibration.substr(calibration.find("[axis_calibration]")));

    const fs::path data = fs::path(SENSORFLOW_SOURCE_DIR) / "data" / "mpu6050";
    // Before: 3.5 %, -0.3 %, 1.5 % and 3.7 % off (data README); none of these files is fitted.
    for (const std::string& recording :
         std::vector<std::string>{"static-x-forward-z-up", "static-x-up-z-forward",
                                  "static-y-down-z-forward", "static-10min"}) {
        CAPTURE(recording);
        const auto check =
            run_ok("accelerometer_check.toml", out,
                   {"correct.calibration=" + (out / "accel_calibration.toml").string(),
                    "src.path=" + (data / (recording + ".csv")).string()});
        const double before = figure(check.result, "before", "mean");
        const double after = figure(check.result, "after", "mean");
        MESSAGE(recording << ": |a| " << before << " -> " << after << " g");
        CHECK(std::abs(after - 1) < 0.005);
        CHECK(std::abs(after - 1) < std::abs(before - 1));
    }
}

TEST_CASE("magnetometer_alignment.toml and heading.toml: the field in the accelerometer's axes, "
          "the heading through roll and tilt") {
    const fs::path out = temp_folder();
    run_ok("accelerometer_fit.toml", out);
    run_ok("magnetometer_fit.toml", out);
    const std::string accel_calibration =
        "accel_calibration.calibration=" + (out / "accel_calibration.toml").string();
    const auto fit =
        run_ok("magnetometer_alignment.toml", out,
               {accel_calibration, "fit.calibration=" + (out / "mag_calibration.toml").string()});
    CHECK(figure(fit.result, "fit", "points") == 98);
    // A field in another unit than its calibration's is refused where the calibration is named.
    const auto wrong_unit = run_graph_file(
        imu_graphs / "magnetometer_alignment.toml", temp_folder(),
        {accel_calibration, "fit.calibration=" + (out / "mag_calibration.toml").string(),
         "compass.stream_units={mag = \"uT\"}"});
    CHECK(wrong_unit.diagnostics.format().find(
              "the calibration is for a signal in gauss but the input is in uT") !=
          std::string::npos);
    // A rotation of 6 deg, mostly about x, well outside its standard errors (0.1 deg).
    CHECK(figure(fit.result, "fit", "rotation_deg") == doctest::Approx(5.968).epsilon(1e-3));
    CHECK(figure(fit.result, "fit", "rotation_x_deg") >
          20 * figure(fit.result, "fit", "rotation_x_std_deg"));
    CHECK(figure(fit.result, "fit", "rms_cosine_after") <
          0.25 * figure(fit.result, "fit", "rms_cosine_before"));

    std::string reference;
    for (std::size_t chunk : {4096u, 7u}) {
        CAPTURE(chunk);
        const fs::path run = temp_folder();
        const auto heading = run_ok(
            "heading.toml", run,
            {accel_calibration, "mag_body.calibration=" + (out / "mag_alignment.toml").string()},
            chunk);
        const std::string text = file_text(run / "heading.csv");
        if (!reference.empty()) {
            CHECK(text == reference);
            continue;
        }
        reference = text;
        auto change = [&](const std::string& stats) {
            return figure(heading.result, stats, "last") - figure(heading.result, stats, "first");
        };
        const double start = figure(heading.result, "yaw_ekf", "first");
        CHECK(figure(heading.result, "yaw_filter", "first") == start);
        CHECK(figure(heading.result, "yaw_gyro_only", "first") == start);
        const double gyro = change("yaw_gyro_only"), ekf = change("yaw_ekf"),
                     filter = change("yaw_filter");
        MESSAGE("heading from " << start << " deg: gyro alone " << gyro << ", EKF " << ekf
                                << ", complementary " << filter);
        // The recording does not come back to its first heading: the gyro alone says -13.5
        // deg, the filters with the field -11.1 (EKF) and -10.3 (complementary). Before the
        // first attitude took its yaw the right way round, the filters with a field ended 35
        // deg from the gyro.
        CHECK(gyro == doctest::Approx(-13.48).epsilon(2e-3));
        CHECK(std::abs(ekf - gyro) < 4);
        CHECK(std::abs(filter - gyro) < 4);
        CHECK(std::abs(ekf - filter) < 2);
        CHECK(std::abs(ekf) > 5);
    }
}

TEST_CASE("imu_chain.toml: one graph from the log to the attitude (resample, low-pass, calibrate, "
          "EKF)") {
    const fs::path out = temp_folder();
    run_ok("accelerometer_fit.toml", out);
    const std::string accel_calibration =
        "accel_calibration.calibration=" + (out / "accel_calibration.toml").string();
    run_ok("gyro_scale_fit.toml", out, {accel_calibration});
    const std::vector<std::string> calibrations = {
        accel_calibration, "gyro_scale.calibration=" + (out / "gyro_scale.toml").string()};
    std::string reference;
    for (std::size_t chunk : {4096u, 7u}) {
        CAPTURE(chunk);
        const fs::path run = temp_folder();
        run_ok("imu_chain.toml", run, calibrations, chunk);
        const std::string text = file_text(run / "imu_chain.csv");
        if (!reference.empty()) {
            CHECK(text == reference);
            continue;
        }
        reference = text;
        // time, ekf roll pitch yaw, ekf_std x y z, accel x y z, rate x y z (200 Hz)
        const auto rows = read_csv_numbers(run / "imu_chain.csv");
        CHECK(rows.size() == 7339);
        const double rest = std::hypot(rows[0][7], rows[0][8], rows[0][9]);
        CHECK(std::abs(rest - 1) < 0.005); // the low-pass starts in its steady state
        constexpr double rad = std::numbers::pi / 180.0;
        double sum = 0;
        std::size_t quiet = 0;
        for (const auto& r : rows) {
            const double a = std::hypot(r[7], r[8], r[9]), w = std::hypot(r[10], r[11], r[12]);
            if (std::abs(a / rest - 1) >= 0.02 || w >= 20) continue;
            const double roll = r[1] * rad, pitch = r[2] * rad;
            const double c = (-std::sin(pitch) * r[7] + std::sin(roll) * std::cos(pitch) * r[8] +
                              std::cos(roll) * std::cos(pitch) * r[9]) /
                             a;
            sum += std::pow(std::acos(std::clamp(c, -1.0, 1.0)) / rad, 2);
            ++quiet;
        }
        const double rms = std::sqrt(sum / static_cast<double>(quiet));
        MESSAGE(quiet << " quiet instants on the 200 Hz grid: EKF " << rms << " deg RMS");
        CHECK(quiet > 1700);
        CHECK(rms < 1.3); // 1.23 deg against the low-passed, calibrated accelerometer
    }
    // A wrong channel count, and a wrong unit, stop the graph before it runs, where they are.
    std::vector<std::string> two_axes = calibrations;
    two_axes.push_back("src.streams={gyro = [\"gyro_x_dps\", \"gyro_y_dps\"], accel = "
                       "[\"accel_x_g\", \"accel_y_g\", \"accel_z_g\"]}");
    const auto wrong_count = run_graph_file(imu_graphs / "imu_chain.toml", temp_folder(), two_axes);
    CHECK_FALSE(wrong_count.valid);
    CHECK(wrong_count.diagnostics.format().find(
              "imu_chain.toml:13:45: error: 'unbias.in' takes 3 channels, but") !=
          std::string::npos);
    std::vector<std::string> in_g = calibrations;
    in_g.push_back("src.stream_units={gyro = \"g\", accel = \"g\"}");
    const auto wrong_unit = run_graph_file(imu_graphs / "imu_chain.toml", temp_folder(), in_g);
    CHECK_FALSE(wrong_unit.valid);
    CHECK(wrong_unit.diagnostics.format().find(
              "the calibration is for a signal in deg/s but the input is in g") !=
          std::string::npos);
}
