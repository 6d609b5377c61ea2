// Corrections against hand-computed values; unit and rate checks; calibration-file errors; the
// polyfit sink recovering known coefficients within their standard errors; and the round trip
// simulate -> fit -> correct of graphs/calibration leaving a residual bias below the noise floor.
#include "graph_test_support.hpp"

#include <doctest/doctest.h>

#include <cmath>
#include <fstream>
#include <numbers>
#include <sstream>

using namespace sensorflow::testing;
namespace fs = std::filesystem;

namespace {

std::vector<std::vector<double>> run_to_csv(const std::string& blocks,
                                            const std::string& connections,
                                            const std::vector<std::string>& columns,
                                            std::size_t chunk = 3) {
    const auto dir = temp_folder();
    std::string cols;
    for (const auto& c : columns) cols += (cols.empty() ? "\"" : ", \"") + c + "\"";
    const std::string toml = "[graph]\nconnections = [" + connections + "]\n" + blocks +
                             "\n[blocks.out]\ntype = \"csv_sink\"\npath = \"o.csv\"\ncolumns = [" +
                             cols + "]\ntime = false\n";
    const GraphOutcome o = run_graph(toml, {}, chunk, false, dir);
    REQUIRE_MESSAGE(o.valid, o.diagnostics.format());
    REQUIRE_MESSAGE(o.error.empty(), o.error);
    return read_csv_numbers(dir / "o.csv");
}

const char* ramp_x = R"(
[blocks.x]
type = "ramp"
samples = 11
sample_rate_hz = 1.0
slope = 1.0
start_value = -5.0
)";

} // namespace

TEST_CASE("polynomial, scale_offset, clip by hand") {
    const std::string blocks = std::string(ramp_x) + R"(
[blocks.p]
type = "polynomial"
coefficients = [1.0, -2.0, 0.5, 0.25]
centre = 1.0
[blocks.s]
type = "scale_offset"
scale = 3.0
offset = -1.5
[blocks.c]
type = "clip"
min = -2.0
max = 3.5
)";
    const auto rows = run_to_csv(
        blocks,
        R"("x -> p -> out.p", "x -> s -> out.s", "x -> c.in", "c.out -> out.c", "c.saturated -> out.sat")",
        {"p", "s", "c", "sat"});
    REQUIRE(rows.size() == 11);
    for (std::size_t i = 0; i < rows.size(); ++i) {
        const double x = -5.0 + static_cast<double>(i), u = x - 1.0;
        CHECK(rows[i][0] == doctest::Approx(1.0 - 2.0 * u + 0.5 * u * u + 0.25 * u * u * u));
        CHECK(rows[i][1] == 3.0 * x - 1.5);
        CHECK(rows[i][2] == std::clamp(x, -2.0, 3.5));
        CHECK(rows[i][3] == ((x < -2.0 || x > 3.5) ? 1.0 : 0.0));
    }
}

TEST_CASE("unit_convert converts and sets the unit") {
    const std::string blocks = R"(
[blocks.r]
type = "constant"
samples = 4
value = 90.0
unit = "deg/s"
[blocks.t]
type = "constant"
samples = 4
value = 25.0
unit = "degC"
[blocks.a]
type = "constant"
samples = 4
value = 2.0
unit = "g"
[blocks.rr]
type = "unit_convert"
to = "rad/s"
[blocks.tk]
type = "unit_convert"
to = "K"
[blocks.am]
type = "unit_convert"
to = "m/s^2"
[blocks.back]
type = "unit_convert"
to = "degC"
)";
    const auto rows = run_to_csv(
        blocks,
        R"("r -> rr -> out.r", "t -> tk -> back -> out.t", "a -> am -> out.a", "tk -> out.k")",
        {"r", "t", "a", "k"});
    REQUIRE(rows.size() == 4);
    CHECK(rows[0][0] == doctest::Approx(std::numbers::pi / 2).epsilon(1e-15));
    CHECK(rows[0][1] == doctest::Approx(25.0).epsilon(1e-15));
    CHECK(rows[0][2] == doctest::Approx(2.0 * 9.80665).epsilon(1e-15));
    CHECK(rows[0][3] == doctest::Approx(298.15).epsilon(1e-15));

    // A stream without a unit needs `from`; a wrong `from` is refused at the parameter.
    const auto d = graph_errors(R"(
[graph]
connections = ["r -> u -> s"]
[blocks.r]
type = "constant"
samples = 4
unit = "K"
[blocks.u]
type = "unit_convert"
from = "g"
to = "m/s^2"
[blocks.s]
type = "null"
)");
    REQUIRE(d.size() == 1);
    CHECK(d.items()[0].where.line == 10); // from = "g"
    CHECK(d.items()[0].message.find("not g") != std::string::npos);
}

namespace {
std::string correction_graph(const std::string& temperature_unit, double temperature_rate,
                             const std::string& correction) {
    return R"(
[graph]
connections = ["a -> tc.in", "t -> tc.temperature", "tc -> out.y"]
[blocks.a]
type = "ramp"
samples = 20
sample_rate_hz = 10.0
slope = 3.0
start_value = 1.0
unit = "deg/s"
[blocks.t]
type = "ramp"
samples = 20
sample_rate_hz = )" +
           std::to_string(temperature_rate) +
           R"(
slope = 10.0
start_value = 20.0
unit = ")" +
           temperature_unit +
           R"("
[blocks.tc]
type = "temperature_correction"
)" + correction +
           R"(
[blocks.out]
type = "csv_sink"
path = "o.csv"
columns = ["y"]
time = false
)";
}
} // namespace

TEST_CASE("temperature_correction by hand: a = (a_m - b(T)) / k(T)") {
    for (const char* unit : {"degC", ""}) { // a stream without a unit is accepted
        const auto dir = temp_folder();
        const GraphOutcome o =
            run_graph(correction_graph(unit, 10.0,
                                       "t_ref_degc = 25.0\noffset = [0.5, 0.02, -1e-3]\n"
                                       "sensitivity = [1.1, 2e-3]\n"),
                      {}, 7, false, dir);
        REQUIRE_MESSAGE(o.valid, o.diagnostics.format());
        REQUIRE_MESSAGE(o.error.empty(), o.error);
        const auto rows = read_csv_numbers(dir / "o.csv");
        REQUIRE(rows.size() == 20);
        for (std::size_t i = 0; i < rows.size(); ++i) {
            const double t = i / 10.0, am = 1.0 + 3.0 * t, x = 20.0 + 10.0 * t - 25.0;
            const double want = (am - (0.5 + 0.02 * x - 1e-3 * x * x)) / (1.1 + 2e-3 * x);
            CHECK(rows[i][0] == doctest::Approx(want).epsilon(1e-14));
        }
    }
}

TEST_CASE("temperature_correction refuses a K stream, another rate, and bad coefficients") {
    auto errors = [](const std::string& toml) { return graph_errors(toml); };
    const auto k = errors(correction_graph("K", 10.0, "t_ref_degc = 25.0\noffset = [0.5]\n"));
    REQUIRE(k.size() == 1);
    CHECK(k.items()[0].message.find("unit mismatch") != std::string::npos);
    CHECK(k.items()[0].where.line == 3); // the connection "t -> tc.temperature"

    const auto rate = errors(correction_graph("degC", 5.0, "t_ref_degc = 25.0\noffset = [0.5]\n"));
    REQUIRE(rate.size() == 1);
    CHECK(rate.items()[0].message.find("sample-rate mismatch") != std::string::npos);

    const auto none = errors(correction_graph("degC", 10.0, ""));
    REQUIRE(none.size() == 1);
    CHECK(none.items()[0].message.find("calibration") != std::string::npos);

    const auto zero_k = errors(
        correction_graph("degC", 10.0, "t_ref_degc = 25.0\noffset = [0.5]\nsensitivity = [0.0]\n"));
    REQUIRE(zero_k.size() == 1);
    CHECK(zero_k.items()[0].message.find("sensitivity") != std::string::npos);
}

TEST_CASE("calibration files of the wrong shape or units are located in the file") {
    struct Bad {
        const char* text;
        std::uint32_t line;
        const char* words;
    } cases[] = {
        {"[temperature_calibration]\nt_ref_degc = 30.0\noffset = \"0.5\"\n", 3, "array of numbers"},
        {"[temperature_calibration]\nt_ref_degc = 30.0\noffset = [0.5, \"x\"]\n", 3, "numbers"},
        {"[temperature_calibration]\nt_ref_degc = 30.0\noffset = []\n", 3, "non-empty"},
        {"[temperature_calibration]\nt_ref_degc = 30.0\ntemperature_unit = \"K\"\noffset = [0.5]\n",
         3, "degC"},
        {"[temperature_calibration]\nt_ref_degc = \"warm\"\noffset = [0.5]\n", 2, "t_ref_degc"},
        {"[temperature_calibration]\noffset = [0.5]\n", 1, "t_ref_degc"},
        {"[temperature_calibration]\nt_ref_degc = 30.0\n", 1, "offset"},
        {"[calibration]\nt_ref_degc = 30.0\n", 1, "[temperature_calibration]"},
        {"[temperature_calibration]\nt_ref_degc = 30.0\noffset = [0.5\n", 3, "TOML"},
        {"[temperature_calibration]\nt_ref_degc = 30.0\nsignal_unit = \"rad/s\"\noffset = [0.5]\n",
         0, "rad/s"},
    };
    for (const Bad& b : cases) {
        CAPTURE(b.text);
        const auto dir = temp_folder();
        const fs::path cal = write_file(dir / "cal.toml", b.text);
        const GraphOutcome o = run_graph(
            correction_graph("degC", 10.0, "calibration = \"cal.toml\"\n"), {}, 0, true, dir);
        REQUIRE(o.diagnostics.size() == 1);
        const auto& e = o.diagnostics.items()[0];
        CAPTURE(e.message);
        CHECK(e.message.find(b.words) != std::string::npos);
        if (b.line) {
            CHECK(e.where.file == cal.string());
            CHECK(e.where.line == b.line);
        } else {
            CHECK(e.where.file != cal.string()); // a mismatch with the graph: at the parameter
        }
    }
    const auto dir = temp_folder();
    const GraphOutcome missing = run_graph(
        correction_graph("degC", 10.0, "calibration = \"nope.toml\"\n"), {}, 0, true, dir);
    REQUIRE(missing.diagnostics.size() == 1);
    CHECK(missing.diagnostics.items()[0].message.find("nope.toml") != std::string::npos);
}

namespace {
std::string read_text(const fs::path& p) {
    std::ifstream in(p);
    std::stringstream s;
    s << in.rdbuf();
    return s.str();
}
} // namespace

TEST_CASE("polyfit recovers the chamber offset of graphs/calibration within its standard errors") {
    const fs::path graphs = SENSORFLOW_GRAPHS_DIR;
    const double truth[] = {0.5, 0.01, 5e-4};
    for (const char* selection : {"bic", "validation"}) {
        CAPTURE(selection);
        const auto dir = temp_folder();
        const std::string toml = read_text(graphs / "calibration" / "fit.toml");
        const GraphOutcome o =
            run_graph(toml, {std::string("fit.selection=") + selection}, 0, false, dir);
        REQUIRE_MESSAGE(o.valid, o.diagnostics.format());
        REQUIRE_MESSAGE(o.error.empty(), o.error);
        const auto& r = o.result;
        CHECK(figure(r, "fit", "order") == 2);
        CHECK(figure(r, "fit", "samples") == 36001);
        // Relative: the rms of n = 36001 samples has a relative standard error 1/sqrt(2n) = 0.4%.
        CHECK(figure(r, "fit", "residual_rms") == doctest::Approx(0.05).epsilon(0.02).scale(0));
        for (int i = 0; i < 3; ++i) {
            const double c = figure(r, "fit", "offset_" + std::to_string(i));
            const double se = figure(r, "fit", "offset_se_" + std::to_string(i));
            CAPTURE(i);
            CAPTURE(c);
            CAPTURE(se);
            CHECK(se > 0.0);
            CHECK(std::abs(c - truth[i]) < 3.0 * se);
        }
        CHECK(fs::exists(dir / "gyro_offset_fit.toml"));
    }
}

TEST_CASE("polyfit with a reference input fits sensitivity and offset; bounded by order checks") {
    // a_m = k(T) r + b(T) + noise with k = 1.02 + 3e-4 (T - 30), b = -0.2 + 0.004 (T - 30).
    const std::string toml = R"(
[graph]
connections = [
  "chamber -> k -> kr.a", "turntable -> kr.b", "chamber -> b -> kb.a", "kr -> kb.b",
  "kb -> noisy.a", "noise -> noisy.b", "noisy -> fit.in", "chamber -> fit.temperature",
  "turntable -> fit.reference",
]
[blocks.chamber]
type = "thermal_ramp"
sample_rate_hz = 10.0
ramp_s = 900.0
[blocks.turntable]
type = "sine"
amplitude = 100.0
frequency_hz = 0.05
sample_rate_hz = 10.0
samples = 18001
unit = "deg/s"
[blocks.k]
type = "polynomial"
coefficients = [1.02, 3e-4]
centre = 30.0
unit = ""
[blocks.b]
type = "polynomial"
coefficients = [-0.2, 0.004]
centre = 30.0
unit = "deg/s"
[blocks.kr]
type = "multiply"
[blocks.kb]
type = "add"
[blocks.noise]
type = "white_noise"
std_dev = 0.05
samples = 18001
sample_rate_hz = 10.0
unit = "deg/s"
seed = 11
[blocks.noisy]
type = "add"
[blocks.fit]
type = "polyfit"
path = "fit.toml"
order = 1
t_ref_degc = 30.0
)";
    const auto dir = temp_folder();
    const GraphOutcome o = run_graph(toml, {}, 0, false, dir);
    REQUIRE_MESSAGE(o.valid, o.diagnostics.format());
    REQUIRE_MESSAGE(o.error.empty(), o.error);
    const double b[] = {-0.2, 0.004}, k[] = {1.02, 3e-4};
    for (int i = 0; i < 2; ++i) {
        const std::string n = std::to_string(i);
        CHECK(std::abs(figure(o.result, "fit", "offset_" + n) - b[i]) <
              3 * figure(o.result, "fit", "offset_se_" + n));
        CHECK(std::abs(figure(o.result, "fit", "sensitivity_" + n) - k[i]) <
              3 * figure(o.result, "fit", "sensitivity_se_" + n));
    }
    const std::string written = read_text(dir / "fit.toml");
    CHECK(written.find("sensitivity = [") != std::string::npos);
    CHECK(written.find("signal_unit = \"deg/s\"") != std::string::npos);

    // Too few points for the order: refused before running, at `order`.
    const std::string short_graph = R"(
[graph]
connections = ["s -> fit.in", "t -> fit.temperature"]
[blocks.s]
type = "constant"
samples = 3
[blocks.t]
type = "ramp"
samples = 3
unit = "degC"
[blocks.fit]
type = "polyfit"
path = "fit.toml"
order = 3
)";
    const auto d = graph_errors(short_graph);
    REQUIRE(d.size() == 1);
    CHECK(d.items()[0].where.line == 14);
    CHECK(d.items()[0].message.find("3 samples") != std::string::npos);

    // A constant temperature cannot give a slope: a clear run-time error.
    std::string flat = short_graph;
    flat.replace(flat.find("order = 3"), 9, "order = 1");
    flat.replace(flat.find("type = \"ramp\"\nsamples = 3"), 24,
                 "type = \"constant\"\nsamples = 30");
    flat.replace(flat.find("samples = 3\n"), 12, "samples = 30\n");
    const GraphOutcome f = run_graph(flat, {}, 0, false, temp_folder());
    CHECK(f.error.find("varies too little") != std::string::npos);
}

TEST_CASE("round trip: simulate -> fit -> correct leaves a residual bias below the noise floor") {
    const fs::path graphs = SENSORFLOW_GRAPHS_DIR;
    const auto dir = temp_folder();
    const GraphOutcome fit =
        run_graph(read_text(graphs / "calibration" / "fit.toml"), {}, 0, false, dir);
    REQUIRE_MESSAGE(fit.error.empty(), fit.error);
    const fs::path cal = dir / "gyro_offset_fit.toml";
    REQUIRE(fs::exists(cal));
    for (std::size_t chunk : {std::size_t{0}, std::size_t{7}}) {
        const auto out = temp_folder();
        const GraphOutcome run =
            run_graph(read_text(graphs / "calibration" / "correct.toml"),
                      {"corrected.calibration=" + cal.string()}, chunk, false, out);
        REQUIRE_MESSAGE(run.valid, run.diagnostics.format());
        REQUIRE_MESSAGE(run.error.empty(), run.error);
        const double n = figure(run.result, "residual", "count");
        const double mean = figure(run.result, "residual", "mean");
        const double sd = figure(run.result, "residual", "std");
        CHECK(n == 36001);
        // Relative: 5 standard errors (1/sqrt(2n) = 0.4%) of the sample standard deviation.
        CHECK(sd == doctest::Approx(0.05).epsilon(0.02).scale(0));
        CHECK(std::abs(mean) < 4.0 * 0.05 / std::sqrt(n)); // below the noise floor of the mean
    }
    // Without correction the same signal has a bias of about 0.5 deg/s: the test can fail.
}
