// The second-order sections an IIR block designed, read from its plan summary
// ("  section K: b0 b1 b2 a0 a1 a2"), so that a hand-written loop runs the very same coefficients.
#pragma once

#include "runtime/session.hpp"

#include <cstdio>
#include <filesystem>
#include <string>
#include <vector>

namespace sensorflow::bench {

struct Biquad {
    double b0, b1, b2, a1, a2; ///< a0 = 1
};

/// The sections of block `block` in `graph`, planned as a dry run.
inline std::vector<Biquad> designed_sections(runtime::PluginRegistry& registry,
                                             const std::filesystem::path& graph,
                                             const std::string& block) {
    runtime::GraphRequest request;
    request.graph = graph;
    request.options.dry_run = true;
    request.options.output_dir = graph.parent_path();
    const runtime::Plan plan = runtime::prepare_graph(request, registry);
    std::vector<Biquad> sections;
    for (const auto& b : plan.blocks)
        if (b.name == block)
            for (const std::string& line : b.block->summary()) {
                double c[6];
                if (std::sscanf(line.c_str(), "  section %*d: %lf %lf %lf %lf %lf %lf", &c[0],
                                &c[1], &c[2], &c[3], &c[4], &c[5]) == 6)
                    sections.push_back({c[0], c[1], c[2], c[4], c[5]});
            }
    return sections;
}

} // namespace sensorflow::bench
