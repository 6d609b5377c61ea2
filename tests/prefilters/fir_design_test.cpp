// Windowed-sinc low-pass against scipy.signal.firwin; moving average.
#include "reference_csv.hpp"
#include "sensorflow/dsp/filter_design_error.hpp"
#include "sensorflow/dsp/fir_design.hpp"

#include <doctest/doctest.h>

#include <algorithm>
#include <string>
#include <vector>

#include <cmath>
#include <numeric>

using namespace sensorflow::dsp;
using sensorflow::dsp::test::read_reference;
using sensorflow::dsp::test::relative_max_error;
using sensorflow::dsp::test::to_double;

TEST_CASE("firwin low-pass taps match scipy to 1e-13 of the largest tap") {
    const auto table = read_reference("firwin_designs.csv");
    REQUIRE(table.rows.size() == 10);
    for (const auto& row : table.rows) {
        const Window window{*parse_window_kind(row[0]), to_double(row[1])};
        const auto numtaps = static_cast<std::size_t>(std::stoul(row[2]));
        std::vector<double> reference;
        for (std::size_t i = 5; i < row.size(); ++i) reference.push_back(to_double(row[i]));
        REQUIRE(reference.size() == numtaps);
        const auto taps = design_fir_lowpass(numtaps, to_double(row[3]), to_double(row[4]), window);
        INFO(row[0] << " beta " << row[1] << " numtaps " << numtaps << " cutoff " << row[3]);
        CHECK(relative_max_error(taps, reference) <= 1e-13);
        CHECK(std::accumulate(taps.begin(), taps.end(), 0.0) ==
              doctest::Approx(1.0).epsilon(1e-14));
    }
}

TEST_CASE("windows are symmetric with the textbook end values") {
    const auto hamming = window_coefficients({WindowKind::hamming}, 11);
    CHECK(hamming.front() == doctest::Approx(0.08).epsilon(1e-15).scale(0));
    CHECK(hamming[5] == doctest::Approx(1.0).epsilon(1e-15));
    const auto kaiser = window_coefficients({WindowKind::kaiser, 6.0}, 12);
    for (std::size_t i = 0; i < 6; ++i)
        CHECK(kaiser[i] == doctest::Approx(kaiser[11 - i]).scale(0));
    // I0(6) = 67.2344069764780..., so the Kaiser ends are 1 / I0(beta).
    CHECK(kaiser.front() == doctest::Approx(1.0 / 67.23440697647797).epsilon(1e-14).scale(0));
}

TEST_CASE("moving average has equal taps summing to one") {
    const auto taps = design_moving_average(8);
    REQUIRE(taps.size() == 8);
    for (double t : taps) CHECK(t == 0.125);
    CHECK_THROWS_AS(design_moving_average(0), FilterDesignError);
}

TEST_CASE("FIR design rejects bad parameters, naming them") {
    const auto parameter_of = [](auto&& f) {
        try {
            f();
        } catch (const FilterDesignError& e) {
            return e.parameter();
        }
        return std::string("no exception");
    };
    CHECK(parameter_of([] { design_fir_lowpass(0, 10, 100); }) == "numtaps");
    CHECK(parameter_of([] { design_fir_lowpass(31, 50, 100); }) == "cutoff_hz");
    CHECK(parameter_of([] { design_fir_lowpass(31, 0, 100); }) == "cutoff_hz");
    CHECK(parameter_of([] { design_fir_lowpass(31, 10, 0); }) == "fs_hz");
    CHECK(parameter_of([] {
              design_fir_lowpass(31, 10, 100, {WindowKind::kaiser, -1});
          }) == "kaiser_beta");
    CHECK(!parse_window_kind("hann").has_value());
}
