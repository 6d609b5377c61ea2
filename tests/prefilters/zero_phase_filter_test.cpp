// Zero-phase filtering against scipy.signal.sosfiltfilt (padtype='odd', default and explicit
// padlen), in memory and streaming through the spill file.
#include "reference_csv.hpp"
#include "sensorflow/dsp/filter_design_error.hpp"
#include "sensorflow/dsp/iir_design.hpp"
#include "sensorflow/dsp/zero_phase_filter.hpp"

#include <doctest/doctest.h>

#include <cstdint>
#include <filesystem>
#include <string>
#include <system_error>

using namespace sensorflow::dsp;
using sensorflow::dsp::test::read_reference;
using sensorflow::dsp::test::read_reference_sos;
using sensorflow::dsp::test::reference_input;
using sensorflow::dsp::test::relative_max_error;

namespace {

constexpr double output_tolerance = 1e-12; // max |y - y_scipy| / max |y_scipy|

const char* const cases[] = {"butter_lp4", "butter_hp3", "cheby1_bp6", "cheby1_bs5", "butter_lp1"};

/// A fresh folder in the test's working directory; the spill files must never outlive a filter.
std::filesystem::path spill_folder() {
    const std::filesystem::path folder = std::filesystem::current_path() / "zero_phase_spill";
    std::filesystem::create_directories(folder);
    return folder;
}

bool folder_is_empty(const std::filesystem::path& folder) {
    return std::filesystem::directory_iterator(folder) == std::filesystem::directory_iterator();
}

std::vector<double> stream(const Sos& sos, const std::vector<double>& x, std::size_t push_chunk,
                           std::size_t drain_chunk, ZeroPhaseOptions options = {}) {
    ZeroPhaseFilter filter(sos, spill_folder(), options);
    for (std::size_t start = 0; start < x.size(); start += push_chunk)
        filter.push(std::span(x).subspan(start, std::min(push_chunk, x.size() - start)));
    filter.finish();
    CHECK(filter.samples_remaining() == x.size());
    std::vector<double> y(x.size() + 5, -1.0);
    std::size_t got = 0;
    while (const std::size_t n =
               filter.drain(std::span(y).subspan(got, std::min(drain_chunk, y.size() - got))))
        got += n;
    CHECK(got == x.size());
    y.resize(got);
    return y;
}

} // namespace

TEST_CASE("scipy's default padlen formula") {
    CHECK(default_filtfilt_padlen(read_reference_sos("butter_lp4")) == 15); // 3 (2*2+1)
    CHECK(default_filtfilt_padlen(read_reference_sos("butter_hp3")) == 12); // odd: 3 (2*2+1-1)
    CHECK(default_filtfilt_padlen(read_reference_sos("butter_lp1")) == 6);
}

TEST_CASE("in-memory filtfilt matches scipy sosfiltfilt") {
    const auto x = reference_input();
    for (const char* name : cases) {
        INFO(std::string(name));
        const auto expected = read_reference(std::string("filter_") + name + "_out.csv");
        const double error = relative_max_error(filtfilt(read_reference_sos(name), x),
                                                expected.numbers("sosfiltfilt"));
        CHECK(error <= output_tolerance);
        MESSAGE(std::string(name) << ": relative error " << error);
    }
    const auto padded = read_reference("filtfilt_padlen.csv");
    const Sos sos = read_reference_sos("butter_lp4");
    CHECK(relative_max_error(filtfilt(sos, x, 0), padded.numbers("padlen0")) <= output_tolerance);
    CHECK(relative_max_error(filtfilt(sos, x, 100), padded.numbers("padlen100")) <=
          output_tolerance);
}

TEST_CASE("streaming zero-phase filter equals the in-memory one bit for bit, any chunking") {
    const auto x = reference_input();
    for (const char* name : cases) {
        INFO(std::string(name));
        const Sos sos = read_reference_sos(name);
        const auto in_memory = filtfilt(sos, x);
        for (std::size_t chunk : {std::size_t{1}, std::size_t{7}, std::size_t{4096}}) {
            CHECK(stream(sos, x, chunk, 13) == in_memory);
        }
        // Blocks smaller than the padding and than the chunks exercise every boundary.
        CHECK(stream(sos, x, 7, 1000, {std::nullopt, 5}) == in_memory);
        CHECK(stream(sos, x, 300, 7, {std::nullopt, 1}) == in_memory);
    }
    const Sos sos = read_reference_sos("butter_lp4");
    CHECK(stream(sos, x, 7, 64, {std::size_t{0}, 16}) == filtfilt(sos, x, 0));
    CHECK(stream(sos, x, 7, 64, {std::size_t{100}, 16}) == filtfilt(sos, x, 100));
    CHECK(folder_is_empty(spill_folder()));
}

TEST_CASE("zero-phase filtering of a signal not longer than padlen is refused, as in scipy") {
    const Sos sos = design_butterworth(Band::lowpass, 4, 10.0, 0.0, 100.0); // padlen 15
    const std::vector<double> short_signal(15, 1.0);
    CHECK_THROWS_AS(filtfilt(sos, short_signal), FilterDesignError);
    ZeroPhaseFilter filter(sos, spill_folder());
    filter.push(short_signal);
    try {
        filter.finish();
        FAIL("finish() accepted 15 samples with padlen 15");
    } catch (const FilterDesignError& e) {
        CHECK(e.parameter() == "padlen");
    }
    const std::vector<double> just_enough(16, 1.0);
    CHECK(filtfilt(sos, just_enough).size() == 16);
}

TEST_CASE("zero-phase filter misuse and I/O failures give clear exceptions") {
    const Sos sos = design_butterworth(Band::lowpass, 2, 10.0, 0.0, 100.0);
    CHECK_THROWS_AS(ZeroPhaseFilter(sos, spill_folder() / "does-not-exist"), std::system_error);
    CHECK_THROWS_AS(ZeroPhaseFilter(sos, spill_folder(), {std::nullopt, 0}), FilterDesignError);
    ZeroPhaseFilter filter(sos, spill_folder());
    std::vector<double> x(100, 2.0), y(100);
    CHECK_THROWS_AS(filter.drain(y), std::logic_error);
    filter.push(x);
    filter.finish();
    CHECK_THROWS_AS(filter.push(x), std::logic_error);
    CHECK(filter.drain(y) == 100);
    for (double v : y) CHECK(v == doctest::Approx(2.0).epsilon(1e-12)); // DC passes unchanged
    CHECK(filter.drain(y) == 0);
}

TEST_CASE("a long recording goes through several default-sized blocks unchanged") {
    // 300000 samples = 4.6 blocks of 65536: the backward pass crosses block boundaries in the file.
    std::vector<double> x(300000);
    std::uint64_t state = 12345;
    for (double& v : x) {
        state = state * 6364136223846793005ULL + 1442695040888963407ULL;
        v = 1.0 + static_cast<double>(state >> 11) * 0x1.0p-53;
    }
    const Sos sos = read_reference_sos("cheby1_bp6");
    CHECK(stream(sos, x, 4096, 10000) == filtfilt(sos, x));
    CHECK(folder_is_empty(spill_folder()));
}
