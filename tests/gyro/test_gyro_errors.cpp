// Bad configurations of the gyro source and the metrics sink: each is refused before anything
// runs, with a message that names the problem, at the line of the offending parameter.
#include "gyro_test_support.hpp"

#include <doctest/doctest.h>

using namespace sensorflow::testing;

namespace {

// The graph's line 5 holds the first of `params`.
std::string gyro_graph(const std::string& params) {
    return "[graph]\nconnections = [\"g.rate -> out\"]\n[blocks.g]\ntype = \"gyro\"\n" + params +
           "\n[blocks.out]\ntype = \"null\"\n";
}

} // namespace

TEST_CASE("gyro: configuration errors") {
    const struct {
        const char* params;
        const char* words;
    } cases[] = {
        {"arw_dps_per_sqrt_hz = -0.001", "out of range"},
        {"rrw_dps_per_sqrt_s = -1e-4", "out of range"},
        {"irw_q = -1e-12", "out of range"},
        {"gm_sigma_dps = -0.002", "out of range"},
        {"gm_tau_s = 0.0", "out of range"},
        {"temperature_noise_degc = -0.05", "out of range"},
        {"adc_bits = 40", "out of range"},
        {"adc_bits = -1", "out of range"},
        {"step_time_s = 5000.0\nduration_s = 100.0", "outside the recording"},
        {"step_time_s = 0.0", "outside the recording"},
        {"step_rate_dps = 10.0\nscenario = \"static\"\nduration_s = 100.0",
         "outside the recording"},
        {"step_time_s = 10.0\nscenario = \"static\"", "no step"},
        {"full_scale_dps = 0.0", "needs a range"},
        {"samples = 100\nduration_s = 10.0", "not both"},
        {"duration_s = 0.001\nsample_rate_hz = 100.0", "no sample"},
        {"scenario = \"ramp\"", "is not one of"},
        {"temperature_profile = \"linear\"", "is not one of"},
        {"gm_sigma = 0.002", "has no parameter"},
        {"thermal_bias_dps = \"0.5\"", "list of numbers"},
    };
    for (const auto& c : cases) {
        CAPTURE(std::string(c.params));
        const auto d = graph_errors(gyro_graph(c.params));
        REQUIRE(d.size() == 1);
        CHECK(d.items()[0].message.find(c.words) != std::string::npos);
        CHECK(d.items()[0].where.line == 5);
    }
    // A valid configuration gives no error (so that the cases above fail for their reason).
    CHECK(graph_errors(gyro_graph("step_time_s = 10.0\nduration_s = 20.0")).empty());
}

TEST_CASE("metrics: configuration errors") {
    const std::string head =
        "[graph]\nconnections = [\"g.rate -> m.estimate\", \"g.true_rate -> m.truth\", "
        "\"g.temperature -> m.raw\"]\n[blocks.g]\ntype = \"gyro\"\nduration_s = 10.0\n"
        "step_time_s = 5.0\n[blocks.m]\ntype = \"metrics\"\n";
    // The gyro's temperature is in degC: not a raw measurement of a rate in deg/s.
    const auto unit = graph_errors(head);
    REQUIRE(unit.size() == 1);
    CHECK(unit.items()[0].message.find("'degC'") != std::string::npos);

    const std::string ok =
        "[graph]\nconnections = [\"g.rate -> m.estimate\", \"g.true_rate -> m.truth\", "
        "\"g.rate -> m.raw\"]\n[blocks.g]\ntype = \"gyro\"\nduration_s = 10.0\n"
        "step_time_s = 5.0\n[blocks.m]\ntype = \"metrics\"\n";
    CHECK(graph_errors(ok).empty());
    const struct {
        const char* params;
        const char* words;
    } cases[] = {
        {"window_s = 0.01", "at least 2"},
        {"window_s = -1.0", "out of range"},
        {"min_static_s = 0.0", "out of range"},
        {"transient_s = -1.0", "out of range"},
        {"settling_band_percent = 0.0", "out of range"},
        {"step_window_s = 0.0", "out of range"},
        {"max_steps = -1", "out of range"},
    };
    for (const auto& c : cases) {
        CAPTURE(std::string(c.params));
        const auto d = graph_errors(ok + c.params + "\n");
        REQUIRE(d.size() == 1);
        CHECK(d.items()[0].message.find(c.words) != std::string::npos);
        CHECK(d.items()[0].where.line == 9);
    }
    // The truth missing: an unconnected required input.
    const auto missing = graph_errors(
        "[graph]\nconnections = [\"g.rate -> m.estimate\"]\n[blocks.g]\ntype = \"gyro\"\n"
        "duration_s = 10.0\nstep_time_s = 5.0\n[blocks.m]\ntype = \"metrics\"\n");
    CHECK_FALSE(missing.empty());
}
