#!/usr/bin/env bash
# The `sensorflow` command end to end: exit codes, messages, and that failures leave no output.
set -uo pipefail
sf=$1
src=$2
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
failures=0
passes=0

expect() { # expect CODE PATTERN -- command...
    local code=$1 pattern=$2
    shift 3
    local out
    out=$("$@" 2>&1)
    local got=$?
    if [[ $got -ne $code ]] || ! grep -qE -- "$pattern" <<<"$out"; then
        echo "FAIL: $* -> exit $got (wanted $code), output:"
        echo "$out" | head -20
        echo "  (wanted pattern: $pattern)"
        failures=$((failures + 1))
    else
        passes=$((passes + 1))
    fi
}

demo=$src/graphs/demo/noisy_sine.toml
expect 0 "summary.rms = " -- "$sf" run "$demo" --out "$work/ok"
[[ -f $work/ok/noisy_sine.csv && -f $work/ok/noisy_sine_stats.json ]] || { echo "FAIL: outputs missing"; failures=$((failures + 1)); }
expect 0 "graph is valid" -- "$sf" validate "$demo"
expect 0 "seed = 1   \(default\)" -- "$sf" run "$demo" --dry-run --out "$work/dry"
[[ ! -e $work/dry ]] || { echo "FAIL: dry run wrote files"; failures=$((failures + 1)); }
expect 0 "digraph" -- "$sf" dot "$demo"
# A graph's plugin_path is code: loaded by default, refused with --no-graph-plugins, and a bad
# entry is reported at its own line and column.
probes=$(cd "$(dirname "$sf")/../tests/runtime/probe_plugins" && pwd)
cat > "$work/with_plugins.toml" <<TOML
[graph]
plugin_path = ["$probes", "no_such_folder"]
connections = ["s -> k -> n"]
[blocks.s]
type = "constant"
value = 1.0
samples = 10
[blocks.k]
type = "keep_every"
[blocks.n]
type = "null"
TOML
expect 3 "with_plugins.toml:2:[0-9]+: error: plugin_path: '.*no_such_folder': no such file" -- "$sf" validate "$work/with_plugins.toml"
expect 3 "with_plugins.toml:2:16: error: the graph loads plugin code from '$probes', and graph plugins are refused" -- "$sf" --no-graph-plugins validate "$work/with_plugins.toml"
# Labels are escaped: a unit with a quote still gives a graph Graphviz reads.
cat > "$work/quoted_unit.toml" <<'TOML'
[graph]
connections = ["s -> a"]
[blocks.s]
type = "constant"
value = 1.0
samples = 10
unit = "in\"H2O"
[blocks.a]
type = "stats"
TOML
"$sf" dot "$work/quoted_unit.toml" > "$work/quoted.dot" || { echo "FAIL: dot"; failures=$((failures + 1)); }
if dot -Tsvg "$work/quoted.dot" > "$work/quoted.svg" 2> "$work/dot.err"; then
    passes=$((passes + 1))
else
    echo "FAIL: Graphviz rejects the dot output: $(cat "$work/dot.err")"
    failures=$((failures + 1))
fi
expect 0 "white_noise +Gaussian white noise" -- "$sf" blocks
expect 0 "cutoff|frequency_hz \(real, Hz\) = 1.0" -- "$sf" describe sine
expect 2 "unknown block type 'sinus'" -- "$sf" describe sinus
expect 2 "" -- "$sf" frobnicate
expect 2 "" -- "$sf" run
expect 0 "loaded .*libsensorflow_sources.so" -- "$sf" plugins
expect 0 "Usage|usage" -- "$sf" --help
expect 0 "Usage|usage" -- "$sf" run --help

# Bad graph files: exit 3, located messages.
expect 3 "graph file not found" -- "$sf" run "$work/nope.toml"
expect 3 "is a folder, not a graph file" -- "$sf" run "$work"
printf '[blocks.a\ntype="sine"\n' >"$work/malformed.toml"
expect 3 "malformed.toml:1:[0-9]+: error: malformed TOML" -- "$sf" validate "$work/malformed.toml"
printf '[blocks.a]\ntype="sine"\n' >"$work/nosink.toml"
expect 3 "has no sink" -- "$sf" run "$work/nosink.toml"
: >"$work/empty.toml"
expect 3 "the graph has no blocks" -- "$sf" run "$work/empty.toml"
expect 3 "chunk size must be between 1" -- "$sf" run "$demo" --chunk-size 0 --out "$work/c0"
expect 3 "sample_rate_hz = -100.0 is out of range" -- "$sf" run "$demo" --set signal.sample_rate_hz=-100.0
expect 3 "did you mean 'amplitude'" -- "$sf" run "$demo" --set signal.amplitud=1
mkdir -p "$work/outdir/taken"
expect 3 "output '.*' is a directory" -- "$sf" run "$demo" --out "$work/outdir" --set "file.path=taken"

# Bad data: exit 1, nothing half-written.
printf 'time,x\n0,1\n1,2\n2,3\n3,' >"$work/truncated.csv"
cat >"$work/csv.toml" <<TOML
[graph]
connections = ["src.x -> out.x"]
[blocks.src]
type = "csv_source"
path = "truncated.csv"
columns = ["x"]
sample_rate_hz = 1.0
missing = "error"
[blocks.out]
type = "csv_sink"
path = "copy.csv"
columns = ["x"]
TOML
expect 1 "truncated.csv:5: column 2 \(x\): missing value" -- "$sf" run "$work/csv.toml" --out "$work/data"
[[ -z $(ls -A "$work/data" 2>/dev/null) ]] || { echo "FAIL: a failed run left files: $(ls "$work/data")"; failures=$((failures + 1)); }

# A plugin path entry that is not a shared library is reported, and the rest still works.
printf 'not a library' >"$work/libsensorflow_junk.so"
expect 0 "failed .*libsensorflow_junk.so: not a loadable shared library" -- "$sf" --plugin-path "$work/libsensorflow_junk.so" plugins
expect 0 "failed .*libsensorflow_junk.so" -- "$sf" plugins --plugin-path "$work/libsensorflow_junk.so"

# inspect and response.
printf 'time_s,x\n0,1\n0.01,2\n0.02,3\n0.5,4\n0.51,5\n' >"$work/timed.csv"
expect 0 "gaps \(steps > 3 x median = 30 ms\): 1, .*longest 0.48 s at t = 0.02 s" -- "$sf" inspect "$work/timed.csv"
expect 1 "no column 'when'" -- "$sf" inspect "$work/timed.csv" --time-column when
expect 0 "^frequency_hz,magnitude" -- "$sf" response "$src/graphs/prefilters/lowpass.toml" lp --freqs 1,2
expect 1 "has no frequency response" -- "$sf" response "$src/graphs/prefilters/lowpass.toml" summary
expect 1 "did you mean 'lp'" -- "$sf" response "$src/graphs/prefilters/lowpass.toml" lpp
# A block applied per channel answers for its instances (alike but for the channel).
cat >"$work/per_channel.toml" <<GRAPH
[graph]
connections = ["src.gyro -> ma -> s"]
[blocks.src]
type = "csv_source"
path = "$src/data/mpu6050/rotate-2x360-ccw-z.csv"
sample_rate_hz = 100.0
streams = { gyro = ["gyro_x_dps", "gyro_y_dps", "gyro_z_dps"] }
[blocks.ma]
type = "moving_average"
taps = 5
[blocks.s]
type = "stats"
GRAPH
expect 0 "^50.0,0.2," -- "$sf" response "$work/per_channel.toml" ma --points 3
expect 1 "did you mean .ma.?" -- "$sf" response "$work/per_channel.toml" mx

echo "cli: $passes passed, $failures failed"
[[ $failures -eq 0 ]]
