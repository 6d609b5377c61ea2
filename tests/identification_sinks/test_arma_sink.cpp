// arma_fit sink: the paper's ARMA(2,1) offset and an AR(1) identified back within 2 standard
// errors with the true order chosen by BIC, the model file read back, validation on another
// batch, and bad input.
#include "../runtime/graph_test_support.hpp"

#include <doctest/doctest.h>
#include <toml++/toml.h>

#include <cmath>
#include <filesystem>

using namespace sensorflow::testing;

namespace {

std::string arma_graph(const std::string& source, const std::string& sink) {
    return "[graph]\nconnections = [\"src -> fit\"]\n[blocks.src]\n" + source +
           "\n[blocks.fit]\ntype = \"arma_fit\"\n" + sink + "\n";
}

const char* paper_offset = "type = \"arma\"\nphi = [[1.0, 1.0], [-0.5, 0.0]]\ng = [1.1, -0.5]\n"
                           "variance = 1e-2\nsample_rate_hz = 10.0\nsamples = 20000\nseed = ";

} // namespace

TEST_CASE("arma_fit: the paper's ARMA(2,1) offset, order by BIC, within 2 standard errors") {
    // Phi = [[1,1],[-0.5,0]], G = [1.1,-0.5]: y_k = y_{k-1} - 0.5 y_{k-2} + e_k - (0.5/1.1)
    // e_{k-1}, e = 1.1 w, var e = 1.21e-2.
    const auto dir = temp_folder();
    const auto o =
        run_graph(arma_graph(std::string(paper_offset) + "3",
                             "path = \"offset.toml\"\ntarget_block = \"kf\"\nmax_p = 3\nmax_q = 2"),
                  {}, 0, false, dir);
    REQUIRE_MESSAGE((o.valid && o.error.empty()), (o.error + o.diagnostics.format()));
    const auto& r = o.result;
    CHECK(figure(r, "fit", "p") == 2);
    CHECK(figure(r, "fit", "q") == 1);
    CHECK(std::abs(figure(r, "fit", "ar_1") - 1.0) < 2 * figure(r, "fit", "ar_1_se"));
    CHECK(std::abs(figure(r, "fit", "ar_2") + 0.5) < 2 * figure(r, "fit", "ar_2_se"));
    CHECK(std::abs(figure(r, "fit", "ma_1") + 0.5 / 1.1) < 2 * figure(r, "fit", "ma_1_se"));
    // Relative: the variance of 20000 innovations has a relative standard error sqrt(2/n) = 1%.
    CHECK(figure(r, "fit", "sigma2") == doctest::Approx(1.21e-2).epsilon(0.05).scale(0));
    CHECK(figure(r, "fit", "ljung_box_p") > 0.01);

    const toml::table doc = toml::parse_file((dir / "offset.toml").string());
    const toml::table* c = doc["blocks"]["kf"]["model"]["noise"][0].as_table();
    REQUIRE(c);
    CHECK((*c)["type"].value_or(std::string()) == "arma");
    CHECK((*c)["ar"][0].value_or(0.0) == figure(r, "fit", "ar_1"));
    CHECK((*c)["ma"][0].value_or(0.0) == figure(r, "fit", "ma_1"));
    CHECK((*c)["variance"].value_or(0.0) == figure(r, "fit", "sigma2"));

    SUBCASE("validation on other batches") {
        for (int seed : {11, 12}) {
            const auto v = run_graph(arma_graph(std::string(paper_offset) + std::to_string(seed),
                                                "validate_with = \"offset.toml\""),
                                     {}, 0, false, dir);
            REQUIRE_MESSAGE((v.valid && v.error.empty()), (v.error + v.diagnostics.format()));
            CHECK(figure(v.result, "fit", "validation_variance_ratio") ==
                  doctest::Approx(1.0).epsilon(0.05));
            CHECK(figure(v.result, "fit", "validation_ljung_box_p") > 0.01);
            CHECK(std::isfinite(figure(v.result, "fit", "validation_log_likelihood_per_sample")));
        }
        // A wrong model (white) on the same batch: variance ratio far from 1, residuals not white.
        write_file(dir / "white.toml", "[blocks.kf.model]\nnoise = [ { type = \"arma\", ar = [], "
                                       "ma = [], variance = 0.01 } ]\n");
        const auto w = run_graph(
            arma_graph(std::string(paper_offset) + "11", "validate_with = \"white.toml\""), {}, 0,
            false, dir);
        REQUIRE_MESSAGE((w.valid && w.error.empty()), (w.error + w.diagnostics.format()));
        CHECK(figure(w.result, "fit", "validation_ljung_box_p") < 1e-6);
    }
    SUBCASE("the written model simulates through model_source (estimation parser)") {
        const auto s = run_graph(
            "[graph]\ninclude = [\"offset.toml\"]\nconnections = [\"kf -> "
            "fit\"]\n[blocks.kf]\ntype = "
            "\"model_source\"\nsamples = 20000\nseed = 5\nmodel = { noise = [ { type = \"white\", "
            "variance = 1.0 } ] }\n[blocks.fit]\ntype = \"arma_fit\"\nvalidate_with = "
            "\"offset.toml\"\n",
            {}, 0, false, dir);
        REQUIRE_MESSAGE((s.valid && s.error.empty()), (s.error + s.diagnostics.format()));
        CHECK(figure(s.result, "fit", "validation_variance_ratio") ==
              doctest::Approx(1.0).epsilon(0.05));
    }
}

TEST_CASE("arma_fit: AR(1) by ML, Burg and Yule-Walker") {
    for (const char* method : {"ml", "burg", "yule_walker"}) {
        CAPTURE(method);
        const auto dir = temp_folder();
        const auto o = run_graph(
            arma_graph("type = \"arma\"\nar = [0.7]\nvariance = 0.04\nsamples = 10000\nseed = 9",
                       std::string("path = \"ar1.toml\"\ntarget_block = \"kf\"\nmethod = \"") +
                           method + "\""),
            {}, 0, false, dir);
        REQUIRE_MESSAGE((o.valid && o.error.empty()), (o.error + o.diagnostics.format()));
        CHECK(figure(o.result, "fit", "p") == 1);
        CHECK(figure(o.result, "fit", "q") == 0);
        // se of an AR(1) coefficient: sqrt((1 - a^2) / n)
        const double se = std::string(method) == "ml" ? figure(o.result, "fit", "ar_1_se")
                                                      : std::sqrt((1 - 0.49) / 10000.0);
        CHECK(std::abs(figure(o.result, "fit", "ar_1") - 0.7) < 2 * se);
        CHECK(std::filesystem::exists(dir / "ar1.toml"));
    }
}

TEST_CASE("arma_fit: bad input is a clear error and writes nothing") {
    SUBCASE("too short for the orders (known length: at validation)") {
        const auto d =
            run_graph(arma_graph("type = \"arma\"\nar = [0.5]\nvariance = 1.0\nsamples = 30",
                                 "path = \"m.toml\"\ntarget_block = \"kf\""),
                      {}, 0, true);
        CHECK_FALSE(d.valid);
        CHECK(d.diagnostics.format().find("needs at least") != std::string::npos);
    }
    SUBCASE("too short (unknown length: at the end)") {
        const auto dir = temp_folder();
        write_file(dir / "data.csv", "x\n1\n2\n3\n1\n2\n4\n5\n");
        const auto o =
            run_graph(arma_graph("type = \"csv_source\"\npath = \"data.csv\"\ncolumns = [\"x\"]\n"
                                 "sample_rate_hz = 10.0",
                                 "path = \"m.toml\"\ntarget_block = \"kf\""),
                      {}, 0, false, dir);
        CHECK(o.error.find("needs at least") != std::string::npos);
        CHECK_FALSE(std::filesystem::exists(dir / "m.toml"));
    }
    SUBCASE("constant") {
        const auto dir = temp_folder();
        const auto o = run_graph(arma_graph("type = \"constant\"\nvalue = 1.0\nsamples = 5000",
                                            "path = \"m.toml\"\ntarget_block = \"kf\""),
                                 {}, 0, false, dir);
        CHECK(o.error.find("equal") != std::string::npos);
        CHECK_FALSE(std::filesystem::exists(dir / "m.toml"));
    }
    SUBCASE("NaN gap") {
        const auto dir = temp_folder();
        std::string csv = "x\n";
        for (int i = 0; i < 500; ++i)
            csv += (i == 123 ? std::string("nan")
                             : std::to_string(std::sin(i * 0.3) + 0.01 * (i % 7))) +
                   "\n";
        write_file(dir / "data.csv", csv);
        const auto o =
            run_graph(arma_graph("type = \"csv_source\"\npath = \"data.csv\"\ncolumns = [\"x\"]\n"
                                 "sample_rate_hz = 10.0\nmissing = \"keep\"",
                                 "path = \"m.toml\"\ntarget_block = \"kf\"\nmax_p = 2\nmax_q = 1"),
                      {}, 0, false, dir);
        // Fitted on the longest stretch without a missing sample: samples 124 .. 499.
        REQUIRE_MESSAGE(o.error.empty(), o.error);
        CHECK(figure(o.result, "fit", "missing_samples") == 1);
        CHECK(figure(o.result, "fit", "samples") == 376);
        std::string tail = "x\n";
        for (int i = 124; i < 500; ++i)
            tail += std::to_string(std::sin(i * 0.3) + 0.01 * (i % 7)) + "\n";
        write_file(dir / "data.csv", tail);
        const auto t =
            run_graph(arma_graph("type = \"csv_source\"\npath = \"data.csv\"\n"
                                 "columns = [\"x\"]\nsample_rate_hz = 10.0",
                                 "path = \"t.toml\"\ntarget_block = \"kf\"\nmax_p = 2\nmax_q = 1"),
                      {}, 0, false, dir);
        REQUIRE_MESSAGE(t.error.empty(), t.error);
        CHECK(figure(o.result, "fit", "sigma2") == figure(t.result, "fit", "sigma2"));
        CHECK(figure(o.result, "fit", "log_likelihood") ==
              figure(t.result, "fit", "log_likelihood"));
    }
}

TEST_CASE("arma_fit: an ARMA(1,1) of 300 samples with a mean fits, every candidate with it") {
    // y = 5 + ARMA(1,1), ar 0.8, ma 0.6: below 350 samples every fit with an MA term used to
    // fail (the Hannan-Rissanen start asked Burg for more coefficients than it takes).
    const std::string graph =
        "[graph]\nconnections = [\"src -> shift -> fit\"]\n[blocks.src]\ntype = \"arma\"\nar = "
        "[0.8]\nma = [0.6]\nvariance = 1.0\nsample_rate_hz = 1.0\nsamples = 300\nseed = 4\n"
        "[blocks.shift]\ntype = \"offset\"\nc = 5.0\n[blocks.fit]\ntype = \"arma_fit\"\npath "
        "= \"m.toml\"\ntarget_block = \"kf\"\nmax_p = 2\nmax_q = 2\n";
    for (const std::string mean : {"sample", "ml"}) {
        CAPTURE(mean);
        const auto dir = temp_folder();
        const auto o = run_graph(graph + "mean = \"" + mean + "\"", {}, 0, false, dir);
        REQUIRE_MESSAGE((o.valid && o.error.empty()), (o.error + o.diagnostics.format()));
        const auto& r = o.result;
        CHECK(figure(r, "fit", "failed_candidates") == 0);
        CHECK(figure(r, "fit", "p") == 1);
        CHECK(figure(r, "fit", "q") == 1);
        CHECK(std::abs(figure(r, "fit", "ar_1") - 0.8) < 2.5 * figure(r, "fit", "ar_1_se"));
        CHECK(std::abs(figure(r, "fit", "ma_1") - 0.6) < 2.5 * figure(r, "fit", "ma_1_se"));
        CHECK(std::abs(figure(r, "fit", "mean") - 5.0) < 1.0);
        // AIC and BIC count the mean: k = p + q + 2.
        const double llf = figure(r, "fit", "log_likelihood");
        CHECK(figure(r, "fit", "aic") == doctest::Approx(-2 * llf + 2 * 4));
        CHECK(figure(r, "fit", "bic") == doctest::Approx(-2 * llf + 4 * std::log(300.0)));
        if (mean == "ml") CHECK(figure(r, "fit", "mean_se") > 0.0);
        const std::string text = file_text(dir / "m.toml");
        CHECK(text.find(mean == "ml" ? "maximum-likelihood mean" : "sample mean") !=
              std::string::npos);
    }
    SUBCASE("zero mean: nothing removed, and the model file says so") {
        const auto dir = temp_folder();
        const auto o = run_graph(graph + "mean = \"zero\"\np = 1\nq = 1", {}, 0, false, dir);
        REQUIRE_MESSAGE((o.valid && o.error.empty()), (o.error + o.diagnostics.format()));
        CHECK(figure(o.result, "fit", "mean") == 0.0);
        CHECK(file_text(dir / "m.toml").find("taken as zero-mean") != std::string::npos);
    }
    SUBCASE("AIC instead of BIC") {
        const auto o = run_graph(graph + "criterion = \"aic\"", {}, 0, false, temp_folder());
        REQUIRE_MESSAGE((o.valid && o.error.empty()), (o.error + o.diagnostics.format()));
        CHECK(figure(o.result, "fit", "aic") <= figure(o.result, "fit", "bic"));
    }
    SUBCASE("a mean that contradicts the detrend, or an ML mean without ML, is refused") {
        CHECK(
            graph_errors(graph + "mean = \"ml\"\ndetrend = 1").format().find("removes the mean") !=
            std::string::npos);
        CHECK(graph_errors(graph + "mean = \"ml\"\nmethod = \"burg\"")
                  .format()
                  .find("method = \"ml\"") != std::string::npos);
    }
}
