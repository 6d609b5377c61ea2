// The graphs of graphs/real on the MPU6050 recordings of data/mpu6050: figures against the
// facts measured in data/mpu6050/README.md, identical for chunk sizes 1, 7 and 4096; bad input.
#include "timing_test_data.hpp"

#include <doctest/doctest.h>

#include <cmath>
#include <fstream>

using namespace sensorflow;
using namespace sensorflow::testing;
namespace fs = std::filesystem;

namespace {

const fs::path real_graphs = fs::path(SENSORFLOW_SOURCE_DIR) / "graphs" / "real";
const fs::path real_data = fs::path(SENSORFLOW_SOURCE_DIR) / "data" / "mpu6050";

std::string all_figures(const runtime::RunResult& r) {
    std::string text;
    char buf[64];
    for (const auto& report : r.reports)
        for (const auto& f : report.figures) {
            std::snprintf(buf, sizeof buf, "%.17g", f.value);
            text += report.block + "." + f.name + " = " + buf + "\n";
        }
    return text;
}

} // namespace

TEST_CASE("static-10min: sampling report, offsets and noise, offset fragment") {
    std::string reference;
    for (std::size_t chunk : {4096u, 7u, 1u}) {
        CAPTURE(chunk);
        const fs::path out = temp_folder();
        const auto o = run_graph_file(real_graphs / "static-10min.toml", out, {}, chunk);
        REQUIRE_MESSAGE((o.valid && o.error.empty()), (o.error + o.diagnostics.format()));
        const auto& r = o.result;
        const std::string figures = all_figures(r);
        if (reference.empty()) reference = figures;
        CHECK(figures == reference);
        if (chunk != 4096) continue;
        MESSAGE((printed(r, "sampling") + printed(r, "z_offset")));
        CHECK(figure(r, "sampling", "samples") == 65067);
        CHECK(figure(r, "sampling", "duration_s") == doctest::Approx(655.1).epsilon(1e-3));
        CHECK(figure(r, "sampling", "step_median_s") ==
              doctest::Approx(2.035e-3).epsilon(2e-3).scale(0));
        CHECK(figure(r, "sampling", "step_min_s") ==
              doctest::Approx(1.2e-3).epsilon(0.02).scale(0));
        CHECK(figure(r, "sampling", "step_max_s") == doctest::Approx(0.50).epsilon(0.01));
        CHECK(figure(r, "sampling", "nominal_rate_hz") == doctest::Approx(491.3).epsilon(2e-3));
        // "about a quarter of the steps are more than 3 times the median" (16029 by numpy)
        CHECK(figure(r, "sampling", "gap_count") == doctest::Approx(16029).epsilon(0.002));
        CHECK(figure(r, "sampling", "gap_longest_at_s") == doctest::Approx(649.788).epsilon(1e-5));
        const double means[] = {4.54, 0.047, 1.122}, stds[] = {0.13, 0.09, 0.11};
        const char* axes[] = {"gyro_x", "gyro_y", "gyro_z"};
        for (int a = 0; a < 3; ++a) {
            CAPTURE(axes[a]);
            CHECK(figure(r, axes[a], "count") == 65067);
            CHECK(figure(r, axes[a], "mean") == doctest::Approx(means[a]).epsilon(0.01).scale(0));
            CHECK(figure(r, axes[a], "std") == doctest::Approx(stds[a]).epsilon(0.05).scale(0));
        }
        CHECK(figure(r, "z_offset", "correction") == doctest::Approx(-1.1221).epsilon(1e-4));
        const std::string fragment = file_text(out / "static_offset.toml");
        CHECK(fragment.find("[blocks.unbias]\nc = -1.122") != std::string::npos);
    }
}

TEST_CASE("rotate-2x360-ccw-z: the integrated angle after offset removal is 720 deg within 3%") {
    const fs::path out = temp_folder();
    const auto s = run_graph_file(real_graphs / "static-10min.toml", out);
    REQUIRE_MESSAGE((s.valid && s.error.empty()), (s.error + s.diagnostics.format()));
    const double c = figure(s.result, "z_offset", "correction");
    char set[64];
    std::snprintf(set, sizeof set, "unbias.c=%.17g", c);
    std::string reference;
    for (std::size_t chunk : {4096u, 7u, 1u}) {
        CAPTURE(chunk);
        const auto o = run_graph_file(real_graphs / "rotate-2x360-ccw-z.toml", out, {set}, chunk);
        REQUIRE_MESSAGE((o.valid && o.error.empty()), (o.error + o.diagnostics.format()));
        const auto& r = o.result;
        const std::string figures = all_figures(r);
        if (reference.empty()) reference = figures;
        CHECK(figures == reference);
        if (chunk != 4096) continue;
        MESSAGE((printed(r, "sampling") + printed(r, "angle")));
        const double angle = figure(r, "angle", "final_value");
        CHECK(std::fabs(angle - 720.0) < 0.03 * 720.0);
        CHECK(angle == doctest::Approx(706.2).epsilon(1e-3)); // README: about 707 deg
        CHECK(printed(r, "angle").find("z angle: 706.") == 0);
        CHECK(printed(r, "angle").find("(true 720 deg") != std::string::npos);
        CHECK(figure(r, "sampling", "samples") == 2393);
        CHECK(figure(r, "sampling", "step_max_s") == doctest::Approx(0.25).epsilon(0.01).scale(0));
        CHECK(figure(r, "sampling", "step_median_s") ==
              doctest::Approx(2.2e-3).epsilon(0.01).scale(0));
    }
    // Without the offset removed, the angle is the raw ~734 deg of the README.
    const auto raw = run_graph_file(real_graphs / "rotate-2x360-ccw-z.toml", out, {"unbias.c=0"});
    REQUIRE(raw.error.empty());
    CHECK(figure(raw.result, "angle", "final_value") == doctest::Approx(733.1).epsilon(1e-3));
}

TEST_CASE("rotate-resampled: a uniform 500 Hz grid gives the same angle; bad gap threshold") {
    const fs::path out = temp_folder();
    const fs::path graph = real_graphs / "rotate-resampled.toml";
    const std::string set = "unbias.c=-1.1221133542090655";
    std::string reference;
    for (std::size_t chunk : {4096u, 7u, 1u}) {
        CAPTURE(chunk);
        const auto o = run_graph_file(graph, out, {set}, chunk);
        REQUIRE_MESSAGE((o.valid && o.error.empty()), (o.error + o.diagnostics.format()));
        const std::string figures = all_figures(o.result);
        if (reference.empty()) reference = figures;
        CHECK(figures == reference);
        const double angle = figure(o.result, "angle", "final_value");
        CHECK(std::fabs(angle - 720.0) < 0.03 * 720.0);
        CHECK(angle == doctest::Approx(706.22).epsilon(1e-4)); // as on the raw time steps
        CHECK(figure(o.result, "sampling", "step_median_s") == doctest::Approx(0.002).scale(0));
        CHECK(figure(o.result, "sampling", "gap_count") == 0);
        CHECK(figure(o.result, "uniform", "gap_nan_samples") == 0);
    }
    // Gaps over 50 ms become missing samples (never invented data); the integral bridges them.
    const auto strict = run_graph_file(graph, out, {set, "uniform.max_gap_s=0.05"});
    REQUIRE(strict.valid);
    CHECK(figure(strict.result, "uniform", "gap_nan_samples") > 2000);
    CHECK(figure(strict.result, "angle", "bridged_gaps") > 0);
    CHECK(std::fabs(figure(strict.result, "angle", "final_value") - 720.0) < 0.03 * 720.0);
    for (const char* bad : {"uniform.max_gap_s=0", "uniform.max_gap_s=-1"}) {
        const auto o = run_graph_file(graph, out, {set, bad});
        CHECK_FALSE(o.valid);
        CHECK(o.diagnostics.format().find("uniform.max_gap_s") != std::string::npos);
    }
}

TEST_CASE("rotate-highpass: rate minus its zero-phase low-pass, the waiting branch on disk") {
    const fs::path out = temp_folder();
    std::string reference;
    for (std::size_t chunk : {4096u, 7u, 1u}) {
        CAPTURE(chunk);
        const auto o = run_graph_file(real_graphs / "rotate-highpass.toml", out, {}, chunk);
        REQUIRE_MESSAGE((o.valid && o.error.empty()), (o.error + o.diagnostics.format()));
        const std::string figures = all_figures(o.result);
        if (reference.empty()) reference = figures;
        CHECK(figures == reference);
        const double rate = figure(o.result, "rate", "mean"),
                     slow = figure(o.result, "slow_stats", "mean"),
                     fast = figure(o.result, "fast_stats", "mean");
        CHECK(figure(o.result, "fast_stats", "count") == figure(o.result, "rate", "count"));
        CHECK(slow + fast == doctest::Approx(rate).epsilon(1e-12));
        CHECK(std::fabs(fast) < 0.05);         // what is left has no mean: 0.0075 deg/s
        CHECK(std::fabs(rate - 30.57) < 0.01); // 720 deg in about 24 s
        CHECK(figure(o.result, "fast_stats", "std") < 0.5 * figure(o.result, "rate", "std"));
        REQUIRE(!o.result.notes.empty());
        CHECK(o.result.notes[0].find("'uniform.out'") != std::string::npos);
    }
}

TEST_CASE("real graphs: bad input files stop with the place, and write nothing") {
    const fs::path dir = temp_folder();
    std::ifstream in(real_data / "rotate-2x360-ccw-z.csv");
    std::vector<std::string> lines;
    for (std::string line; std::getline(in, line);) lines.push_back(line);
    REQUIRE(lines.size() == 2394);
    auto write_variant = [&](const std::string& name, std::size_t line_index,
                             const std::string& replacement) {
        auto copy = lines;
        copy[line_index] = replacement;
        std::string text;
        for (const auto& l : copy) text += l + "\n";
        return write_file(dir / name, text);
    };
    // line 1001 of the file (index 1000) gets the time of line 11
    auto backwards = lines[1000];
    backwards.replace(0, backwards.find(','), lines[10].substr(0, lines[10].find(',')));
    const fs::path back = write_variant("backwards.csv", 1000, backwards);
    // A time cell with text: in the rows csv_source reads at start (for the nominal rate), the
    // graph is refused with the place; later in the file, the run stops with it.
    auto text_row = [&](std::size_t index) {
        auto row = lines[index];
        row.replace(0, row.find(','), "12.3O");
        return row;
    };
    const fs::path early = write_variant("text_time_early.csv", 1000, text_row(1000));
    const fs::path late = write_variant("text_time_late.csv", 2000, text_row(2000));

    const fs::path out = temp_folder();
    const auto b =
        run_graph_file(real_graphs / "static-10min.toml", out, {"src.path=" + back.string()});
    CHECK(b.error.find("backwards.csv:1001: column 'time_s': time ") != std::string::npos);
    CHECK(b.error.find("goes back from the previous row's") != std::string::npos);
    CHECK_FALSE(fs::exists(out / "static_offset.toml"));
    const auto te = run_graph_file(real_graphs / "rotate-2x360-ccw-z.toml", out,
                                   {"src.path=" + early.string()});
    CHECK_FALSE(te.valid);
    CHECK(te.diagnostics.format().find(
              "text_time_early.csv:1001: column 1 (time_s): not a number: '12.3O'") !=
          std::string::npos);
    const auto tl =
        run_graph_file(real_graphs / "static-10min.toml", out, {"src.path=" + late.string()});
    CHECK(tl.valid);
    CHECK(tl.error.find("text_time_late.csv:2001: column 1 (time_s): not a number: '12.3O'") !=
          std::string::npos);
    CHECK_FALSE(fs::exists(out / "static_offset.toml"));
    MESSAGE((b.error + "\n" + te.diagnostics.format() + tl.error));
    // Nothing half-written beside the target either.
    for (const auto& entry : fs::directory_iterator(out)) CHECK(entry.path().filename() == "");
}
