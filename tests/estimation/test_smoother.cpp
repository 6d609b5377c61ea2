// The RTS smoother's bounded-memory machinery: scratch files, block sizes, irregular timestamps.
// (Its numbers are checked against statsmodels in test_statsmodels_oracle.cpp.)
#include "toml_value.hpp"

#include <sensorflow/estimation/model_toml.hpp>
#include <sensorflow/estimation/rts_smoother.hpp>
#include <sensorflow/estimation/simulator.hpp>

#include <doctest/doctest.h>

#include <filesystem>

using namespace sensorflow;
using namespace sensorflow::estimation;

namespace {

const Model& test_model() {
    static const Model model = model_from_value(test::parse_toml(R"(
        signal = [ { type = "integrated_random_walk", name = "trend", q = 0.01, initial_variance = 10.0 } ]
        noise = [ { type = "gauss_markov", name = "gm", tau_s = 2.0, sigma = 0.3 }, { type = "white", variance = 0.05 } ]
    )"));
    return model;
}

std::vector<double> smoothed_means(RtsSmoother& smoother) {
    std::vector<double> mean(smoother.samples() * smoother.state_size());
    smoother.read(0, mean);
    return mean;
}

} // namespace

TEST_CASE("spill files live in the scratch folder only while open, and are never visible") {
    const std::filesystem::path folder = std::filesystem::current_path() / "estimation-scratch";
    std::filesystem::remove_all(folder);
    std::filesystem::create_directories(folder);
    {
        SpillFile file(folder, 3);
        const double records[6] = {1, 2, 3, 4, 5, 6};
        file.append(2, records);
        file.write(0, 1, records + 3); // overwrite the first record
        double back[6] = {};
        file.read(0, 2, back);
        CHECK(back[0] == 4);
        CHECK(back[5] == 6);
        CHECK(
            std::filesystem::is_empty(folder)); // unlinked at creation: the OS deletes it on close
        CHECK_THROWS_AS(file.read(1, 2, back), ProcessingError);
    }
    CHECK_THROWS_WITH_AS(SpillFile(folder / "missing", 3),
                         doctest::Contains("cannot create a scratch file"), ConfigError);
    std::filesystem::remove_all(folder);
}

TEST_CASE("the smoother's result does not depend on its block size") {
    std::vector<double> z(1000);
    Simulator(test_model(), 0.1, 9).run(z);
    z[400] = std::numeric_limits<double>::quiet_NaN();
    RtsSmoother one(test_model(), {.dt = 0.1}, {.block_samples = 1});
    RtsSmoother many(test_model(), {.dt = 0.1}, {.block_samples = 333});
    one.push(std::span(z).first(500));
    one.push(std::span(z).subspan(500));
    many.push(z);
    one.smooth();
    many.smooth();
    CHECK(smoothed_means(one) == smoothed_means(many));

    // Smoothing never increases the variance; it equals the filter's at the last sample.
    const std::size_t n = many.state_size();
    std::vector<double> filtered(1000 * n * n), smoothed(1000 * n * n), mean(1000 * n);
    RtsSmoother with_outputs(test_model(), {.dt = 0.1});
    with_outputs.push(z, {}, {.covariance = filtered});
    with_outputs.smooth();
    with_outputs.read(0, mean, smoothed);
    for (std::size_t k = 0; k < 1000; ++k)
        for (std::size_t i = 0; i < n; ++i)
            CHECK(smoothed[k * n * n + i * n + i] <= filtered[k * n * n + i * n + i] * (1 + 1e-12));
    for (std::size_t j = 0; j < n * n; ++j)
        CHECK(smoothed[999 * n * n + j] == filtered[999 * n * n + j]);
}

TEST_CASE("irregular timestamps: the backward pass rediscretizes each step") {
    std::vector<double> z(600), t(600);
    Simulator(test_model(), 0.1, 10).run(z);
    // Equal spacing given as timestamps must reproduce the regular stream.
    for (std::size_t k = 0; k < t.size(); ++k) t[k] = 0.25 * static_cast<double>(k);
    RtsSmoother regular(test_model(), {.dt = 0.25}, {.block_samples = 50});
    RtsSmoother stamped(test_model(), {.dt = 0.25}, {.block_samples = 50});
    regular.push(z);
    stamped.push(z, t);
    regular.smooth();
    stamped.smooth();
    const auto a = smoothed_means(regular), b = smoothed_means(stamped);
    for (std::size_t i = 0; i < a.size(); ++i) CHECK(a[i] == doctest::Approx(b[i]).epsilon(1e-13));

    // Alternating gaps of 0.75 s and 0.25 s: the model's time differs, so must the result.
    for (std::size_t k = 0; k < t.size(); ++k)
        t[k] = (k % 2 ? 0.25 : 0.0) + 0.5 * static_cast<double>(k);
    RtsSmoother uneven(test_model(), {.dt = 0.25}, {.block_samples = 50});
    uneven.push(z, t);
    uneven.smooth();
    const auto c = smoothed_means(uneven);
    double difference = 0.0;
    for (std::size_t i = 0; i < a.size(); ++i)
        difference = std::max(difference, std::abs(a[i] - c[i]));
    CHECK(difference > 1e-3);
}
