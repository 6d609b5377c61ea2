// Checks a block's parameters against its spec: names, types, limits, choices, required ones;
// fills defaults and resolves paths. Every problem becomes a located diagnostic.
#pragma once

#include "runtime/diagnostics.hpp"
#include "runtime/graph_document.hpp"

#include <sensorflow/params.hpp>
#include <sensorflow/spec.hpp>

#include <filesystem>
#include <optional>

namespace sensorflow::runtime {

struct ResolvedParameters {
    Parameters params;
    std::vector<std::string> defaulted;
};

struct PathBases {
    std::filesystem::path graph_dir;  ///< relative input paths written in the file
    std::filesystem::path output_dir; ///< relative output paths
    /// Output paths may leave output_dir (absolute, or through ".."): --allow-outside-out.
    bool outputs_anywhere = false;
};

/// Returns nothing when any parameter is wrong (the reasons are in `out`).
std::optional<ResolvedParameters> check_parameters(const BlockEntry& entry, const BlockSpec& spec,
                                                   const PathBases& bases, Diagnostics& out);

} // namespace sensorflow::runtime
