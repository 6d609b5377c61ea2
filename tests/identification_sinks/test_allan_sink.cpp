// allan sink: the streaming accumulator against the analysis library, theoretical curves of
// white noise and a random walk inside the confidence intervals, the noise terms of a simulated
// gyro within 10%, the model file read back (toml++ and the estimation parser through
// model_source), and bad input.
#include "../runtime/graph_test_support.hpp"
#include "linear_trend.hpp"

#include <sensorflow/identification/allan_deviation.hpp>
#include <sensorflow/identification/streaming_allan.hpp>

#include <doctest/doctest.h>
#include <toml++/toml.h>

#include <cmath>
#include <filesystem>
#include <random>

using namespace sensorflow::testing;
namespace id = sensorflow::identification;

namespace {

std::string allan_graph(const std::string& source, const std::string& sink_extra) {
    return "[graph]\nconnections = [\"src -> allan\"]\n[blocks.src]\n" + source +
           "\n[blocks.allan]\ntype = \"allan\"\npath = \"curve.csv\"\n" + sink_extra + "\n";
}

} // namespace

namespace {

// Allan, modified Allan and Hadamard sums over the complete clusters only, term by term from
// running sums of y: the gap rule written out in the most direct way.
id::StreamingAllan::Sums complete_cluster_sums(const std::vector<double>& y, std::size_t m) {
    const std::size_t n = y.size();
    std::vector<double> s(n + 1, 0.0);
    std::vector<std::size_t> gaps(n + 1, 0);
    for (std::size_t i = 0; i < n; ++i) {
        s[i + 1] = s[i] + (std::isnan(y[i]) ? 0.0 : y[i]);
        gaps[i + 1] = gaps[i] + std::isnan(y[i]);
    }
    auto sum = [&](std::size_t a, std::size_t b) { return s[b] - s[a]; };
    auto complete = [&](std::size_t a, std::size_t b) { return gaps[b] == gaps[a]; };
    id::StreamingAllan::Sums out;
    std::vector<double> d(n + 1, std::nan("")); // Allan term at phase point k
    for (std::size_t k = 2 * m; k <= n; ++k) {
        d[k] = sum(k - m, k) - sum(k - 2 * m, k - m);
        if (!complete(k - 2 * m, k)) continue;
        out.overlapping += d[k] * d[k];
        ++out.overlapping_terms;
    }
    for (std::size_t k = 3 * m; k <= n; ++k) {
        if (!complete(k - 3 * m, k)) continue;
        const double h = sum(k - m, k) - 2 * sum(k - 2 * m, k - m) + sum(k - 3 * m, k - 2 * m);
        out.hadamard += h * h;
        ++out.hadamard_terms;
    }
    for (std::size_t j = 3 * m - 1; j <= n; ++j) {
        if (!complete(j + 1 - 3 * m, j)) continue;
        double w = 0;
        for (std::size_t i = j + 1 - m; i <= j; ++i) w += d[i];
        out.modified += w * w;
        ++out.modified_terms;
    }
    return out;
}

} // namespace

TEST_CASE("StreamingAllan over gaps: the sums of the complete clusters only") {
    std::mt19937_64 rng(11);
    std::normal_distribution<double> n01;
    std::vector<double> y(30000);
    for (auto& v : y) v = 2.0 + n01(rng);
    // A leading gap, isolated missing samples, a run of 500, a trailing gap.
    for (std::size_t i : {0u, 1u, 2u, 777u, 5001u, 5002u, 29998u, 29999u}) y[i] = std::nan("");
    for (std::size_t i = 12000; i < 12500; ++i) y[i] = std::nan("");
    const std::vector<std::size_t> sizes = {1, 2, 7, 64, 300, 2000, 9000};
    id::StreamingAllan s(sizes, true, true);
    for (std::size_t i = 0; i < y.size(); i += 1000)
        s.push(std::span<const double>(y).subspan(i, std::min<std::size_t>(1000, y.size() - i)));
    CHECK(s.missing() == 508);
    for (std::size_t k = 0; k < sizes.size(); ++k) {
        CAPTURE(sizes[k]);
        const auto want = complete_cluster_sums(y, sizes[k]);
        const auto& got = s.sums(k);
        CHECK(got.overlapping_terms == want.overlapping_terms);
        CHECK(got.hadamard_terms == want.hadamard_terms);
        CHECK(got.modified_terms == want.modified_terms);
        CHECK(got.overlapping == doctest::Approx(want.overlapping).epsilon(1e-9));
        CHECK(got.hadamard == doctest::Approx(want.hadamard).epsilon(1e-9));
        CHECK(got.modified == doctest::Approx(want.modified).epsilon(1e-9));
    }
}

TEST_CASE("allan sink over gaps: a leading gap gives the curve of the rest; gaps reported") {
    const auto dir = temp_folder();
    std::mt19937_64 rng(3);
    std::normal_distribution<double> n01;
    std::vector<double> x(20000);
    for (auto& v : x) v = 0.1 * n01(rng);
    auto csv_of = [&](std::size_t from, std::size_t gap_begin, std::size_t gap_end) {
        std::string csv = "x,y\n";
        for (std::size_t i = from; i < x.size(); ++i)
            csv += (i >= gap_begin && i < gap_end ? std::string("nan") : std::to_string(x[i])) +
                   ",0\n";
        return csv;
    };
    const std::string graph = allan_graph(
        "type = \"csv_source\"\npath = \"data.csv\"\ncolumns = [\"x\"]\nsample_rate_hz = 100.0",
        "fit = false");
    write_file(dir / "data.csv", csv_of(300, 0, 0));
    const auto cut = run_graph(graph, {}, 0, false, dir);
    REQUIRE_MESSAGE(cut.error.empty(), cut.error);
    const auto cut_rows = read_csv_numbers(dir / "curve.csv");
    write_file(dir / "data.csv", csv_of(0, 0, 300));
    const auto gap = run_graph(graph, {}, 0, false, dir);
    REQUIRE_MESSAGE(gap.error.empty(), gap.error);
    CHECK(figure(gap.result, "allan", "missing_samples") == 300);
    CHECK(figure(gap.result, "allan", "in.missing_samples") == 300);
    CHECK(figure(gap.result, "allan", "in.missing_gaps") == 1);
    const auto gap_rows = read_csv_numbers(dir / "curve.csv");
    REQUIRE(cut_rows.size() > 8);
    REQUIRE(gap_rows.size() >= cut_rows.size());
    for (std::size_t k = 0; k < cut_rows.size(); ++k) {
        CAPTURE(cut_rows[k][0]);
        CHECK(gap_rows[k][0] == cut_rows[k][0]);
        CHECK(gap_rows[k][2] == doctest::Approx(cut_rows[k][2]).epsilon(1e-9)); // deviation
        CHECK(gap_rows[k][3] == doctest::Approx(cut_rows[k][3]).epsilon(1e-9)); // interval
    }
    // A gap in the middle: white noise of std 0.1 at 100 Hz keeps adev = 0.1 / sqrt(tau fs).
    write_file(dir / "data.csv", csv_of(0, 8000, 8300));
    const auto mid = run_graph(graph, {}, 0, false, dir);
    REQUIRE_MESSAGE(mid.error.empty(), mid.error);
    for (const auto& r : read_csv_numbers(dir / "curve.csv")) {
        if (r[0] > 2.0) break;
        CAPTURE(r[0]);
        CHECK(r[2] == doctest::Approx(0.1 / std::sqrt(r[0] * 100.0)).epsilon(0.15));
    }
}

TEST_CASE("StreamingAllan equals allan_deviation (overlapping, modified, Hadamard)") {
    std::mt19937_64 rng(5);
    std::normal_distribution<double> n01;
    std::vector<double> y(20000);
    double rw = 0.0;
    for (auto& v : y) {
        rw += 0.01 * n01(rng);
        v = 3.0 + n01(rng) + rw; // an offset, white noise and a random walk
    }
    const std::vector<std::size_t> sizes = {1, 2, 3, 5, 8, 13, 100, 1000, 5000};
    id::StreamingAllan s(sizes, true, true);
    for (std::size_t i = 0; i < y.size(); i += 777)
        s.push(std::span<const double>(y).subspan(i, std::min<std::size_t>(777, y.size() - i)));
    id::AllanOptions o;
    o.grid = id::ClusterGrid::explicit_sizes;
    o.cluster_sizes = sizes;
    for (auto kind :
         {id::AllanKind::overlapping, id::AllanKind::modified, id::AllanKind::hadamard}) {
        o.kind = kind;
        const auto curve = id::allan_deviation(y, 1.0, o);
        for (std::size_t k = 0; k < sizes.size(); ++k) {
            const auto& sum = s.sums(k);
            const double m = static_cast<double>(sizes[k]);
            double var = 0;
            if (kind == id::AllanKind::overlapping)
                var = sum.overlapping / (2 * m * m * static_cast<double>(sum.overlapping_terms));
            else if (kind == id::AllanKind::modified)
                var = sum.modified / (2 * m * m * m * m * static_cast<double>(sum.modified_terms));
            else
                var = sum.hadamard / (6 * m * m * static_cast<double>(sum.hadamard_terms));
            CAPTURE(k);
            CHECK(var == doctest::Approx(curve.points[k].variance).epsilon(1e-10).scale(0));
        }
    }
}

TEST_CASE("allan: white noise and random walk follow their theoretical curves") {
    // White: AVAR(m) = s2 / m. Discrete random walk of step variance v: AVAR(m) = v (2m^2+1)/(6m).
    struct Case {
        const char* source;
        double param;
        bool white;
    };
    for (const Case& c :
         {Case{"type = \"white_noise\"\nstd_dev = 0.5\nsample_rate_hz = 10.0\nsamples = "
               "200000\nseed = 3",
               0.25, true},
          Case{"type = \"random_walk\"\nvariance_per_step = 1e-4\nsample_rate_hz = 10.0\nsamples = "
               "200000\nseed = 4",
               1e-4, false}}) {
        const auto dir = temp_folder();
        const auto o =
            run_graph(allan_graph(c.source, "confidence = 0.999\nfit = false"), {}, 0, false, dir);
        REQUIRE_MESSAGE((o.valid && o.error.empty()), (o.error + o.diagnostics.format()));
        const auto rows = read_csv_numbers(dir / "curve.csv");
        REQUIRE(rows.size() > 10);
        for (const auto& r : rows) {
            const double m = r[1];
            const double theory =
                c.white ? std::sqrt(c.param / m) : std::sqrt(c.param * (2 * m * m + 1) / (6 * m));
            CAPTURE(m);
            CHECK(r[3] <= theory);
            CHECK(theory <= r[4]);
        }
    }
}

TEST_CASE("allan: noise terms of a simulated 24 h static gyro within 10%, model file round trip") {
    const double n_true = 0.01, k_true = 1e-4, sigma_true = 0.005, tau_true = 20.0;
    for (int seed : {1, 2}) {
        CAPTURE(seed);
        const auto dir = temp_folder();
        const std::string src =
            "type = \"model_source\"\nsample_rate_hz = 10.0\nduration_s = 86400.0\nunit = "
            "\"deg/s\"\nseed = " +
            std::to_string(seed) +
            "\nmodel = { noise = [ { type = \"white\", variance = 1e-3 }, { type = "
            "\"random_walk\", q = 1e-8 }, { type = \"gauss_markov\", tau_s = 20.0, sigma = 0.005 } "
            "] }";
        const auto o =
            run_graph(allan_graph(src, "grid = \"per_decade\"\npoints_per_decade = 8\n"
                                       "terms = [\"angle_random_walk\", \"rate_random_walk\"]\n"
                                       "gauss_markov = true\nbootstrap = 0\nmodel_path = "
                                       "\"model.toml\"\n"
                                       "target_block = \"gyro\""),
                      {}, 0, false, dir);
        REQUIRE_MESSAGE((o.valid && o.error.empty()), (o.error + o.diagnostics.format()));
        const double n = figure(o.result, "allan", "angle_random_walk");
        const double k = figure(o.result, "allan", "rate_random_walk");
        const double s = figure(o.result, "allan", "gauss_markov_sigma");
        const double t = figure(o.result, "allan", "gauss_markov_tau_s");
        CHECK(std::abs(n / n_true - 1) < 0.1);
        CHECK(std::abs(k / k_true - 1) < 0.1);
        CHECK(std::abs(s / sigma_true - 1) < 0.1);
        CHECK(std::abs(t / tau_true - 1) < 0.1);

        // toml++: the values are the fitted ones.
        const toml::table doc = toml::parse_file((dir / "model.toml").string());
        const toml::array* noise = doc["blocks"]["gyro"]["model"]["noise"].as_array();
        REQUIRE(noise);
        REQUIRE(noise->size() == 3);
        const toml::table& white = *noise->get(0)->as_table();
        CHECK(white["type"].value_or(std::string()) == "white");
        CHECK(white["variance"].value_or(0.0) ==
              doctest::Approx(n * n * 10.0).epsilon(1e-12).scale(0));
        const toml::table& rrw = *noise->get(1)->as_table();
        CHECK(rrw["q"].value_or(0.0) == doctest::Approx(k * k).epsilon(1e-12).scale(0));
        const toml::table& gm = *noise->get(2)->as_table();
        CHECK(gm["tau_s"].value_or(0.0) == t);
        CHECK(gm["sigma"].value_or(0.0) == s);

        // The estimation library's parser: a model_source configured by the file, via include.
        const std::string again = "[graph]\ninclude = [\"model.toml\"]\nconnections = [\"gyro -> "
                                  "st\"]\n[blocks.gyro]\ntype = "
                                  "\"model_source\"\nsamples = 1000\nmodel = { noise = [ { type = "
                                  "\"white\", variance = 1.0 } ] }\n"
                                  "[blocks.st]\ntype = \"stats\"\npath = \"st.json\"\n";
        const auto o2 = run_graph(again, {}, 0, false, dir);
        REQUIRE_MESSAGE((o2.valid && o2.error.empty()), (o2.error + o2.diagnostics.format()));
        // Variance of 1000 samples: white 1e-3 dominates (the included model replaced variance 1).
        CHECK(figure(o2.result, "st", "std") < 0.2);
    }
}

TEST_CASE("LinearTrend: the least-squares slope over chunks of any size") {
    // x = 3 + 0.25 k + a zero-sum wiggle, in uneven chunks, with a large mean: exactly 0.25.
    std::vector<double> x(10007);
    for (std::size_t k = 0; k < x.size(); ++k)
        x[k] = 1e6 + 0.25 * static_cast<double>(k) + (k % 2 == 0 ? 0.5 : -0.5);
    // The alternating wiggle's own slope over an odd count: computed directly.
    double mk = 0, mx = 0;
    for (std::size_t k = 0; k < x.size(); ++k) {
        mk += static_cast<double>(k);
        mx += x[k];
    }
    mk /= static_cast<double>(x.size());
    mx /= static_cast<double>(x.size());
    double c = 0, m2 = 0;
    for (std::size_t k = 0; k < x.size(); ++k) {
        c += (static_cast<double>(k) - mk) * (x[k] - mx);
        m2 += (static_cast<double>(k) - mk) * (static_cast<double>(k) - mk);
    }
    for (std::size_t chunk : {std::size_t{1}, std::size_t{7}, std::size_t{4096}, x.size()}) {
        CAPTURE(chunk);
        id::LinearTrend trend;
        for (std::size_t i = 0; i < x.size(); i += chunk)
            trend.push(std::span(x).subspan(i, std::min(chunk, x.size() - i)));
        CHECK(trend.samples() == x.size());
        CHECK(trend.slope_per_sample() == doctest::Approx(c / m2).epsilon(1e-9));
    }
    CHECK(id::LinearTrend().slope_per_sample() == 0.0);
}

TEST_CASE("allan: the rate ramp's model has the recording's sign") {
    for (const double slope : {2e-4, -2e-4}) {
        CAPTURE(slope);
        const auto dir = temp_folder();
        const std::string src =
            "type = \"model_source\"\nsample_rate_hz = 10.0\nduration_s = 7200.0\nseed = 3\n"
            "model = { noise = [ { type = \"white\", variance = 1e-3 }, { type = \"ramp\", "
            "initial = [0.0, " +
            std::to_string(slope) + "] } ] }";
        const auto o = run_graph(allan_graph(src, "terms = [\"angle_random_walk\", \"rate_ramp\"]\n"
                                                  "model_path = \"model.toml\"\n"
                                                  "target_block = \"gyro\""),
                                 {}, 0, false, dir);
        REQUIRE_MESSAGE((o.valid && o.error.empty()), (o.error + o.diagnostics.format()));
        const double r = figure(o.result, "allan", "rate_ramp");
        CHECK(std::abs(r / std::abs(slope) - 1) < 0.2);
        const toml::table doc = toml::parse_file((dir / "model.toml").string());
        const toml::array* noise = doc["blocks"]["gyro"]["model"]["noise"].as_array();
        REQUIRE(noise);
        const toml::table* ramp = nullptr;
        for (const auto& c : *noise)
            if (c.as_table() && (*c.as_table())["type"].value_or(std::string()) == "ramp")
                ramp = c.as_table();
        REQUIRE(ramp);
        const toml::array* initial = (*ramp)["initial"].as_array();
        REQUIRE(initial);
        REQUIRE(initial->size() == 2);
        CHECK(initial->get(1)->value_or(0.0) == doctest::Approx(std::copysign(r, slope)));
    }
}

TEST_CASE("allan: bad input is a clear error and writes nothing") {
    SUBCASE("cluster times longer than the recording") {
        const auto dir = temp_folder();
        const auto d = run_graph(
            allan_graph(
                "type = \"white_noise\"\nstd_dev = 1.0\nsample_rate_hz = 10.0\nsamples = 100",
                "cluster_times_s = [1.0, 100.0]"),
            {}, 0, false, dir);
        CHECK_FALSE(d.valid);
        CHECK(d.diagnostics.format().find("cluster time 100") != std::string::npos);
    }
    SUBCASE("constant data") {
        const auto dir = temp_folder();
        const auto o = run_graph(allan_graph("type = \"constant\"\nvalue = 2.0\nsamples = 1000",
                                             "model_path = \"m.toml\"\ntarget_block = \"x\""),
                                 {}, 0, false, dir);
        CHECK(o.error.find("equal") != std::string::npos);
        CHECK_FALSE(std::filesystem::exists(dir / "m.toml"));
        CHECK_FALSE(std::filesystem::exists(dir / "curve.csv"));
    }
    SUBCASE("every sample missing") {
        const auto dir = temp_folder();
        write_file(dir / "data.csv", "x,y\nnan,1\nnan,2\nnan,3\nnan,4\n");
        const auto o =
            run_graph(allan_graph("type = \"csv_source\"\npath = \"data.csv\"\ncolumns = "
                                  "[\"x\"]\nsample_rate_hz = 10.0\nmissing = \"keep\"",
                                  "fit = false"),
                      {}, 0, false, dir);
        CHECK(o.error.find("every sample") != std::string::npos);
        CHECK_FALSE(std::filesystem::exists(dir / "curve.csv"));
    }
    SUBCASE("too short for a fit") {
        const auto dir = temp_folder();
        const auto o = run_graph(
            allan_graph(
                "type = \"white_noise\"\nstd_dev = 1.0\nsample_rate_hz = 10.0\nsamples = 12",
                "model_path = \"m.toml\"\ntarget_block = \"x\"\ngauss_markov = true"),
            {}, 0, false, dir);
        CHECK(o.error.find("noise fit failed") != std::string::npos);
        CHECK_FALSE(std::filesystem::exists(dir / "m.toml"));
    }
}

TEST_CASE("allan: with the length known, the grid reaches the largest cluster size the library's "
          "does (the last octave was missing)") {
    for (const std::string grid : {"octave", "per_decade"}) {
        CAPTURE(grid);
        const auto dir = temp_folder();
        const auto o = run_graph(
            allan_graph("type = \"model_source\"\nsamples = 1000\nsample_rate_hz = 1.0\nseed = "
                        "3\nmodel = { noise = [ { type = \"random_walk\", q = 1.0 } ] }",
                        "fit = false\ngrid = \"" + grid + "\""),
            {}, 0, false, dir);
        REQUIRE_MESSAGE((o.valid && o.error.empty()), (o.error + o.diagnostics.format()));
        id::AllanOptions options;
        options.grid = grid == "octave" ? id::ClusterGrid::octave : id::ClusterGrid::per_decade;
        const std::vector<std::size_t> want = id::cluster_sizes(1000, options);
        std::vector<std::size_t> got;
        for (const auto& row : read_csv_numbers(dir / "curve.csv"))
            got.push_back(static_cast<std::size_t>(row[1]));
        CHECK(got == want);
        CHECK(got.back() == (grid == "octave" ? 128u : 200u));
    }
}
