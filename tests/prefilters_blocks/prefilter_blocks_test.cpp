// The prefilter blocks run through the real runtime (inline TOML graphs: csv_source -> block ->
// csv_sink) and compared with scipy.signal's outputs on the same input to 1e-12, at several
// chunk sizes; then their design errors, each located at its parameter.
#include "graph_test_support.hpp"

#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>
#include <complex>
#include <fstream>
#include <sstream>

using namespace sensorflow::testing;
namespace fs = std::filesystem;

namespace {

const fs::path reference_dir = fs::path(SENSORFLOW_REFERENCE_DIR) / "prefilter_blocks";

/// One column of a reference file (a '#' comment line, a header, then numbers).
std::vector<double> reference(const std::string& name) {
    std::ifstream in(reference_dir / (name + ".csv"));
    REQUIRE_MESSAGE(in, "missing reference " << name);
    std::string line;
    std::vector<double> values;
    while (std::getline(in, line)) {
        if (line.empty() || line[0] == '#' || !(std::isdigit(line[0]) || line[0] == '-')) continue;
        values.push_back(std::stod(line));
    }
    return values;
}

std::string graph_for(const std::string& block_toml) {
    return "[graph]\nconnections = [\"src -> f -> out\"]\n"
           "[blocks.src]\ntype = \"csv_source\"\npath = \"" +
           (reference_dir / "input.csv").string() +
           "\"\ncolumns = [\"x\"]\nsample_rate_hz = 100.0\n"
           "[blocks.f]\n" +
           block_toml +
           "\n[blocks.out]\ntype = \"csv_sink\"\npath = \"o.csv\"\ncolumns = [\"y\"]\ntime = "
           "false\n";
}

std::vector<double> run_block(const std::string& block_toml, std::size_t chunk) {
    const auto dir = temp_folder();
    const GraphOutcome o = run_graph(graph_for(block_toml), {}, chunk, false, dir);
    REQUIRE_MESSAGE(o.valid, o.diagnostics.format());
    REQUIRE_MESSAGE(o.error.empty(), o.error);
    std::vector<double> y;
    for (const auto& row : read_csv_numbers(dir / "o.csv")) y.push_back(row.at(0));
    return y;
}

double max_abs_difference(const std::vector<double>& a, const std::vector<double>& b) {
    double d = 0.0;
    for (std::size_t i = 0; i < a.size(); ++i) d = std::max(d, std::abs(a[i] - b[i]));
    return d;
}

void check_case(const std::string& name, const std::string& block_toml) {
    const std::vector<double> want = reference(name);
    REQUIRE(want.size() > 100);
    for (std::size_t chunk : {std::size_t{7}, std::size_t{4096}, std::size_t{256}}) {
        CAPTURE(name);
        CAPTURE(chunk);
        const std::vector<double> got = run_block(block_toml, chunk);
        REQUIRE(got.size() == want.size());
        CHECK(max_abs_difference(got, want) <= 1e-12);
    }
}

struct SosCase {
    const char* name;
    const char* toml;
};

const SosCase sos_cases[] = {
    {"butter_lp4", "type = \"butterworth\"\norder = 4\ncutoff_hz = 5.0\n"},
    {"butter_hp3", "type = \"butterworth\"\nband = \"highpass\"\norder = 3\ncutoff_hz = 2.0\n"},
    {"butter_bp2",
     "type = \"butterworth\"\nband = \"bandpass\"\norder = 2\nlow_hz = 5.0\nhigh_hz = 15.0\n"},
    {"butter_bs8",
     "type = \"butterworth\"\nband = \"bandstop\"\norder = 8\nlow_hz = 8.0\nhigh_hz = 15.0\n"},
    {"cheby1_lp5", "type = \"chebyshev1\"\norder = 5\nripple_db = 1.0\ncutoff_hz = 10.0\n"},
    {"cheby1_hp2",
     "type = \"chebyshev1\"\nband = \"highpass\"\norder = 2\nripple_db = 0.5\ncutoff_hz = 3.0\n"},
    {"cheby1_bp4", "type = \"chebyshev1\"\nband = \"bandpass\"\norder = 4\nripple_db = 0.5\n"
                   "low_hz = 5.0\nhigh_hz = 20.0\n"},
    {"cheby1_bs3", "type = \"chebyshev1\"\nband = \"bandstop\"\norder = 3\nripple_db = 2.0\n"
                   "low_hz = 10.0\nhigh_hz = 14.0\n"},
    {"notch12", "type = \"notch\"\ncentre_hz = 12.0\nquality = 5.0\n"},
    {"exp_smoothing", "type = \"exponential_smoothing\"\ntau_s = 0.25\n"},
};

} // namespace

TEST_CASE("IIR blocks match scipy sosfilt, sosfilt with sosfilt_zi * x[0], and sosfiltfilt") {
    for (const SosCase& c : sos_cases) {
        check_case(c.name, c.toml);
        check_case(std::string(c.name) + "_steady",
                   std::string(c.toml) + "steady_state_start = true\n");
        check_case(std::string(c.name) + "_zero_phase",
                   std::string(c.toml) + "zero_phase = true\n");
    }
}

TEST_CASE("FIR blocks match scipy lfilter, from rest and from lfilter_zi * x[0]") {
    const SosCase cases[] = {
        {"fir_hamming31", "type = \"fir_lowpass\"\ntaps = 31\ncutoff_hz = 10.0\n"},
        {"fir_blackman41",
         "type = \"fir_lowpass\"\ntaps = 41\ncutoff_hz = 8.0\nwindow = \"blackman\"\n"},
        {"fir_kaiser64", "type = \"fir_lowpass\"\ntaps = 64\ncutoff_hz = 5.0\nwindow = \"kaiser\"\n"
                         "kaiser_beta = 6.0\n"},
        {"moving_average10", "type = \"moving_average\"\ntaps = 10\n"},
    };
    for (const SosCase& c : cases) {
        check_case(c.name, c.toml);
        check_case(std::string(c.name) + "_steady",
                   std::string(c.toml) + "steady_state_start = true\n");
    }
}

TEST_CASE("decimate matches scipy decimate(zero_phase=False) and divides the rate") {
    check_case("decimate_iir_q4", "type = \"decimate\"\nfactor = 4\n");
    check_case("decimate_iir_q3_n4", "type = \"decimate\"\nfactor = 3\norder = 4\n");
    check_case("decimate_fir_q3", "type = \"decimate\"\nfactor = 3\nfilter = \"fir\"\n");
    check_case("decimate_fir_q5_n30",
               "type = \"decimate\"\nfactor = 5\nfilter = \"fir\"\norder = 30\n");

    // The output stream's rate is the input's over the factor: a downstream block sees 25 Hz.
    const auto dir = temp_folder();
    const std::string toml = graph_for("type = \"decimate\"\nfactor = 4\n");
    const GraphOutcome o = run_graph(toml, {}, 0, false, dir);
    REQUIRE(o.error.empty());
    const auto rows = [&] {
        // time column on: second sample at 1 / 25 s
        const auto d2 = temp_folder();
        std::string t = toml;
        t.replace(t.find("time = false"), 12, "time = true");
        REQUIRE(run_graph(t, {}, 0, false, d2).error.empty());
        return read_csv_numbers(d2 / "o.csv");
    }();
    REQUIRE(rows.size() > 2);
    CHECK(rows[1][0] == doctest::Approx(0.04).scale(0));
}

TEST_CASE("frequency responses without running data, against scipy sosfreqz / freqz") {
    std::ifstream in(reference_dir / "responses.csv");
    std::string line;
    std::getline(in, line);
    std::getline(in, line);
    std::vector<std::array<double, 5>> rows;
    while (std::getline(in, line)) {
        std::array<double, 5> r{};
        std::stringstream s(line);
        std::string cell;
        for (double& v : r) {
            std::getline(s, cell, ',');
            v = std::stod(cell);
        }
        rows.push_back(r);
    }
    REQUIRE(rows.size() == 7);
    struct Check {
        const char* toml;
        std::size_t re;
    } checks[] = {{"type = \"butterworth\"\norder = 4\ncutoff_hz = 5.0\n", 1},
                  {"type = \"fir_lowpass\"\ntaps = 31\ncutoff_hz = 10.0\n", 3}};
    for (const Check& c : checks) {
        const fs::path dir = temp_folder();
        sensorflow::runtime::GraphRequest request;
        request.graph = write_file(dir / "graph.toml", graph_for(c.toml));
        request.options.dry_run = true;
        request.options.output_dir = dir;
        sensorflow::runtime::Plan plan =
            sensorflow::runtime::prepare_graph(request, built_plugins());
        const sensorflow::Block* block = nullptr;
        for (const auto& b : plan.blocks)
            if (b.name == "f") block = b.block.get();
        REQUIRE(block);
        REQUIRE(block->has_frequency_response());
        CHECK(!block->summary().empty());
        for (const auto& r : rows) {
            const std::complex<double> h = block->frequency_response(r[0]);
            CHECK(std::abs(h - std::complex<double>(r[c.re], r[c.re + 1])) <= 1e-12);
        }
    }
}

namespace {
/// The one diagnostic of a graph whose block `f` is `block_toml`: message and line.
sensorflow::runtime::Diagnostic only_error(const std::string& block_toml) {
    CAPTURE(block_toml);
    const auto d = graph_errors(graph_for(block_toml));
    REQUIRE_MESSAGE(d.size() == 1, d.format());
    return d.items()[0];
}
/// Line of `key` in the graph (1-based).
std::uint32_t line_of(const std::string& block_toml, const std::string& key) {
    std::stringstream s(graph_for(block_toml));
    std::string line;
    std::uint32_t n = 0;
    while (std::getline(s, line)) {
        ++n;
        if (line.rfind(key + " =", 0) == 0) return n;
    }
    return 0;
}
void check_error_at(const std::string& block_toml, const std::string& key,
                    const std::string& words) {
    const auto e = only_error(block_toml);
    CAPTURE(e.message);
    CHECK(e.where.line == line_of(block_toml, key));
    CHECK(e.message.find(words) != std::string::npos);
}
} // namespace

TEST_CASE("bad designs are located at their parameter") {
    check_error_at("type = \"butterworth\"\ncutoff_hz = 50.0\n", "cutoff_hz", "Nyquist");
    check_error_at("type = \"butterworth\"\ncutoff_hz = 70.0\n", "cutoff_hz", "Nyquist");
    check_error_at("type = \"chebyshev1\"\nband = \"highpass\"\ncutoff_hz = 60.0\n", "cutoff_hz",
                   "Nyquist");
    check_error_at("type = \"butterworth\"\norder = 0\ncutoff_hz = 5.0\n", "order", "order");
    check_error_at("type = \"butterworth\"\norder = 9\ncutoff_hz = 5.0\n", "order", "order");
    check_error_at("type = \"butterworth\"\nband = \"bandpass\"\nlow_hz = 20.0\nhigh_hz = 10.0\n",
                   "high_hz", "reversed");
    check_error_at("type = \"chebyshev1\"\nband = \"bandstop\"\nlow_hz = 10.0\nhigh_hz = 55.0\n",
                   "high_hz", "Nyquist");
    check_error_at("type = \"butterworth\"\nband = \"bandpass\"\ncutoff_hz = 10.0\nlow_hz = 1.0\n"
                   "high_hz = 2.0\n",
                   "cutoff_hz", "two edges");
    check_error_at("type = \"butterworth\"\nlow_hz = 10.0\ncutoff_hz = 5.0\n", "low_hz",
                   "one cutoff");
    check_error_at("type = \"chebyshev1\"\ncutoff_hz = 5.0\nripple_db = 0.0\n", "ripple_db",
                   "ripple_db");
    check_error_at("type = \"notch\"\ncentre_hz = 50.0\n", "centre_hz", "Nyquist");
    check_error_at("type = \"notch\"\ncentre_hz = 10.0\nquality = -1.0\n", "quality", "quality");
    // At or below 2 f0 / fs the notch's bandwidth reaches Nyquist: degenerate or unstable.
    check_error_at("type = \"notch\"\ncentre_hz = 10.0\nquality = 0.2\n", "quality",
                   "must be above 2 centre_hz / fs = 0.2");
    check_error_at("type = \"fir_lowpass\"\ncutoff_hz = 50.0\n", "cutoff_hz", "cutoff");
    check_error_at("type = \"fir_lowpass\"\ncutoff_hz = 5.0\nwindow = \"kaiser\"\n", "window",
                   "kaiser_beta");
    check_error_at("type = \"decimate\"\nfactor = 1\n", "factor", "factor");
    check_error_at("type = \"decimate\"\nfactor = 4\norder = 12\n", "order", "order");
    check_error_at("type = \"exponential_smoothing\"\ntau_s = 0.0\n", "tau_s", "tau_s");
    check_error_at("type = \"butterworth\"\ncutoff_hz = 5.0\nzero_phase = true\n"
                   "steady_state_start = true\n",
                   "steady_state_start", "zero_phase");
    // A recording of 1500 samples is too short for a 2000-sample padding: the CSV source does
    // not know its length beforehand, so this is a clear run-time error.
    const GraphOutcome short_run = run_graph(
        graph_for("type = \"butterworth\"\ncutoff_hz = 5.0\nzero_phase = true\npadlen = 2000\n"));
    CHECK(short_run.error.find("1500 samples") != std::string::npos);
    CHECK(short_run.error.find("padlen = 2000") != std::string::npos);
    // A source that knows its length is refused before running, at padlen.
    const auto known = graph_errors(
        "[graph]\nconnections = [\"src -> f -> out\"]\n[blocks.src]\ntype = \"constant\"\n"
        "samples = 30\n[blocks.f]\ntype = \"butterworth\"\ncutoff_hz = 5.0\nzero_phase = true\n"
        "padlen = 40\n[blocks.out]\ntype = \"null\"\n");
    REQUIRE(known.size() == 1);
    CHECK(known.items()[0].where.line == 10); // padlen = 40
    // A missing edge is reported at the block.
    const auto e = only_error("type = \"butterworth\"\nband = \"bandstop\"\nlow_hz = 3.0\n");
    CHECK(e.message.find("high_hz") != std::string::npos);
}

TEST_CASE("an irregular stream is refused with resample as the fix") {
    const auto dir = temp_folder();
    write_file(dir / "irregular.csv", "t,x\n0,1\n0.1,2\n0.3,3\n0.35,4\n");
    const std::string toml = "[graph]\nconnections = [\"src.x -> f -> out\"]\n"
                             "[blocks.src]\ntype = \"csv_source\"\npath = \"irregular.csv\"\n"
                             "columns = [\"x\"]\ntime_column = \"t\"\n"
                             "[blocks.f]\ntype = \"butterworth\"\ncutoff_hz = 1.0\n"
                             "[blocks.out]\ntype = \"null\"\n";
    const GraphOutcome o = run_graph(toml, {}, 0, true, dir);
    CHECK_FALSE(o.valid);
    CHECK(o.diagnostics.format().find("resample") != std::string::npos);
}

TEST_CASE("the graphs of graphs/prefilters run") {
    for (const char* name : {"lowpass.toml", "filter_bank.toml"}) {
        CAPTURE(name);
        std::ifstream in(fs::path(SENSORFLOW_SOURCE_DIR) / "graphs" / "prefilters" / name);
        std::stringstream text;
        text << in.rdbuf();
        const GraphOutcome o = run_graph(text.str());
        REQUIRE_MESSAGE(o.valid, o.diagnostics.format());
        CHECK_MESSAGE(o.error.empty(), o.error);
    }
}
