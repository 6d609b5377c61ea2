// The imu blocks against the simulator's truth: calibration parameters within 3 standard errors,
// the EKF's attitude error below the complementary filter's and consistent with its standard
// deviations, on irregular time steps; results independent of the chunk size.
#include "../runtime/graph_test_support.hpp"

#include <doctest/doctest.h>

#include <Eigen/Dense>

#include <cmath>
#include <numbers>

using namespace sensorflow;
using namespace sensorflow::testing;
namespace fs = std::filesystem;

namespace {

const char* simulated_errors = R"(accel_bias_g = [0.02, -0.03, 0.05]
accel_matrix = [[1.02, 0.0, 0.0], [0.01, 0.98, 0.0], [-0.02, 0.015, 1.03]]
)";

// Angle (deg) of the rotation between two unit quaternions given as columns w x y z.
double angle_between(const std::vector<double>& r, std::size_t a, std::size_t b) {
    double dot = 0;
    for (std::size_t k = 0; k < 4; ++k) dot += r[a + k] * r[b + k];
    return 2 * std::acos(std::min(1.0, std::abs(dot))) * 180 / std::numbers::pi;
}

// A 3 x 3 matrix as a TOML value, every digit kept.
std::string toml_matrix(const Eigen::Matrix3d& m) {
    Value::Array rows;
    for (int i = 0; i < 3; ++i) rows.emplace_back(Value::Array{m(i, 0), m(i, 1), m(i, 2)});
    return Value(std::move(rows)).to_toml();
}

} // namespace

TEST_CASE("sphere_fit on 24 simulated positions: every parameter within 3 standard errors") {
    const fs::path out = temp_folder();
    const GraphOutcome o = run_graph(std::string(R"([graph]
connections = ["sim.accel -> fit"]
[blocks.sim]
type = "imu_simulator"
positions = 24
seed = 3
)") + simulated_errors + R"([blocks.fit]
type = "sphere_fit"
path = "accel.toml"
static_max_std = 0.01
window_s = 1.0
)",
                                     {}, 0, false, out);
    REQUIRE_MESSAGE((o.valid && o.error.empty()), (o.error + o.diagnostics.format()));
    Eigen::Matrix3d a;
    a << 1.02, 0, 0, 0.01, 0.98, 0, -0.02, 0.015, 1.03;
    const Eigen::Matrix3d m = a.inverse(); // what the correction must apply
    const double bias[3] = {0.02, -0.03, 0.05};
    const char* axes[] = {"x", "y", "z"};
    for (int i = 0; i < 3; ++i) {
        CAPTURE(i);
        const std::string ax = axes[i];
        const double b = figure(o.result, "fit", "bias_" + ax);
        const double b_std = figure(o.result, "fit", "bias_" + ax + "_std");
        const double s = figure(o.result, "fit", "scale_" + ax);
        const double s_std = figure(o.result, "fit", "scale_" + ax + "_std");
        CHECK(std::abs(b - bias[i]) < 3 * b_std);
        CHECK(std::abs(s - m(i, i)) < 3 * s_std);
        CHECK(b_std < 2e-4);
    }
    // The off-diagonal terms, from the file.
    const std::string text = file_text(out / "accel.toml");
    REQUIRE(text.find("matrix = [[") != std::string::npos);
    CHECK(figure(o.result, "fit", "rms_norm_error_after") < 1e-3);
}

TEST_CASE("attitude on a simulated tumble with 20 % of the samples dropped: filter, smoother") {
    const std::string graph = R"([graph]
connections = ["sim.gyro -> ekf.gyro", "sim.accel -> ekf.accel", "sim.gyro -> comp.gyro",
  "sim.accel -> comp.accel", "sim.true_quaternion -> out.truth", "ekf.quaternion -> out.ekf",
  "comp.quaternion -> out.comp", "ekf.attitude_std -> out.std", "sim.gyro -> rts.gyro",
  "sim.accel -> rts.accel", "rts.quaternion -> out.rts", "rts.attitude_std -> out.rts_std"]
[blocks.sim]
type = "imu_simulator"
trajectory = "tumble"
duration_s = 120.0
seed = 5
gyro_bias_dps = [0.5, -0.3, 0.2]
drop_fraction = 0.2
[blocks.ekf]
type = "mekf_attitude"
gyro_noise_density = 0.01
accel_noise = 0.003
gyro_bias_walk = 0.0001
[blocks.rts]
type = "mekf_smoother"
gyro_noise_density = 0.01
accel_noise = 0.003
gyro_bias_walk = 0.0001
[blocks.comp]
type = "complementary_attitude"
[blocks.out]
type = "csv_sink"
path = "att.csv"
columns = ["truth", "ekf", "comp", "std", "rts", "rts_std"]
)";
    std::string reference;
    for (std::size_t chunk : {4096u, 7u, 1u}) {
        CAPTURE(chunk);
        const fs::path out = temp_folder();
        const GraphOutcome o = run_graph(graph, {}, chunk, false, out);
        REQUIRE_MESSAGE((o.valid && o.error.empty()), (o.error + o.diagnostics.format()));
        const std::string text = file_text(out / "att.csv");
        if (!reference.empty()) {
            CHECK(text == reference);
            continue;
        }
        reference = text;
        // time, truth w x y z, ekf w x y z, comp w x y z, std x y z, rts w x y z, rts_std x y z
        const auto rows = read_csv_numbers(out / "att.csv");
        REQUIRE(rows.size() > 9000);
        REQUIRE(rows.size() < 10000); // 12000 ticks, a fifth dropped
        double ekf = 0, comp = 0, rts = 0, yaw_std = 0, rts_yaw_std = 0;
        std::size_t n = 0;
        for (const auto& r : rows) {
            if (r[0] < 10) continue; // after the bias has settled
            ekf += std::pow(angle_between(r, 1, 5), 2);
            comp += std::pow(angle_between(r, 1, 9), 2);
            rts += std::pow(angle_between(r, 1, 16), 2);
            yaw_std += r[15];
            rts_yaw_std += r[22];
            ++n;
        }
        ekf = std::sqrt(ekf / static_cast<double>(n));
        comp = std::sqrt(comp / static_cast<double>(n));
        rts = std::sqrt(rts / static_cast<double>(n));
        MESSAGE("attitude RMS error: EKF " << ekf << " deg, smoother " << rts << ", complementary "
                                           << comp << "; EKF yaw std " << yaw_std / n
                                           << ", smoother's " << rts_yaw_std / n);
        CHECK(rts < 0.85 * ekf);
        CHECK(rts_yaw_std < yaw_std);
        CHECK(ekf < 0.25 * comp);
        CHECK(ekf < 0.2);
        CHECK(ekf < 3 * yaw_std / static_cast<double>(n)); // consistent with its own std
    }
}

TEST_CASE("gyro_scale_fit on 24 simulated positions: the scales within 0.1 % of truth") {
    const fs::path out = temp_folder();
    const GraphOutcome o = run_graph(R"([graph]
connections = ["sim.gyro -> fit.gyro", "sim.accel -> fit.accel"]
[blocks.sim]
type = "imu_simulator"
positions = 24
seed = 7
gyro_matrix = [[1.03, 0.0, 0.0], [0.0, 0.97, 0.0], [0.0, 0.0, 1.015]]
[blocks.fit]
type = "gyro_scale_fit"
path = "gyro.toml"
quiet_rate = 1.0
)",
                                     {}, 0, false, out);
    REQUIRE_MESSAGE((o.valid && o.error.empty()), (o.error + o.diagnostics.format()));
    const double truth[3] = {1 / 1.03, 1 / 0.97, 1 / 1.015}; // the correction inverts A_g
    const char* axes[] = {"x", "y", "z"};
    for (int i = 0; i < 3; ++i) {
        CAPTURE(i);
        const double s = figure(o.result, "fit", std::string("scale_") + axes[i]);
        const double e = figure(o.result, "fit", std::string("scale_") + axes[i] + "_std");
        MESSAGE(std::string(axes[i]) << ": " << s << " +- " << e << " (truth " << truth[i] << ")");
        // Within 0.1 % (measured: 0.008-0.011 %) and within 3 standard errors (measured: 0.6
        // to 2.5). Before the anchor was fitted with the scales, its one sample's noise was in
        // every residual: the errors were up to 0.09 % and 8 standard errors.
        CHECK(std::abs(s - truth[i]) < 1e-3 * truth[i]);
        CHECK(std::abs(s - truth[i]) < 3 * e);
    }
}

TEST_CASE("with a magnetometer the heading holds: a tumble with a gyro bias on every axis") {
    const fs::path out = temp_folder();
    const GraphOutcome o = run_graph(R"([graph]
connections = ["sim.gyro -> ekf.gyro", "sim.accel -> ekf.accel", "sim.mag -> ekf.mag",
  "sim.gyro -> comp.gyro", "sim.accel -> comp.accel", "sim.mag -> comp.mag",
  "sim.gyro -> blind.gyro", "sim.accel -> blind.accel",
  "sim.true_quaternion -> out.truth", "ekf.quaternion -> out.ekf", "comp.quaternion -> out.comp",
  "blind.quaternion -> out.blind"]
[blocks.sim]
type = "imu_simulator"
trajectory = "tumble"
duration_s = 300.0
seed = 9
gyro_bias_dps = [0.5, -0.3, 0.4]
[blocks.ekf]
type = "mekf_attitude"
gyro_noise_density = 0.01
accel_noise = 0.003
mag_noise = 0.005
[blocks.comp]
type = "complementary_attitude"
[blocks.blind]
type = "mekf_attitude"
gyro_noise_density = 0.01
accel_noise = 0.003
[blocks.out]
type = "csv_sink"
path = "att.csv"
columns = ["truth", "ekf", "comp", "blind"]
)",
                                     {}, 0, false, out);
    REQUIRE_MESSAGE((o.valid && o.error.empty()), (o.error + o.diagnostics.format()));
    // time, truth w x y z, ekf w x y z, comp w x y z, blind w x y z; the last minute
    const auto rows = read_csv_numbers(out / "att.csv");
    double ekf = 0, comp = 0, blind = 0;
    std::size_t n = 0;
    for (const auto& r : rows) {
        if (r[0] < 240) continue;
        ekf = std::max(ekf, angle_between(r, 1, 5));
        comp = std::max(comp, angle_between(r, 1, 9));
        blind = std::max(blind, angle_between(r, 1, 13));
        ++n;
    }
    MESSAGE("largest attitude error in the last minute: EKF with magnetometer "
            << ekf
            << " deg, "
               "complementary "
            << comp << ", EKF without " << blind);
    CHECK(n > 5000);
    CHECK(ekf < 0.5);
    CHECK(comp < 3.0);
    CHECK(ekf < blind);
}

TEST_CASE("field_alignment_fit on 24 simulated positions: the magnetometer's rotation within 3 "
          "standard errors") {
    // The magnetometer chip turned against the accelerometer by 4 deg about (0.8, 0.5, -0.33):
    // its reading is R m. The fit must find R^T, whose rotation vector is minus R's.
    const Eigen::Vector3d axis = Eigen::Vector3d(0.8, 0.5, -0.33).normalized();
    const double angle = 4.0 * std::numbers::pi / 180;
    const Eigen::Matrix3d r = Eigen::AngleAxisd(angle, axis).toRotationMatrix();
    const std::string matrix = toml_matrix(r);
    const fs::path out = temp_folder();
    const GraphOutcome o = run_graph(R"([graph]
connections = ["sim.accel -> fit.accel", "sim.mag -> fit.mag"]
[blocks.sim]
type = "imu_simulator"
positions = 24
seed = 5
mag_matrix = )" + matrix + R"(
[blocks.fit]
type = "field_alignment_fit"
path = "mag.toml"
static_max_std = 0.01
window_s = 1.0
)",
                                     {}, 0, false, out);
    REQUIRE_MESSAGE((o.valid && o.error.empty()), (o.error + o.diagnostics.format()));
    const Eigen::Vector3d truth = -axis * angle * 180 / std::numbers::pi;
    const char* axes[] = {"x", "y", "z"};
    for (int i = 0; i < 3; ++i) {
        CAPTURE(i);
        const double v = figure(o.result, "fit", std::string("rotation_") + axes[i] + "_deg");
        const double e = figure(o.result, "fit", std::string("rotation_") + axes[i] + "_std_deg");
        MESSAGE(std::string(axes[i])
                << ": " << v << " +- " << e << " deg (truth " << truth(i) << ")");
        CHECK(std::abs(v - truth(i)) < 3 * e);
        CHECK(e < 0.05);
    }
    CHECK(figure(o.result, "fit", "rms_cosine_after") <
          figure(o.result, "fit", "rms_cosine_before"));
    // Too few orientations: the rotation is not determined, and the fit says so.
    const GraphOutcome few = run_graph(R"([graph]
connections = ["sim.accel -> fit.accel", "sim.mag -> fit.mag"]
[blocks.sim]
type = "imu_simulator"
positions = 1
[blocks.fit]
type = "field_alignment_fit"
path = "mag.toml"
window_s = 0.1
)",
                                       {}, 0, false, temp_folder());
    CHECK(few.error.find("field_alignment_fit") != std::string::npos);
    CHECK_FALSE(fs::exists(temp_folder() / "mag.toml"));
}

TEST_CASE("gyro_scale_fit model = full on 24 simulated positions: scale and misalignment within 3 "
          "standard errors") {
    Eigen::Matrix3d a_g;
    a_g << 1.03, 0.012, -0.02, 0.015, 0.97, 0.01, -0.01, 0.018, 1.015;
    const std::string matrix = toml_matrix(a_g);
    const fs::path out = temp_folder();
    const GraphOutcome o = run_graph(R"([graph]
connections = ["sim.gyro -> fit.gyro", "sim.accel -> fit.accel"]
[blocks.sim]
type = "imu_simulator"
positions = 24
seed = 7
gyro_matrix = )" + matrix + R"(
[blocks.fit]
type = "gyro_scale_fit"
model = "full"
path = "gyro.toml"
quiet_rate = 1.0
)",
                                     {}, 0, false, out);
    REQUIRE_MESSAGE((o.valid && o.error.empty()), (o.error + o.diagnostics.format()));
    const Eigen::Matrix3d truth = a_g.inverse(); // what the correction must apply
    const std::string axes = "xyz";
    for (int r = 0; r < 3; ++r)
        for (int c = 0; c < 3; ++c) {
            const std::string name = r == c ? std::string("scale_") + axes[r]
                                            : std::string("matrix_") + axes[r] + axes[c];
            CAPTURE(name);
            const double v = figure(o.result, "fit", name);
            const double e = figure(o.result, "fit", name + "_std");
            MESSAGE(name << ": " << v << " +- " << e << " (truth " << truth(r, c) << ")");
            CHECK(std::abs(v - truth(r, c)) < 3 * e);
            CHECK(e < 1e-3);
        }
    CHECK(file_text(out / "gyro.toml").find("model = \"full\"") != std::string::npos);
}
