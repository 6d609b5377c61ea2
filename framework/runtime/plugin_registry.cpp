#include "runtime/plugin_registry.hpp"

#include "runtime/missing_data.hpp"

#include <algorithm>
#include <cstdlib>
#include <system_error>

namespace sensorflow::runtime {

namespace fs = std::filesystem;

namespace {
bool is_plugin_file_name(const fs::path& p) {
    const std::string name = p.filename().string();
    return name.starts_with("libsensorflow_") && p.extension() == ".so";
}
} // namespace

void PluginRegistry::load(const fs::path& path, bool optional) {
    std::error_code ec;
    if (fs::is_directory(path, ec)) {
        std::vector<fs::path> files;
        for (const auto& entry : fs::directory_iterator(path, ec))
            if (is_plugin_file_name(entry.path())) files.push_back(entry.path());
        std::sort(files.begin(), files.end()); // deterministic order, whatever the file system
        for (const auto& f : files) load_file(f);
    } else if (fs::exists(path, ec)) {
        load_file(path);
    } else if (!optional) {
        failed_.push_back({path, "no such file or folder"});
    }
}

void PluginRegistry::load_file(const fs::path& file) {
    std::error_code ec;
    fs::path canonical = fs::weakly_canonical(file, ec);
    if (ec) canonical = file;
    if (std::find(seen_.begin(), seen_.end(), canonical) != seen_.end()) return;
    seen_.push_back(canonical);

    auto library = std::make_unique<boost::dll::shared_library>();
    try {
        library->load(boost::dll::fs::path(canonical.string()),
                      boost::dll::load_mode::default_mode);
    } catch (const std::exception& e) {
        failed_.push_back({file, std::string("not a loadable shared library: ") + e.what()});
        return;
    }
    if (!library->has(plugin_abi_symbol)) {
        failed_.push_back({file, std::string("not a sensorflow plugin: no symbol '") +
                                     plugin_abi_symbol +
                                     "' (register blocks with SENSORFLOW_PLUGIN)"});
        return;
    }
    const std::uint32_t abi = library->get_alias<PluginAbiFunction>(plugin_abi_symbol)();
    if (abi != abi_version) {
        failed_.push_back({file, "built for plugin ABI " + std::to_string(abi) +
                                     ", this sensorflow has ABI " + std::to_string(abi_version) +
                                     ": rebuild the plugin against SDK " + sdk_version});
        return;
    }
    if (!library->has(plugin_manifest_symbol)) {
        failed_.push_back({file, std::string("no symbol '") + plugin_manifest_symbol +
                                     "' (register blocks with SENSORFLOW_PLUGIN)"});
        return;
    }

    LoadedPlugin info{file, {}, {}, {}};
    try {
        const PluginManifest& manifest =
            library->get_alias<PluginManifestFunction>(plugin_manifest_symbol)();
        info.name = manifest.name;
        info.sdk_version = manifest.sdk_version;
        for (const BlockRegistration& reg : manifest.blocks) {
            BlockSpec spec = reg.spec();
            add_missing_data_parameter(spec);
            const std::string type = spec.type;
            if (auto it = blocks_.find(type); it != blocks_.end()) {
                conflicts_.push_back({type, it->second.file, file});
                continue;
            }
            info.block_types.push_back(type);
            blocks_.emplace(type, RegisteredBlock{std::move(spec), reg, file, {}});
        }
    } catch (const std::exception& e) {
        failed_.push_back({file, std::string("its block declarations failed: ") + e.what()});
        return;
    }
    loaded_.push_back(std::move(info));
    libraries_.push_back(std::move(library));
}

void PluginRegistry::add_local(BlockSpec spec, std::function<std::unique_ptr<Block>()> make,
                               const std::string& origin) {
    add_missing_data_parameter(spec);
    const std::string type = spec.type;
    if (auto it = blocks_.find(type); it != blocks_.end()) {
        conflicts_.push_back({type, it->second.file, origin});
        return;
    }
    blocks_.emplace(type, RegisteredBlock{std::move(spec), {}, origin, std::move(make)});
}

void PluginRegistry::remove_local(std::string_view type) {
    auto it = blocks_.find(std::string(type));
    // The entry is kept (a node keeps its address), so plans made before it stay valid.
    if (it != blocks_.end() && it->second.make_local) retired_.push_back(blocks_.extract(it));
}

const RegisteredBlock* PluginRegistry::find(std::string_view type) const {
    auto it = blocks_.find(std::string(type));
    return it == blocks_.end() ? nullptr : &it->second;
}

std::vector<std::string> PluginRegistry::block_types() const {
    std::vector<std::string> types;
    for (const auto& [type, _] : blocks_) types.push_back(type);
    return types;
}

void PluginRegistry::report_conflicts(Diagnostics& out) const {
    for (const TypeConflict& c : conflicts_)
        out.error({},
                  "block type '" + c.type + "' is declared by two plugins: '" + c.first.string() +
                      "' and '" + c.second.string() + "'",
                  "remove one of the two files from the plugin path, or rename the block type");
}

std::vector<fs::path> default_plugin_path() {
    std::vector<fs::path> path;
    std::error_code ec;
    const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
    const fs::path beside = exe.parent_path() / SENSORFLOW_RELATIVE_PLUGIN_DIR;
    // The folder relative to the executable is this installation's; the configured prefix is
    // only a fallback for executables moved elsewhere (never both: one plugin, one copy).
    if (!ec && fs::is_directory(beside, ec))
        path.push_back(beside.lexically_normal());
    else
        path.push_back(SENSORFLOW_INSTALLED_PLUGIN_DIR);
    for (fs::path& folder : plugin_path_from_environment()) path.push_back(std::move(folder));
    return path;
}

std::vector<fs::path> plugin_path_from_environment() {
    std::vector<fs::path> path;
    if (const char* env = std::getenv("SENSORFLOW_PLUGIN_PATH")) {
        std::string_view list(env);
        while (!list.empty()) {
            const auto colon = list.find(':');
            const std::string_view item = list.substr(0, colon);
            if (!item.empty()) path.emplace_back(std::string(item));
            if (colon == std::string_view::npos) break;
            list.remove_prefix(colon + 1);
        }
    }
    return path;
}

} // namespace sensorflow::runtime
