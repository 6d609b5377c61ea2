// Frequency responses against scipy.signal.sosfreqz / freqz at given frequencies in Hz.
#include "reference_csv.hpp"
#include "sensorflow/dsp/fir_design.hpp"
#include "sensorflow/dsp/frequency_response.hpp"
#include "sensorflow/dsp/iir_design.hpp"

#include <doctest/doctest.h>

#include <algorithm>
#include <string>
#include <vector>

#include <complex>
#include <map>
#include <numbers>

using namespace sensorflow::dsp;
using sensorflow::dsp::test::read_reference;
using sensorflow::dsp::test::read_reference_sos;
using sensorflow::dsp::test::to_double;

TEST_CASE("frequency responses match scipy to 1e-12 of the peak magnitude") {
    const auto table = read_reference("frequency_responses.csv");
    std::map<std::string, std::pair<std::vector<double>, std::vector<std::complex<double>>>> cases;
    for (const auto& row : table.rows) {
        auto& [f, h] = cases[row[0]];
        f.push_back(to_double(row[1]));
        h.emplace_back(to_double(row[2]), to_double(row[3]));
    }
    REQUIRE(cases.size() == 3);
    const double fs = 1000.0;
    for (const auto& [name, reference] : cases) {
        INFO(std::string(name));
        const auto& [f, expected] = reference;
        std::vector<std::complex<double>> actual;
        if (name == "cheby1_bp6")
            actual = sos_frequency_response(read_reference_sos("cheby1_bp6"), f, fs);
        else if (name == "butter_lp4")
            actual =
                sos_frequency_response(design_butterworth(Band::lowpass, 4, 50.0, 0, fs), f, fs);
        else
            actual = fir_frequency_response(design_fir_lowpass(31, 100.0, fs), f, fs);
        REQUIRE(actual.size() == expected.size());
        double peak = 0.0, error = 0.0;
        for (std::size_t i = 0; i < actual.size(); ++i) {
            peak = std::max(peak, std::abs(expected[i]));
            error = std::max(error, std::abs(actual[i] - expected[i]));
        }
        CHECK(error <= 1e-12 * peak);
    }
}

TEST_CASE("a second-order Butterworth low-pass is 3 dB down and 90 degrees late at its cutoff") {
    const double fs = 1000.0;
    const std::vector<double> f{0.0, 50.0};
    const auto h = sos_frequency_response(design_butterworth(Band::lowpass, 2, 50.0, 0, fs), f, fs);
    CHECK(magnitude_db(h[0]) == doctest::Approx(0.0).epsilon(1e-12));
    CHECK(magnitude_db(h[1]) == doctest::Approx(20.0 * std::log10(std::sqrt(0.5))).epsilon(1e-10));
    CHECK(phase_rad(h[1]) == doctest::Approx(-std::numbers::pi / 2.0).epsilon(1e-9));
}
