// A plugin with the right ABI but no manifest symbol.
#include <sensorflow/version.hpp>

#include <boost/dll/alias.hpp>

namespace {
std::uint32_t abi_version() {
    return SENSORFLOW_ABI_VERSION;
}
} // namespace
BOOST_DLL_ALIAS(abi_version, sensorflow_plugin_abi_version)
