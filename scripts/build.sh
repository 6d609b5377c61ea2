#!/usr/bin/env bash
# Configures and builds into build/ (or $SENSORFLOW_BUILD_DIR), Release unless told otherwise.
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
build=${SENSORFLOW_BUILD_DIR:-$root/build}
cmake -S "$root" -B "$build" -DCMAKE_BUILD_TYPE="${CMAKE_BUILD_TYPE:-Release}" "$@" >/dev/null
cmake --build "$build" -j"$(nproc)"
