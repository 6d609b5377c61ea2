#!/usr/bin/env bash
# The out-of-tree plugin walk-through of examples/custom_block/README.md, step by step: install this
# build to a temporary prefix, build the example plugin against that installation with
# find_package(sensorflow), run the installed `sensorflow` on the example's graph and check its
# outputs, its reported figure, `describe` and an error located in the graph file.
#
#   out_of_tree_example.sh <build dir> <source dir> <cmake> [<c++ compiler>] [<config>]
#
# Needs a complete build (ctest runs after `cmake --build`, as in CI).
set -euo pipefail

if [[ $# -lt 3 ]]; then
  echo "usage: $0 <build dir> <source dir> <cmake> [<c++ compiler>] [<config>]" >&2
  exit 2
fi
build_dir=$1
source_dir=$2
cmake=$3
cxx=${4:-}
config=${5:-}
example=$source_dir/examples/custom_block

work=$(mktemp -d -t sensorflow-example.XXXXXX)
trap 'rm -rf "$work"' EXIT
prefix=$work/prefix
log=$work/step.log

fail() {
  echo "FAILED: $*" >&2
  if [[ -s $log ]]; then
    echo "---- output of the failed step ----" >&2
    tail -n 60 "$log" >&2
    echo "-----------------------------------" >&2
  fi
  exit 1
}
step() { echo "== $*"; }
# run <description> <command...>: runs the command with its output in $log, fails loudly.
run() {
  local what=$1
  shift
  if ! "$@" >"$log" 2>&1; then fail "$what (command: $*)"; fi
}
expect_in_log() {
  grep -q -- "$1" "$log" || fail "$2: expected '$1' in the output"
}

config_args=()
[[ -n $config ]] && config_args=(--config "$config")

step "install the build to a temporary prefix"
run "cmake --install of $build_dir (is the build complete? run cmake --build first)" \
  "$cmake" --install "$build_dir" --prefix "$prefix" "${config_args[@]}"
sensorflow=$prefix/bin/sensorflow
[[ -x $sensorflow ]] || fail "no installed command at $sensorflow"
for f in include/sensorflow/sdk.hpp lib*/cmake/sensorflow/sensorflowConfig.cmake \
         lib*/cmake/sensorflow/sensorflowConfigVersion.cmake \
         lib*/cmake/sensorflow/SensorflowPlugin.cmake; do
  compgen -G "$prefix/$f" >/dev/null || fail "not installed: $f"
done

step "the installed command finds the installed plugins"
run "installed 'sensorflow plugins'" env -u SENSORFLOW_PLUGIN_PATH "$sensorflow" plugins
expect_in_log "loaded  $prefix/" "installed 'sensorflow plugins' (plugins loaded from the prefix)"
if grep -q "^loaded  $build_dir" "$log"; then fail "the installed command loaded plugins of the build tree"; fi
if grep -q "^failed" "$log"; then fail "a plugin of the installation failed to load"; fi
run "installed 'sensorflow blocks'" env -u SENSORFLOW_PLUGIN_PATH "$sensorflow" blocks
for type in sine white_noise add stats csv_sink; do
  expect_in_log "$type" "installed 'sensorflow blocks'"
done

step "configure the example against the installation"
cmake_args=(-S "$example" -B "$work/build" -DCMAKE_PREFIX_PATH="$prefix"
            -DCMAKE_COMPILE_WARNING_AS_ERROR=ON -DCMAKE_FIND_USE_PACKAGE_REGISTRY=OFF)
[[ -n $cxx ]] && cmake_args+=(-DCMAKE_CXX_COMPILER="$cxx")
run "configure examples/custom_block with CMAKE_PREFIX_PATH=$prefix" "$cmake" "${cmake_args[@]}"
found=$(sed -n 's/^sensorflow_DIR:PATH=//p' "$work/build/CMakeCache.txt")
[[ $found == "$prefix"/* ]] || fail "find_package(sensorflow) found '$found', not the installation in $prefix"

step "build the example plugin"
run "build examples/custom_block" "$cmake" --build "$work/build" -j2 "${config_args[@]}"
plugin=$(find "$work/build" -name 'libsensorflow_rate_of_change.so' -print -quit)
[[ -n $plugin ]] || fail "the build made no libsensorflow_rate_of_change.so"

step "describe the block (plugin given by --plugin-path)"
run "sensorflow --plugin-path <build> describe rate_of_change" \
  "$sensorflow" --plugin-path "$(dirname "$plugin")" describe rate_of_change
expect_in_log "lag_s (real, s)" "describe rate_of_change (the parameter, its type and unit)"
expect_in_log "limits: 0.0 < lag_s <= 60.0" "describe rate_of_change (the parameter's limits)"

step "run the example graph (plugin given by SENSORFLOW_PLUGIN_PATH)"
out=$work/out
run "sensorflow run examples/custom_block/graph.toml" \
  env SENSORFLOW_PLUGIN_PATH="$(dirname "$plugin")" "$sensorflow" run "$example/graph.toml" --out "$out"
cat "$log"
expect_in_log "acceleration.max_abs_rate = " "the block's reported figure"
# The 0.5 Hz, 2 deg/s sine changes at up to 2 pi 0.5 x 2 = 6.28 deg/s^2; the 0.1 s lag barely
# lowers that and the noise barely adds to it.
max_rate=$(sed -n 's/^acceleration\.max_abs_rate = \([^ ]*\).*/\1/p' "$log")
awk -v r="$max_rate" 'BEGIN { exit !(r > 5.5 && r < 7.0) }' ||
  fail "acceleration.max_abs_rate = $max_rate, expected about 6.3 deg/s^2"
expect_in_log "acceleration.max_abs_rate = [^ ]* deg/s^2" "the unit of the reported figure"
[[ -s $out/acceleration.csv ]] || fail "no output $out/acceleration.csv"
[[ -s $out/acceleration_stats.json ]] || fail "no output $out/acceleration_stats.json"
rows=$(($(wc -l <"$out/acceleration.csv") - 1))
[[ $rows -eq 2000 ]] || fail "acceleration.csv has $rows rows, expected 2000 (20 s at 100 Hz)"
head -n 1 "$out/acceleration.csv" | grep -q '^time_s,acceleration$' || fail "acceleration.csv header"

step "an impossible lag is reported at its place in the graph file"
sed 's/^lag_s = 0\.1$/lag_s = 0.015/' "$example/graph.toml" >"$work/bad.toml"
grep -q '^lag_s = 0.015$' "$work/bad.toml" || fail "could not write the bad graph (lag_s line changed?)"
lag_line=$(grep -n '^lag_s = ' "$work/bad.toml" | cut -d: -f1)
set +e
SENSORFLOW_PLUGIN_PATH="$(dirname "$plugin")" "$sensorflow" validate "$work/bad.toml" >"$log" 2>&1
status=$?
set -e
cat "$log"
[[ $status -eq 3 ]] || fail "validate of a graph with lag_s = 0.015 exited with $status, expected 3"
expect_in_log "bad.toml:$lag_line:" "the error's location (line $lag_line of the graph)"
expect_in_log "not a whole number of sample periods" "the error's message"

echo "out-of-tree example: all steps passed"
