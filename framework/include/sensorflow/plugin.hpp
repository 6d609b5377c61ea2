// Registration: a plugin library lists its blocks once,
//
//   SENSORFLOW_PLUGIN("arithmetic", sensorflow::block<Gain>(), sensorflow::block<Offset>())
//
// and exports, through two Boost.DLL aliases, its ABI version (checked before anything else) and
// its manifest. Each block class has `static BlockSpec spec()` and a default constructor.
// Build plugins with hidden visibility (the CMake helper sensorflow_add_plugin does) so that
// two plugins' same-named classes never bind to each other when loaded into one process.
#pragma once

#include "sensorflow/block.hpp"
#include "sensorflow/version.hpp"

#include <boost/dll/alias.hpp>

#include <cstdint>
#include <memory>
#include <vector>

namespace sensorflow {

struct BlockRegistration {
    BlockSpec (*spec)() = nullptr;
    std::unique_ptr<Block> (*create)() = nullptr;
};

struct PluginManifest {
    const char* name = "";
    const char* sdk_version = "";
    std::vector<BlockRegistration> blocks;
};

template <class B>
BlockRegistration block() {
    return {&B::spec, []() -> std::unique_ptr<Block> { return std::make_unique<B>(); }};
}

using PluginAbiFunction = std::uint32_t();
using PluginManifestFunction = const PluginManifest&();

inline constexpr const char* plugin_abi_symbol = "sensorflow_plugin_abi_version";
inline constexpr const char* plugin_manifest_symbol = "sensorflow_plugin_manifest";

} // namespace sensorflow

#define SENSORFLOW_PLUGIN(plugin_name, ...)                                                        \
    namespace sensorflow_plugin_entry {                                                            \
    namespace {                                                                                    \
    std::uint32_t abi_version() { return SENSORFLOW_ABI_VERSION; }                                 \
    const ::sensorflow::PluginManifest& manifest() {                                               \
        static const ::sensorflow::PluginManifest m{plugin_name, SENSORFLOW_SDK_VERSION,           \
                                                    {__VA_ARGS__}};                                \
        return m;                                                                                  \
    }                                                                                              \
    }                                                                                              \
    }                                                                                              \
    BOOST_DLL_ALIAS(sensorflow_plugin_entry::abi_version, sensorflow_plugin_abi_version)           \
    BOOST_DLL_ALIAS(sensorflow_plugin_entry::manifest, sensorflow_plugin_manifest)
