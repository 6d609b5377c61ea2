#!/usr/bin/env bash
# The command with missing data: the report on stderr (also with --quiet), --strict's exit code,
# and no output left by a strict failure.
set -euo pipefail
sensorflow=$1
here=$2
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
fail() { echo "FAIL: $*"; exit 1; }

{
  echo "x,y"
  for i in $(seq 0 999); do
    if [[ $i == 300 || $i == 301 || $i == 700 ]]; then echo ",$i"; else echo "$((i % 17)),$i"; fi
  done
} > "$work/data.csv"
cat > "$work/g.toml" <<'TOML'
[graph]
connections = ["src.x -> lp -> out.x"]
[blocks.src]
type = "csv_source"
path = "data.csv"
columns = ["x"]
sample_rate_hz = 10.0
[blocks.lp]
type = "exponential_smoothing"
tau_s = 0.5
[blocks.out]
type = "csv_sink"
path = "o.csv"
columns = ["x"]
TOML

"$sensorflow" run "$work/g.toml" --out "$work/out" -q 2> "$work/err" > "$work/stdout" ||
  fail "run with missing data failed"
grep -q "missing data met by 2 block input(s):" "$work/err" || fail "no report: $(cat "$work/err")"
grep -q "lp (exponential_smoothing) input 'in' from src.x: 3 samples missing in 2 gaps; first at sample 300 (t = 30 s), longest 2 samples at sample 300 (t = 30 s)" "$work/err" ||
  fail "report lines: $(cat "$work/err")"
grep -q "restart: output missing while the input is" "$work/err" || fail "policy not said"
[[ ! -s "$work/stdout" ]] || fail "--quiet printed figures"
"$sensorflow" run "$work/g.toml" --out "$work/out" > "$work/stdout" 2> /dev/null
grep -q "^lp.in.missing_samples = 3" "$work/stdout" || fail "figure missing: $(cat "$work/stdout")"

rm -rf "$work/out"
set +e
"$sensorflow" run "$work/g.toml" --out "$work/out" --strict 2> "$work/err"
code=$?
set -e
[[ $code == 1 ]] || fail "--strict exit code $code"
grep -q "'src.x' has a missing (NaN) sample at sample 300 (t = 30 s)" "$work/err" ||
  fail "strict message: $(cat "$work/err")"
[[ ! -e "$work/out/o.csv" ]] || fail "a strict failure left an output"

"$sensorflow" describe butterworth | grep -q "^missing samples: restart: " || fail "describe"
"$sensorflow" validate "$work/g.toml" | grep -q "missing samples: restart" || fail "plan"

# batch: the figures reach the summary; --strict fails the run, exit 1.
"$sensorflow" batch "$work/g.toml" --inputs "$work/data.csv" --bind src.path --out "$work/batch" -q \
  > /dev/null 2>&1 || fail "batch failed"
head -1 "$work/batch/summary.csv" | grep -q "lp.in.missing_samples" ||
  fail "summary columns: $(head -1 "$work/batch/summary.csv")"
set +e
"$sensorflow" batch "$work/g.toml" --inputs "$work/data.csv" --bind src.path --out "$work/strict" \
  -q --strict > /dev/null 2>&1
code=$?
set -e
[[ $code == 1 ]] || fail "batch --strict exit code $code"
grep -q "strict" "$work/strict/summary.csv" || fail "batch --strict: no reason in the summary"

# inspect reports time faults with their lines.
{
  echo "time_s,x"
  for i in $(seq 0 99); do
    if [[ $i == 40 ]]; then echo "99999999999,5"; elif [[ $i == 60 ]]; then echo "0.59,1"; else echo "0.$(printf %02d $i),1"; fi
  done
} > "$work/faults.csv"
"$sensorflow" inspect "$work/faults.csv" > "$work/inspect" || fail "inspect failed"
grep -q "faults.csv:42: wild time 99999999999.0 s between 0.39 s and 0.41 s: row dropped" "$work/inspect" ||
  fail "inspect: $(cat "$work/inspect")"
grep -q "faults.csv:62: duplicate time 0.59 s" "$work/inspect" || fail "inspect duplicate"
# A csv_source with a time column reads a pipe: the file is opened once.
cat > "$work/timed.toml" <<'TOML'
[graph]
connections = ["src.x -> out.x"]
[blocks.src]
type = "csv_source"
path = "faults.csv"
columns = ["x"]
time_column = "time_s"
bad_time = "drop"
[blocks.out]
type = "csv_sink"
path = "piped.csv"
columns = ["x"]
TOML
mkfifo "$work/pipe.csv"
cat "$work/faults.csv" > "$work/pipe.csv" &
timeout 20 "$sensorflow" run "$work/timed.toml" --set "src.path=$work/pipe.csv" --out "$work" -q \
  2> /dev/null || fail "reading a pipe failed"
[[ $(wc -l < "$work/piped.csv") == 99 ]] || fail "pipe: $(wc -l < "$work/piped.csv") lines, not 99"
echo "missing data CLI: all checks passed"
