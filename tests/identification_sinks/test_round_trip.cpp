// Identification round trip (paper sections 2.2 and 5): simulate the paper's ARMA offset, identify
// it with graphs/identification/offset_arma.toml, and filter another recording with the model file
// it wrote, included unchanged into `kalman` and `pseudo_model_ekf` graphs. The identified model
// must do as well as the true one: error variance against the truth within 10%.
#include "../runtime/graph_test_support.hpp"

#include <doctest/doctest.h>

#include <cmath>

using namespace sensorflow;
using namespace sensorflow::testing;

namespace {

runtime::RunResult run_file(const std::string& graph, const std::filesystem::path& out,
                            const std::vector<std::filesystem::path>& includes = {}) {
    runtime::GraphRequest request;
    request.graph = std::filesystem::path(SENSORFLOW_GRAPHS_DIR) / "identification" / graph;
    request.includes = includes;
    request.options.output_dir = out;
    runtime::Plan plan = runtime::prepare_graph(request, built_plugins());
    return runtime::execute(plan);
}

} // namespace

TEST_CASE(
    "an identified offset model filters as well as the true one, in kalman and pseudo-model") {
    const auto dir = temp_folder();
    run_file("offset_arma.toml", dir);
    const auto model_file = dir / "offset_arma_model.toml";
    REQUIRE(std::filesystem::exists(model_file));

    for (const std::string graph : {"offset_arma_kalman.toml", "offset_arma_pseudo.toml"}) {
        CAPTURE(graph);
        const runtime::RunResult with = run_file(graph, dir, {model_file});
        const double identified = figure(with, "identified_error_stats", "rms");
        const double truth = figure(with, "true_error_stats", "rms");
        const double ratio = identified * identified / (truth * truth);
        MESSAGE(graph << ": error variance, identified / true model: " << ratio);
        CHECK(ratio > 0.9);
        CHECK(ratio < 1.1);

        // Without the model file the placeholder offset model (white noise) is wrong, and the
        // comparison above fails.
        const runtime::RunResult without = run_file(graph, dir);
        const double placeholder = figure(without, "identified_error_stats", "rms");
        MESSAGE(graph << ": error variance, placeholder / true model: "
                      << placeholder * placeholder / (truth * truth));
        CHECK(placeholder * placeholder > 1.1 * truth * truth);
    }
}
