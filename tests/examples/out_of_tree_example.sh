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

# Arguments, the temporary folder, fail/step/run/expect_in_log, install_sdk and build_example.
source "$(dirname "${BASH_SOURCE[0]}")/common.sh"
example=$source_dir/examples/custom_block

install_sdk sine white_noise add stats csv_sink
build_example "$example" rate_of_change

step "describe the block (plugin given by --plugin-path)"
run "sensorflow --plugin-path <build> describe rate_of_change" \
  "$sensorflow" --plugin-path "$plugin_dir" describe rate_of_change
expect_in_log "lag_s (real, s)" "describe rate_of_change (the parameter, its type and unit)"
expect_in_log "limits: 0.0 < lag_s <= 60.0" "describe rate_of_change (the parameter's limits)"

step "run the example graph (plugin given by SENSORFLOW_PLUGIN_PATH)"
out=$work/out
run "sensorflow run examples/custom_block/graph.toml" \
  env SENSORFLOW_PLUGIN_PATH="$plugin_dir" "$sensorflow" run "$example/graph.toml" --out "$out"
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
SENSORFLOW_PLUGIN_PATH="$plugin_dir" "$sensorflow" validate "$work/bad.toml" >"$log" 2>&1
status=$?
set -e
cat "$log"
[[ $status -eq 3 ]] || fail "validate of a graph with lag_s = 0.015 exited with $status, expected 3"
expect_in_log "bad.toml:$lag_line:" "the error's location (line $lag_line of the graph)"
expect_in_log "not a whole number of sample periods" "the error's message"

echo "out-of-tree example: all steps passed"
