// allan: the uncertainty of the noise-term fit. The bootstrap's standard errors against the
// spread of estimates over independent simulated records with known terms, the flags of terms
// at a bound or not identifiable, and the fitted curve inside the curve's own interval on the
// gyro simulator's static recording (a real-like sensor: a drift with no IEEE term,
// quantization, a thermal correction).
#include "../runtime/graph_test_support.hpp"

#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <map>
#include <string>
#include <vector>

using namespace sensorflow::testing;

namespace {

std::string truth_graph(int seed, const std::string& model, const std::string& allan_extra) {
    return "[graph]\nconnections = [\"gyro -> allan\"]\n[blocks.gyro]\ntype = "
           "\"model_source\"\nsample_rate_hz = 1.0\nduration_s = 86400.0\nunit = \"deg/s\"\nseed "
           "= " +
           std::to_string(seed) + "\nmodel = " + model +
           "\n[blocks.allan]\ntype = \"allan\"\npath = \"curve.csv\"\ngrid = "
           "\"per_decade\"\npoints_per_decade = 8\n" +
           allan_extra + "\n";
}

// White 0.005 deg/s/sqrt(Hz) at 1 Hz, rate random walk 1e-4 deg/s/sqrt(s), Gauss-Markov
// 0.002 deg/s with 100 s: the terms of the 4 h, 100 Hz record, 24 h at 1 Hz.
const std::string three_terms =
    "{ noise = [ { type = \"white\", variance = 2.5e-5 }, { type = \"random_walk\", q = 1e-8 }, "
    "{ type = \"gauss_markov\", tau_s = 100.0, sigma = 0.002 } ] }";
const std::string three_term_fit =
    "terms = [\"angle_random_walk\", \"rate_random_walk\"]\ngauss_markov = true\nbootstrap = 20";

} // namespace

TEST_CASE("allan bootstrap: truth within 2 standard errors in at least 7 of 8 records, and the "
          "standard errors the size of the spread over the records") {
    const std::map<std::string, double> truth = {{"angle_random_walk", 0.005},
                                                 {"rate_random_walk", 1e-4},
                                                 {"gauss_markov_sigma", 0.002},
                                                 {"gauss_markov_tau_s", 100.0}};
    std::map<std::string, std::vector<double>> estimates, errors;
    for (int seed = 1; seed <= 8; ++seed) {
        const auto o =
            run_graph(truth_graph(seed, three_terms, three_term_fit), {}, 0, false, temp_folder());
        REQUIRE_MESSAGE((o.valid && o.error.empty()), (o.error + o.diagnostics.format()));
        for (const auto& [key, value] : truth) {
            estimates[key].push_back(figure(o.result, "allan", key));
            errors[key].push_back(figure(o.result, "allan", key + "_std"));
            CHECK(figure(o.result, "allan", key + "_dropped_fraction") == 0.0);
        }
    }
    for (const auto& [key, value] : truth) {
        CAPTURE(key);
        const std::vector<double>& e = estimates[key];
        const std::vector<double>& s = errors[key];
        int inside = 0;
        double mean = 0.0, mean_error = 0.0;
        for (std::size_t i = 0; i < e.size(); ++i) {
            inside += std::abs(e[i] - value) <= 2.0 * s[i];
            mean += e[i] / 8.0;
            mean_error += s[i] / 8.0;
        }
        double spread = 0.0;
        for (double x : e) spread += (x - mean) * (x - mean) / 7.0;
        spread = std::sqrt(spread);
        CAPTURE(spread);
        CAPTURE(mean_error);
        CHECK(inside >= 7);
        // Eight records estimate a spread to about 25 %; measured ratios 1.2 - 1.5 here.
        CHECK(mean_error > 0.7 * spread);
        CHECK(mean_error < 2.0 * spread);
    }
}

TEST_CASE("allan bootstrap: a term the curve cannot see is flagged, not printed as a fit") {
    SUBCASE("a Gauss-Markov hump fitted to white noise alone is at its bound (dropped)") {
        const auto o = run_graph(
            truth_graph(3,
                        "{ noise = [ { type = \"white\", variance = 2.5e-5 }, { type = "
                        "\"random_walk\", q = 1e-12 } ] }",
                        "terms = [\"angle_random_walk\"]\ngauss_markov = true\nbootstrap = 10"),
            {}, 0, false, temp_folder());
        REQUIRE_MESSAGE((o.valid && o.error.empty()), (o.error + o.diagnostics.format()));
        CHECK(figure(o.result, "allan", "angle_random_walk_determined") == 1.0);
        CHECK(figure(o.result, "allan", "gauss_markov_sigma_determined") == 0.0);
    }
    SUBCASE("a hump hidden under a stronger rate random walk is not identifiable") {
        const auto o = run_graph(
            truth_graph(5,
                        "{ noise = [ { type = \"white\", variance = 2.5e-5 }, { type = "
                        "\"random_walk\", q = 1e-7 }, { type = \"gauss_markov\", tau_s = 100.0, "
                        "sigma = 0.0005 } ] }",
                        three_term_fit),
            {}, 0, false, temp_folder());
        REQUIRE_MESSAGE((o.valid && o.error.empty()), (o.error + o.diagnostics.format()));
        CHECK(figure(o.result, "allan", "angle_random_walk_determined") == 1.0);
        CHECK(figure(o.result, "allan", "rate_random_walk_determined") == 1.0);
        CHECK(figure(o.result, "allan", "gauss_markov_tau_s_determined") == 0.0);
        const double tau = figure(o.result, "allan", "gauss_markov_tau_s");
        CHECK(figure(o.result, "allan", "gauss_markov_tau_s_std") > 0.3 * tau);
    }
    SUBCASE("one record has no spread") {
        const auto d = graph_errors(truth_graph(1, three_terms, "bootstrap = 1"));
        CHECK(d.format().find("bootstrap") != std::string::npos);
    }
}

TEST_CASE("allan: on the gyro simulator's static recording the fitted curve lies inside the "
          "curve's 95 % interval at 90 % of the cluster times or more") {
    // A model that is right lies in a 68 % interval at about 68 % of the points, so the check
    // takes the 95 % interval. The recording holds terms the fit has no shape for (the
    // integrated-random-walk drift, the thermal correction's residue).
    const auto dir = temp_folder();
    const auto o =
        run_graph_file(std::filesystem::path(SENSORFLOW_GRAPHS_DIR) / "gyro" / "identify.toml", dir,
                       {"gyro.duration_s=3600", "allan.confidence=0.95", "allan.bootstrap=0",
                        "arma.max_q=0", "arma_fast.max_q=0"});
    REQUIRE_MESSAGE((o.valid && o.error.empty()), (o.error + o.diagnostics.format()));
    const auto rows = read_csv_numbers(dir / "gyro_allan.csv");
    REQUIRE(rows.size() > 20);
    std::size_t inside = 0;
    for (const auto& r : rows) inside += r[3] <= r[5] && r[5] <= r[4];
    CAPTURE(inside);
    CAPTURE(rows.size());
    CHECK(static_cast<double>(inside) >= 0.9 * static_cast<double>(rows.size()));
}

namespace {

// `key: value` lines of a flat YAML file, the value's text kept as written.
std::map<std::string, std::string> flat_yaml(const std::string& text) {
    std::map<std::string, std::string> out;
    std::size_t start = 0;
    while (start < text.size()) {
        const std::size_t end = std::min(text.find('\n', start), text.size());
        const std::string line = text.substr(start, end - start);
        start = end + 1;
        if (line.empty() || line[0] == '#') continue;
        const auto colon = line.find(": ");
        if (colon != std::string::npos) out[line.substr(0, colon)] = line.substr(colon + 2);
    }
    return out;
}

} // namespace

TEST_CASE("allan: the Kalibr / imu_utils export, in SI units and YAML 1.1 floats") {
    struct Case {
        std::string unit, kind;
        double factor;
    };
    for (const Case& c : {Case{"deg/s", "gyroscope", 3.14159265358979323846 / 180.0},
                          Case{"g", "accelerometer", 9.80665}}) {
        CAPTURE(c.unit);
        const auto dir = temp_folder();
        std::string graph = truth_graph(
            2, three_terms, three_term_fit + std::string("\nexport_path = \"imu.yaml\""));
        graph.replace(graph.find("unit = \"deg/s\""), std::string("unit = \"deg/s\"").size(),
                      "unit = \"" + c.unit + "\"");
        const auto o = run_graph(graph, {}, 0, false, dir);
        REQUIRE_MESSAGE((o.valid && o.error.empty()), (o.error + o.diagnostics.format()));
        const auto yaml = flat_yaml(file_text(dir / "imu.yaml"));
        const std::string density = yaml.at(c.kind + "_noise_density");
        // PyYAML, which Kalibr uses, reads a float only with a point and a signed exponent.
        CHECK(density.find('.') != std::string::npos);
        CHECK(density.find("e-") != std::string::npos);
        CHECK(std::stod(density) ==
              doctest::Approx(figure(o.result, "allan", "angle_random_walk") * c.factor)
                  .epsilon(1e-9));
        CHECK(std::stod(yaml.at(c.kind + "_random_walk")) ==
              doctest::Approx(figure(o.result, "allan", "rate_random_walk") * c.factor)
                  .epsilon(1e-9));
        CHECK(std::stod(yaml.at("update_rate")) == 1.0);
        CHECK(yaml.at(c.kind == "gyroscope" ? "gyr_n" : "acc_n") == density);
    }
    SUBCASE("a stream without a rate unit is refused at the parameter") {
        std::string graph = truth_graph(
            2, three_terms, three_term_fit + std::string("\nexport_path = \"imu.yaml\""));
        graph.replace(graph.find("unit = \"deg/s\""), std::string("unit = \"deg/s\"").size(),
                      "unit = \"V\"");
        const auto d = graph_errors(graph);
        CHECK(d.format().find("neither a rate nor an acceleration") != std::string::npos);
    }
}
