// Streaming decimation against scipy.signal.decimate(x, q, n, ftype, zero_phase=False).
#include "reference_csv.hpp"
#include "sensorflow/dsp/decimator.hpp"
#include "sensorflow/dsp/filter_design_error.hpp"

#include <doctest/doctest.h>

#include <algorithm>
#include <string>
#include <vector>

using namespace sensorflow::dsp;
using sensorflow::dsp::test::read_reference;
using sensorflow::dsp::test::reference_input;
using sensorflow::dsp::test::relative_max_error;

namespace {

std::vector<double> decimate_in_chunks(Decimator& decimator, const std::vector<double>& x,
                                       std::size_t chunk) {
    std::vector<double> y;
    std::vector<double> out(chunk);
    for (std::size_t start = 0; start < x.size(); start += chunk) {
        const auto in = std::span(x).subspan(start, std::min(chunk, x.size() - start));
        const std::size_t expected = decimator.output_count(in.size());
        const std::size_t n = decimator.process(in, out);
        CHECK(n == expected);
        y.insert(y.end(), out.begin(), out.begin() + static_cast<std::ptrdiff_t>(n));
    }
    return y;
}

struct DecimationCase {
    const char* file;
    Decimator (*make)();
};

const DecimationCase decimation_cases[] = {
    {"decimate_iir_q4.csv", [] { return Decimator::chebyshev(4); }},
    {"decimate_iir_q3_n4.csv", [] { return Decimator::chebyshev(3, 4); }},
    {"decimate_fir_q3.csv", [] { return Decimator::fir(3); }},
    {"decimate_fir_q5.csv", [] { return Decimator::fir(5); }},
};

} // namespace

TEST_CASE("Decimator matches scipy decimate(zero_phase=False), bit-identical across chunkings") {
    const auto x = reference_input();
    for (const auto& c : decimation_cases) {
        INFO(std::string(c.file));
        const auto expected = read_reference(c.file).numbers("decimate");
        Decimator whole = c.make();
        const auto y = decimate_in_chunks(whole, x, x.size());
        CHECK(relative_max_error(y, expected) <= 1e-12);
        for (std::size_t chunk : {std::size_t{1}, std::size_t{7}, std::size_t{4096}}) {
            Decimator chunked = c.make();
            CHECK(decimate_in_chunks(chunked, x, chunk) == y);
        }
        whole.reset();
        CHECK(decimate_in_chunks(whole, x, 333) == y);
    }
}

TEST_CASE("Decimator counts its outputs and rejects bad parameters") {
    Decimator d = Decimator::fir(4);
    CHECK(d.output_count(0) == 0);
    CHECK(d.output_count(1) == 1);
    CHECK(d.output_count(5) == 2);
    std::vector<double> in(3, 1.0), out(1);
    CHECK(d.process(in, out) == 1); // inputs 0, 1, 2: keeps 0
    CHECK(d.output_count(1) == 0);  // input 3
    CHECK(d.output_count(2) == 1);  // inputs 3, 4: keeps 4
    std::vector<double> too_small;
    CHECK_THROWS_AS(d.process(std::vector<double>(2, 1.0), too_small), std::invalid_argument);
    CHECK_THROWS_AS(Decimator::chebyshev(1), FilterDesignError);
    CHECK_THROWS_AS(Decimator::chebyshev(4, 0), FilterDesignError);
    CHECK_THROWS_AS(Decimator::fir(0), FilterDesignError);
    CHECK_THROWS_AS(Decimator::fir(2, 0), FilterDesignError);
}
