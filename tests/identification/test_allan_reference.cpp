// Allan-family deviations against scripts/reference/identification_allan.py (direct summation,
// textbook formulas), to 1e-12 relative.
#include "reference_files.hpp"

#include "sensorflow/identification/allan_deviation.hpp"

#include <doctest/doctest.h>

#include <cmath>
#include <map>
#include <stdexcept>

using namespace sensorflow::identification;

namespace {

AllanKind kind_from_name(const std::string& name) {
    if (name == "overlapping") return AllanKind::overlapping;
    if (name == "modified") return AllanKind::modified;
    if (name == "hadamard") return AllanKind::hadamard;
    throw std::runtime_error("unknown kind " + name);
}

} // namespace

TEST_CASE("Allan, modified Allan and Hadamard deviations match the direct-formula reference") {
    constexpr double sample_rate_hz = 100.0;
    constexpr double tolerance = 1e-12; // relative
    struct Expected {
        std::vector<std::size_t> m;
        std::vector<double> deviation;
    };
    std::map<std::pair<std::string, std::string>, Expected> expected;
    for (const auto& row : test::read_rows("allan_reference.csv")) {
        auto& e = expected[{row[0], row[1]}];
        e.m.push_back(std::stoul(row[2]));
        e.deviation.push_back(std::stod(row[4]));
    }
    REQUIRE(expected.size() == 9);
    std::size_t compared = 0;
    for (const auto& [key, e] : expected) {
        const auto rate = test::read_series("allan_series_" + key.first + ".csv");
        AllanOptions options;
        options.kind = kind_from_name(key.second);
        options.grid = ClusterGrid::explicit_sizes;
        options.cluster_sizes = e.m;
        const AllanCurve curve = allan_deviation(rate, sample_rate_hz, options);
        REQUIRE(curve.points.size() == e.m.size());
        for (std::size_t k = 0; k < e.m.size(); ++k) {
            CAPTURE(key.first);
            CAPTURE(key.second);
            CAPTURE(e.m[k]);
            CHECK(curve.points[k].m == e.m[k]);
            CHECK(curve.points[k].tau_s ==
                  doctest::Approx(e.m[k] / sample_rate_hz).epsilon(1e-15).scale(0));
            CHECK(std::abs(curve.points[k].deviation / e.deviation[k] - 1.0) < tolerance);
            ++compared;
        }
    }
    CHECK(compared > 100);
}
