// A validated graph ready to run: block instances started in topological order, every stream's
// metadata known, every parameter resolved. Building a plan is also how a graph is validated.
#pragma once

#include "runtime/diagnostics.hpp"
#include "runtime/graph_document.hpp"
#include "runtime/plugin_registry.hpp"

#include <sensorflow/block.hpp>

#include <filesystem>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

namespace sensorflow::runtime {

struct PlanOptions {
    std::vector<std::string> overrides;     ///< --set block.param=value
    std::optional<std::size_t> chunk_size;  ///< --chunk-size, overrides the file's
    std::filesystem::path output_dir = "."; ///< base of relative output paths
    std::filesystem::path scratch_dir;      ///< for whole-record blocks; default: system temp
    bool dry_run = false;                   ///< start blocks without letting them open files
    bool strict_missing = false; ///< --strict: any missing sample in any stream fails the run
    /// --allow-outside-out: output paths may be absolute or leave output_dir through "..".
    /// Off by default, so a graph (which anyone may have written) cannot replace files
    /// elsewhere.
    bool outputs_anywhere = false;
    /// Run chains of sample-by-sample blocks as one fused pass (--no-fuse: each apart).
    bool fuse = true;
    /// Asked by blocks that wait in start() (StartContext::stop_requested): true once the user
    /// wants the run to stop.
    std::function<bool()> stop_check;
};

inline constexpr std::size_t default_chunk_size = 4096;
inline constexpr std::size_t max_chunk_size = std::size_t{1} << 22;

struct PlannedEdge {
    std::size_t from_block, from_port, to_block, to_port;
    SourceLocation where;
};

/// A block instance as the executor runs it. A block applied per channel to a C-channel stream is
/// C instances, named "NAME[CHANNEL]".
struct PlannedBlock {
    std::string name;
    std::size_t lane = 0, lanes = 1; ///< which of a per-channel block's instances this is
    const RegisteredBlock* registered = nullptr;
    SourceLocation where;
    Parameters params;
    std::vector<std::string> defaulted; ///< parameters that took their spec's default
    /// One per channel: the spec's ports (or those a parameter names), a multichannel port
    /// once per channel ("gyro[x]"); input_first[p] is the spec port p's first (size ports + 1).
    std::vector<PortSpec> input_ports, output_ports;
    std::vector<std::size_t> input_first, output_first;
    std::unique_ptr<Block> block;
    std::vector<std::optional<std::size_t>> input_edges; ///< per input channel
    std::vector<std::vector<std::size_t>> output_edges;  ///< per output channel
    std::vector<StreamInfo> inputs, outputs;
    RateChange rate;
    MissingPolicy missing_policy = MissingPolicy::undeclared; ///< its `on_missing`

    const BlockSpec& spec() const { return registered->spec; }
};

/// A block's ports: its spec's, or those a parameter names (outputs_named_by / inputs_named_by).
/// Names that are not identifiers are made so ('-' and spaces become '_'); numbers become colN.
std::vector<PortSpec> effective_ports(const BlockSpec& spec, const Parameters& params,
                                      bool outputs);

struct Plan {
    GraphDocument document;
    std::vector<PlannedBlock> blocks; ///< in execution (topological) order
    std::vector<PlannedEdge> edges;
    std::size_t chunk_size = default_chunk_size;
    std::string provenance;            ///< one line of JSON
    bool strict_missing = false;       ///< --strict or graph.strict_missing
    std::filesystem::path scratch_dir; ///< where blocks and the executor spill to disk
    /// A live source feeds the graph: a stop request ends the live inputs and the run finishes
    /// (outputs written), instead of failing with nothing kept.
    bool live = false;
    bool fuse = true; ///< PlanOptions::fuse
};

/// Checks everything, reporting all errors at once through GraphError.
Plan build_plan(GraphDocument document, const PluginRegistry& registry, const PlanOptions& options);

} // namespace sensorflow::runtime
