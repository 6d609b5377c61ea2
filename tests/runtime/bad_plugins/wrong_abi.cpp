// A plugin built for another ABI: the loader must refuse it before reading its manifest.
#include <boost/dll/alias.hpp>

#include <cstdint>

namespace {
std::uint32_t abi_version() {
    return 999;
}
} // namespace
BOOST_DLL_ALIAS(abi_version, sensorflow_plugin_abi_version)
