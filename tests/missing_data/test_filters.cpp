// The restart policy of every prefilter: the output is missing exactly where the input is, and
// a stated settling time after each gap it is within 1e-4 of the same filter on the recording
// without the gap (the test signal's noise is 0.05); bit-identical for any chunk size.
#include "missing_data_support.hpp"

#include <doctest/doctest.h>

#include <cmath>
#include <cstring>

using namespace sensorflow;
using namespace sensorflow::testing;

namespace {

struct FilterCase {
    const char* name;
    std::string params; // the block's table, without its type line
    std::size_t settle; // samples after a gap
    std::size_t before; // samples before a gap that may differ too (zero-phase)
    std::size_t factor; // decimation
    double tolerance;
};

std::string filter_graph(const std::string& type, const std::string& params) {
    return "[graph]\nconnections = [\"src.x -> fx -> out.x\", \"src.y -> fy -> out.y\"]\n"
           "[blocks.src]\ntype = \"csv_source\"\npath = \"data.csv\"\ncolumns = [\"x\", \"y\"]\n"
           "sample_rate_hz = 100.0\n"
           "[blocks.fx]\ntype = \"" +
           type + "\"\n" + params + "\n[blocks.fy]\ntype = \"" + type + "\"\n" + params +
           "\n[blocks.out]\ntype = \"csv_sink\"\npath = \"o.csv\"\ncolumns = [\"x\", \"y\"]\n";
}

bool same_bits(const std::vector<double>& a, const std::vector<double>& b) {
    return a.size() == b.size() && std::memcmp(a.data(), b.data(), a.size() * sizeof(double)) == 0;
}

} // namespace

TEST_CASE("prefilters restart after gaps: missing where the input is, settled after") {
    const GappedSignal s = gapped_signal();
    const auto dir = temp_folder();
    write_columns(dir / "data.csv", {"x", "y"}, {s.gapped, s.clean});
    const FilterCase cases[] = {
        {"butterworth", "cutoff_hz = 5.0\norder = 4", 200, 0, 1, 1e-4},
        {"butterworth", "cutoff_hz = 5.0\norder = 4\nsteady_state_start = true", 200, 0, 1, 1e-4},
        {"butterworth", "band = \"highpass\"\ncutoff_hz = 1.0\norder = 2", 300, 0, 1, 1e-4},
        {"chebyshev1", "cutoff_hz = 5.0\norder = 4\nripple_db = 1.0", 300, 0, 1, 1e-4},
        {"notch", "centre_hz = 10.0\nquality = 5.0", 300, 0, 1, 1e-4},
        {"exponential_smoothing", "tau_s = 0.1", 200, 0, 1, 1e-4},
        {"fir_lowpass", "taps = 31\ncutoff_hz = 5.0", 31, 0, 1, 1e-12},
        {"moving_average", "taps = 20", 20, 0, 1, 1e-12},
        {"butterworth", "cutoff_hz = 5.0\norder = 4\nzero_phase = true", 200, 200, 1, 1e-4},
        {"decimate", "factor = 4", 300, 0, 4, 1e-4},
        {"decimate", "factor = 4\nfilter = \"fir\"", 100, 0, 4, 1e-12},
    };
    for (const FilterCase& c : cases) {
        CAPTURE(c.name);
        CAPTURE(c.params);
        std::vector<double> reference;
        for (std::size_t chunk : {7u, 4096u}) {
            CAPTURE(chunk);
            const auto o = run_graph(filter_graph(c.name, c.params), {}, chunk, false, dir);
            REQUIRE_MESSAGE((o.valid && o.error.empty()), (o.error + o.diagnostics.format()));
            const auto x = read_column(dir / "o.csv", "x");
            const auto y = read_column(dir / "o.csv", "y");
            REQUIRE(x.size() == (s.gapped.size() + c.factor - 1) / c.factor);
            // The input as the output sees it: every factor-th sample.
            std::vector<double> seen;
            for (std::size_t i = 0; i < s.gapped.size(); i += c.factor) seen.push_back(s.gapped[i]);
            CHECK(missing_positions(x) == missing_positions(seen));
            CHECK(missing_positions(y).empty());
            const double worst =
                largest_difference_after(x, y, seen, c.settle / c.factor, c.before / c.factor);
            CHECK(worst <= c.tolerance);
            if (reference.empty()) reference = x;
            CHECK(same_bits(x, reference));
            CHECK(figure(o.result, "fx", "in.missing_samples") == 110);
        }
    }
}
