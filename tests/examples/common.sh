# shellcheck shell=bash disable=SC2034  # the variables set here are for the scripts sourcing it
# Shared steps of the out-of-tree example tests, sourced by each of them: read the arguments, make
# a temporary folder, install the build to a prefix in it and check the installation, configure and
# build an example folder against that installation.
#
#   source common.sh "$@"      # with the arguments <build dir> <source dir> <cmake> [<c++>] [<config>]
#
# Sets build_dir, source_dir, cmake, cxx, config, work (removed on exit), prefix, log, sensorflow.

if [[ $# -lt 3 ]]; then
  echo "usage: $0 <build dir> <source dir> <cmake> [<c++ compiler>] [<config>]" >&2
  exit 2
fi
build_dir=$1
source_dir=$2
cmake=$3
cxx=${4:-}
config=${5:-}

work=$(mktemp -d -t sensorflow-example.XXXXXX)
trap 'rm -rf "$work"' EXIT
prefix=$work/prefix
log=$work/step.log
sensorflow=$prefix/bin/sensorflow

config_args=()
[[ -n $config ]] && config_args=(--config "$config")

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
# run_invalid <description> <command...>: the command must exit 3 (an invalid graph).
run_invalid() {
  local what=$1 status
  shift
  set +e
  "$@" >"$log" 2>&1
  status=$?
  set -e
  cat "$log"
  [[ $status -eq 3 ]] || fail "$what exited with $status, expected 3 (command: $*)"
}
# figure <name>: the value of a figure `name = value unit` printed by the last run.
figure() {
  local value
  value=$(sed -n "s/^$1 = \([^ ]*\).*/\1/p" "$log")
  [[ -n $value ]] || fail "the run printed no figure '$1'"
  echo "$value"
}
# check <awk condition> <message>: the condition on the awk variables given after it, e.g.
#   check 'v > 0.29 && v < 0.31' "gyro offset $v" -v v="$v"
check() {
  local condition=$1 message=$2
  shift 2
  awk "$@" "BEGIN { exit !($condition) }" || fail "$message"
}

# install_sdk <block type...>: installs the build to $prefix and checks that the installed command
# loads the installed plugins (and not the build tree's), which provide the given block types.
install_sdk() {
  step "install the build to a temporary prefix"
  run "cmake --install of $build_dir (is the build complete? run cmake --build first)" \
    "$cmake" --install "$build_dir" --prefix "$prefix" "${config_args[@]}"
  [[ -x $sensorflow ]] || fail "no installed command at $sensorflow"
  local f type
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
  for type in "$@"; do
    expect_in_log "$type" "installed 'sensorflow blocks'"
  done
}

# build_example <example folder> <plugin target>: configures and builds the folder against the
# installation, with warnings as errors; sets plugin_dir to the folder holding the plugin file.
build_example() {
  local example=$1 target=$2 name found plugin
  name=$(basename "$example")
  step "configure examples/$name against the installation"
  local args=(-S "$example" -B "$work/build-$name" -DCMAKE_PREFIX_PATH="$prefix"
              -DCMAKE_COMPILE_WARNING_AS_ERROR=ON -DCMAKE_FIND_USE_PACKAGE_REGISTRY=OFF)
  [[ -n $cxx ]] && args+=(-DCMAKE_CXX_COMPILER="$cxx")
  run "configure examples/$name with CMAKE_PREFIX_PATH=$prefix" "$cmake" "${args[@]}"
  found=$(sed -n 's/^sensorflow_DIR:PATH=//p' "$work/build-$name/CMakeCache.txt")
  [[ $found == "$prefix"/* ]] || fail "find_package(sensorflow) found '$found', not the installation in $prefix"

  step "build the examples/$name plugin"
  run "build examples/$name" "$cmake" --build "$work/build-$name" -j2 "${config_args[@]}"
  plugin=$(find "$work/build-$name" -name "libsensorflow_$target.so" -print -quit)
  [[ -n $plugin ]] || fail "the build made no libsensorflow_$target.so"
  plugin_dir=$(dirname "$plugin")
}
