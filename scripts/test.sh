#!/usr/bin/env bash
# Sets everything up, builds, and runs the whole test suite; then the same tests built with
# AddressSanitizer and UndefinedBehaviorSanitizer (skip those with SENSORFLOW_SKIP_SANITIZE=1).
# The sanitizer build compiles fixed-size filters up to 4 states only (the rest take the
# dynamic-size code): the fixed-size instantiations dominate its compile time. It leaves the
# Python module out: an ASan-built extension needs the sanitizer preloaded into the interpreter.
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
"$root/scripts/install-deps.sh"
"$root/scripts/build.sh"
ctest --test-dir "$root/build" --output-on-failure -j"$(nproc)"
if [[ ${SENSORFLOW_SKIP_SANITIZE:-0} != 1 ]]; then
  SENSORFLOW_BUILD_DIR=$root/build-sanitize CMAKE_BUILD_TYPE=Debug \
    "$root/scripts/build.sh" -DSENSORFLOW_SANITIZE=ON -DSENSORFLOW_MAX_FIXED_STATES=4 -DSENSORFLOW_BUILD_BENCH=OFF -DSENSORFLOW_WITH_MPI=OFF -DSENSORFLOW_PYTHON=OFF
  ASAN_OPTIONS=detect_leaks=0 ctest --test-dir "$root/build-sanitize" --output-on-failure -j"$(nproc)"
fi
