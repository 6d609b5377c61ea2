// Streaming SOS filtering against scipy.signal.sosfilt, with and without sosfilt_zi * x[0].
#include "reference_csv.hpp"
#include "sensorflow/dsp/filter_design_error.hpp"
#include "sensorflow/dsp/sos_filter.hpp"

#include <doctest/doctest.h>

#include <cmath>
#include <string>

using namespace sensorflow::dsp;
using sensorflow::dsp::test::read_reference;
using sensorflow::dsp::test::read_reference_sos;
using sensorflow::dsp::test::reference_input;
using sensorflow::dsp::test::relative_max_error;

namespace {

// Outputs: max |y - y_scipy| <= 1e-12 max |y_scipy|.
constexpr double output_tolerance = 1e-12;

const char* const cases[] = {"butter_lp4", "butter_hp3", "cheby1_bp6", "cheby1_bs5", "butter_lp1"};

std::vector<double> filter_in_chunks(SosFilter& filter, const std::vector<double>& x,
                                     std::size_t chunk) {
    std::vector<double> y(x.size());
    for (std::size_t start = 0; start < x.size(); start += chunk) {
        const std::size_t n = std::min(chunk, x.size() - start);
        filter.process(std::span(x).subspan(start, n), std::span(y).subspan(start, n));
    }
    return y;
}

} // namespace

TEST_CASE("SosFilter matches scipy sosfilt from rest and from sosfilt_zi * x[0]") {
    const auto x = reference_input();
    for (const char* name : cases) {
        INFO(std::string(name));
        const Sos sos = read_reference_sos(name);
        const auto out = read_reference(std::string("filter_") + name + "_out.csv");
        SosFilter filter(sos);
        const auto from_rest = filter_in_chunks(filter, x, x.size());
        const double rest_error = relative_max_error(from_rest, out.numbers("sosfilt"));
        CHECK(rest_error <= output_tolerance);

        filter.reset_steady_state(x[0]);
        const auto steady = filter_in_chunks(filter, x, x.size());
        const double steady_error = relative_max_error(steady, out.numbers("sosfilt_zi"));
        CHECK(steady_error <= output_tolerance);
        MESSAGE(std::string(name) << ": relative error " << rest_error << " from rest, "
                                  << steady_error << " from steady state");
    }
}

TEST_CASE("SosFilter output is bit-identical whatever the chunking") {
    const auto x = reference_input();
    for (const char* name : cases) {
        INFO(std::string(name));
        SosFilter whole(read_reference_sos(name));
        whole.reset_steady_state(x[0]);
        const auto reference = filter_in_chunks(whole, x, x.size());
        for (std::size_t chunk : {std::size_t{1}, std::size_t{7}, std::size_t{4096}}) {
            SosFilter chunked(read_reference_sos(name));
            chunked.reset_steady_state(x[0]);
            CHECK(filter_in_chunks(chunked, x, chunk) == reference);
        }
    }
}

TEST_CASE("SosFilter filters in place and reports its DF-II-T state") {
    const auto x = reference_input();
    const Sos sos = read_reference_sos("cheby1_bp6");
    SosFilter a(sos), b(sos);
    std::vector<double> in_place = x;
    a.process(in_place, in_place);
    CHECK(in_place == filter_in_chunks(b, x, 100));

    // Restarting a filter from another's state continues its output exactly.
    SosFilter first(sos), second(sos);
    std::vector<double> head(500), tail(x.size() - 500), all(x.size());
    first.process(std::span(x).first(500), head);
    second.set_state(first.state());
    second.process(std::span(x).subspan(500), tail);
    SosFilter reference(sos);
    reference.process(x, all);
    CHECK(relative_max_error(tail, std::span(all).subspan(500)) <= 1e-14);
}

TEST_CASE("sosfilt_zi is the steady state of a constant input") {
    const Sos sos = read_reference_sos("butter_lp4");
    SosFilter filter(sos);
    filter.reset_steady_state(2.5);
    std::vector<double> constant(50, 2.5), y(50);
    filter.process(constant, y);
    for (double v : y) CHECK(v == doctest::Approx(2.5).epsilon(1e-13));
}

TEST_CASE("SosFilter rejects malformed sections") {
    CHECK_THROWS_AS(SosFilter(Sos{}), FilterDesignError);
    CHECK_THROWS_AS(SosFilter(Sos{{1, 0, 0, 2, 0, 0}}), FilterDesignError);
    CHECK_THROWS_AS(SosFilter(Sos{{1, NAN, 0, 1, 0, 0}}), FilterDesignError);
    SosFilter filter(Sos{{1, 0, 0, 1, 0, 0}});
    std::vector<SectionState> wrong(2);
    CHECK_THROWS_AS(filter.set_state(wrong), FilterDesignError);
    std::vector<double> in(3), out(2);
    CHECK_THROWS_AS(filter.process(in, out), std::invalid_argument);
}
