// Versions a plugin is built against. The runtime refuses a plugin whose ABI version differs from
// its own before touching anything else in it: the SDK's classes cross the library boundary as C++
// objects, so their layout is the contract.
#pragma once

#include <cstdint>

#define SENSORFLOW_SDK_VERSION "0.1.0"
#define SENSORFLOW_ABI_VERSION 7u

namespace sensorflow {
inline constexpr const char* sdk_version = SENSORFLOW_SDK_VERSION;
inline constexpr std::uint32_t abi_version = SENSORFLOW_ABI_VERSION;
} // namespace sensorflow
