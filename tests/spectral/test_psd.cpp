// psd: Welch's estimate against scipy.signal.welch for four windows, segment lengths (odd
// included), overlaps and detrends, to 1e-10 relative; chunk sizes do not matter; the white
// level and noise density of simulated white noise, the 1/f corner of white noise plus a random
// walk; segments with a missing sample left out; a segment longer than the recording refused.
#include "../runtime/graph_test_support.hpp"

#include <doctest/doctest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <string>
#include <vector>

using namespace sensorflow::testing;

namespace {

const std::filesystem::path reference_dir =
    std::filesystem::path(SENSORFLOW_REFERENCE_DIR) / "spectral";

// config -> psd values in frequency order.
std::map<std::string, std::vector<double>> welch_reference() {
    std::ifstream in(reference_dir / "welch_reference.csv");
    std::map<std::string, std::vector<double>> r;
    std::string line;
    std::getline(in, line);
    while (std::getline(in, line)) {
        const auto a = line.find(','), b = line.find(',', a + 1);
        r[line.substr(0, a)].push_back(std::stod(line.substr(b + 1)));
    }
    return r;
}

std::filesystem::path series_csv(const std::filesystem::path& dir) {
    std::ifstream in(reference_dir / "welch_series.csv");
    std::string text = "x\n", line;
    while (std::getline(in, line)) text += line + "\n";
    return write_file(dir / "series.csv", text);
}

std::string psd_graph(const std::string& params) {
    return "[graph]\nconnections = [\"src.x -> psd\"]\n[blocks.src]\ntype = \"csv_source\"\npath "
           "= \"series.csv\"\ncolumns = [\"x\"]\nsample_rate_hz = 100.0\n[blocks.psd]\ntype = "
           "\"psd\"\npath = \"psd.csv\"\n" +
           params + "\n";
}

} // namespace

TEST_CASE("psd: scipy.signal.welch's density to 1e-10, for any chunk size") {
    const auto reference = welch_reference();
    const auto dir = temp_folder();
    series_csv(dir);
    struct Config {
        const char* name;
        const char* params;
    };
    for (const Config& c :
         {Config{"hann_256_half_constant", "segment_samples = 256\noverlap = 0.5"},
          Config{"hamming_200_quarter_linear",
                 "segment_samples = 200\noverlap = 0.25\nwindow = \"hamming\"\ndetrend = "
                 "\"linear\""},
          Config{"boxcar_128_none_none",
                 "segment_samples = 128\noverlap = 0.0\nwindow = \"boxcar\"\ndetrend = \"none\""},
          Config{"blackman_511_threequarter_constant",
                 "segment_samples = 511\noverlap = 0.75\nwindow = \"blackman\""}}) {
        for (std::size_t chunk : {0u, 1u, 777u}) {
            CAPTURE(c.name);
            CAPTURE(chunk);
            const auto o = run_graph(psd_graph(c.params), {}, chunk, false, dir);
            REQUIRE_MESSAGE((o.valid && o.error.empty()), (o.error + o.diagnostics.format()));
            const auto rows = read_csv_numbers(dir / "psd.csv");
            const std::vector<double>& want = reference.at(c.name);
            REQUIRE(rows.size() == want.size());
            double worst = 0.0;
            for (std::size_t k = 0; k < rows.size(); ++k) {
                worst = std::max(worst, std::abs(rows[k][1] / want[k] - 1.0));
                CHECK(rows[k][2] == doctest::Approx(std::sqrt(rows[k][1])).epsilon(1e-15));
            }
            CHECK(worst < 1e-10);
            CHECK(figure(o.result, "psd", "resolution_hz") == rows[1][0]);
        }
    }
}

TEST_CASE("psd: the white level and noise density of white noise, the corner of a random walk") {
    // White noise of std 0.05 at 100 Hz: one-sided density 2 s^2 / fs = 5e-5, N = s / sqrt(fs)
    // = 0.005 /sqrt(Hz).
    const std::string white = "type = \"white_noise\"\nstd_dev = 0.05\nsample_rate_hz = "
                              "100.0\nsamples = 400000\nseed = 5";
    const auto dir = temp_folder();
    const auto o = run_graph("[graph]\nconnections = [\"src -> psd\"]\n[blocks.src]\n" + white +
                                 "\n[blocks.psd]\ntype = \"psd\"\npath = \"psd.csv\"\n",
                             {}, 0, false, dir);
    REQUIRE_MESSAGE((o.valid && o.error.empty()), (o.error + o.diagnostics.format()));
    // The median of ~2000 bins of a chi-square(2 x 194 segments) estimate: within 1 %.
    CHECK(figure(o.result, "psd", "white_psd") == doctest::Approx(5e-5).epsilon(0.01));
    CHECK(figure(o.result, "psd", "noise_density") == doctest::Approx(0.005).epsilon(0.005));
    CHECK(std::isnan(figure(o.result, "psd", "corner_hz")));

    // Plus a random walk of step variance 1e-7: its density 1e-7 / (fs (2 sin(pi f / fs))^2)
    // x 2 crosses twice the white level where (2 pi f / fs)^2 fs = 2e-7 / 5e-5, f = 0.1 Hz.
    const auto o2 = run_graph(
        "[graph]\nconnections = [\"src -> sum.a\", \"walk -> sum.b\", \"sum -> psd\"]\n"
        "[blocks.src]\n" +
            white +
            "\n[blocks.walk]\ntype = \"random_walk\"\nvariance_per_step = 1e-7\nsample_rate_hz = "
            "100.0\nsamples = 400000\nseed = 6\n[blocks.sum]\ntype = \"add\"\n[blocks.psd]\ntype "
            "= \"psd\"\npath = \"psd.csv\"\nsegment_samples = 65536\n",
        {}, 0, false, dir);
    REQUIRE_MESSAGE((o2.valid && o2.error.empty()), (o2.error + o2.diagnostics.format()));
    const double corner = figure(o2.result, "psd", "corner_hz");
    CHECK(corner > 0.07);
    CHECK(corner < 0.14);
}

TEST_CASE("psd: a segment with a missing sample is left out; too short a record is refused") {
    const auto dir = temp_folder();
    std::string text = "x\n";
    for (int i = 0; i < 1000; ++i)
        text += (i == 300 ? std::string("nan") : std::to_string(std::sin(i * 0.1))) + "\n";
    write_file(dir / "series.csv", text);
    const auto o = run_graph(psd_graph("segment_samples = 100\noverlap = 0.0"), {}, 0, false, dir);
    REQUIRE_MESSAGE((o.valid && o.error.empty()), (o.error + o.diagnostics.format()));
    CHECK(figure(o.result, "psd", "segments") == 9);
    CHECK(figure(o.result, "psd", "skipped_segments") == 1);
    const std::string before = file_text(dir / "psd.csv");
    write_file(dir / "series.csv", "x\n1.0\n2.0\n3.0\n");
    const auto bad = run_graph(psd_graph("segment_samples = 100"), {}, 0, false, dir);
    CHECK(bad.error.find("no complete segment") != std::string::npos);
    CHECK(file_text(dir / "psd.csv") == before); // a failed run leaves the output as it was
}

TEST_CASE("psd on the real MPU6050 at rest: the noise density agrees with the Allan fit's angle "
          "random walk and the maximum-likelihood model on every axis") {
    // graphs/identification/mpu6050_static_noise.toml: measured 0.0193 / 0.0140 / 0.0158
    // deg/s/sqrt(Hz) from the PSD against 0.0172 / 0.0128 / 0.0153 from the Allan fit.
    const auto dir = temp_folder();
    const auto o = run_graph_file(std::filesystem::path(SENSORFLOW_GRAPHS_DIR) / "identification" /
                                      "mpu6050_static_noise.toml",
                                  dir, {"allan.bootstrap=10"});
    REQUIRE_MESSAGE((o.valid && o.error.empty()), (o.error + o.diagnostics.format()));
    for (const std::string axis : {"x", "y", "z"}) {
        CAPTURE(axis);
        const double psd = figure(o.result, "psd[" + axis + "]", "noise_density");
        const double allan = figure(o.result, "allan[" + axis + "]", "angle_random_walk");
        CHECK(psd > 0.01);
        CHECK(std::abs(psd / allan - 1.0) < 0.15);
        CHECK(figure(o.result, "allan[" + axis + "]", "angle_random_walk_determined") == 1.0);
        CHECK(std::filesystem::exists(dir / ("mpu6050_static_psd." + axis + ".csv")));
        // model_fit on the same record: white noise plus an AR(1), phi 0.62-0.64 on every axis
        // (a corner near fs (1 - phi) / (2 pi) = 6 Hz, where the PSD rolls off); its density
        // below the corner, 2 var / (fs (1 - phi)^2) + 2 white / fs, measured 1.26-1.35 times
        // the PSD's median over 0.2-4 Hz (the AR(1) shape is not the PSD's exact one).
        const std::string ml = "ml[" + axis + "]";
        const double phi = figure(o.result, ml, "colour.ar[0]");
        CHECK(phi > 0.55);
        CHECK(phi < 0.75);
        const double low =
            2.0 * figure(o.result, ml, "colour.variance") / (100.0 * (1.0 - phi) * (1.0 - phi)) +
            2.0 * figure(o.result, ml, "arw.variance") / 100.0;
        const double ratio = low / figure(o.result, "psd[" + axis + "]", "white_psd");
        CHECK(ratio > 0.8);
        CHECK(ratio < 1.6);
    }
}
