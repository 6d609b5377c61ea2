// Finds plugin libraries, checks their ABI version before anything else, and keeps every block
// type they declare. Each file that fails records why, for `sensorflow plugins`.
#pragma once

#include "runtime/diagnostics.hpp"

#include <sensorflow/plugin.hpp>

#include <boost/dll/shared_library.hpp>

#include <filesystem>
#include <functional>
#include <map>
#include <memory>
#include <string>
#include <vector>

namespace sensorflow::runtime {

struct LoadedPlugin {
    std::filesystem::path file;
    std::string name;
    std::string sdk_version;
    std::vector<std::string> block_types;
};

struct FailedPlugin {
    std::filesystem::path file;
    std::string reason;
};

struct RegisteredBlock {
    BlockSpec spec;
    BlockRegistration registration;
    std::filesystem::path file;
    /// Blocks added in process (add_local) are made by this instead of registration.create.
    std::function<std::unique_ptr<Block>()> make_local;

    std::unique_ptr<Block> create() const {
        return make_local ? make_local() : registration.create();
    }
};

struct TypeConflict {
    std::string type;
    std::filesystem::path first, second;
};

class PluginRegistry {
public:
    PluginRegistry() = default;
    PluginRegistry(const PluginRegistry&) = delete;
    PluginRegistry& operator=(const PluginRegistry&) = delete;

    /// A folder (its libsensorflow_*.so files) or one library file. Missing folders are skipped
    /// silently only when `optional` is set; otherwise they are recorded as failures.
    void load(const std::filesystem::path& path, bool optional = false);

    /// A block type defined by the program that hosts the runtime rather than by a plugin file
    /// (the Python module's array inputs, outputs and Python-written blocks). `origin` is shown
    /// where a plugin file would be. A type already declared is a conflict, as between plugins.
    void add_local(BlockSpec spec, std::function<std::unique_ptr<Block>()> make,
                   const std::string& origin);

    /// Forgets a type added by add_local (a Python block class defined again); plans made
    /// before keep working.
    void remove_local(std::string_view type);

    const RegisteredBlock* find(std::string_view type) const;
    std::vector<std::string> block_types() const;
    const std::map<std::string, RegisteredBlock>& blocks() const { return blocks_; }

    const std::vector<LoadedPlugin>& loaded() const { return loaded_; }
    const std::vector<FailedPlugin>& failed() const { return failed_; }
    const std::vector<TypeConflict>& conflicts() const { return conflicts_; }
    /// Type conflicts are errors for every command that runs a graph.
    void report_conflicts(Diagnostics& out) const;

private:
    void load_file(const std::filesystem::path& file);

    // Libraries stay loaded for the registry's lifetime: blocks hold code from them.
    std::vector<std::unique_ptr<boost::dll::shared_library>> libraries_;
    std::vector<std::filesystem::path> seen_;
    std::map<std::string, RegisteredBlock> blocks_;
    std::vector<std::map<std::string, RegisteredBlock>::node_type> retired_;
    std::vector<LoadedPlugin> loaded_;
    std::vector<FailedPlugin> failed_;
    std::vector<TypeConflict> conflicts_;
};

/// The default search path, in order: the plugin folder of the installation this executable
/// belongs to (build tree or install prefix), then each folder of SENSORFLOW_PLUGIN_PATH.
std::vector<std::filesystem::path> default_plugin_path();

/// The folders of SENSORFLOW_PLUGIN_PATH (colon-separated), in order.
std::vector<std::filesystem::path> plugin_path_from_environment();

} // namespace sensorflow::runtime
