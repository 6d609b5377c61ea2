// Streaming FIR filtering against scipy.signal.lfilter(taps, 1, x).
#include "reference_csv.hpp"
#include "sensorflow/dsp/filter_design_error.hpp"
#include "sensorflow/dsp/fir_design.hpp"
#include "sensorflow/dsp/fir_filter.hpp"

#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

using namespace sensorflow::dsp;
using sensorflow::dsp::test::read_reference;
using sensorflow::dsp::test::reference_input;
using sensorflow::dsp::test::relative_max_error;

namespace {

struct FirCase {
    const char* name;
    std::size_t taps;
};
constexpr FirCase fir_cases[] = {{"hamming31", 31}, {"kaiser64", 64}, {"average10", 10}};

std::vector<double> filter_in_chunks(FirFilter& filter, const std::vector<double>& x,
                                     std::size_t chunk) {
    std::vector<double> y(x.size());
    for (std::size_t start = 0; start < x.size(); start += chunk) {
        const std::size_t n = std::min(chunk, x.size() - start);
        filter.process(std::span(x).subspan(start, n), std::span(y).subspan(start, n));
    }
    return y;
}

} // namespace

TEST_CASE("FirFilter matches scipy lfilter to 1e-12 and is bit-identical across chunkings") {
    const auto x = reference_input();
    const auto taps_table = read_reference("fir_taps.csv");
    const auto out = read_reference("fir_out.csv");
    for (const auto& c : fir_cases) {
        INFO(std::string(c.name));
        auto taps = taps_table.numbers(c.name);
        taps.resize(c.taps); // the file pads shorter filters with zeros
        FirFilter filter(taps);
        const auto whole = filter_in_chunks(filter, x, x.size());
        CHECK(relative_max_error(whole, out.numbers(c.name)) <= 1e-12);
        for (std::size_t chunk : {std::size_t{1}, std::size_t{7}, std::size_t{4096}}) {
            FirFilter chunked(taps);
            CHECK(filter_in_chunks(chunked, x, chunk) == whole);
        }
    }
}

TEST_CASE("the library's designs drive the filter like scipy's taps") {
    const auto x = reference_input();
    const auto out = read_reference("fir_out.csv");
    FirFilter hamming(design_fir_lowpass(31, 10.0, 100.0));
    CHECK(relative_max_error(filter_in_chunks(hamming, x, 64), out.numbers("hamming31")) <= 1e-12);
    FirFilter kaiser(design_fir_lowpass(64, 0.1, 2.0, {WindowKind::kaiser, 6.0}));
    CHECK(relative_max_error(filter_in_chunks(kaiser, x, 64), out.numbers("kaiser64")) <= 1e-12);
    FirFilter average(design_moving_average(10));
    CHECK(relative_max_error(filter_in_chunks(average, x, 64), out.numbers("average10")) <= 1e-12);
}

TEST_CASE("FirFilter reset returns to rest; bad taps are rejected") {
    FirFilter filter({0.5, 0.5});
    std::vector<double> in{2.0, 4.0}, out(2);
    filter.process(in, out);
    CHECK(out == std::vector<double>{1.0, 3.0});
    filter.reset();
    filter.process(in, out);
    CHECK(out == std::vector<double>{1.0, 3.0});
    CHECK_THROWS_AS(FirFilter({}), FilterDesignError);
    CHECK_THROWS_AS(FirFilter({1.0, INFINITY}), FilterDesignError);
}
