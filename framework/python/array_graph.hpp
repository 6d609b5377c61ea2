// A graph made to run on a program's arrays: the sources it names are replaced by array_input
// blocks, and every stream it asks for gets an array_output. The rest of the graph, and every check
// the planner makes, is what `sensorflow run` does with the same file.
#pragma once

#include "array_io.hpp"

#include "runtime/plan.hpp"
#include "runtime/session.hpp"

#include <memory>
#include <string>
#include <vector>

namespace sensorflow::python {

/// Arrays in place of one source block.
struct ArrayInputRequest {
    std::string block;
    /// A single port may leave its name empty: it takes the one the graph's connections use.
    /// A rate of 0 takes the replaced block's own `sample_rate_hz`; empty units its `units`
    /// (by column) or `stream_units`.
    FeedLayout layout;
    std::shared_ptr<Feed> feed;
};

struct ArrayRun {
    runtime::Plan plan;
    std::vector<std::shared_ptr<Capture>> captures; ///< one per requested output, in order
};

/// " (text)", or "" for no text: a "did you mean" after a message.
inline std::string in_parentheses(const std::string& text) {
    return text.empty() ? text : " (" + text + ")";
}

/// The array_output block's name for a requested stream ("ekf.signal").
std::string output_block_name(const std::string& stream);

/// Reads, edits, checks and plans the graph. Throws runtime::GraphError with every problem,
/// located in the graph file, or at "inputs" / "outputs[K]" for what the program asked.
ArrayRun prepare_array_run(runtime::GraphRequest request, runtime::PluginRegistry& registry,
                           std::vector<ArrayInputRequest> inputs,
                           const std::vector<std::string>& outputs);

} // namespace sensorflow::python
