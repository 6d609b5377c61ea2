// Butterworth / Chebyshev I / notch designs against scipy.signal (butter, cheby1, iirnotch).
#include "reference_csv.hpp"
#include "sensorflow/dsp/filter_design_error.hpp"
#include "sensorflow/dsp/iir_design.hpp"

#include <doctest/doctest.h>

#include <cmath>
#include <map>
#include <string>
#include <tuple>

using namespace sensorflow::dsp;
using sensorflow::dsp::test::read_reference;
using sensorflow::dsp::test::to_double;

namespace {

// Norm: per section, max |c - c_ref| over the numerator divided by max |b_ref|, and likewise
// for the denominator; the gain-carrying first numerator is thus judged on its own scale.
constexpr double sos_tolerance = 1e-10;

double section_error(const SosSection& actual, const SosSection& expected) {
    double worst = 0.0;
    for (std::size_t part = 0; part < 6; part += 3) {
        double scale = 0.0, error = 0.0;
        for (std::size_t i = part; i < part + 3; ++i) {
            scale = std::max(scale, std::abs(expected[i]));
            const double difference = std::abs(actual[i] - expected[i]);
            if (!(difference <= error)) error = difference;
        }
        const double relative = error / scale;
        if (!(relative <= worst)) worst = relative;
    }
    return worst;
}

struct DesignKey {
    std::string family, band;
    int order;
    double ripple, f1, f2, fs;
    bool operator<(const DesignKey& o) const {
        return std::tie(family, band, order, ripple, f1, f2, fs) <
               std::tie(o.family, o.band, o.order, o.ripple, o.f1, o.f2, o.fs);
    }
};

template <class F>
void check_throws_naming(F&& f, const std::string& parameter) {
    try {
        f();
        FAIL("no exception, expected one naming " << parameter);
    } catch (const FilterDesignError& e) {
        CHECK(e.parameter() == parameter);
        CHECK(std::string(e.what()).find(parameter) != std::string::npos);
    }
}

} // namespace

TEST_CASE("Butterworth and Chebyshev I designs match scipy's sos to 1e-10 over the grid") {
    const auto table = read_reference("iir_designs.csv");
    std::map<DesignKey, Sos> expected;
    for (const auto& row : table.rows) {
        const DesignKey key{row[0],
                            row[1],
                            std::stoi(row[2]),
                            to_double(row[3]),
                            to_double(row[4]),
                            to_double(row[5]),
                            to_double(row[6])};
        SosSection s;
        for (std::size_t i = 0; i < 6; ++i) s[i] = to_double(row[8 + i]);
        expected[key].push_back(s);
    }
    REQUIRE(expected.size() == 448);

    double worst = 0.0;
    for (const auto& [key, reference] : expected) {
        const Band band = *parse_band(key.band);
        const Sos actual =
            key.family == "butter"
                ? design_butterworth(band, key.order, key.f1, key.f2, key.fs)
                : design_chebyshev1(band, key.order, key.ripple, key.f1, key.f2, key.fs);
        INFO(key.family << " " << key.band << " order " << key.order << " rp " << key.ripple
                        << " f " << key.f1 << "/" << key.f2 << " fs " << key.fs);
        REQUIRE(actual.size() == reference.size());
        for (std::size_t i = 0; i < actual.size(); ++i) {
            const double e = section_error(actual[i], reference[i]);
            CHECK_MESSAGE(e <= sos_tolerance, "section " << i << " relative error " << e);
            worst = std::max(worst, e);
        }
    }
    MESSAGE("worst relative section error over the grid: " << worst);
}

TEST_CASE("notch matches scipy's iirnotch") {
    const auto table = read_reference("notch_designs.csv");
    REQUIRE(!table.rows.empty());
    for (const auto& row : table.rows) {
        const SosSection actual =
            design_notch(to_double(row[0]), to_double(row[1]), to_double(row[2]));
        SosSection reference;
        for (std::size_t i = 0; i < 6; ++i) reference[i] = to_double(row[3 + i]);
        CHECK(section_error(actual, reference) <= 1e-14);
    }
}

TEST_CASE("IIR design rejects parameters that cannot give a filter, naming them") {
    check_throws_naming([] { design_butterworth(Band::lowpass, 0, 10, 0, 100); }, "order");
    check_throws_naming([] { design_butterworth(Band::lowpass, 9, 10, 0, 100); }, "order");
    check_throws_naming([] { design_butterworth(Band::lowpass, 4, 50, 0, 100); }, "f1_hz");
    check_throws_naming([] { design_butterworth(Band::highpass, 4, 60, 0, 100); }, "f1_hz");
    check_throws_naming([] { design_butterworth(Band::lowpass, 4, 0, 0, 100); }, "f1_hz");
    check_throws_naming([] { design_butterworth(Band::lowpass, 4, -1, 0, 100); }, "f1_hz");
    check_throws_naming([] { design_butterworth(Band::lowpass, 4, NAN, 0, 100); }, "f1_hz");
    check_throws_naming([] { design_butterworth(Band::bandpass, 4, 30, 20, 100); }, "f2_hz");
    check_throws_naming([] { design_butterworth(Band::bandstop, 4, 20, 20, 100); }, "f2_hz");
    check_throws_naming([] { design_butterworth(Band::bandpass, 4, 20, 50, 100); }, "f2_hz");
    check_throws_naming([] { design_butterworth(Band::lowpass, 4, 10, 0, 0); }, "fs_hz");
    check_throws_naming([] { design_butterworth(Band::lowpass, 4, 10, 0, -100); }, "fs_hz");
    check_throws_naming([] { design_chebyshev1(Band::lowpass, 4, 0.0, 10, 0, 100); }, "ripple_db");
    check_throws_naming([] { design_chebyshev1(Band::lowpass, 4, -1.0, 10, 0, 100); }, "ripple_db");
    check_throws_naming([] { design_notch(50, 0, 1000); }, "quality");
    check_throws_naming([] { design_notch(500, 30, 1000); }, "f0_hz");
    // Valid low-pass designs do not look at the unused upper edge.
    CHECK(design_butterworth(Band::lowpass, 4, 10, 123456, 100).size() == 2);
}

TEST_CASE("band names parse") {
    CHECK(parse_band("lowpass") == Band::lowpass);
    CHECK(parse_band("stop") == Band::bandstop);
    CHECK(!parse_band("notch").has_value());
    CHECK(band_name(Band::bandpass) == "bandpass");
}
