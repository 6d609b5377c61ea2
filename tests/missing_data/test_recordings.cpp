// Whole recordings with gaps: the barometer case that once gave a flat line with exit 0, the
// gyro chain through a 30 s dropout, and a real MPU6050 recording with a stretch taken out.
#include "missing_data_support.hpp"

#include <doctest/doctest.h>

#include <cmath>
#include <random>

using namespace sensorflow;
using namespace sensorflow::testing;
namespace fs = std::filesystem;

namespace {

const fs::path here = fs::path(SENSORFLOW_SOURCE_DIR) / "tests" / "missing_data";

double mean_between(const std::vector<double>& v, const std::vector<double>& t, double from,
                    double to) {
    double sum = 0;
    std::size_t n = 0;
    for (std::size_t i = 0; i < v.size(); ++i)
        if (t[i] >= from && t[i] < to && !std::isnan(v[i])) {
            sum += v[i];
            ++n;
        }
    return n ? sum / static_cast<double>(n) : std::nan("");
}

} // namespace

TEST_CASE("barometer: 8 empty cells no longer hide a +0.6 hPa step") {
    const auto dir = temp_folder();
    std::mt19937_64 rng(7);
    std::normal_distribution<double> noise(0.0, 0.05);
    const std::size_t n = 120000;
    std::vector<double> p(n), temp(n);
    for (std::size_t i = 0; i < n; ++i) {
        const double t = static_cast<double>(i) / 200.0;
        p[i] = 1013.25 + (t >= 400.0 ? 0.6 : 0.0) + noise(rng);
        temp[i] = 21.0 + 0.001 * t;
    }
    const std::size_t gaps[] = {15702, 15703, 30000, 45001, 60000, 79000, 100000, 110000};
    for (std::size_t g : gaps) p[g] = std::nan("");
    write_columns(dir / "barometer.csv", {"pressure_hpa", "temperature_degc"}, {p, temp});
    const auto o = run_graph_file(here / "barometer.toml", dir,
                                  {"src.path=" + (dir / "barometer.csv").string()});
    REQUIRE_MESSAGE((o.valid && o.error.empty()), (o.error + o.diagnostics.format()));
    const auto estimate = read_column(dir / "pressure.csv", "pressure");
    const auto time = read_column(dir / "pressure.csv", "time_s");
    REQUIRE(estimate.size() == n);
    CHECK(missing_positions(estimate).empty());
    const double before = mean_between(estimate, time, 300.0, 399.0);
    const double after = mean_between(estimate, time, 410.0, 590.0);
    CHECK(before == doctest::Approx(1013.25).epsilon(1e-5));
    CHECK(after - before == doctest::Approx(0.6).epsilon(0.02));
    CHECK(figure(o.result, "kf", "predicted_only_samples") == 8);
    CHECK(figure(o.result, "pressure", "nan_count") == 0);
    // The report names each gap: 8 samples in 7 gaps (two are adjacent), from row 15702.
    REQUIRE(!o.result.missing.empty());
    const auto& r = o.result.missing.front();
    CHECK(r.block == "lp");
    CHECK(r.missing == 8);
    CHECK(r.gaps == 7);
    CHECK(r.first.index == 15702);
    CHECK(r.first.time_s == doctest::Approx(78.51));
    CHECK(r.longest == 2);
    // ... and each one, with its place.
    REQUIRE(r.listed.size() == 7);
    CHECK(r.listed[0].start.index == 15702);
    CHECK(r.listed[0].samples == 2);
    CHECK(r.listed[6].start.index == 110000);
    const auto lines = r.lines();
    CHECK(lines.at(1) == "    gaps at sample 15702 (t = 78.51 s, 2), sample 30000 (t = 150 s, 1), "
                         "sample 45001 (t = 225.005 s, 1), sample 60000 (t = 300 s, 1), sample "
                         "79000 (t = 395 s, 1), sample 100000 (t = 500 s, 1), sample 110000 (t = "
                         "550 s, 1)");
}

TEST_CASE("gyro chain: after a 30 s dropout the corrected rate is the gap-free one's") {
    const auto gap_dir = temp_folder(), ref_dir = temp_folder();
    const auto gap = run_graph_file(here / "gyro_dropout.toml", gap_dir);
    REQUIRE_MESSAGE((gap.valid && gap.error.empty()), (gap.error + gap.diagnostics.format()));
    const auto ref = run_graph_file(here / "gyro_dropout.toml", ref_dir,
                                    {"dropout.intervals_s=[[500.0, 501.0]]"});
    REQUIRE_MESSAGE((ref.valid && ref.error.empty()), (ref.error + ref.diagnostics.format()));
    CHECK(figure(gap.result, "dropout", "masked_samples") == 3000);
    CHECK(figure(gap.result, "ekf", "predicted_only_samples") == 3000);
    CHECK(figure(ref.result, "ekf", "predicted_only_samples") == 0);

    const auto t = read_column(gap_dir / "gyro.csv", "time_s");
    const auto corrected = read_column(gap_dir / "gyro.csv", "corrected");
    const auto reference = read_column(ref_dir / "gyro.csv", "corrected");
    const auto thermal = read_column(gap_dir / "gyro.csv", "temperature_corrected");
    const auto truth = read_column(gap_dir / "gyro.csv", "true_rate");
    // The chain's parts follow their policies: the temperature-corrected rate is missing exactly
    // in the dropout, the EKF predicts through it (never missing).
    std::size_t missing_in = 0, missing_out = 0;
    for (std::size_t i = 0; i < t.size(); ++i) {
        const bool inside = t[i] >= 20.0 && t[i] < 50.0;
        if (std::isnan(thermal[i])) ++(inside ? missing_in : missing_out);
    }
    CHECK(missing_in == 3000);
    CHECK(missing_out == 0);
    CHECK(missing_positions(corrected).empty());
    // Settled 5 s after the dropout: within 0.002 deg/s of the gap-free run (the EKF's noise at
    // rest is 0.006 deg/s), and it still follows the step at 90 s.
    double worst = 0;
    for (std::size_t i = 0; i < t.size(); ++i)
        if (t[i] >= 55.0) worst = std::max(worst, std::abs(corrected[i] - reference[i]));
    CHECK(worst < 0.002);
    CHECK(mean_between(corrected, t, 100.0, 120.0) ==
          doctest::Approx(mean_between(truth, t, 100.0, 120.0)).epsilon(0.01));
}

TEST_CASE("a real MPU6050 recording with 30 s taken out: filters recover, Allan holds") {
    const fs::path data = fs::path(SENSORFLOW_SOURCE_DIR) / "data" / "mpu6050" / "static-10min.csv";
    const std::string graph = "[graph]\nconnections = [\"src.gyro_z_dps -> cut -> grid -> lp -> "
                              "out.z\", \"grid -> allan\", \"lp -> st\"]\n"
                              "[blocks.src]\ntype = \"csv_source\"\npath = " +
                              detail::quote_toml(data.string()) +
                              "\ncolumns = [\"gyro_z_dps\"]\nunits = [\"deg/s\"]\n"
                              "time_column = \"time_s\"\n"
                              "[blocks.cut]\ntype = \"mask\"\nintervals_s = [[200.0, 230.0]]\n"
                              "[blocks.grid]\ntype = \"resample\"\nrate_hz = 100.0\n"
                              "max_gap_s = 0.6\nstart_time_s = 0.01\n"
                              "[blocks.lp]\ntype = \"butterworth\"\ncutoff_hz = 2.0\n"
                              "steady_state_start = true\n"
                              "[blocks.allan]\ntype = \"allan\"\npath = \"allan.csv\"\n"
                              "fit = false\n[blocks.st]\ntype = \"stats\"\n"
                              "[blocks.out]\ntype = \"csv_sink\"\npath = \"z.csv\"\n"
                              "columns = [\"z\"]\n";
    const auto gap_dir = temp_folder(), ref_dir = temp_folder();
    const auto gap = run_graph(graph, {}, 0, false, gap_dir);
    REQUIRE_MESSAGE((gap.valid && gap.error.empty()), (gap.error + gap.diagnostics.format()));
    const auto ref = run_graph(graph, {"cut.intervals_s=[[9000.0, 9001.0]]"}, 0, false, ref_dir);
    REQUIRE_MESSAGE((ref.valid && ref.error.empty()), (ref.error + ref.diagnostics.format()));
    // The logger is bursty (65067 samples in 655 s, steps up to 0.5 s): the grid at 100 Hz
    // bridges its own gaps (max_gap_s), so only the 30 s taken out are missing after it.
    CHECK(figure(gap.result, "cut", "masked_samples") > 2000);
    const auto t = read_column(gap_dir / "z.csv", "time_s");
    const auto z = read_column(gap_dir / "z.csv", "z");
    const auto zr = read_column(ref_dir / "z.csv", "z");
    REQUIRE(z.size() == zr.size());
    double worst = 0;
    std::size_t missing = 0;
    for (std::size_t i = 0; i < t.size(); ++i) {
        if (std::isnan(z[i])) {
            ++missing;
            CHECK((t[i] >= 199.4 && t[i] < 230.6));
        } else if (t[i] > 235.0 || t[i] < 199.0) {
            worst = std::max(worst, std::abs(z[i] - zr[i]));
        }
    }
    CHECK(missing >= 2990);
    CHECK(missing <= 3060);
    CHECK(worst < 1e-6);
    CHECK(figure(gap.result, "st", "mean") ==
          doctest::Approx(figure(ref.result, "st", "mean")).epsilon(1e-3));
    // The Allan deviation from the complete clusters matches the full record's at short tau.
    const auto a = read_csv_numbers(gap_dir / "allan.csv");
    const auto b = read_csv_numbers(ref_dir / "allan.csv");
    for (std::size_t k = 0; k < 6; ++k) {
        CAPTURE(a[k][0]);
        CHECK(a[k][0] == b[k][0]);
        CHECK(a[k][2] == doctest::Approx(b[k][2]).epsilon(0.05));
    }
}

TEST_CASE("graphs/real/static-gap.toml runs and reports the gap at every block") {
    const fs::path graph = fs::path(SENSORFLOW_SOURCE_DIR) / "graphs" / "real" / "static-gap.toml";
    std::string reference;
    for (std::size_t chunk : {7u, 4096u}) {
        CAPTURE(chunk);
        const auto o = run_graph_file(graph, temp_folder(), {}, chunk);
        REQUIRE_MESSAGE((o.valid && o.error.empty()), (o.error + o.diagnostics.format()));
        const double missing = figure(o.result, "lp", "in.missing_samples");
        CHECK(missing == doctest::Approx(3000).epsilon(0.01)); // 30 s at 100 Hz
        CHECK(figure(o.result, "kf", "predicted_only_samples") == missing);
        CHECK(figure(o.result, "allan", "missing_samples") == missing);
        CHECK(figure(o.result, "rate", "nan_count") == 0);
        // The gyro z offset of data/mpu6050/README.md (1.12211 deg/s) through the gap.
        CHECK(figure(o.result, "rate", "mean") == doctest::Approx(1.1221).epsilon(2e-3));
        std::string lines;
        for (const auto& r : o.result.missing)
            for (const auto& l : r.lines()) lines += l + "\n";
        CHECK(o.result.missing.size() == 5);
        if (reference.empty()) reference = lines;
        CHECK(lines == reference);
    }
}
