// model_fit: maximum likelihood of a model's free parameters against statsmodels'
// UnobservedComponents on the same series (scripts/reference/identification_model_fit.py:
// white + random walk + Gauss-Markov at 10 Hz, 4000 samples): the likelihood at the truth (the
// filter alone), the estimates, their standard errors and the written model; bad addresses.
#include "../runtime/graph_test_support.hpp"

#include <doctest/doctest.h>
#include <toml++/toml.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <string>

using namespace sensorflow::testing;

namespace {

// quantity,value rows.
std::map<std::string, double> model_fit_reference() {
    std::ifstream in(std::filesystem::path(SENSORFLOW_REFERENCE_DIR) / "identification" /
                     "model_fit_reference.csv");
    std::map<std::string, double> r;
    std::string line;
    std::getline(in, line); // header
    while (std::getline(in, line)) {
        const auto comma = line.find(',');
        if (comma != std::string::npos)
            r[line.substr(0, comma)] = std::stod(line.substr(comma + 1));
    }
    return r;
}

// The series as a one-column CSV with a header, for csv_source.
std::filesystem::path series_csv(const std::filesystem::path& dir) {
    std::ifstream in(std::filesystem::path(SENSORFLOW_REFERENCE_DIR) / "identification" /
                     "model_fit_series.csv");
    std::string text = "rate\n", line;
    while (std::getline(in, line)) text += line + "\n";
    return write_file(dir / "series.csv", text);
}

std::string fit_graph(const std::string& start, const std::string& extra = "") {
    return "[graph]\nconnections = [\"src.rate -> fit\"]\n[blocks.src]\ntype = "
           "\"csv_source\"\npath = \"series.csv\"\ncolumns = [\"rate\"]\nsample_rate_hz = "
           "10.0\n[blocks.fit]\ntype = "
           "\"model_fit\"\nfree = [\"white.variance\", \"rrw.q\", \"bias.tau_s\", "
           "\"bias.sigma\"]\nmodel = { noise = [ { type = \"white\", variance = " +
           start + "\npath = \"fitted.toml\"\ntarget_block = \"kf\"\n" + extra;
}

} // namespace

TEST_CASE("model_fit: the likelihood, estimates and standard errors of statsmodels' "
          "UnobservedComponents") {
    const auto ref = model_fit_reference();
    const auto dir = temp_folder();
    series_csv(dir);
    SUBCASE("the likelihood at the truth: the filter alone, no optimiser") {
        const auto o = run_graph(
            fit_graph("2.5e-3 }, { type = \"random_walk\", name = \"rrw\", q = 1e-4 }, { type = "
                      "\"gauss_markov\", name = \"bias\", tau_s = 5.0, sigma = 0.1 } ] }"),
            {}, 0, false, dir);
        REQUIRE_MESSAGE((o.valid && o.error.empty()), (o.error + o.diagnostics.format()));
        CHECK(figure(o.result, "fit", "start_log_likelihood") ==
              doctest::Approx(ref.at("log_likelihood_at_truth")).epsilon(1e-9));
    }
    SUBCASE("the maximum from a start 20-50 % off") {
        const auto o = run_graph(
            fit_graph("2.0e-3 }, { type = \"random_walk\", name = \"rrw\", q = 5e-5 }, { type = "
                      "\"gauss_markov\", name = \"bias\", tau_s = 3.0, sigma = 0.08 } ] }"),
            {}, 0, false, dir);
        REQUIRE_MESSAGE((o.valid && o.error.empty()), (o.error + o.diagnostics.format()));
        const auto& r = o.result;
        // Both optimisers stop within ~1e-5 of the maximum of log L (the gradient tolerances).
        CHECK(std::abs(figure(r, "fit", "log_likelihood") - ref.at("log_likelihood")) < 1e-4);
        // Estimates: as far apart as a flat maximum lets two optimisers stop, well under a
        // hundredth of a standard error.
        for (const char* key : {"white.variance", "rrw.q", "bias.tau_s", "bias.sigma"}) {
            CAPTURE(key);
            const double se = ref.at(std::string(key) + "_se");
            CHECK(std::abs(figure(r, "fit", key) - ref.at(key)) < 0.01 * se);
            CHECK(figure(r, "fit", std::string(key) + "_se") == doctest::Approx(se).epsilon(0.02));
        }
        CHECK(std::abs(figure(r, "fit", "aic") - (-2 * ref.at("log_likelihood") + 8)) < 2e-4);
        // The written model is the fitted one, and the estimation parser reads it.
        const toml::table doc = toml::parse_file((dir / "fitted.toml").string());
        const toml::array* noise = doc["blocks"]["kf"]["model"]["noise"].as_array();
        REQUIRE(noise);
        CHECK((*noise->get(2)->as_table())["tau_s"].value_or(0.0) ==
              figure(r, "fit", "bias.tau_s"));
        const auto again = run_graph(
            "[graph]\ninclude = [\"fitted.toml\"]\nconnections = [\"src.rate -> kf\", \"kf -> "
            "null\"]\n[blocks.src]\ntype = \"csv_source\"\npath = \"series.csv\"\ncolumns = "
            "[\"rate\"]\nsample_rate_hz = "
            "10.0\n[blocks.kf]\ntype = \"kalman\"\nmodel = { noise = [ { type = \"white\", "
            "variance = 1.0 } ] }\n[blocks.null]\ntype = \"null\"\n",
            {}, 0, false, dir);
        CHECK_MESSAGE((again.valid && again.error.empty()),
                      (again.error + again.diagnostics.format()));
    }
    SUBCASE("bad addresses are located errors naming what exists") {
        const std::string model =
            "2.5e-3 }, { type = \"random_walk\", name = \"rrw\", q = 1e-4 } ] }";
        const auto d = run_graph(fit_graph(model), {}, 0, true, dir);
        CHECK_FALSE(d.valid);
        CHECK(d.diagnostics.format().find("no component 'bias'") != std::string::npos);
        const auto d2 = run_graph(
            "[graph]\nconnections = [\"src.rate -> fit\"]\n[blocks.src]\ntype = "
            "\"csv_source\"\npath = \"series.csv\"\ncolumns = [\"rate\"]\nsample_rate_hz = "
            "10.0\n[blocks.fit]\ntype = "
            "\"model_fit\"\nfree = [\"rrw.qq\"]\nmodel = { noise = [ { type = \"white\", variance "
            "= 1.0 }, { type = \"random_walk\", name = \"rrw\", q = 1e-4 } ] }\n",
            {}, 0, true, dir);
        CHECK_FALSE(d2.valid);
        CHECK(d2.diagnostics.format().find("did you mean 'q'") != std::string::npos);
    }
}
