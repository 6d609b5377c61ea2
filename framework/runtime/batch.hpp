// Many runs of one graph: each input file (bound to a parameter) crossed with each point of a
// parameter grid, on a pool of threads. Plugins are loaded once; every run is its own graph
// instance (blocks keep no global state), so runs share nothing but the read-only registry.
#pragma once

#include "runtime/executor.hpp"
#include "runtime/session.hpp"

#include <atomic>
#include <filesystem>
#include <functional>
#include <map>
#include <string>
#include <vector>

namespace sensorflow::runtime {

struct Sweep {
    std::string parameter;           ///< block.param
    std::vector<std::string> values; ///< TOML spellings
};

/// A batch request that cannot work as written (a bad --sweep, --inputs matching nothing, no
/// --bind where one is needed): a command-line usage error, exit code 2.
class BatchUsageError : public Error {
public:
    using Error::Error;
};

/// `block.param=v1,v2,v3` (commas inside brackets or quotes do not split). Throws
/// BatchUsageError.
Sweep parse_sweep(const std::string& text);

struct BatchRequest {
    std::filesystem::path graph;
    std::vector<std::filesystem::path> includes;
    std::vector<std::string> overrides;        ///< applied to every run
    std::vector<std::filesystem::path> inputs; ///< empty: the graph runs once per grid point
    std::string bind;                          ///< block.param that receives each input's path
    std::vector<Sweep> sweeps;
    std::filesystem::path output_dir = "batch-out";
    std::optional<std::size_t> chunk_size;
    unsigned threads = 1;
    bool resume = false;
    bool strict_missing = false;   ///< --strict: any missing sample fails a run
    bool outputs_anywhere = false; ///< --allow-outside-out
};

/// One run: an input crossed with a grid point.
struct WorkItem {
    std::size_t index = 0;
    std::filesystem::path input;                                   ///< empty without inputs
    std::vector<std::pair<std::string, std::string>> sweep_values; ///< parameter, value
    std::filesystem::path output_dir;
    std::string label; ///< input stem and grid point, for tables and messages
};

enum class ItemStatus { done, failed, skipped, interrupted };

struct ItemResult {
    ItemStatus status = ItemStatus::failed;
    double seconds = 0.0;
    std::uint64_t samples = 0;
    std::string error;
    std::vector<std::pair<std::string, double>> figures; ///< "block.figure", value
};

/// The work items of a request, in a fixed order (inputs outer, grid inner).
std::vector<WorkItem> plan_batch(const BatchRequest& request);

/// Runs one item: its graph with the input bound and the grid point set, outputs into its own
/// folder, and last a provenance file that marks the item complete (for --resume).
ItemResult run_item(const BatchRequest& request, const WorkItem& item,
                    const PluginRegistry& registry, const std::atomic<bool>* stop,
                    const std::function<void(std::uint64_t)>& on_samples);

/// What `--resume` compares: graph hash, parameters, input size and modification time.
std::string provenance_key(const BatchRequest& request, const WorkItem& item);

struct BatchProgress {
    std::atomic<std::uint64_t> samples{0};
    std::atomic<std::size_t> finished{0};
    std::size_t total = 0;
};

/// Runs every item on `request.threads` threads; results in item order.
/// Validates the graph at every grid point (with the first input) before anything runs;
/// BatchUsageError naming the point and the graph's located errors.
void check_batch(const BatchRequest& request, const std::vector<WorkItem>& items,
                 const PluginRegistry& registry);

std::vector<ItemResult> run_batch(const BatchRequest& request, const std::vector<WorkItem>& items,
                                  const PluginRegistry& registry, const std::atomic<bool>* stop,
                                  BatchProgress& progress);

/// summary.csv and summary.json in the output folder (written atomically), one row per item.
void write_summary(const BatchRequest& request, const std::vector<WorkItem>& items,
                   const std::vector<ItemResult>& results);

/// A short table for the terminal.
std::string summary_table(const std::vector<WorkItem>& items,
                          const std::vector<ItemResult>& results);

const char* status_name(ItemStatus status);
/// The run's outcome for summaries: a resumed run is "ok" (whether it was resumed is a column).
const char* outcome_name(ItemStatus status);

} // namespace sensorflow::runtime
